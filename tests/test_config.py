"""Scene config loading and validation (phasefield.io.config)."""

from __future__ import annotations

import copy
import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from phasefield.errors import ConfigError, PhasefieldError
from phasefield.io.config import GRID_SPEC, SOLVER_SPEC, load_scene, scene_to_config
from phasefield.scene import GridSettings, Scene, SolverSettings, Sphere

CONFIGS = Path(__file__).resolve().parents[1] / "configs"


def base() -> dict:
    """A valid two-sphere fixed-volume config."""
    return {
        "spheres": [
            {"center": [0, 0, -1.05], "radius": 1.0, "contact_angle": 30},
            {"center": [0, 0, 1.05], "radius": 1.0, "contact_angle": 30},
        ],
        "liquid": {"volume": 0.05},
    }


def error_of(config) -> ConfigError:
    """The ConfigError raised by load_scene(config)."""
    with pytest.raises(ConfigError) as info:
        load_scene(config)
    err = info.value
    assert "\n" not in str(err), f"message is not one line: {str(err)!r}"
    assert isinstance(err, PhasefieldError) and isinstance(err, ValueError)
    return err


def without_scene_config(scene: Scene) -> Scene:
    """The scene with its raw config dropped, to compare the validated content only."""
    return dataclasses.replace(scene, config={})


# --------------------------------------------------------------------------
# valid configs
# --------------------------------------------------------------------------


def test_minimal_config_loads_with_defaults():
    scene = load_scene(base())
    assert scene.spheres == (Sphere((0.0, 0.0, -1.05), 1.0, 30.0), Sphere((0.0, 0.0, 1.05), 1.0, 30.0))
    assert scene.volume == 0.05 and scene.pressure is None and scene.mode == "fixed_volume"
    assert scene.surface_tension == 1.0
    # auto resolves to the (r, z) grid: the two spheres are coaxial
    assert scene.grid == dataclasses.replace(GridSettings(), axisymmetric=True) and scene.solver == SolverSettings()
    assert all(isinstance(c, float) for c in scene.spheres[0].center)


def test_config_is_the_raw_dict_as_given_and_a_copy():
    raw = base()
    scene = load_scene(raw)
    assert scene.config == raw
    raw["spheres"][0]["radius"] = 5.0
    assert scene.config["spheres"][0]["radius"] == 1.0


def test_full_config_loads():
    raw = base()
    raw["liquid"] = {"pressure": -3}
    raw["surface_tension"] = 0.072
    raw["grid"] = {
        "spacing": 0.02,
        "interface_width": 0.03,
        "cells_per_width": 2,
        "solid_margin": 4,
        "box_margin": 3,
        "max_cells": 1_000_000,
    }
    raw["solver"] = {
        "method": "cahn-hilliard",
        "max_iterations": 100,
        "energy_tol": 1e-8,
        "pressure_tol": 1e-2,
        "force_tol": 0,
        "check_every": 10,
        "history": 5,
        "time_step": 0.1,
    }
    scene = load_scene(raw)
    assert scene.pressure == -3.0 and scene.volume is None and scene.mode == "fixed_pressure"
    assert scene.grid.spacing == 0.02 and scene.grid.max_cells == 1_000_000
    assert scene.solver.method == "cahn-hilliard" and scene.solver.time_step == 0.1
    assert isinstance(scene.grid.cells_per_width, float)


def test_single_sphere_and_null_auto_settings():
    raw = {
        "spheres": [{"center": [0, 0, 0], "radius": 2, "contact_angle": 180}],
        "liquid": {"volume": 1},
        "grid": {"spacing": None},
        "solver": None,
    }
    scene = load_scene(raw)
    assert scene.grid.spacing is None and scene.solver == SolverSettings()


def test_integral_float_accepted_for_integers():
    raw = base()
    raw["grid"] = {"max_cells": 4e7}
    assert load_scene(raw).grid.max_cells == 40_000_000


def test_numpy_values_accepted():
    raw = base()
    raw["spheres"][0]["center"] = np.array([0.0, 0.0, -1.05])
    raw["spheres"][0]["radius"] = np.float64(1.0)
    raw["solver"] = {"history": np.int64(4)}
    scene = load_scene(raw)
    assert scene.spheres[0].radius == 1.0 and scene.solver.history == 4


def test_slight_overlap_tolerated():
    raw = base()
    raw["spheres"][1]["center"] = [0, 0, 0.96]  # overlap 0.04 < 5% of radius 1
    load_scene(raw)


@pytest.mark.parametrize("path", sorted(CONFIGS.glob("*.yaml")), ids=lambda p: p.name)
def test_every_shipped_config_loads(path):
    """Every scene of configs/ loads; a study (study_*.yaml) loads with every point's scene."""
    if path.name.startswith("study_"):
        from phasefield.study import load_study

        scenes = [load_scene(p.config) for p in load_study(path).points]
    else:
        scenes = [load_scene(path)]
    for scene in scenes:
        assert scene.spheres and (scene.volume is None) != (scene.pressure is None)


@pytest.mark.parametrize("name", ["pendular.yaml", "pendular_pressure.yaml"])
def test_shipped_configs_load(name):
    scene = load_scene(CONFIGS / name)
    assert len(scene.spheres) == 2
    assert [s.radius for s in scene.spheres] == [1.0, 1.0]
    assert [s.center[2] for s in scene.spheres] == [-1.05, 1.05]
    assert all(s.contact_angle == 30 for s in scene.spheres)
    if name == "pendular.yaml":
        assert scene.volume == 0.05
    else:
        assert scene.pressure == -5.0


def test_yaml_file_with_exponent_floats(tmp_path):
    # PyYAML (YAML 1.1) would read 1e-9 as a string; our loader must not.
    path = tmp_path / "scene.yaml"
    path.write_text(
        "spheres:\n  - {center: [0, 0, 0], radius: 1, contact_angle: 0}\n"
        "liquid: {volume: 5e-2}\nsolver: {energy_tol: 1e-9, max_iterations: 2e3}\n"
    )
    scene = load_scene(path)
    assert scene.volume == 0.05 and scene.solver.energy_tol == 1e-9 and scene.solver.max_iterations == 2000
    assert load_scene(str(path)).volume == 0.05


def test_load_scene_rejects_other_types():
    with pytest.raises(TypeError):
        load_scene(42)


# --------------------------------------------------------------------------
# round trip
# --------------------------------------------------------------------------


def test_round_trip_of_a_full_scene():
    raw = base()
    raw["grid"] = {"spacing": 0.01}
    raw["solver"] = {"method": "cahn-hilliard", "time_step": 0.5}
    scene = load_scene(raw)
    config = scene_to_config(scene)
    again = load_scene(config)
    assert without_scene_config(again) == without_scene_config(scene)
    # complete: every setting spelled out
    assert set(config["grid"]) == {f.name for f in dataclasses.fields(GridSettings)}
    assert set(config["solver"]) == {f.name for f in dataclasses.fields(SolverSettings)}
    assert scene_to_config(again) == config


def test_round_trip_through_yaml(tmp_path):
    import yaml

    scene = load_scene({**base(), "liquid": {"pressure": -2.5}})
    path = tmp_path / "scene.yaml"
    path.write_text(yaml.safe_dump(scene_to_config(scene)))
    assert without_scene_config(load_scene(path)) == without_scene_config(scene)


def test_specs_cover_every_dataclass_field():
    # A setting added to GridSettings/SolverSettings must also be made loadable.
    assert set(GRID_SPEC) == {f.name for f in dataclasses.fields(GridSettings)}
    assert set(SOLVER_SPEC) == {f.name for f in dataclasses.fields(SolverSettings)}


# --------------------------------------------------------------------------
# validation errors
# --------------------------------------------------------------------------


def mutate(path: tuple, value=None, delete: bool = False) -> dict:
    """A copy of base() with the item at ``path`` set to ``value`` (or deleted)."""
    raw = base()
    node = raw
    for key in path[:-1]:
        node = node[key]
    if delete:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return raw


CASES = [
    # (id, config, expected field, words expected in the reason)
    ("missing spheres", mutate(("spheres",), delete=True), "spheres", "missing"),
    ("missing liquid", mutate(("liquid",), delete=True), "liquid", "missing"),
    ("missing radius", mutate(("spheres", 1, "radius"), delete=True), "spheres[1].radius", "missing"),
    ("missing center", mutate(("spheres", 0, "center"), delete=True), "spheres[0].center", "missing"),
    ("missing angle", mutate(("spheres", 0, "contact_angle"), delete=True), "spheres[0].contact_angle", "missing"),
    ("radius zero", mutate(("spheres", 1, "radius"), 0), "spheres[1].radius", "> 0"),
    ("radius negative", mutate(("spheres", 0, "radius"), -1.0), "spheres[0].radius", "> 0"),
    ("radius string", mutate(("spheres", 0, "radius"), "1.0"), "spheres[0].radius", "number"),
    ("radius bool", mutate(("spheres", 0, "radius"), True), "spheres[0].radius", "boolean"),
    ("radius nan", mutate(("spheres", 0, "radius"), float("nan")), "spheres[0].radius", "finite"),
    ("radius inf", mutate(("spheres", 0, "radius"), float("inf")), "spheres[0].radius", "finite"),
    ("radius null", mutate(("spheres", 0, "radius"), None), "spheres[0].radius", "null"),
    ("angle above 180", mutate(("spheres", 0, "contact_angle"), 181), "spheres[0].contact_angle", "[0, 180]"),
    ("angle negative", mutate(("spheres", 1, "contact_angle"), -0.5), "spheres[1].contact_angle", "[0, 180]"),
    ("center of 2", mutate(("spheres", 0, "center"), [0, 0]), "spheres[0].center", "3 numbers"),
    ("center scalar", mutate(("spheres", 0, "center"), 0.0), "spheres[0].center", "3 numbers"),
    ("center string", mutate(("spheres", 0, "center"), "0 0 0"), "spheres[0].center", "3 numbers"),
    ("center item", mutate(("spheres", 0, "center"), [0, "a", 0]), "spheres[0].center[1]", "number"),
    ("center nan", mutate(("spheres", 0, "center"), [0, 0, float("nan")]), "spheres[0].center[2]", "finite"),
    ("sphere not mapping", mutate(("spheres", 1), [0, 0, 1]), "spheres[1]", "mapping"),
    ("spheres not list", mutate(("spheres",), {"center": [0, 0, 0]}), "spheres", "list"),
    ("spheres empty", mutate(("spheres",), []), "spheres", "at least one"),
    ("volume zero", mutate(("liquid", "volume"), 0), "liquid.volume", "> 0"),
    ("volume negative", mutate(("liquid", "volume"), -0.05), "liquid.volume", "> 0"),
    ("volume string", mutate(("liquid", "volume"), "0.05"), "liquid.volume", "number"),
    ("volume bool", mutate(("liquid", "volume"), False), "liquid.volume", "boolean"),
    ("volume inf", mutate(("liquid", "volume"), math.inf), "liquid.volume", "finite"),
    ("both volume and pressure", mutate(("liquid", "pressure"), -3.0), "liquid", "not both"),
    ("neither volume nor pressure", mutate(("liquid",), {}), "liquid", "one of"),
    ("liquid not mapping", mutate(("liquid",), 0.05), "liquid", "mapping"),
    ("pressure nan", mutate(("liquid",), {"pressure": float("nan")}), "liquid.pressure", "finite"),
    ("surface tension zero", mutate(("surface_tension",), 0), "surface_tension", "> 0"),
    ("surface tension bool", mutate(("surface_tension",), True), "surface_tension", "boolean"),
    ("spacing zero", mutate(("grid",), {"spacing": 0}), "grid.spacing", "> 0"),
    ("spacing negative", mutate(("grid",), {"spacing": -0.02}), "grid.spacing", "> 0"),
    ("interface width zero", mutate(("grid",), {"interface_width": 0.0}), "grid.interface_width", "> 0"),
    ("max_cells fractional", mutate(("grid",), {"max_cells": 2.5}), "grid.max_cells", "integer"),
    ("max_cells bool", mutate(("grid",), {"max_cells": True}), "grid.max_cells", "integer"),
    ("max_cells string", mutate(("grid",), {"max_cells": "many"}), "grid.max_cells", "integer"),
    ("grid not mapping", mutate(("grid",), [0.02]), "grid", "mapping"),
    ("solver method", mutate(("solver",), {"method": "newton"}), "solver.method", "lbfgs"),
    ("solver method type", mutate(("solver",), {"method": 1}), "solver.method", "lbfgs"),
    ("max_iterations fractional", mutate(("solver",), {"max_iterations": 10.5}), "solver.max_iterations", "integer"),
    ("max_iterations negative", mutate(("solver",), {"max_iterations": -1}), "solver.max_iterations", ">= 0"),
    ("check_every zero", mutate(("solver",), {"check_every": 0}), "solver.check_every", ">= 1"),
    ("history string", mutate(("solver",), {"history": "10"}), "solver.history", "integer"),
    ("energy_tol negative", mutate(("solver",), {"energy_tol": -1e-9}), "solver.energy_tol", ">= 0"),
    ("time_step zero", mutate(("solver",), {"time_step": 0}), "solver.time_step", "> 0"),
]


@pytest.mark.parametrize("config, field, words", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_validation_error(config, field, words):
    err = error_of(config)
    assert err.field == field
    assert words in err.reason
    assert str(err).startswith(field)


@pytest.mark.parametrize(
    "path, typo, suggestion, field",
    [
        ((), "sphere", "spheres", "sphere"),
        ((), "surface_tenson", "surface_tension", "surface_tenson"),
        (("spheres", 0), "radus", "radius", "spheres[0].radus"),
        (("spheres", 1), "contact_angel", "contact_angle", "spheres[1].contact_angel"),
        (("liquid",), "volum", "volume", "liquid.volum"),
        (("grid",), "spaceing", "spacing", "grid.spaceing"),
        (("solver",), "max_iteration", "max_iterations", "solver.max_iteration"),
    ],
)
def test_unknown_key_did_you_mean(path, typo, suggestion, field):
    raw = base()
    raw.setdefault("grid", {})
    raw.setdefault("solver", {})
    node = raw
    for key in path:
        node = node[key]
    # rename a key when the typo stands for one that is there (so the typo is the only error)
    if suggestion in node:
        node[typo] = node.pop(suggestion)
    else:
        node[typo] = 1
    err = error_of(raw)
    assert err.field == field
    assert f"did you mean '{suggestion}'?" in err.reason


def test_unknown_key_without_close_match_lists_allowed():
    raw = base()
    raw["zzz"] = 1
    err = error_of(raw)
    assert err.field == "zzz" and "allowed keys" in err.reason and "spheres" in err.reason


def test_solver_method_did_you_mean():
    err = error_of(mutate(("solver",), {"method": "cahn_hilliard"}))
    assert "did you mean 'cahn-hilliard'?" in err.reason


def test_solver_preconditioner_is_one_of_the_known():
    err = error_of(mutate(("solver",), {"preconditioner": "multigrid"}))
    assert err.field == "solver.preconditioner" and "bulk_hessian" in err.reason and "diagonal" in err.reason


def test_overlapping_spheres_named():
    raw = base()
    raw["spheres"].append({"center": [5, 0, 0], "radius": 1, "contact_angle": 0})
    raw["spheres"].append({"center": [5, 0, 1.5], "radius": 0.5, "contact_angle": 0})  # overlaps sphere 2 by 0.0
    raw["spheres"].append({"center": [5, 0, 1.4], "radius": 0.5, "contact_angle": 0})  # overlaps 2 and 3
    err = error_of(raw)
    assert err.field == "spheres"
    assert "spheres[2] and spheres[4]" in err.reason
    assert "5%" in err.reason


def test_coincident_spheres():
    raw = base()
    raw["spheres"][1]["center"] = [0, 0, -1.05]
    err = error_of(raw)
    assert err.field == "spheres" and "spheres[0] and spheres[1]" in err.reason


# --------------------------------------------------------------------------
# files
# --------------------------------------------------------------------------


def test_missing_file(tmp_path):
    path = tmp_path / "nope.yaml"
    err = error_of(path)
    assert err.field == str(path) and "no such file" in err.reason


def test_directory_instead_of_file(tmp_path):
    err = error_of(tmp_path)
    assert err.field == str(tmp_path)


def test_yaml_syntax_error(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("spheres:\n  - {center: [0, 0, 0], radius: 1\nliquid: {volume: 1}\n")
    err = error_of(path)
    assert err.field == str(path)
    assert "invalid YAML at line" in err.reason


def test_yaml_tab_indentation_error(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("liquid:\n\tvolume: 1\n")
    err = error_of(path)
    assert err.field == str(path) and "invalid YAML" in err.reason


def test_yaml_duplicate_key(tmp_path):
    path = tmp_path / "dup.yaml"
    path.write_text("spheres:\n  - {center: [0, 0, 0], radius: 1, radius: 2, contact_angle: 0}\nliquid: {volume: 1}\n")
    err = error_of(path)
    assert err.field == str(path) and "duplicate key 'radius'" in err.reason


def test_empty_file(tmp_path):
    path = tmp_path / "empty.yaml"
    path.write_text("# nothing\n")
    err = error_of(path)
    assert err.field == str(path) and "empty" in err.reason


def test_binary_file(tmp_path):
    path = tmp_path / "binary.yaml"
    path.write_bytes(b"\xff\xfe\x00\x81garbage")
    err = error_of(path)
    assert err.field == str(path)


def test_top_level_not_a_mapping(tmp_path):
    path = tmp_path / "list.yaml"
    path.write_text("- 1\n- 2\n")
    err = error_of(path)
    assert err.field == str(path) and "mapping" in err.reason


def test_error_in_file_names_field(tmp_path):
    path = tmp_path / "scene.yaml"
    path.write_text("spheres:\n  - {center: [0, 0, 0], radius: -1, contact_angle: 0}\nliquid: {volume: 1}\n")
    err = error_of(path)
    assert err.field == "spheres[0].radius"


# --------------------------------------------------------------------------
# property tests
# --------------------------------------------------------------------------

finite = st.floats(min_value=-100, max_value=100, allow_nan=False)


@st.composite
def valid_configs(draw) -> dict:
    """Random valid configs: spheres in a row along a random direction, never overlapping."""
    n = draw(st.integers(1, 5))
    radii = draw(st.lists(st.floats(0.05, 3.0), min_size=n, max_size=n))
    gaps = draw(st.lists(st.floats(0.0, 1.0), min_size=n, max_size=n))
    origin = np.array(draw(st.lists(finite, min_size=3, max_size=3)))
    direction = np.array(draw(st.sampled_from([(1, 0, 0), (0, 1, 0), (0, 0, 1), (0.6, 0.8, 0)])), dtype=float)
    spheres, s = [], 0.0
    for i, r in enumerate(radii):
        if i:
            s += radii[i - 1] + r + gaps[i]
        center = origin + s * direction
        angle = draw(st.one_of(st.floats(0, 180), st.integers(0, 180)))
        spheres.append({"center": [float(c) for c in center], "radius": r, "contact_angle": angle})
    if draw(st.booleans()):
        liquid = {"volume": draw(st.floats(1e-6, 10.0))}
    else:
        liquid = {"pressure": draw(finite)}
    config = {"spheres": spheres, "liquid": liquid}
    if draw(st.booleans()):
        config["surface_tension"] = draw(st.floats(1e-3, 100.0))
    if draw(st.booleans()):
        config["grid"] = draw(
            st.fixed_dictionaries(
                {},
                optional={
                    "spacing": st.one_of(st.none(), st.floats(1e-3, 1.0)),
                    "interface_width": st.one_of(st.none(), st.floats(1e-3, 1.0)),
                    "cells_per_width": st.floats(0.5, 4.0),
                    "max_cells": st.integers(1, 10**8),
                },
            )
        )
    if draw(st.booleans()):
        config["solver"] = draw(
            st.fixed_dictionaries(
                {},
                optional={
                    "method": st.sampled_from(["lbfgs", "cahn-hilliard"]),
                    "max_iterations": st.integers(0, 10**6),
                    "energy_tol": st.floats(0, 1e-3),
                    "check_every": st.integers(1, 1000),
                    "time_step": st.one_of(st.none(), st.floats(1e-6, 1.0)),
                },
            )
        )
    return config


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(valid_configs())
def test_random_valid_configs_load_and_round_trip(config):
    scene = load_scene(config)
    assert len(scene.spheres) == len(config["spheres"])
    assert (scene.volume is None) != (scene.pressure is None)
    again = load_scene(scene_to_config(scene))
    assert without_scene_config(again) == without_scene_config(scene)


BAD_VALUES = st.one_of(
    st.just(float("nan")),
    st.just(float("inf")),
    st.just(-float("inf")),
    st.booleans(),
    st.text(max_size=5),
    st.none(),
    st.just([1.0]),
    st.just({"a": 1}),
)


@st.composite
def invalid_configs(draw) -> tuple[dict, str]:
    """A valid config with exactly one thing broken, and the field the error must name."""
    config = copy.deepcopy(draw(valid_configs()))
    i = draw(st.integers(0, len(config["spheres"]) - 1))
    sphere = config["spheres"][i]
    kind = draw(
        st.sampled_from(
            [
                "radius",
                "angle",
                "bad_radius",
                "center",
                "missing",
                "unknown",
                "liquid_both",
                "liquid_none",
                "volume",
                "method",
                "spacing",
                "integer",
                "overlap",
                "empty",
            ]
        )
    )
    if kind == "radius":
        sphere["radius"] = draw(st.floats(-10, 0))
        return config, f"spheres[{i}].radius"
    if kind == "angle":
        sphere["contact_angle"] = draw(st.one_of(st.floats(180.001, 1e6), st.floats(-1e6, -0.001)))
        return config, f"spheres[{i}].contact_angle"
    if kind == "bad_radius":
        sphere["radius"] = draw(BAD_VALUES)
        return config, f"spheres[{i}].radius"
    if kind == "center":
        sphere["center"] = draw(
            st.one_of(
                st.lists(finite, max_size=2), st.lists(finite, min_size=4, max_size=6), finite, st.text(max_size=3)
            )
        )
        return config, f"spheres[{i}].center"
    if kind == "missing":
        key = draw(st.sampled_from(["center", "radius", "contact_angle"]))
        del sphere[key]
        return config, f"spheres[{i}].{key}"
    if kind == "unknown":
        sphere["colour"] = "red"
        return config, f"spheres[{i}].colour"
    if kind == "liquid_both":
        config["liquid"] = {"volume": 1.0, "pressure": -1.0}
        return config, "liquid"
    if kind == "liquid_none":
        config["liquid"] = {}
        return config, "liquid"
    if kind == "volume":
        config["liquid"] = {"volume": draw(st.one_of(st.floats(-10, 0), BAD_VALUES))}
        return config, "liquid.volume"
    if kind == "method":
        config["solver"] = {"method": draw(st.text(max_size=8).filter(lambda m: m not in ("lbfgs", "cahn-hilliard")))}
        return config, "solver.method"
    if kind == "spacing":
        config["grid"] = {"spacing": draw(st.one_of(st.floats(-1, 0), st.just(float("nan")), st.booleans()))}
        return config, "grid.spacing"
    if kind == "integer":
        config["solver"] = {
            "check_every": draw(st.one_of(st.floats(0.1, 0.9), st.integers(-5, 0), st.text(max_size=3)))
        }
        return config, "solver.check_every"
    if kind == "overlap":
        if len(config["spheres"]) < 2:
            config["spheres"].append(dict(sphere, center=list(sphere["center"])))
        config["spheres"][1]["center"] = list(config["spheres"][0]["center"])
        return config, "spheres"
    config["spheres"] = []
    return config, "spheres"


@settings(max_examples=50, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(invalid_configs())
def test_random_invalid_configs_raise_config_error(case):
    config, field = case
    err = error_of(config)
    assert err.field == field
    assert err.reason


@pytest.mark.slow
@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(valid_configs())
def test_random_valid_scenes_build_a_grid(config):
    """Every valid scene gets an initial grid and field, or a one-line refusal naming the field."""
    from phasefield import grid as gridmod

    config = copy.deepcopy(config)
    rmax = max(s["radius"] for s in config["spheres"])
    config["grid"] = {"spacing": rmax / 4, "max_cells": 300_000}  # coarse: the test is the plumbing
    config.pop("solver", None)
    scene = load_scene(config)
    try:
        h, eps = gridmod.resolve_resolution(scene)
        reach = gridmod.choose_initial_reach(scene)
        g = gridmod.build_grid(scene, h, eps, *gridmod.initial_box(scene, h, eps, reach))
    except ConfigError as err:
        assert err.field in ("grid.spacing", "liquid", "liquid.volume") and "\n" not in str(err), err
        return
    phi = gridmod.initial_field(scene, g, reach)
    assert g.n_cells <= 300_000 and g.active.any()
    assert np.all(np.isfinite(g.psi)) and g.psi.min() >= 0 and g.psi.max() <= 1
    assert np.all(np.isfinite(g.wall)) and np.all(np.abs(phi) <= 1)


def test_a_grid_larger_than_the_memory_is_refused_before_allocating(monkeypatch):
    from phasefield import grid as gridmod
    from phasefield import simulate

    monkeypatch.setattr(gridmod, "available_memory", lambda: 50 * 2**20)  # 50 MiB
    scene = load_scene(dict(base(), grid={"cells_per_meniscus": 30, "axisymmetric": False}))
    with pytest.raises(ConfigError) as info:
        simulate(scene)
    assert info.value.field == "grid.spacing"
    assert "GiB of memory" in info.value.reason and "available" in info.value.reason
    need = gridmod.memory_estimate(10**6, 2, 10)
    assert need == 10**6 * 8 * (gridmod.ARRAYS_PER_CELL + 20 + 2)
    with_table = gridmod.memory_estimate(10**6, 2, 10, preconditioner=True)
    assert with_table == need + 10**6 * 8 * gridmod.PRECONDITIONER_ARRAYS_PER_CELL


def test_available_memory_is_read():
    from phasefield import grid as gridmod

    mem = gridmod.available_memory()
    assert mem is None or mem > 2**20


def test_the_user_guide_documents_every_scene_key():
    """docs/user_guide.md's scene file reference names every key the parser accepts (as `block.key` or
    under the block's own heading), so a key added to the parser without its documentation fails here."""
    from phasefield.io import config

    guide = (Path(__file__).resolve().parents[1] / "docs" / "user_guide.md").read_text()
    reference = guide[guide.index("## Scene file reference") :]
    reference = reference[: reference.index("\n## ", 1)]
    blocks = {
        "": config.SCENE_KEYS,
        "spheres": config.SPHERE_KEYS,
        "liquid": config.LIQUID_KEYS,
        "grid": tuple(config.GRID_SPEC),
        "solver": tuple(config.SOLVER_SPEC),
        "sweep": config.SWEEP_KEYS,
    }
    missing = [
        f"{block}.{key}".lstrip(".")
        for block, keys in blocks.items()
        for key in keys
        if f"`{key}`" not in reference and f"{key}:" not in reference
    ]
    assert not missing, f"not in docs/user_guide.md's scene file reference: {missing}"

"""The accuracy knob: presets chosen from a name or a number, their settings, the error estimate
from the companion coarse solve, and the targets on exact bridges (on the (r, z) grid, where a
solve takes well under a second)."""

import dataclasses

import pytest
from _tiers import sample

from phasefield import presets, simulate
from phasefield.errors import ConfigError
from phasefield.exact import young_laplace as yl
from phasefield.io.config import load_scene, scene_to_config


def _config(theta, volume, gap, acc, **grid):
    return {
        "spheres": [
            {"center": [0, 0, -1 - gap / 2], "radius": 1, "contact_angle": theta},
            {"center": [0, 0, 1 + gap / 2], "radius": 1, "contact_angle": theta},
        ],
        "liquid": {"volume": volume},
        "grid": {"axisymmetric": True, **grid},
        "accuracy": acc,
    }


@pytest.mark.parametrize(
    "value, name",
    [
        ("fast", "fast"),
        ("accurate", "accurate"),
        (0.06, "fast"),
        (0.05, "fast"),
        (0.02, "default"),
        (0.01, "default"),
        (0.005, "accurate"),
        (0.003, "accurate"),
    ],
)
def test_preset_for(value, name):
    assert presets.preset_for(value).name == name


@pytest.mark.parametrize(
    "acc, grid, match",
    [
        ("fastest", {}, "did you mean 'fast'"),
        (1e-4, {}, r"\[0.003, 1\]"),
        (True, {}, "expected one of"),
        ("default", {"spacing": 0.02}, "remove grid.spacing"),
        ("default", {"cells_per_meniscus": 30}, "remove grid.cells_per_meniscus"),
    ],
)
def test_bad_accuracy_is_refused(acc, grid, match):
    with pytest.raises(ConfigError, match=match) as info:
        load_scene(_config(30.0, 0.05, 0.1, acc, **grid))
    assert info.value.field == "accuracy"


@pytest.mark.slow
def test_a_sweep_at_fixed_pressure_estimates_the_volume():
    """At fixed pressure (dp = -2, 20 deg, from gap 0.1, ``default``) a state's volume is an output: its
    estimate brackets the exact bridge's volume, as the force estimate brackets its force."""
    from phasefield import sweep as run_sweep

    cfg = _config(20.0, 0.05, 0.1, "default")
    del cfg["grid"]
    cfg["liquid"] = {"pressure": -2.0}
    cfg["sweep"] = {"move": [1], "direction": [0, 0, 1], "step": 0.05, "max_displacement": 0.05}
    r = run_sweep(load_scene(cfg))
    states = [s for s in r.steps if s["error_estimate"] is not None]
    assert len(states) == 2
    for s in states:
        ex = yl.bridge_fixed_pressure(-2.0, s["gaps"]["0-1"], 20.0)
        est = s["error_estimate"]
        assert est["laplace_pressure"] == 0.0
        assert abs(s["volume"] - ex.volume) <= est["volume"]
        assert abs(-s["forces"][1][2] - ex.force) <= est["force"][1]


@pytest.mark.slow  # 13 s cold: the default tier's budget
def test_a_fast_sweep_has_no_companion():
    """``fast``'s half resolution (4 cells per meniscus) is below what a sweep's companion needs to
    resolve a bridge's topology: the sweep runs at 8 cells per meniscus and says its states have no
    estimate."""
    from phasefield import sweep as run_sweep
    from phasefield.cli import format_sweep_summary

    cfg = _config(30.0, 0.01, 0.2, "fast")
    del cfg["grid"]
    cfg["sweep"] = {"move": [1], "direction": [0, 0, 1], "step": 0.02, "max_displacement": 0.04}
    r = run_sweep(load_scene(cfg))
    assert r.accuracy["companion"] is None and r.accuracy["states_estimated"] == 0
    assert r.accuracy["cells_per_meniscus"] == 8.0 and r.accuracy["estimates"].startswith("none: a companion at 4")
    assert len(r.steps) == 3 and all(s["error_estimate"] is None for s in r.steps)
    assert "error estimates none: a companion at 4 cells" in format_sweep_summary(r.to_dict())


def test_accuracy_with_an_extrapolated_sweep_is_refused():
    cfg = _config(30.0, 0.05, 0.1, "fast")
    cfg["grid"] = {}
    cfg["sweep"] = {
        "move": [1],
        "direction": [0, 0, 1],
        "step": 0.05,
        "max_displacement": 0.2,
        "extrapolate_rupture": True,
    }
    with pytest.raises(ConfigError, match="drop sweep.extrapolate_rupture") as info:
        load_scene(cfg)
    assert info.value.field == "accuracy"


@pytest.mark.slow
@pytest.mark.parametrize("theta, gap, governed_by", sample([(30.0, 0.22, "fold"), (60.0, 0.25, "instability")], 2))
def test_a_sweep_to_accuracy_estimates_every_step_and_the_rupture(theta, gap, governed_by):
    """``accuracy: default`` in a pull-off (V 0.01, the (r, z) grid chosen by the knob): a companion
    sweep at 11 cells per meniscus gives each regular state an error estimate that brackets the exact
    force at its gap, and the rupture an estimate that brackets the exact end of the branch: at 30 deg the
    fold (the rupture gap extrapolated to zero width), at 60 deg the onset of the antisymmetric mode (the
    gap as found)."""
    from phasefield import sweep
    from phasefield.exact.unequal import antisymmetric_onset
    from phasefield.studies.sweep import sweep_csv

    cfg = _config(theta, 0.01, gap, "default")
    del cfg["grid"]
    cfg["sweep"] = {"move": [1], "direction": [0, 0, 1], "step": 0.02, "max_displacement": 0.1}
    r = sweep(load_scene(cfg))
    assert r.settings["grid"]["axisymmetric"] == {"requested": "auto", "used": True}
    acc = r.accuracy
    assert acc["preset"] == "default" and acc["companion_cells_per_meniscus"] == 11.0
    regular = [s for s in r.steps if s["kind"] in ("start", "step") and s["bridges"]]
    assert len(regular) >= 3 and acc["states_estimated"] >= len(regular)
    for s in regular:
        exact = yl.bridge_fixed_volume(0.01, s["gaps"]["0-1"], theta).force
        assert abs(-s["forces"][1][2] - exact) <= s["error_estimate"]["force"][1]
    assert all(s["error_estimate"] is None for s in r.steps if s["kind"] not in ("start", "step"))
    rup = acc["rupture"]
    end = yl.rupture_gap(0.01, theta).gap if governed_by == "fold" else antisymmetric_onset(0.01, theta)
    found = rup["gaps"]["0-1"]
    assert rup["governed_by"] == governed_by and rup["extrapolated"] == (governed_by == "fold")
    assert abs(found - end) <= rup["error_estimate"]
    if governed_by == "fold":
        # the fine sweep alone is short of the fold; the extrapolation comes closer
        assert abs(found - end) < abs(r.rupture_gaps["0-1"] - end)
    assert "F1_error_estimate" in sweep_csv(r).splitlines()[0]


def test_config_round_trip_keeps_the_target():
    scene = load_scene(_config(30.0, 0.05, 0.1, "accurate"))
    again = load_scene(scene_to_config(scene))
    assert again.accuracy == "accurate" and again.grid == scene.grid


def test_apply_preset_sets_resolution_and_tolerances():
    scene = load_scene(_config(30.0, 0.05, 0.1, "fast"))
    s = presets.apply_preset(scene, presets.PRESETS["fast"])
    assert s.accuracy is None
    assert s.grid.cells_per_meniscus == 8.0 and s.grid.cells_per_width == 1.5 and s.grid.spacing is None
    assert s.solver.force_tol == 1e-2 and s.grid.axisymmetric


def test_richardson_is_exact_for_a_power_law():
    """Q(L) = Q* + C L^-p: Q_L + (Q_L - Q_{L/2}) / (2^p - 1) recovers Q* exactly."""
    q = lambda n: 2.0 + 0.7 * n**-presets.ORDER  # noqa: E731
    assert q(40) + presets.richardson(q(40), q(20)) == pytest.approx(2.0, rel=1e-13)


@pytest.mark.parametrize("theta, volume, gap", [(30.0, 0.01, 0.1), (0.0, 0.1, 0.1)])
def test_default_meets_one_percent_and_its_estimate_brackets(theta, volume, gap):
    ex = yl.bridge_fixed_volume(volume, gap, theta)
    r = simulate(load_scene(_config(theta, volume, gap, "default")))
    f = r.spheres[0]["force"][2]
    assert abs(f / ex.force - 1) < 0.01
    est = r.accuracy["error_estimate"]
    assert abs(f - ex.force) <= est["force"][0]
    assert abs(r.laplace_pressure - ex.laplace_pressure) <= est["laplace_pressure"]
    assert r.accuracy["preset"] == "default" and not r.accuracy["extrapolated"]
    assert r.accuracy["companion_cells_per_meniscus"] == 11.0


def test_accurate_extrapolates_to_a_third_of_a_percent(monkeypatch):
    """Extrapolation as ``accurate`` does it on the 3-D grid, run on the (r, z) grid at its interface
    width (80 cells per meniscus at 3 cells per width, companion 40).  theta 30, V 0.01, gap 0.1: the
    extrapolated force within 0.3% of the exact one and inside its error estimate; the field's own
    force is kept, and is further off."""
    three_d_like = dataclasses.replace(presets.PRESETS["accurate"], rz_cells_per_meniscus=None, rz_extrapolate=None)
    monkeypatch.setitem(presets.PRESETS, "accurate", three_d_like)
    ex = yl.bridge_fixed_volume(0.01, 0.1, 30.0)
    r = simulate(load_scene(_config(30.0, 0.01, 0.1, "accurate")))
    assert r.accuracy["extrapolated"] and r.accuracy["cells_per_meniscus"] == 80.0
    f = r.spheres[0]["force"][2]
    assert abs(f / ex.force - 1) < 0.003
    assert abs(f - ex.force) <= r.accuracy["error_estimate"]["force"][0]
    raw = r.accuracy["unextrapolated"]["forces"][0][2]
    assert abs(raw - ex.force) > abs(f - ex.force)
    assert r.volume == pytest.approx(0.01, rel=1e-10)


@pytest.mark.slow  # a second or more: the default tier keeps to its budget
def test_accurate_on_the_axisymmetric_grid_refines_the_lattice():
    """On the (r, z) grid ``accurate`` puts 3 cells across an interface of 160 cells per meniscus
    (companion 80) and does not extrapolate.  theta 30, V 0.1, gap 0.1 missed 0.5% in pressure at 80
    cells per meniscus (-0.57% extrapolated); here it is within 0.3% in force (inside the convergence
    index) and 0.5% in pressure.  The shape is measured on the fine (r, z) field itself; its section
    force agrees with the exact force as closely as the virtual-work force does."""
    ex = yl.bridge_fixed_volume(0.1, 0.1, 30.0)
    r = simulate(load_scene(_config(30.0, 0.1, 0.1, "accurate")))
    assert r.accuracy["cells_per_meniscus"] == 160.0 and r.accuracy["cells_per_width"] == 3.0
    assert r.accuracy["companion_cells_per_meniscus"] == 80.0
    assert not r.accuracy["extrapolated"] and r.accuracy["safety_factor"] == presets.SAFETY
    f = r.spheres[0]["force"][2]
    assert abs(f / ex.force - 1) < 0.003
    assert abs(f - ex.force) <= r.accuracy["error_estimate"]["force"][0]
    assert abs(r.laplace_pressure - ex.laplace_pressure) < 0.005 * max(abs(ex.laplace_pressure), 1.0)
    assert r.accuracy["shape_measures_from"] == "fine" and r.settings["shape_field"] == "the (r, z) field"
    assert abs(r.spheres[0]["force_sharp"][2] / ex.force - 1) < 0.003
    assert r.spheres[0]["contact_angle_mean"] == pytest.approx(30.0, abs=0.5)
    # the snapshot's revolved field is at 1.5 cells per width, not the fine lattice
    assert r.settings["snapshot_spacing"] == pytest.approx(2 * r.settings["spacing"])
    # the neck radius is the fine (r, z) field's
    assert r.bridges[0]["neck_radius"] == pytest.approx(ex.neck_radius, rel=2e-3)


@pytest.mark.slow
def test_accurate_on_the_3d_grid_adds_the_lattice_bias_to_its_estimates():
    """``accurate`` on the 3-D grid (grid.axisymmetric: false keeps the coaxial pair there) extrapolates
    40 and 20 cells per meniscus.  theta 60, V 0.1, gap 0.1: force within 0.3% and pressure within 0.5%
    of the exact bridge; the pressure error (-0.42%) is many times the correction |delta| (0.05%), the
    lattice bias of a 1.5-cell interface, so the estimate adds the bias measured on the 12 cases (1%) and
    then brackets the exact answer."""
    ex = yl.bridge_fixed_volume(0.1, 0.1, 60.0)
    cfg = _config(60.0, 0.1, 0.1, "accurate", axisymmetric=False)
    r = simulate(load_scene(cfg))
    assert r.settings["axisymmetric"] == {"requested": False, "used": False} and r.accuracy["extrapolated"]
    assert r.accuracy["lattice_bias"] == {"force": 0.002, "laplace_pressure": 0.01}
    f, dp, est = r.spheres[0]["force"][2], r.laplace_pressure, r.accuracy["error_estimate"]
    assert abs(f / ex.force - 1) < 0.003 and abs(dp / ex.laplace_pressure - 1) < 0.005
    delta_dp = abs(dp - r.accuracy["unextrapolated"]["laplace_pressure"])
    assert abs(dp - ex.laplace_pressure) > 3 * delta_dp  # the correction alone misses it
    assert est["laplace_pressure"] == pytest.approx(delta_dp + 0.01 * abs(dp), rel=1e-9)
    assert abs(dp - ex.laplace_pressure) <= est["laplace_pressure"]
    assert abs(f - ex.force) <= est["force"][0]


def test_command_line_reports_the_estimate(tmp_path, capsys):
    import json

    import yaml

    from phasefield.cli import main

    cfg = tmp_path / "scene.yaml"
    raw = _config(30.0, 0.05, 0.1, "fast")
    del raw["grid"]  # the knob picks the (r, z) grid of the coaxial pair itself
    cfg.write_text(yaml.safe_dump(raw))
    code = main(["run", str(cfg), "--out", str(tmp_path / "out")])
    out = capsys.readouterr().out
    data = json.loads((tmp_path / "out" / "result.json").read_text())
    # exit 1 where the estimate does not confirm the target (the results are written all the same)
    assert code == (0 if data["accuracy"]["target_confirmed"] else 1)
    assert data["accuracy"]["preset"] == "fast" and len(data["accuracy"]["error_estimate"]["force"]) == 2
    assert "accuracy:          fast (8 cells per meniscus, checked against a solve at 4)" in out
    assert "error estimate:" in out
    assert data["settings"]["axisymmetric"] == {"requested": "auto", "used": True}
    assert "grid:              (r, z) of the coaxial scene," in out and "(chosen by grid.axisymmetric: auto)" in out
    # the stored config loads back, with its target
    assert load_scene(data["config"]).accuracy == "fast"


def test_fixed_pressure_estimates_the_volume_too():
    """At fixed pressure the volume is an output: it gets an estimate and, when extrapolated, is
    extrapolated; against the exact bridge at dp = -2, gap 0.05, 20 deg (default preset: 1% force)."""
    ex = yl.bridge_fixed_pressure(-2.0, 0.05, 20.0)
    cfg = _config(20.0, 0.05, 0.05, "default")
    cfg["liquid"] = {"pressure": -2.0}
    r = simulate(load_scene(cfg))
    est = r.accuracy["error_estimate"]
    assert "volume" in est and est["volume"] > 0
    assert abs(r.spheres[0]["force"][2] / ex.force - 1) < 0.01
    assert abs(r.volume - ex.volume) <= est["volume"]

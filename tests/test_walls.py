"""Flat walls (``walls:``): a sphere-plate bridge against the exact one (phasefield.exact.plate), a wall at the
mirror plane of a pair against the pair, and the momentum balance.

A sphere of radius 1 (angle 30 deg) at gap 0.05 above a plate z = 0 (angle 40 deg) holding V = 0.025: the exact
bridge pulls with F = 5.2262 at dp = -10.380.  The (r, z) grid at the default resolution gives -0.71% in force and
-0.49% in pressure, falling to -0.25% at 48 cells per meniscus; the 3-D grid at 14 cells per meniscus -0.98% and
-1.46% (docs/validate_walls.txt).  Tolerances are 1% and 1.5%: a plate at 90 deg instead of 40 deg pulls with
2.76, a factor of two, and a wall force left out of the wall's wetting term (cos theta) shifts the force by
40%.  With the plate at 90 deg the bridge is half the pair at twice the gap holding twice the volume: the field
agrees with the pair's to 0.03% at the same spacing, where each differs from the exact one by 0.25%.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from phasefield import Wall, load_scene
from phasefield import simulate as run
from phasefield import sweep as run_sweep
from phasefield.errors import ConfigError
from phasefield.exact.plate import bridge_sphere_plate, plate_rupture
from phasefield.geometry import coaxial_frame, solid_gaps
from phasefield.io.config import scene_to_config
from phasefield.studies.sweep import sweep_csv
from phasefield.symmetry import scene_mirrors

THETA_SPHERE, THETA_WALL, VOLUME, GAP = 30.0, 40.0, 0.025, 0.05


def config(theta_wall=THETA_WALL, grid=None, normal=(0, 0, 1), gap=GAP, **extra):
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    return {
        "spheres": [{"center": list((1.0 + gap) * n), "radius": 1.0, "contact_angle": THETA_SPHERE}],
        "walls": [{"point": [0, 0, 0], "normal": list(normal), "contact_angle": theta_wall}],
        "liquid": {"volume": VOLUME},
        "grid": grid or {"axisymmetric": True},
        **extra,
    }


# -- the scene ---------------------------------------------------------------------------------------------


def test_a_wall_is_parsed_with_a_unit_normal_and_written_back():
    scene = load_scene(config(normal=(0, 0, 2)))
    assert scene.walls == (Wall(point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0), contact_angle=THETA_WALL),)
    assert load_scene(scene_to_config(scene)).walls == scene.walls
    assert solid_gaps(scene) == {(0, 1): pytest.approx(GAP)}


@pytest.mark.parametrize(
    "wall, field, match",
    [
        ({"point": [0, 0, 0], "normal": [0, 0, 0], "contact_angle": 40}, "walls[0].normal", "zero"),
        ({"point": [0, 0, 0], "normal": [0, 0, 1]}, "walls[0].contact_angle", "missing"),
        ({"point": [0, 0, 0.5], "normal": [0, 0, 1], "contact_angle": 40}, "walls[0]", "into the wall"),
        ({"point": [0, 0, 0], "normal": [0, 0, 1], "contact_angle": 200}, "walls[0].contact_angle", "180"),
    ],
)
def test_a_bad_wall_is_refused_naming_its_field(wall, field, match):
    cfg = config()
    cfg["walls"] = [wall]
    with pytest.raises(ConfigError, match=match) as info:
        load_scene(cfg)
    assert info.value.field == field


def refused_on_the_r_z_grid(cfg, field, match):
    """``cfg`` (with ``grid.axisymmetric: true``) is refused naming ``field``, and runs on the 3-D grid under
    ``auto``."""
    with pytest.raises(ConfigError, match=match) as info:
        load_scene(cfg)
    assert info.value.field == field
    assert load_scene({**cfg, "grid": {"axisymmetric": "auto"}}).grid.axisymmetric is False


def test_the_r_z_grid_needs_a_wall_normal_to_the_axis():
    assert coaxial_frame(load_scene(config(grid={"axisymmetric": False}))) is not None
    # the sphere on the wall's normal, and a second sphere off it
    cfg = config(normal=(0, 0.6, 0.8))
    cfg["spheres"].append({"center": [0, 0, 4], "radius": 1.0, "contact_angle": 30})
    refused_on_the_r_z_grid(cfg, "grid.axisymmetric", "normal to every wall")


def test_hysteresis_with_walls_is_refused():
    cfg = config(sweep={"move": [0], "direction": [0, 0, 1], "step": 0.01, "max_displacement": 0.02})
    cfg["spheres"][0]["contact_angle"] = {"advancing": 40, "receding": 20}
    with pytest.raises(ConfigError, match="without walls"):
        load_scene(cfg)


def test_a_wall_keeps_only_the_mirrors_that_contain_its_normal():
    mirrors = scene_mirrors(load_scene(config(grid={"axisymmetric": False})))
    assert mirrors.axes == (0, 1)


# -- the bridge -----------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def plate_rz():
    """configs/sphere_plate.yaml: this scene, on the (r, z) grid that grid.axisymmetric: auto picks."""
    scene = load_scene(Path(__file__).resolve().parents[1] / "configs" / "sphere_plate.yaml")
    assert scene.walls == load_scene(config()).walls and scene.grid.axisymmetric is True
    return run(scene)


def test_a_sphere_plate_bridge_matches_the_exact_one(plate_rz):
    exact = bridge_sphere_plate(VOLUME, GAP, THETA_SPHERE, THETA_WALL)
    assert -plate_rz.spheres[0]["force"][2] == pytest.approx(exact.force, rel=0.01)
    assert plate_rz.laplace_pressure == pytest.approx(exact.laplace_pressure, rel=0.015)
    assert plate_rz.clusters[0]["walls"] == [0] and plate_rz.clusters[0]["morphology"] == "pendular ring"
    assert plate_rz.status == 0, plate_rz.warnings


def test_the_wall_holds_what_pulls_the_sphere(plate_rz):
    """Momentum balance: the liquid exerts no net force, so the wall's virtual-work force (its own formula,
    from the wall's indicator) is the sphere's reversed, to the convergence of the relaxation."""
    f_sphere, f_wall = np.asarray(plate_rz.spheres[0]["force"]), np.asarray(plate_rz.walls[0]["force"])
    assert np.linalg.norm(f_sphere + f_wall) < 1e-3 * np.linalg.norm(f_sphere)
    # and the sharp section force on the sphere (the plane midway to the wall) is a third measure
    assert -plate_rz.spheres[0]["force_sharp"][2] == pytest.approx(-f_sphere[2], rel=0.01)


def test_a_wall_at_the_mirror_plane_of_a_pair_is_the_pair():
    h = 0.0072
    wall = run(load_scene(config(theta_wall=90.0, grid={"axisymmetric": True, "spacing": h})))
    pair = run(
        load_scene(
            {
                "spheres": [
                    {"center": [0, 0, 1 + GAP], "radius": 1.0, "contact_angle": THETA_SPHERE},
                    {"center": [0, 0, -1 - GAP], "radius": 1.0, "contact_angle": THETA_SPHERE},
                ],
                "liquid": {"volume": 2 * VOLUME},
                "grid": {"axisymmetric": True, "spacing": h},
            }
        )
    )
    assert wall.spheres[0]["force"][2] == pytest.approx(pair.spheres[0]["force"][2], rel=1e-3)
    assert wall.laplace_pressure == pytest.approx(pair.laplace_pressure, rel=2e-3)
    assert wall.energy == pytest.approx(0.5 * pair.energy, rel=2e-3)


def test_the_3d_grid_holds_a_tilted_wall():
    """The same bridge on the 3-D grid, on a plate tilted by 30 degrees (no mirror along the tilt): the force
    along the wall's normal within 2% of the exact one (14 cells per meniscus: -1.0%; 10 here), none along the
    wall."""
    normal = np.array([0.0, 0.5, np.sqrt(0.75)])
    res = run(load_scene(config(grid={"axisymmetric": False, "cells_per_meniscus": 10}, normal=list(normal))))
    exact = bridge_sphere_plate(VOLUME, GAP, THETA_SPHERE, THETA_WALL)
    f = np.asarray(res.spheres[0]["force"])
    assert -f @ normal == pytest.approx(exact.force, rel=0.02)
    assert np.linalg.norm(np.cross(f, normal)) < 1e-4 * exact.force
    assert np.asarray(res.walls[0]["force"]) @ normal == pytest.approx(-f @ normal, rel=1e-3)


def test_a_pull_off_from_a_plate_reports_the_wall_and_its_rupture():
    sweep = {"move": [0], "direction": [0, 0, 1], "step": 0.1, "max_displacement": 0.4, "locate_rupture": False}
    res = run_sweep(load_scene(config(grid={"axisymmetric": True, "cells_per_meniscus": 10}, sweep=sweep)))
    table = sweep_csv(res).splitlines()
    assert "gap_0-w0" in table[0] and "W0_z" in table[0]
    assert '"[0,w0]"' in table[1]
    lost = [e for e in res.events if e["what"] == "bridge lost"]
    assert lost and lost[0]["spheres"] == [0] and lost[0]["walls"] == [0]


@pytest.mark.slow  # 15 s: the exact fold by continuation (6 s) and two located (r, z) pull-offs
def test_the_rupture_off_a_plate_is_at_the_fold():
    """The (r, z) pull-off at default locates the rupture within 2.5% of the exact fold (measured -1.45%, as
    between two spheres: -1.1% at 30 degrees); to the default accuracy target, within its estimate."""
    sweep = {"move": [0], "direction": [0, 0, 1], "step": 0.04, "max_displacement": 0.5}
    res = run_sweep(load_scene(config(sweep=sweep)))
    exact = plate_rupture(VOLUME, THETA_SPHERE, THETA_WALL)
    assert GAP + res.rupture_displacement == pytest.approx(exact, rel=0.025)
    # to the default accuracy target the fold's rupture is extrapolated (measured +0.52%, estimate 0.0069),
    # and every estimated state has the wall's force estimate too
    res = run_sweep(load_scene({**config(sweep={**sweep, "step": 0.1}, grid={}), "accuracy": "default"}))
    rupture = res.accuracy["rupture"]
    assert rupture["extrapolated"] and abs(GAP + rupture["displacement"] - exact) < rupture["error_estimate"]
    assert "W0_error_estimate" in sweep_csv(res).splitlines()[0]
    assert all(len(r["error_estimate"]["wall_force"]) == 1 for r in res.steps if r["error_estimate"])


@pytest.mark.slow  # 9 s of continuation
def test_the_fold_off_a_plate_at_90_degrees_is_half_the_pair_s():
    from phasefield.exact import young_laplace

    assert plate_rupture(VOLUME, THETA_SPHERE, 90.0) == pytest.approx(
        young_laplace.rupture_gap(2 * VOLUME, THETA_SPHERE).gap / 2, rel=1e-5
    )


# -- the 3-D state's outputs ------------------------------------------------------------------------------


def test_the_3d_snapshot_exports_the_wall_and_a_surface_clipped_at_it(tmp_path):
    from phasefield.analysis.surface import liquid_surface
    from phasefield.io.export import WALLS_NAME, export_snapshot

    scene = load_scene(config(grid={"axisymmetric": False, "cells_per_meniscus": 10}))
    res = run(scene, snapshot_path=tmp_path / "snapshot.h5")
    mesh = liquid_surface(scene, res.state.grid, res.state.phi, res.state.mirrors)
    heights = np.asarray(mesh.points)[:, 2]
    # the surface ends on the plate (its contact line there), never below it
    assert heights.min() >= -1e-9 and heights.min() < 1e-6
    written = export_snapshot(tmp_path / "snapshot.h5", tmp_path / "vtk")
    assert written[WALLS_NAME].exists()


def test_under_gravity_the_sphere_and_the_plate_carry_the_liquid_s_weight():
    """A sphere above a plate under gravity along the axis (Bo 1): the forces on the two solids add up to the
    liquid's weight (measured within 0.2% of it, 4e-5 of the force)."""
    cfg = config(gravity={"acceleration": [0, 0, -1.0], "density": 1.0}, grid={"axisymmetric": True})
    res = run(load_scene(cfg))
    total = np.add(res.spheres[0]["force"], res.walls[0]["force"])
    assert total[2] == pytest.approx(-res.volume, rel=0.01)
    assert np.linalg.norm(total[:2]) < 1e-12


# -- what the review found ------------------------------------------------------------------------------------


def test_rings_of_coaxial_spheres_on_a_floor_are_refused_on_the_r_z_grid():
    """The (r, z) grid starts from the auto lens: two rings (sphere-sphere, sphere-floor) of given volumes
    would share one volume there, so that start is refused on it and runs on the 3-D grid under auto."""
    cfg = {
        "spheres": [
            {"center": [0, 0, 1.1], "radius": 1.0, "contact_angle": 30},
            {"center": [0, 0, 3.15], "radius": 1.0, "contact_angle": 30},
        ],
        "walls": [{"point": [0, 0, 0], "normal": [0, 0, 1], "contact_angle": 40}],
        "liquid": {"volume": 0.05, "initial": "rings", "ring_volumes": [0.01, 0.04]},
        "grid": {"axisymmetric": True},
    }
    refused_on_the_r_z_grid(cfg, "liquid.initial", "auto lens")


def test_a_warm_start_keeps_the_liquid_on_the_wall():
    """Carried onto a sphere lifted by 0.02, the field on the plate stays where it was (3-D: no displacement at
    the wall; (r, z): the box's lower end and the field below the plate's contact line unchanged)."""
    from phasefield.axisymmetric import carry, coaxial_frame
    from phasefield.remap import displacement_field

    scene = load_scene(config())
    lifted = scene.moved(np.array([[0.0, 0.0, 0.02]]))
    on_wall = np.array([[0.3, 0.0, 0.0], [0.0, 0.2, 0.0]])
    assert np.abs(displacement_field(lifted, on_wall, [[0.0, 0.0, 0.02]], 0.01)).max() < 1e-3
    res = run(scene).state.coaxial
    moved = carry(res, coaxial_frame(lifted).canonical(lifted))
    assert moved.grid.z0 == res.grid.z0
    # just above the plate (in the canonical frame, z from the sphere's centre), inside the bridge's foot
    k = int(np.searchsorted(res.grid.axes()[1], res.canonical.walls[0].point[2] + 0.005))
    assert np.allclose(moved.phi[:, k], res.phi[:, k], atol=0.05)


def test_an_accuracy_target_estimates_the_wall_s_force():
    res = run(load_scene({**config(), "accuracy": "default", "grid": {}}))
    est = res.accuracy["error_estimate"]
    assert len(est["force"]) == 1 and len(est["wall_force"]) == 1
    assert est["wall_force"][0] == pytest.approx(est["force"][0], rel=0.05)
    assert len(res.accuracy["companion"]["forces"]) == 2  # the sphere's, then the wall's


def test_a_sphere_touching_the_plate():
    """Gap 0: the force within 1% of the exact bridge (measured -0.37%); no section between the sphere and the
    plate can be cut clear of their diffuse walls, so the section force is not given (and no warning)."""
    res = run(load_scene(config(gap=0.0)))
    exact = bridge_sphere_plate(VOLUME, 0.0, THETA_SPHERE, THETA_WALL)
    assert -res.spheres[0]["force"][2] == pytest.approx(exact.force, rel=0.01)
    assert res.spheres[0]["force_sharp"] is None and res.status == 0

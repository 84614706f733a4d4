"""Gravity: the hydrostatic energy of the liquid (``gravity`` in a scene), against the exact axisymmetric
bridge under gravity (phasefield.exact.unequal.bridge_axisymmetric with ``weight``) and the momentum balance
(the spheres carry the liquid's weight)."""

import numpy as np
import pytest

from phasefield import axisymmetric as ax
from phasefield import load_scene, simulate
from phasefield.analysis import meridian
from phasefield.errors import ConfigError
from phasefield.exact.unequal import bridge_axisymmetric
from phasefield.symmetry import scene_mirrors

# a vertical bridge, sphere 1 above sphere 0: Bond number 1, large enough that the two forces differ by 12%
VOLUME, GAP, ANGLE, BOND = 0.3, 0.3, 30.0, 1.0


def _vertical(gap=GAP, volume=VOLUME, angle=ANGLE, bond=BOND, **more):
    c = 1.0 + 0.5 * gap
    return {
        "spheres": [
            {"center": [0, 0, -c], "radius": 1.0, "contact_angle": angle},
            {"center": [0, 0, c], "radius": 1.0, "contact_angle": angle},
        ],
        "liquid": {"volume": volume},
        "gravity": {"acceleration": [0, 0, -1.0], "density": bond},
        **more,
    }


@pytest.fixture(scope="module")
def exact():
    return bridge_axisymmetric(VOLUME, GAP, ANGLE, ANGLE, weight=-BOND)


# -- the exact solver ---------------------------------------------------------------------------------


def test_exact_bridge_carries_the_weight_of_its_liquid(exact):
    """F_0 - F_1 = w V: the contact lines and the hydrostatic pressure on the caps (integrated in closed
    form) against the volume of the meridian's integral; the upper sphere holds more."""
    f0, f1 = exact.forces
    assert f0 - f1 == pytest.approx(-BOND * VOLUME, rel=1e-8)
    assert f1 > f0
    # the liquid sags: the lower contact line wets more, and the neck rises above the middle of the gap
    assert exact.half_filling_angles[0] > exact.half_filling_angles[1]
    assert exact.neck_height > 0.01


def test_exact_bridge_without_gravity_is_recovered_as_the_bond_number_vanishes():
    plain = bridge_axisymmetric(VOLUME, GAP, ANGLE, ANGLE)
    faint = bridge_axisymmetric(VOLUME, GAP, ANGLE, ANGLE, weight=-1e-9)
    assert faint.laplace_pressure == pytest.approx(plain.laplace_pressure, rel=1e-8)
    np.testing.assert_allclose(faint.forces, plain.forces, rtol=1e-8)
    assert abs(faint.neck_height) < 1e-6


def test_exact_bridge_turned_upside_down_is_the_mirror_image(exact):
    """Gravity reversed (sphere 0 above): the same bridge mirrored through the middle of the gap."""
    flipped = bridge_axisymmetric(VOLUME, GAP, ANGLE, ANGLE, weight=BOND)
    assert flipped.laplace_pressure == pytest.approx(exact.laplace_pressure, rel=1e-8)
    np.testing.assert_allclose(flipped.forces, exact.forces[::-1], rtol=1e-8)
    assert flipped.neck_height == pytest.approx(-exact.neck_height, rel=1e-6)


# -- the (r, z) grid against the exact bridge --------------------------------------------------------


def _neck_height(res):
    """The height of the neck of an (r, z) state (0 mid-gap): the vertex of a parabola fitted to the
    phi = 0 meridian near its smallest radius between the spheres."""
    z_mid = 0.5 * sum(s.center[2] for s in res.canonical.spheres)
    pts = np.concatenate([c for c, _ in meridian.meridian_curves(res.canonical, res.grid, res.phi)])
    pts = pts[(np.abs(pts[:, 1] - z_mid) < 0.5 * GAP) & (pts[:, 0] > 0.1)]
    k = int(np.argmin(pts[:, 0]))
    near = np.abs(pts[:, 1] - pts[k, 1]) < 0.06
    c2, c1, _ = np.polyfit(pts[near, 1], pts[near, 0], 2)
    return -c1 / (2 * c2) - z_mid


def test_vertical_bridge_on_the_rz_grid_matches_the_exact_bridge(exact):
    """Default settings (22 cells per meniscus): the force on each sphere within 1.2% (the grid's
    discretisation error, the same as without gravity), their difference (the weight) within 0.2%, the
    Laplace pressure at the reference point within 1%, and the neck's height within 10% of its rise."""
    scene = load_scene(_vertical())
    assert scene.grid.axisymmetric is True  # gravity along the axis keeps the axis of revolution
    res = ax.relax_coaxial(scene)
    f0, f1 = res.axial_forces[0], -res.axial_forces[1]
    assert f0 == pytest.approx(exact.forces[0], rel=0.012)
    assert f1 == pytest.approx(exact.forces[1], rel=0.012)
    assert f1 - f0 == pytest.approx(exact.forces[1] - exact.forces[0], rel=2e-3)
    assert res.laplace_pressure == pytest.approx(exact.laplace_pressure, rel=0.01)
    assert _neck_height(res) == pytest.approx(exact.neck_height, rel=0.1)


def test_fixed_pressure_under_gravity_holds_the_exact_volume(exact):
    """At the exact bridge's pressure at the reference point, a fixed-pressure run holds its volume and
    its forces within 2.5% (this bulging bridge, dp > 0, is 2.0% short of its volume at the default
    resolution without gravity too), and the weight within 0.5%."""
    cfg = _vertical()
    cfg["liquid"] = {"pressure": exact.laplace_pressure}
    res = ax.relax_coaxial(load_scene(cfg))
    assert res.volume == pytest.approx(VOLUME, rel=0.025)
    f0, f1 = res.axial_forces[0], -res.axial_forces[1]
    assert f0 == pytest.approx(exact.forces[0], rel=0.025)
    assert f1 == pytest.approx(exact.forces[1], rel=0.025)
    assert f1 - f0 == pytest.approx(BOND * res.volume, rel=5e-3)


def test_reference_point_sets_where_the_pressure_is_reported(exact):
    """The Laplace pressure is hydrostatic: reported at a reference point 0.2 higher, it is lower by
    rho g 0.2, and the forces do not change."""
    cfg = _vertical()
    cfg["gravity"]["reference_point"] = [0.0, 0.0, 0.2]
    high = ax.relax_coaxial(load_scene(cfg))
    low = ax.relax_coaxial(load_scene(_vertical()))
    assert high.laplace_pressure - low.laplace_pressure == pytest.approx(-BOND * 0.2, rel=2e-3)
    np.testing.assert_allclose(high.axial_forces, low.axial_forces, rtol=1e-4)


# -- the 3-D grid ------------------------------------------------------------------------------------


@pytest.mark.slow  # 9 s cold: the default tier's budget
def test_horizontal_bridge_on_the_3d_grid_carries_its_weight():
    """Gravity across the axis: no axis of revolution, so the 3-D grid (auto), and the mirror plane normal
    to g is dropped; the spheres' forces along g add up to the liquid's weight (within 1%), and their
    axial parts stay opposite."""
    cfg = {
        "spheres": [
            {"center": [-1.1, 0, 0], "radius": 1.0, "contact_angle": 30},
            {"center": [1.1, 0, 0], "radius": 1.0, "contact_angle": 30},
        ],
        "liquid": {"volume": 0.1},
        "gravity": {"acceleration": [0, 0, -1.0], "density": 0.5},
        "grid": {"cells_per_meniscus": 14},
    }
    scene = load_scene(cfg)
    assert scene.grid.axisymmetric is False
    assert 2 not in scene_mirrors(scene).axes and 1 in scene_mirrors(scene).axes
    result = simulate(scene)
    forces = np.array([s["force"] for s in result.spheres])
    assert forces[:, 2].sum() == pytest.approx(-0.5 * result.volume, rel=0.01)
    assert forces[0, 0] == pytest.approx(-forces[1, 0], rel=1e-9)
    assert result.settings["gravity"]["bond_number"] == pytest.approx(0.5)


def test_vertical_bridge_on_the_3d_grid_matches_the_exact_bridge(exact):
    """The same vertical bridge on the 3-D grid (coarse, 14 cells per meniscus): each force within 2.5%
    and their difference, the weight, within 1%."""
    scene = load_scene(_vertical(grid={"axisymmetric": False, "cells_per_meniscus": 14}))
    assert 2 not in scene_mirrors(scene).axes
    result = simulate(scene)
    f0, f1 = result.spheres[0]["force"][2], -result.spheres[1]["force"][2]
    assert f0 == pytest.approx(exact.forces[0], rel=0.025)
    assert f1 == pytest.approx(exact.forces[1], rel=0.025)
    assert f1 - f0 == pytest.approx(exact.forces[1] - exact.forces[0], rel=0.01)


# -- the scene ---------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "block, field",
    [
        ({"acceleration": [0, 0, 0], "density": 1.0}, "gravity.acceleration"),
        ({"acceleration": [0, 0, -1], "density": -1.0}, "gravity.density"),
        ({"acceleration": [0, -1], "density": 1.0}, "gravity.acceleration"),
        ({"acceleration": [0, 0, -1]}, "gravity.density"),
        ({"acceleration": [0, 0, -1], "density": 1.0, "reference": [0, 0, 0]}, "gravity.reference"),
    ],
)
def test_bad_gravity_is_a_one_line_error_naming_the_field(block, field):
    cfg = _vertical()
    cfg["gravity"] = block
    with pytest.raises(ConfigError) as err:
        load_scene(cfg)
    assert err.value.field == field and "\n" not in str(err.value)


def test_gravity_across_the_axis_cannot_run_on_the_rz_grid():
    cfg = _vertical(grid={"axisymmetric": True})
    cfg["gravity"]["acceleration"] = [1.0, 0, -1.0]
    with pytest.raises(ConfigError, match="not along the spheres' axis") as err:
        load_scene(cfg)
    assert err.value.field == "gravity.acceleration"
    del cfg["grid"]
    assert load_scene(cfg).grid.axisymmetric is False  # auto: the 3-D grid


def test_reference_point_defaults_to_the_centroid_and_stays_when_spheres_move():
    scene = load_scene(_vertical())
    assert scene.gravity.reference_point == (0.0, 0.0, 0.0)
    moved = scene.moved(np.array([[0, 0, -0.1], [0, 0, 0.3]]))
    assert moved.gravity.reference_point == (0.0, 0.0, 0.0)
    assert load_scene(moved.config).gravity.reference_point == (0.0, 0.0, 0.0)


def test_the_si_example_matches_the_exact_bridge_in_newtons():
    """configs/pendular_gravity.yaml (water on 0.93 mm beads, Bo 0.116): forces in newtons within 1.2% of
    the exact bridge's, the upper bead's larger by the liquid's weight rho g V (within 2%)."""
    from pathlib import Path

    scene = load_scene(Path(__file__).resolve().parents[1] / "configs" / "pendular_gravity.yaml")
    radius, sigma = 0.93e-3, scene.surface_tension
    bond = 998.0 * 9.81 * radius**2 / sigma
    ex = bridge_axisymmetric(scene.volume / radius**3, 0.1, 30.0, 30.0, weight=-bond)
    result = simulate(scene)
    f0, f1 = result.spheres[0]["force"][2], -result.spheres[1]["force"][2]
    assert f0 == pytest.approx(ex.forces[0] * sigma * radius, rel=0.012)
    assert f1 == pytest.approx(ex.forces[1] * sigma * radius, rel=0.012)
    assert f1 - f0 == pytest.approx(998.0 * 9.81 * scene.volume, rel=0.02)
    assert result.laplace_pressure == pytest.approx(ex.laplace_pressure * sigma / radius, rel=0.01)


def test_a_scene_built_in_python_resolves_the_reference_point_as_a_file_does():
    from phasefield.scene import Gravity, Scene, Sphere

    spheres = (Sphere((0, 0, -1.0), 1.0, 30.0), Sphere((0, 0, 1.2), 1.0, 30.0))
    scene = Scene(spheres=spheres, volume=0.1, gravity=Gravity((0, 0, -1.0), 0.5))
    assert scene.gravity.reference_point == pytest.approx((0.0, 0.0, 0.1))
    with pytest.raises(ConfigError, match="gravity.density"):
        Scene(spheres=spheres, volume=0.1, gravity=Gravity((0, 0, -1.0), 0.0))


@pytest.mark.parametrize("grid", [{}, {"axisymmetric": False, "cells_per_meniscus": 14}], ids=["rz", "3d"])
def test_sharp_shape_measures_under_gravity(exact, grid):
    """The sharp measures take the pressure as hydrostatic: the fitted meniscus of each ray has the local
    curvature, the contact-line force the hydrostatic pressure on the cap, and the section force the weight
    of the liquid in the sphere's cell.  The apparent angles within 1.6 deg of Young's (a uniform curvature
    gave 26.4 and 33.6), both sharp forces within 1.2% of the exact ones on the (r, z) grid (2.5% on the
    coarse 3-D grid), the wetted areas within 2% (5%), and no consistency warning."""
    result = simulate(load_scene(_vertical(grid=grid)))
    assert not result.warnings
    for s, sphere in enumerate(result.spheres):
        sign = 1.0 if s == 0 else -1.0
        assert sphere["contact_angle_mean"] == pytest.approx(ANGLE, abs=1.6)
        assert sign * sphere["force_sharp"][2] == pytest.approx(exact.forces[s], rel=0.025 if grid else 0.012)
        assert sign * sphere["force_contact_line"][2] == pytest.approx(exact.forces[s], rel=0.025 if grid else 0.012)
        cap = 2 * np.pi * (1 - np.cos(np.radians(exact.half_filling_angles[s])))
        assert sphere["wetted_area_sharp"] == pytest.approx(cap, rel=0.05 if grid else 0.02)

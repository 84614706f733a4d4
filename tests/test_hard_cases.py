"""Hard cases that break naive phase-field codes: each asserts physics against an exact solution.

Exact references: :func:`phasefield.exact.bridge_fixed_volume` (equal spheres, one wetting
angle) and :func:`phasefield.exact.unequal.bridge_axisymmetric` (any radii, angles on either
side, convex non-wetting bridges, overlapping spheres).  Test resolution is the coarse one of
tests/test_pendular_bridge.py (14 cells per meniscus) with its tolerances unless a case says
otherwise; ``validation/stress.py`` runs the same matrix and prints the measured errors.
Complete wetting (0 deg) and touching spheres (gap 0) are in the core validation matrix of
tests/test_pendular_bridge.py; the solvers' step rejection and non-finite guard in
tests/test_solvers.py; volume conservation across a rupture in tests/test_rupture.py.
"""

from __future__ import annotations

import numpy as np
import pytest
from _tiers import sample

from phasefield import builders, simulate
from phasefield import grid as gridmod
from phasefield.analysis import measures
from phasefield.analysis.measures import axial_force
from phasefield.exact import young_laplace as yl
from phasefield.exact.unequal import bridge_axisymmetric
from phasefield.io.snapshot import Snapshot


def two_spheres(*args, grid=None, **kwargs):
    """:func:`phasefield.builders.two_spheres` on the 3-D grid, which these cases stress (auto would take
    the (r, z) grid for a coaxial pair)."""
    return builders.two_spheres(*args, grid={"axisymmetric": False, **(grid or {})}, **kwargs)


LEVEL = 14.0
GRID = {"cells_per_meniscus": LEVEL}
FORCE_TOL = 0.035
PRESSURE_TOL = 0.05
VOLUME_TOL = 1e-8


def _check_equilibrium(res, volume, third_law=1e-6):
    """Converged, energy monotone, volume to 1e-8, forces equal and opposite: to round-off where a
    mirror plane lies between the spheres, else to ``third_law`` relative (the grid breaks the
    translation invariance that makes it exact in the continuum)."""
    assert res.converged, res.warnings
    assert res.convergence["energy_monotone"]
    assert res.volume == pytest.approx(volume, rel=VOLUME_TOL)
    f0, f1 = (np.array(s["force"]) for s in res.spheres)
    scale = max(np.linalg.norm(f0), 1e-3)
    np.testing.assert_allclose(f0, -f1, rtol=0, atol=third_law * scale)


# -- contact angles ----------------------------------------------------------------------------


@pytest.mark.parametrize("theta", sample([150.0, 120.0], 2))
def test_non_wetting_bridge_is_the_exact_convex_one(theta):
    """Strongly non-wetting spheres: a convex bridge at positive pressure that pushes them apart."""
    volume, gap = 0.05, 0.02
    exact = bridge_axisymmetric(volume, gap, theta, theta)
    res = simulate(two_spheres(theta, gap, volume=volume, grid=GRID))
    _check_equilibrium(res, volume)
    assert exact.force < 0 and exact.laplace_pressure > 0
    assert axial_force(res) == pytest.approx(exact.force, rel=FORCE_TOL)
    assert res.laplace_pressure == pytest.approx(exact.laplace_pressure, rel=PRESSURE_TOL)
    # the mirror symmetry holds this state; the run says that it may not be stable (next test)
    assert res.status != 0 and any("non-wetting" in w for w in res.warnings)


@pytest.mark.slow
def test_non_wetting_bridge_escapes_sideways_without_the_symmetry():
    """The symmetric non-wetting bridge is a saddle: carried onto the full box and nudged two cells
    sideways it lowers its energy by letting the liquid out of the gap, and the repulsion vanishes."""
    theta, volume, gap = 120.0, 0.05, 0.02
    grid = {"cells_per_meniscus": 10.0}
    held = simulate(two_spheres(theta, gap, volume=volume, grid=grid))
    assert axial_force(held) == pytest.approx(bridge_axisymmetric(volume, gap, theta, theta).force, rel=FORCE_TOL)
    full = two_spheres(theta, gap, volume=volume, grid=dict(grid, symmetry=False))
    st = held.state
    h, eps = gridmod.resolve_resolution(full)
    g = gridmod.build_grid(full, h, eps, *gridmod.initial_box(full, h, eps, gridmod.choose_initial_reach(full)))
    phi = np.roll(measures.sample(st.grid, st.phi, g.points(), st.mirrors), 2, axis=0)
    nudged = Snapshot(
        config={}, phi=phi, grid_origin=g.origin, grid_spacing=h, iteration=0, solver_state={}, measures={}
    )
    free = simulate(full, restart=nudged)
    assert free.converged and free.volume == pytest.approx(volume, rel=VOLUME_TOL)
    assert free.energy < held.energy - 0.1
    assert np.linalg.norm(free.spheres[1]["force"]) < 0.02 * abs(axial_force(held))


@pytest.mark.slow
def test_nearly_drying_spheres_squeeze_the_liquid_out():
    """At 170 deg the liquid leaves the gap as free droplets; their pressure is that of a sphere of
    their volume, 2 sigma / rho, and no force is left on the spheres."""
    volume, gap = 0.05, 0.02
    res = simulate(two_spheres(170.0, gap, volume=volume, grid=GRID))
    assert res.converged and res.volume == pytest.approx(volume, rel=VOLUME_TOL)
    assert not res.bridges and res.clusters and all(not b["spheres"] for b in res.clusters)
    each = volume / len(res.clusters)
    rho = (3 * each / (4 * np.pi)) ** (1 / 3)
    assert res.laplace_pressure == pytest.approx(2 / rho, rel=0.03)
    assert max(np.linalg.norm(s["force"]) for s in res.spheres) < 0.01 * 2 * np.pi
    if len(res.clusters) > 1:  # mirror images of one droplet: said, not hidden
        assert any("mirror-image copies" in w for w in res.warnings)


@pytest.mark.slow
def test_very_different_angles_on_the_two_sides():
    """10 deg below, 80 deg above: no mirror plane between the spheres; pressure near zero, so
    the pressure is held to 3% of the Laplace scale sigma/R."""
    volume, gap = 0.05, 0.05
    exact = bridge_axisymmetric(volume, gap, 10.0, 80.0)
    res = simulate(two_spheres((10.0, 80.0), gap, volume=volume, grid={"cells_per_meniscus": 18.0}))
    _check_equilibrium(res, volume, third_law=2e-3)
    assert axial_force(res) == pytest.approx(exact.force, rel=FORCE_TOL)
    assert res.laplace_pressure == pytest.approx(exact.laplace_pressure, abs=0.03)


# -- geometry -----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "gap,volume,theta",
    sample(
        [(-0.005, 0.05, 30.0), (-0.02, 0.05, 30.0), (-0.05, 0.05, 30.0), (-0.02, 0.05, 60.0), (0.002, 0.01, 30.0)], 5
    ),
    ids=["overlap0.5%", "overlap2%", "overlap5%", "overlap2%-60deg", "gap0.3cell"],
)
def test_overlapping_and_sub_voxel_gaps(gap, volume, theta):
    """Overlaps up to the 5% the config allows, and a gap of 0.3 cells.  With overlap the liquid
    presses on each sphere only outside their intersection circle (the exact force subtracts the
    solid-contact disk), which the virtual-work force reproduces."""
    exact = bridge_axisymmetric(volume, gap, theta, theta)
    res = simulate(two_spheres(theta, gap, volume=volume, grid=GRID))
    _check_equilibrium(res, volume)
    if gap > 0:
        assert gap < 0.5 * res.settings["spacing"]
    assert axial_force(res) == pytest.approx(exact.force, rel=FORCE_TOL)
    assert res.laplace_pressure == pytest.approx(exact.laplace_pressure, rel=PRESSURE_TOL)
    assert not res.warnings


@pytest.mark.slow
def test_radii_one_to_ten():
    """A grain on a ten times larger one: the box spans only the liquid, not the big sphere."""
    volume, gap = 0.05, 0.05
    exact = bridge_axisymmetric(volume, gap, 30.0, 30.0, 1.0, 10.0)
    res = simulate(two_spheres(30.0, gap, volume=volume, radii=(1.0, 10.0), grid=GRID))
    _check_equilibrium(res, volume, third_law=2e-3)
    assert axial_force(res) == pytest.approx(exact.force, rel=FORCE_TOL)
    assert res.laplace_pressure == pytest.approx(exact.laplace_pressure, rel=PRESSURE_TOL)
    assert not res.warnings  # incl. the sharp section force agreeing within 1%
    assert res.state.grid.n_cells < 400_000


@pytest.mark.slow
def test_a_tiny_volume_is_flagged_and_the_suggested_spacing_resolves_it():
    """V = 0.01 on a grid of spacing 0.06 (the meniscus is 0.06 across): the run says it is
    under-resolved (status 1; its force is 8% off) and names a spacing; at that spacing the
    warning is gone and the force is the exact one."""
    volume, theta = 0.01, 30.0
    exact = yl.bridge_fixed_volume(volume, 0.0, theta)
    coarse = simulate(two_spheres(theta, 0.0, volume=volume, grid={"spacing": 0.06}))
    assert coarse.status != 0
    flagged = [w for w in coarse.warnings if w.startswith("under-resolved")]
    assert flagged and "refine to spacing <= " in flagged[0]
    suggested = float(flagged[0].split("refine to spacing <= ")[1].split()[0])
    assert suggested < 0.06
    fine = simulate(two_spheres(theta, 0.0, volume=volume, grid={"spacing": suggested}))
    assert not [w for w in fine.warnings if w.startswith("under-resolved")], fine.warnings
    assert axial_force(fine) == pytest.approx(exact.force, rel=FORCE_TOL)


def test_a_meniscus_of_a_few_interface_widths_is_flagged():
    """A bridge resolved as a body whose meniscus curvature radius (0.083 exact) is within 3
    interface widths (0.09): flagged, with the spacing that would put 3 widths across it, and the
    meniscus radius of the bridge (from Young-Laplace at the neck) close to the exact one."""
    volume, gap, theta = 0.01, 0.1, 30.0
    exact = yl.bridge_fixed_volume(volume, gap, theta)
    rho_exact = 1.0 / (1.0 / exact.neck_radius - exact.laplace_pressure)
    res = simulate(two_spheres(theta, gap, volume=volume, grid={"spacing": 0.02}))
    flagged = [w for w in res.warnings if w.startswith("under-resolved")]
    assert res.status != 0 and res.bridges and flagged, res.warnings
    assert "meniscus curvature radius" in flagged[0]
    rho = res.bridges[0]["meniscus_radius"]
    assert rho == pytest.approx(rho_exact, rel=0.1)
    cells_per_width = res.settings["interface_width"] / res.settings["spacing"]
    suggested = float(flagged[0].split("refine to spacing <= ")[1].split()[0])
    assert suggested == pytest.approx(rho / (3 * cells_per_width), rel=5e-3)  # printed to 3 digits


# -- placement on the grid -----------------------------------------------------------------------


@pytest.mark.slow
def test_rotated_scene_gives_the_same_force():
    """The bridge axis at 30 deg to the grid axes (no mirror plane left but one): force magnitude
    within 0.5% of the grid-aligned bridge, forces along the axis."""
    theta, volume, gap = 30.0, 0.05, 0.05
    aligned = simulate(two_spheres(theta, gap, volume=volume, grid=GRID))
    axis = (0.0, np.sin(np.radians(30)), np.cos(np.radians(30)))
    rotated = simulate(two_spheres(theta, gap, volume=volume, axis=axis, grid=GRID))
    _check_equilibrium(rotated, volume, third_law=1e-4)
    assert axial_force(rotated, axis) == pytest.approx(axial_force(aligned), rel=0.005)
    f0 = np.array(rotated.spheres[0]["force"])
    assert np.linalg.norm(np.cross(f0, axis)) < 1e-3 * np.linalg.norm(f0)
    assert rotated.laplace_pressure == pytest.approx(aligned.laplace_pressure, rel=0.005)


@pytest.mark.slow
def test_grid_offset_by_a_fraction_of_a_cell_gives_the_same_force():
    """The box is placed relative to the scene, so translating the scene changes nothing; what could
    matter is where the spheres fall between cell centres.  Shift the grid by (0.37, 0.21, 0.13)
    cells under a fixed scene (full box, no mirrors): force and pressure within 0.5%."""
    from phasefield.calibration import lattice_surface_tension
    from phasefield.discrete import DiscreteProblem
    from phasefield.model import EnergyModel
    from phasefield.solvers.lbfgs import relax_lbfgs
    from phasefield.symmetry import NO_MIRRORS

    scene = two_spheres(30.0, 0.05, volume=0.05, grid={"cells_per_meniscus": 10.0, "symmetry": False})
    h, eps = gridmod.resolve_resolution(scene)
    model = EnergyModel.for_scene(scene, eps, kappa_scale=1.0 / lattice_surface_tension(eps / h))
    reach = gridmod.choose_initial_reach(scene)
    lo, hi = gridmod.initial_box(scene, h, eps, reach)
    out = []
    for shift in (np.zeros(3), h * np.array([0.37, 0.21, 0.13])):
        g = gridmod.build_grid(scene, h, eps, lo + shift, hi + shift)
        res = relax_lbfgs(
            DiscreteProblem(scene, g, model, NO_MIRRORS),
            gridmod.initial_field(scene, g, reach),
            scene.solver,
            volume_target=scene.volume,
        )
        assert res.converged
        out.append((0.5 * (res.forces[0][2] - res.forces[1][2]), res.laplace_pressure, res.forces))
    (f_a, p_a, _), (f_b, p_b, forces_b) = out
    assert f_b == pytest.approx(f_a, rel=0.005)
    assert p_b == pytest.approx(p_a, rel=0.005)
    assert np.hypot(*forces_b[1][:2]) < 1e-3 * abs(f_b)  # off-centre cells: no spurious side force


@pytest.mark.slow
def test_translating_the_scene_changes_nothing():
    a = simulate(two_spheres(30.0, 0.05, volume=0.05, grid=GRID))
    b = simulate(two_spheres(30.0, 0.05, volume=0.05, center=(0.123, -4.56, 7.89), grid=GRID))
    assert axial_force(b) == pytest.approx(axial_force(a), rel=1e-6)  # the same to the solver tolerance


# -- near the fold -------------------------------------------------------------------------------


@pytest.mark.slow
def test_bridge_at_97_percent_of_the_fold_from_a_cold_start():
    """Near the fold the bridge's soft mode makes relaxation slow and a thin neck tempts a naive
    code to rupture.  At the default resolution the diffuse fold lies 1.3% before the exact one
    (tests/test_rupture.py), so 97% of the exact fold gap is the nearest gap at which the model
    must still hold the bridge: it does.  Near the fold F(gap) falls steeply (exact: 0.611 at 97%,
    0.573 at 98.5%, 0.489 at the fold), so the fold shift moves the force more than elsewhere: the
    force must lie between the exact force here and the exact force 1.5% of the fold gap further
    (each within the core 3.5%)."""
    theta, volume = 30.0, 0.05
    fold = yl.rupture_gap(volume, theta)
    gap = 0.97 * fold.gap
    exact = yl.bridge_fixed_volume(volume, gap, theta)
    res = simulate(two_spheres(theta, gap, volume=volume, grid={"cells_per_meniscus": 22.0}))
    _check_equilibrium(res, volume)
    assert res.bridges and res.clusters[0]["spheres"] == [0, 1]
    further = yl.bridge_fixed_volume(volume, gap + 0.015 * fold.gap, theta)
    assert further.force * (1 - FORCE_TOL) <= axial_force(res) <= exact.force * (1 + FORCE_TOL)

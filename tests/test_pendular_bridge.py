"""The simulator against the exact Young-Laplace solution of a pendular bridge.

Test resolution is coarse (``cells_per_meniscus`` = 14, about 1 s a case);
the tolerances are what that resolution honestly reaches (measured with
``validation/validate_pendular.py``), several times tighter than the effect of
any physics error we know of: a wrong contact angle by 5 degrees, a missing
pressure term, the wrong wall construction or a wrong force derivative each
move force or pressure by 5-50%.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from _tiers import sample

from phasefield import builders, simulate
from phasefield.exact import young_laplace as yl
from phasefield.io.config import load_scene

TEST_RESOLUTION = 14.0
FORCE_TOL = 0.035  # relative
PRESSURE_TOL = 0.05
NECK_TOL = 0.02
VOLUME_TOL = 1e-8


def two_spheres(contact_angle, gap, *, volume=None, pressure=None, resolution=TEST_RESOLUTION, **solver):
    """The coaxial pair on the 3-D grid, which this file validates (auto would take the (r, z) grid,
    validated in tests/test_axisymmetric.py)."""
    return builders.two_spheres(
        contact_angle,
        gap,
        volume=volume,
        pressure=pressure,
        grid={"cells_per_meniscus": resolution, "axisymmetric": False},
        solver=solver,
    )


def attraction(result):
    """Attractive force, averaged over the two spheres (each is checked separately too)."""
    return 0.5 * (result.spheres[0]["force"][2] - result.spheres[1]["force"][2])


FIXED_VOLUME = list(itertools.product([0.0, 30.0, 60.0], [0.01, 0.05, 0.1], [0.0, 0.05, 0.1]))


@pytest.mark.parametrize("theta,volume,gap", sample(FIXED_VOLUME, 27))
def test_fixed_volume_matches_exact(theta, volume, gap):
    exact = yl.bridge_fixed_volume(volume, gap, theta)
    res = simulate(two_spheres(theta, gap, volume=volume))
    assert res.converged, res.warnings
    assert res.volume == pytest.approx(volume, rel=VOLUME_TOL)
    # equal and opposite, along the axis
    f0, f1 = np.array(res.spheres[0]["force"]), np.array(res.spheres[1]["force"])
    np.testing.assert_allclose(f0, -f1, atol=1e-6 * exact.force)
    assert np.hypot(f0[0], f0[1]) < 1e-6 * exact.force
    assert attraction(res) == pytest.approx(exact.force, rel=FORCE_TOL)
    assert res.laplace_pressure == pytest.approx(
        exact.laplace_pressure, rel=PRESSURE_TOL, abs=0.02
    )  # near-zero pressures: absolute, in sigma/R
    assert res.bridges[0]["neck_radius"] == pytest.approx(exact.neck_radius, rel=NECK_TOL)
    assert len(res.clusters) == 1 and res.clusters[0]["spheres"] == [0, 1]


FIXED_PRESSURE = [(0.0, -5.0, 0.05), (0.0, -2.0, 0.1), (30.0, -5.0, 0.02), (30.0, -2.0, 0.05)]


@pytest.mark.slow
@pytest.mark.parametrize("theta,pressure,gap", sample(FIXED_PRESSURE, 4))
def test_fixed_pressure_matches_exact(theta, pressure, gap):
    exact = yl.bridge_fixed_pressure(pressure, gap, theta)
    res = simulate(two_spheres(theta, gap, pressure=pressure))
    assert res.converged, res.warnings
    assert res.laplace_pressure == pressure
    assert attraction(res) == pytest.approx(exact.force, rel=FORCE_TOL)
    assert res.volume == pytest.approx(exact.volume, rel=2 * PRESSURE_TOL)
    assert res.bridges[0]["neck_radius"] == pytest.approx(exact.neck_radius, rel=NECK_TOL)


@pytest.mark.slow
def test_default_resolution_is_more_accurate():
    """The default setting (22 cells per meniscus) reaches the documented accuracy on a case."""
    exact = yl.bridge_fixed_volume(0.05, 0.05, 30.0)
    res = simulate(two_spheres(30.0, 0.05, volume=0.05, resolution=22.0))
    assert attraction(res) == pytest.approx(exact.force, rel=0.01)
    assert res.laplace_pressure == pytest.approx(exact.laplace_pressure, rel=0.02)


@pytest.mark.slow
def test_force_agrees_with_neck_formula():
    """Independent estimate: F = 2 pi sigma r_n - pi r_n^2 dp from the measured neck and pressure."""
    res = simulate(two_spheres(30.0, 0.05, volume=0.05))
    r = res.bridges[0]["neck_radius"]
    neck_force = 2 * np.pi * r - np.pi * r * r * res.laplace_pressure
    assert attraction(res) == pytest.approx(neck_force, rel=0.01)


@pytest.mark.slow
def test_liquid_is_not_moved_through_the_bulk():
    """Strong suction at fixed volume: the bulk phases stay at exactly +-1 (h'(+-1) = 0),
    so no liquid leaks into the gas and the bridge holds all of it."""
    res = simulate(two_spheres(0.0, 0.0, volume=0.01))
    assert res.laplace_pressure < -15
    assert res.volume == pytest.approx(0.01, rel=VOLUME_TOL)
    assert res.clusters[0]["volume"] == pytest.approx(0.01, rel=1e-6)


@pytest.mark.slow
def test_symmetry_reduction_gives_the_full_box_answer():
    sym = simulate(two_spheres(30.0, 0.05, volume=0.05, resolution=10.0))
    cfg = two_spheres(30.0, 0.05, volume=0.05, resolution=10.0).config
    cfg = {**cfg, "grid": {**cfg["grid"], "symmetry": False}}
    full = simulate(load_scene(cfg))
    assert sym.settings["symmetry"]["factor"] == 8 and full.settings["symmetry"]["factor"] == 1
    # different cell alignment with the mid-plane: agreement to the discretisation error
    assert attraction(sym) == pytest.approx(attraction(full), rel=0.01)
    assert sym.laplace_pressure == pytest.approx(full.laplace_pressure, rel=0.01)


@pytest.mark.slow  # a second or more: the default tier keeps to its budget
def test_cahn_hilliard_reaches_the_same_equilibrium():
    lb = simulate(two_spheres(30.0, 0.1, volume=0.05, resolution=10.0))
    ch = simulate(two_spheres(30.0, 0.1, volume=0.05, resolution=10.0, method="cahn-hilliard"))
    assert ch.converged, ch.warnings
    assert ch.convergence["energy_monotone"]
    assert ch.volume == pytest.approx(0.05, rel=VOLUME_TOL)
    assert attraction(ch) == pytest.approx(attraction(lb), rel=2e-3)
    assert ch.laplace_pressure == pytest.approx(lb.laplace_pressure, rel=5e-3)


@pytest.mark.slow
def test_box_grows_when_the_liquid_reaches_it(monkeypatch):
    """A box too small for the liquid is enlarged and the answer is unchanged."""
    import phasefield.grid as gridmod

    scene = two_spheres(30.0, 0.05, volume=0.05, resolution=10.0)
    normal = simulate(scene)
    original = gridmod.initial_box

    def tight_box(scene_, h, eps, reach, sample=None):
        lo, hi = original(scene_, h, eps, reach, sample)
        mid = 0.5 * (lo + hi)
        shrink = np.array([0.55, 0.55, 1.0])  # cuts through the bridge laterally
        return mid - shrink * (mid - lo), mid + shrink * (hi - mid)

    monkeypatch.setattr(gridmod, "initial_box", tight_box)
    grown = simulate(scene)
    assert grown.settings["box_enlargements"] >= 1
    assert grown.converged
    assert attraction(grown) == pytest.approx(attraction(normal), rel=0.01)
    assert grown.laplace_pressure == pytest.approx(normal.laplace_pressure, rel=0.01)


@pytest.mark.slow
def test_cahn_hilliard_at_fixed_pressure_reaches_the_same_equilibrium():
    lb = simulate(two_spheres(30.0, 0.05, pressure=-5.0, resolution=8.0))
    ch = simulate(two_spheres(30.0, 0.05, pressure=-5.0, resolution=8.0, method="cahn-hilliard"))
    assert ch.converged, ch.warnings
    assert attraction(ch) == pytest.approx(attraction(lb), rel=2e-3)
    assert ch.volume == pytest.approx(lb.volume, rel=5e-3)


@pytest.mark.slow
def test_two_separate_bridges_are_two_bodies():
    """Four spheres in two pairs, mirror images of each other: the reduced box holds one
    bridge; the full scene reports two bodies, each with half the liquid and the
    two-sphere force."""
    x = 1.6
    cfg = {
        "spheres": [
            {"center": [-x, 0, -1.05], "radius": 1.0, "contact_angle": 30},
            {"center": [-x, 0, 1.05], "radius": 1.0, "contact_angle": 30},
            {"center": [x, 0, -1.05], "radius": 1.0, "contact_angle": 30},
            {"center": [x, 0, 1.05], "radius": 1.0, "contact_angle": 30},
        ],
        "liquid": {"volume": 0.1},
        "grid": {"cells_per_meniscus": 10.0 * np.sqrt(2), "axisymmetric": False},
    }
    res = simulate(load_scene(cfg))
    assert res.settings["symmetry"]["factor"] == 8
    assert sorted(c["spheres"] for c in res.clusters) == [[0, 1], [2, 3]]
    for c in res.clusters:
        assert c["volume"] == pytest.approx(0.05, rel=1e-3)
    exact = yl.bridge_fixed_volume(0.05, 0.1, 30.0)
    for s in range(4):
        fz = res.spheres[s]["force"][2]
        assert abs(fz) == pytest.approx(exact.force, rel=FORCE_TOL)
        assert np.sign(fz) == (1 if s % 2 == 0 else -1)
    assert {tuple(b["spheres"]) for b in res.bridges} == {(0, 1), (2, 3)}


@pytest.mark.slow
@pytest.mark.parametrize("theta,tol", sample([(30.0, 0.08), (60.0, 0.03)], 2))
def test_energy_and_wetted_area_converge_to_exact(theta, tol):
    """The diffuse energy and wetted area carry a first-order error in the interface
    width (docs/validation.md, "Where the error comes from"): within the measured bounds at test resolution, and
    closer at the default resolution."""
    exact = yl.bridge_fixed_volume(0.05, 0.1, theta)
    errors = []
    for resolution in (TEST_RESOLUTION, 22.0):
        res = simulate(two_spheres(theta, 0.1, volume=0.05, resolution=resolution))
        e_err = res.energy / exact.surface_energy - 1
        a_err = res.spheres[0]["wetted_area"] / exact.wetted_area - 1
        assert abs(e_err) < tol and abs(a_err) < tol
        errors.append((abs(e_err), abs(a_err)))
    assert errors[1][0] < errors[0][0] and errors[1][1] < errors[0][1]

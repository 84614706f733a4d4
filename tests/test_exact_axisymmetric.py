"""The general axisymmetric two-sphere bridge (phasefield.exact.unequal) against what it must reduce to."""

from __future__ import annotations

import math

import pytest
from _tiers import sample

from phasefield.errors import PhasefieldError
from phasefield.exact import young_laplace as yl
from phasefield.exact.unequal import bridge_axisymmetric, lens_volume


@pytest.mark.parametrize("theta", [30.0, 80.0])
def test_equal_spheres_give_the_symmetric_bridge(theta):
    u = bridge_axisymmetric(0.05, 0.05, theta, theta)
    e = yl.bridge_fixed_volume(0.05, 0.05, theta)
    assert u.force == pytest.approx(e.force, rel=1e-8)
    assert u.laplace_pressure == pytest.approx(e.laplace_pressure, rel=1e-8)
    assert u.half_filling_angles[0] == pytest.approx(u.half_filling_angles[1], rel=1e-7)
    assert u.force_spread < 1e-8 * abs(u.force)


@pytest.mark.slow
def test_swapping_the_spheres_swaps_the_contact_lines():
    a = bridge_axisymmetric(0.05, 0.05, 20.0, 50.0, 1.0, 4.0)
    b = bridge_axisymmetric(0.05, 0.05, 50.0, 20.0, 4.0, 1.0)
    assert a.force == pytest.approx(b.force, rel=1e-7)
    assert a.laplace_pressure == pytest.approx(b.laplace_pressure, rel=1e-7)
    assert a.contact_radii == pytest.approx(b.contact_radii[::-1], rel=1e-6)
    assert a.force_spread < 1e-8 * abs(a.force)


def test_a_large_sphere_approaches_the_sphere_plate_limit():
    """Against a sphere of radius 1000 (nearly a plate) at gap 0 and small volume the force tends to the
    sphere-plate value 2 pi R sigma (cos t1 + cos t2) of the small-volume limit (Willett 2000), here
    for R = 1 and 30 deg on both: within 5% at V = 1e-4."""
    u = bridge_axisymmetric(1e-4, 0.0, 30.0, 30.0, 1.0, 1000.0)
    assert u.force == pytest.approx(2 * math.pi * 2 * math.cos(math.radians(30)), rel=0.05)


def test_the_overlap_is_continuous_with_contact():
    """The lens correction (volume and solid-contact disk) makes the bridge continuous through gap 0."""
    touching = bridge_axisymmetric(0.05, 0.0, 30.0, 30.0)
    overlapping = bridge_axisymmetric(0.05, -1e-5, 30.0, 30.0)
    assert overlapping.force == pytest.approx(touching.force, rel=1e-3)
    assert overlapping.laplace_pressure == pytest.approx(touching.laplace_pressure, rel=1e-3)


def test_lens_volume():
    assert lens_volume(1.0, 1.0, 2.0) == 0.0
    assert lens_volume(1.0, 2.0, 0.5) == pytest.approx(4 / 3 * math.pi)
    # two unit balls with centres 1 apart: 5 pi / 12
    assert lens_volume(1.0, 1.0, 1.0) == pytest.approx(5 * math.pi / 12)


def test_non_wetting_bridge_is_convex_and_repulsive():
    u = bridge_axisymmetric(0.05, 0.02, 120.0, 120.0)
    assert u.laplace_pressure > 0 and u.force < 0
    assert u.bulge_radius > max(u.contact_radii)


def test_refuses_what_it_cannot_solve():
    with pytest.raises(PhasefieldError):
        bridge_axisymmetric(0.05, 0.05, 2.0, 30.0)
    with pytest.raises(PhasefieldError):
        bridge_axisymmetric(0.05, -0.2, 30.0, 30.0)


# Surface Evolver's onset of a negative Hessian eigenvalue of the symmetric bridge (one quarter, no
# mid-plane mirror, refinement level 3, bisected to 1e-3; validation/asymmetric_stability.py, 2026-12-16):
# an independent tool, discretised, hence the 0.5% tolerance.
EVOLVER_ONSETS = [(60.0, 0.01, 0.3133), (60.0, 0.05, 0.5448), (45.0, 0.01, 0.2999)]


@pytest.mark.slow
@pytest.mark.parametrize("theta, volume, evolver", sample(EVOLVER_ONSETS, 3))
def test_antisymmetric_onset_matches_surface_evolver(theta, volume, evolver):
    from phasefield.exact.unequal import antisymmetric_onset

    onset = antisymmetric_onset(volume, theta)
    assert onset == pytest.approx(evolver, rel=0.005)
    assert onset < 0.99 * yl.rupture_gap(volume, theta).gap


@pytest.mark.slow
def test_wetting_bridge_stays_stable_up_to_its_fold():
    from phasefield.exact.unequal import antisymmetric_onset

    assert antisymmetric_onset(0.01, 30.0) is None

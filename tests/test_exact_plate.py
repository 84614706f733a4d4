"""The exact sphere-plate bridge (phasefield.exact.plate) against two independent solutions: half of the
mirror-symmetric two-sphere bridge (a plate at 90 degrees is its mirror plane), and the bridge to a sphere
whose radius grows without bound (phasefield.exact.unequal)."""

import pytest

from phasefield.errors import PhasefieldError
from phasefield.exact import bridge_fixed_volume
from phasefield.exact.plate import bridge_sphere_plate
from phasefield.exact.unequal import bridge_axisymmetric


@pytest.mark.parametrize("theta, volume, gap", [(30.0, 0.05, 0.1), (60.0, 0.01, 0.05), (10.0, 0.1, 0.2)])
def test_a_plate_at_90_degrees_is_the_mirror_plane_of_a_pair(theta, volume, gap):
    pair = bridge_fixed_volume(2 * volume, 2 * gap, theta)
    plate = bridge_sphere_plate(volume, gap, theta, 90.0)
    assert plate.force == pytest.approx(pair.force, rel=1e-8)
    assert plate.laplace_pressure == pytest.approx(pair.laplace_pressure, rel=1e-8)
    assert plate.half_filling_angle == pytest.approx(pair.half_filling_angle, rel=1e-8)
    assert plate.contact_radii[1] == pytest.approx(pair.neck_radius, rel=1e-8)
    assert plate.force_spread < 1e-8 * plate.force


@pytest.mark.slow  # 10 s: the shooting on spheres of radius 100 and 1000
def test_a_plate_is_the_limit_of_a_large_sphere():
    """A bridge to a sphere of radius R0 approaches the plate's as 1/R0: within 0.6% at R0 = 100 and ten
    times closer at R0 = 1000."""
    plate = bridge_sphere_plate(0.05, 0.1, 30.0, 60.0)
    errors = []
    for big in (100.0, 1000.0):
        sphere = bridge_axisymmetric(0.05, 0.1, 60.0, 30.0, radius0=big, radius1=1.0, steps=16)
        errors.append(abs(sphere.force / plate.force - 1))
        assert sphere.contact_radii[0] == pytest.approx(plate.contact_radii[1], rel=10 / big)
    assert errors[0] < 0.006 and 7 < errors[0] / errors[1] < 13


@pytest.mark.slow  # a second or more: the default tier keeps to its budget
def test_a_more_wettable_plate_pulls_harder():
    forces = [bridge_sphere_plate(0.05, 0.1, 30.0, tp).force for tp in (10.0, 60.0, 120.0)]
    assert all(a > b for a, b in zip(forces, forces[1:]))


@pytest.mark.slow  # the default tier's budget
def test_no_bridge_is_an_error():
    with pytest.raises(PhasefieldError):
        bridge_sphere_plate(0.001, 1.0, 30.0, 30.0)
    with pytest.raises(PhasefieldError, match="theta_plate"):
        bridge_sphere_plate(0.05, 0.1, 30.0, 0.0)

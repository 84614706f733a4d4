"""The exact bridge with pinned contact lines (phasefield.exact.unequal.bridge_pinned): the reference for
contact lines held between their receding and advancing angles."""

import pytest

from phasefield.errors import PhasefieldError
from phasefield.exact.unequal import bridge_axisymmetric, bridge_pinned

VOLUME, GAP, ANGLE = 0.05, 0.1, 30.0


@pytest.fixture(scope="module")
def free():
    return bridge_axisymmetric(VOLUME, GAP, ANGLE, ANGLE)


def test_pinning_a_free_bridge_where_it_stands_gives_back_its_young_angle(free):
    pinned = bridge_pinned(VOLUME, GAP, free.half_filling_angles)
    assert pinned.contact_angles == pytest.approx((ANGLE, ANGLE), abs=1e-8)
    assert pinned.force == pytest.approx(free.force, rel=1e-9)
    assert pinned.laplace_pressure == pytest.approx(free.laplace_pressure, rel=1e-9)
    assert pinned.force_spread < 1e-8 * pinned.force


@pytest.mark.parametrize("gap", [0.06, 0.15])
def test_a_pinned_bridge_is_the_free_bridge_of_its_apparent_angle(free, gap):
    """Moved with its lines pinned, the bridge's apparent angle changes (it recedes when pulled, advances
    when pushed); the free bridge of that angle at the new gap has the pinned filling angle, pressure and
    force (two independent solutions: the free one by continuation in the angle from 60 degrees)."""
    pinned = bridge_pinned(VOLUME, gap, free.half_filling_angles)
    theta = pinned.contact_angles[0]
    assert (theta < ANGLE) == (gap > GAP)
    assert pinned.contact_angles[1] == pytest.approx(theta, abs=1e-7)  # symmetric
    other = bridge_axisymmetric(VOLUME, gap, theta, theta)
    assert other.half_filling_angles[0] == pytest.approx(free.half_filling_angles[0], rel=1e-7)
    assert other.force == pytest.approx(pinned.force, rel=1e-7)
    assert other.laplace_pressure == pytest.approx(pinned.laplace_pressure, rel=1e-7)


def test_unequal_pinning_gives_unequal_angles(free):
    beta0, beta1 = free.half_filling_angles
    pinned = bridge_pinned(VOLUME, GAP, (beta0 + 2.0, beta1 - 2.0))
    assert pinned.contact_angles[0] < ANGLE < pinned.contact_angles[1]
    assert pinned.half_filling_angles == pytest.approx((beta0 + 2.0, beta1 - 2.0), rel=1e-9)


@pytest.mark.slow  # the default tier's budget
def test_an_impossible_pinned_bridge_is_an_error():
    with pytest.raises(PhasefieldError, match="no bridge"):
        bridge_pinned(VOLUME, 1.5, (20.0, 20.0))  # past the rupture of any bridge of this volume

"""Validation of the exact Young-Laplace pendular-bridge solver (phasefield.exact).

1. every row of the independent reference tables in shared/reference/, to the
   printed precision;
2. published closed forms within their accuracy: the rupture distance of
   Lian, Thornton & Adams (1993) with the V^(2/3) correction of Willett et al.
   (2000), and Willett's simple force law in its small-volume regime;
3. internal consistency: force at neck = force at contact line,
   dE/dV|_gap = dp, F = +dE/dgap|_V (finite differences of the sharp interfacial
   energy), an independent r(z) re-integration of the solutions, the exact
   cylinder solution, fixed-volume vs fixed-pressure solutions, branch stability;
4. scaling with radius and surface tension.
"""

from __future__ import annotations

import functools
import math
from pathlib import Path

import numpy as np
import pytest
from _tiers import sample
from scipy.integrate import solve_ivp

from phasefield.errors import PhasefieldError
from phasefield.exact import (
    BridgeSolution,
    NoBridgeError,
    bridge_fixed_pressure,
    bridge_fixed_pressure_all,
    bridge_fixed_volume,
    rupture_gap,
)

REF = Path(__file__).resolve().parents[2] / "shared" / "reference"


# --------------------------------------------------------------------------- #
# helpers                                                                     #
# --------------------------------------------------------------------------- #
def _read_table(name):
    path = REF / name
    if not path.exists():
        return None, []
    lines = [ln.rstrip("\n") for ln in path.read_text().splitlines()]
    body = [ln for ln in lines if ln.strip() and not ln.startswith("#")]
    header = body[0].split("\t")
    return header, [dict(zip(header, ln.split("\t"))) for ln in body[1:]]


def _ref_rows(name):
    header, rows = _read_table(name)
    if header is None:
        return [pytest.param(None, marks=pytest.mark.skip(reason=f"{REF / name} not available"))]
    return rows


def _close(value, printed):
    """|value - printed| within 0.6 units of the printed last digit."""
    decimals = len(printed.split(".")[1]) if "." in printed else 0
    tol = 0.6 * 10.0 ** (-decimals)
    return abs(value - float(printed)) <= tol, tol


def _check_row(row, got):
    bad = []
    for key, value in got.items():
        ok, tol = _close(value, row[key])
        if not ok:
            bad.append(f"{key}: got {value:.7g}, table {row[key]} (tol {tol:g})")
    assert not bad, "; ".join(bad)


@functools.cache
def _fv(volume, gap, theta):
    return bridge_fixed_volume(volume, gap, theta)


@functools.cache
def _rup(volume, theta):
    return rupture_gap(volume, theta)


def _row_id(row):
    return "-".join(f"{v}" for v in list(row.values())[:3]) if isinstance(row, dict) else None


def _independent_check(sol: BridgeSolution):
    """Re-integrate the meridian as r(z) (LSODA) from the neck and check the solution.

    Independent of the solver's arc-length shooting: r'' = (1 + r'^2)/r - dp
    (1 + r'^2)^(3/2) with r(0) = r0, r'(0) = 0, integrated to the contact height;
    the end point must lie on the sphere with the contact angle theta, the
    volume (solid of revolution minus the caps) must match, and the interface
    must stay outside the sphere before the contact line.
    """
    R = sol.radius
    r0, dp = sol.neck_radius / R, sol.laplace_pressure * R / sol.surface_tension
    zc, zc0 = sol.contact_height / R, 1.0 + sol.gap / (2 * R)

    def rhs(z, y):
        r, p, v = y
        q = 1.0 + p * p
        return [p, q / r - dp * q**1.5, math.pi * r * r]

    out = solve_ivp(rhs, (0.0, zc), [r0, 0.0, 0.0], method="LSODA", rtol=1e-12, atol=1e-14, dense_output=True)
    assert out.status == 0
    r, p, v = out.y[:, -1]
    beta = math.atan2(r, zc0 - zc)
    assert math.hypot(r, zc0 - zc) == pytest.approx(1.0, abs=2e-8)
    assert r * R == pytest.approx(sol.contact_radius, rel=2e-8)
    assert math.degrees(beta) == pytest.approx(sol.half_filling_angle, abs=1e-6)
    angle = math.atan2(1.0, p) - beta  # meridian tangent angle minus polar angle
    assert math.degrees(angle) == pytest.approx(sol.contact_angle, abs=1e-6)
    h = 1.0 - math.cos(beta)
    vol = 2.0 * (v - math.pi * h * h * (3.0 - h) / 3.0)
    assert vol * R**3 == pytest.approx(sol.volume, rel=1e-7)
    zz = np.linspace(0.0, zc, 2001)[:-1]
    rr = out.sol(zz)[0]
    assert np.all(rr**2 + (zz - zc0) ** 2 > 1.0 - 1e-9), "interface cuts through the sphere"


# --------------------------------------------------------------------------- #
# 1. reference tables                                                         #
# --------------------------------------------------------------------------- #
@pytest.mark.parametrize("row", sample(_ref_rows("pendular_exact.tsv"), 6), ids=_row_id)
def test_reference_fixed_volume(row):
    sol = _fv(float(row["volume"]), float(row["gap"]), float(row["contact_angle_deg"]))
    _check_row(
        row,
        {
            "force_over_2piRsigma": sol.force / (2 * math.pi),
            "half_filling_angle_deg": sol.half_filling_angle,
            "laplace_pressure": sol.laplace_pressure,
            "neck_radius": sol.neck_radius,
        },
    )
    assert sol.gap == pytest.approx(float(row["gap"]), abs=1e-10)
    assert sol.volume == pytest.approx(float(row["volume"]), rel=1e-9)


@pytest.mark.parametrize("row", sample(_ref_rows("pendular_exact_fixed_pressure.tsv"), 9), ids=_row_id)
def test_reference_fixed_pressure(row):
    dp, gap, theta = float(row["laplace_pressure"]), float(row["gap"]), float(row["contact_angle_deg"])
    if row["volume"] == "none":
        # no bridge on any branch (so bridge_fixed_pressure raises NoBridgeError,
        # checked in test_no_stable_bridge_message_and_type)
        assert bridge_fixed_pressure_all(dp, gap, theta) == []
        return
    sol = bridge_fixed_pressure(dp, gap, theta)
    _check_row(
        row,
        {
            "half_filling_angle_deg": sol.half_filling_angle,
            "volume": sol.volume,
            "force_over_2piRsigma": sol.force / (2 * math.pi),
            "neck_radius": sol.neck_radius,
        },
    )
    assert sol.laplace_pressure == pytest.approx(dp, rel=1e-12)
    assert sol.gap == pytest.approx(gap, abs=1e-11)


@pytest.mark.parametrize("row", sample(_ref_rows("pendular_rupture.tsv"), 3), ids=_row_id)
def test_reference_rupture(row):
    sol = _rup(float(row["volume"]), float(row["contact_angle_deg"]))
    _check_row(
        row,
        {
            "rupture_gap": sol.gap,
            "half_filling_angle_deg_at_rupture": sol.half_filling_angle,
            "neck_radius_at_rupture": sol.neck_radius,
            "laplace_pressure_at_rupture": sol.laplace_pressure,
            "force_over_2piRsigma_at_rupture": sol.force / (2 * math.pi),
        },
    )


@pytest.mark.parametrize(
    "theta,volume", sample([(t, v) for t in (0.0, 20.0, 40.0) for v in (0.001, 0.01, 0.05, 0.2)] + [(30.0, 0.01)], 13)
)
def test_rupture_distance_lian_willett(theta, volume):
    """D_rup/R = (1 + theta/2)(V*^(1/3) + 0.1 V*^(2/3)), D = full surface-surface gap.

    Lian et al. (1993) give (1 + theta/2) V*^(1/3); Willett et al. (2000) added the
    V^(2/3) term.  It is a fit; against the exact solution it is within 4 % for
    theta <= 40 deg and V* <= 0.2 (it degrades to ~10 % at 60 deg), tolerance 5 %.
    The half-gap interpretation would be off by a factor 2.
    """
    fit = (1.0 + math.radians(theta) / 2.0) * (volume ** (1 / 3) + 0.1 * volume ** (2 / 3))
    assert _rup(volume, theta).gap == pytest.approx(fit, rel=0.05)


def _willett_simple(gap, volume, theta):
    s_plus = (gap / 2.0) * math.sqrt(1.0 / volume)  # half separation * sqrt(R/V)
    return math.cos(math.radians(theta)) / (1.0 + 2.1 * s_plus + 10.0 * s_plus**2)


@pytest.mark.parametrize(
    "theta,volume,tol",
    [
        (0.0, 1e-6, 0.03),
        (20.0, 1e-6, 0.03),
        (40.0, 1e-6, 0.03),
        (0.0, 1e-5, 0.04),
        (20.0, 1e-5, 0.04),
    ],
)
@pytest.mark.parametrize("s_plus", [0.0, 0.25, 0.5, 1.0])
def test_force_willett_simple_small_volume(theta, volume, tol, s_plus):
    """Willett et al. (2000): F/(2 pi R sigma) = cos(theta)/(1 + 2.1 S+ + 10 S+^2).

    S+ = (D/2) sqrt(R/V) (equivalently 1 + 1.05 S + 2.5 S^2 with S = D sqrt(R/V)).
    This simple form is the small-volume, small-angle limit; there it is good to
    a few percent: measured within 1.9 % for V* = 1e-6 (theta <= 40 deg) and
    3.6 % for V* = 1e-5 (theta <= 20 deg), S+ <= 1.  At V* = 1e-3 it is off by
    7-10 % at contact, at theta = 40 deg and V* = 1e-5, S+ = 1 by 7 %.
    """
    gap = 2.0 * s_plus * math.sqrt(volume)
    sol = bridge_fixed_volume(volume, gap, theta)
    assert sol.force / (2 * math.pi) == pytest.approx(_willett_simple(gap, volume, theta), rel=tol)


@pytest.mark.parametrize("theta", [0.0, 40.0])
def test_force_willett_is_small_volume_limit(theta):
    """The deviation from Willett's simple law (largest at contact) shrinks as V -> 0."""
    errs = [
        abs(bridge_fixed_volume(v, 0.0, theta).force / (2 * math.pi) / math.cos(math.radians(theta)) - 1)
        for v in (1e-3, 1e-4, 1e-5, 1e-6)
    ]
    assert errs == sorted(errs, reverse=True)
    assert errs[-1] < 0.02 and errs[0] > 0.05


# --------------------------------------------------------------------------- #
# 3. internal consistency                                                     #
# --------------------------------------------------------------------------- #
# (theta, V, gap): concave, near rupture on both sheets of the chart, convex
# bellies (theta = 80, r0 > cos(theta)), touching spheres
_CASES = [
    (0.0, 0.01, 0.05),
    (0.0, 0.05, 0.0),
    (20.0, 0.2, 0.3),
    (30.0, 0.05, 0.47),
    (40.0, 0.001, 0.134),
    (40.0, 0.05, 0.52),
    (60.0, 0.05, 0.6),
    (60.0, 0.2, 0.0),
    (80.0, 0.05, 0.2),
    (80.0, 0.01, 0.44),
]


@pytest.mark.parametrize("theta,volume,gap", _CASES)
def test_independent_reintegration(theta, volume, gap):
    sol = _fv(volume, gap, theta)
    _independent_check(sol)
    assert sol.force_contact_line == pytest.approx(sol.force, rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("theta,volume,gap", _CASES[:8])
def test_energy_derivative_wrt_volume_is_pressure(theta, volume, gap):
    """dE/dV at fixed gap = p_liquid - p_gas, E = sigma (A_lg - 2 cos(theta) A_wet)."""
    h = 1e-3 * volume
    e_plus = bridge_fixed_volume(volume + h, gap, theta).surface_energy
    e_minus = bridge_fixed_volume(volume - h, gap, theta).surface_energy
    sol = _fv(volume, gap, theta)
    assert (e_plus - e_minus) / (2 * h) == pytest.approx(sol.laplace_pressure, rel=1e-5, abs=1e-6)


@pytest.mark.parametrize("theta,volume,gap", _CASES[:8])
def test_energy_derivative_wrt_gap_is_force(theta, volume, gap):
    """Attractive force = +dE/dgap at fixed volume (separating costs energy).

    The repulsive (generalized) force conjugate to the gap is -dE/dgap.
    """
    h = 2e-5  # small: near the fold F(gap) has a square-root singularity
    sol = _fv(volume, gap, theta)
    if gap >= h:
        e_p = bridge_fixed_volume(volume, gap + h, theta).surface_energy
        e_m = bridge_fixed_volume(volume, gap - h, theta).surface_energy
        dEdD = (e_p - e_m) / (2 * h)
    else:  # one-sided, second order
        e1 = bridge_fixed_volume(volume, gap + h, theta).surface_energy
        e2 = bridge_fixed_volume(volume, gap + 2 * h, theta).surface_energy
        dEdD = (-3 * sol.surface_energy + 4 * e1 - e2) / (2 * h)
    assert dEdD == pytest.approx(sol.force, rel=1e-5)


@pytest.mark.parametrize("theta,gap", [(60.0, 0.124), (70.0, 0.5), (45.0, 0.2), (80.0, 0.3)])
def test_exact_cylinder(theta, gap):
    """The cylinder r = R cos(theta) is an exact bridge for every gap (beta = 90 - theta).

    It is a singular point of the free-gap shooting chart, so this checks the
    arc-length chart against a closed form: dp = sigma/c, F = pi sigma c.
    """
    c = math.cos(math.radians(theta))
    h = 1.0 - math.sin(math.radians(theta))
    volume = math.pi * c * c * (gap + 2 * h) - 2 * math.pi * h * h * (3 - h) / 3
    sol = bridge_fixed_volume(volume, gap, theta)
    assert sol.neck_radius == pytest.approx(c, rel=1e-9)
    assert sol.laplace_pressure == pytest.approx(1.0 / c, rel=1e-9)
    assert sol.half_filling_angle == pytest.approx(90.0 - theta, abs=1e-7)
    assert sol.force == pytest.approx(math.pi * c, rel=1e-9)
    r, _ = sol.profile(51)
    assert np.max(np.abs(r - c)) < 1e-8


@pytest.mark.parametrize("theta,volume,gap", [(0.0, 0.05, 0.2), (40.0, 0.05, 0.52), (80.0, 0.05, 0.0)])
def test_profile(theta, volume, gap):
    sol = _fv(volume, gap, theta)
    r, z = sol.profile(4001)
    assert r.shape == z.shape == (4001,)
    zc0 = 1.0 + gap / 2
    # ends on the two spheres, neck at the symmetry plane, mirror symmetric
    assert math.hypot(r[-1], z[-1] - zc0) == pytest.approx(1.0, abs=1e-9)
    assert math.hypot(r[0], z[0] + zc0) == pytest.approx(1.0, abs=1e-9)
    assert r[2000] == pytest.approx(sol.neck_radius, rel=1e-12) and z[2000] == 0.0
    np.testing.assert_allclose(r, r[::-1], rtol=1e-12)
    np.testing.assert_allclose(z, -z[::-1], atol=1e-12)
    assert np.all(np.diff(z) > 0)
    # volume of revolution minus the two caps
    h = 1.0 - math.cos(math.radians(sol.half_filling_angle))
    vol = np.trapezoid(math.pi * r * r, z) - 2 * math.pi * h * h * (3 - h) / 3
    assert vol == pytest.approx(sol.volume, rel=2e-5)


@pytest.mark.slow
def test_fixed_volume_branch_is_continuous_from_contact_to_rupture():
    """Along the stable branch the neck thins monotonically up to the fold, beyond it nothing."""
    volume, theta = 0.05, 40.0
    rup = _rup(volume, theta)
    gaps = np.linspace(0.0, 0.999 * rup.gap, 12)
    necks = [bridge_fixed_volume(volume, g, theta).neck_radius for g in gaps]
    assert np.all(np.diff(necks) < 0)
    assert necks[-1] > rup.neck_radius
    with pytest.raises(NoBridgeError):
        bridge_fixed_volume(volume, 1.001 * rup.gap, theta)
    # at the fold the gap is stationary: nearby volumes rupture at nearby gaps only
    assert bridge_fixed_volume(volume, 0.99999 * rup.gap, theta).neck_radius == pytest.approx(rup.neck_radius, rel=0.05)


@pytest.mark.parametrize(
    "theta,volume,gap",
    sample(
        [
            (0.0, 0.001, 0.09),
            (20.0, 0.05, 0.3),
            (30.0, 0.2, 0.78),
            (40.0, 0.01, 0.29),
            (60.0, 0.2, 1.0),
            (80.0, 0.05, 0.7),
        ],
        2,
    ),
)
def test_fast_and_robust_fixed_volume_paths_agree(theta, volume, gap):
    """Newton in the arc-length chart vs. the neck-radius walk on the chart sheets."""
    fast = bridge_fixed_volume(volume, gap, theta)
    slow = bridge_fixed_volume(volume, gap, theta, robust=True)
    assert fast.neck_radius == pytest.approx(slow.neck_radius, rel=1e-8)
    assert fast.laplace_pressure == pytest.approx(slow.laplace_pressure, rel=1e-8, abs=1e-8)


@pytest.mark.slow
def test_long_bridge_by_continuation():
    """theta = 80 deg, V = 0.2: r0 turns back along the family (central belly between
    two necks); rupture and near-rupture bridges come from the continuation."""
    rup = _rup(0.2, 80.0)
    assert rup.gap == pytest.approx(1.31032, abs=1e-4)
    sol = bridge_fixed_volume(0.2, 0.995 * rup.gap, 80.0)
    _independent_check(sol)
    r, z = sol.profile(2001)
    assert r[1000] > r[1000:].min() + 1e-3  # the symmetry plane is a belly, the necks lie inside


@pytest.mark.parametrize(
    "theta,volume,frac",
    sample(
        [
            (0.0, 0.001, 0.3),
            (0.0, 0.05, 0.6),
            (20.0, 0.01, 0.5),
            (40.0, 0.01, 0.98),
            (60.0, 0.05, 0.9),
            (80.0, 0.001, 0.5),
        ],
        6,
    ),
)
def test_fixed_volume_solution_is_a_fixed_pressure_root(theta, volume, frac):
    """Solve at fixed V, then at the resulting (dp, gap): the same bridge must be found."""
    gap = frac * _rup(volume, theta).gap
    sol = _fv(volume, gap, theta)
    found = bridge_fixed_pressure_all(sol.laplace_pressure, gap, theta)
    match = [b for b, _ in found if b.volume == pytest.approx(volume, rel=1e-7)]
    assert len(match) == 1
    assert match[0].neck_radius == pytest.approx(sol.neck_radius, rel=1e-7)


@pytest.mark.parametrize("theta,dp,gap", [(0.0, -10.0, 0.05), (20.0, -5.0, 0.1), (40.0, -2.0, 0.05)])
def test_fixed_pressure_branches(theta, dp, gap):
    """Stable root: thicker neck, d(dp)/dV > 0 at fixed gap; unstable root: the opposite.

    Both are volume-stable, so the fixed-volume solver reproduces each of them,
    and finite differences of the fixed-volume pressure give the branch slopes.
    """
    st = bridge_fixed_pressure(dp, gap, theta, branch="stable")
    un = bridge_fixed_pressure(dp, gap, theta, branch="unstable")
    assert un.neck_radius < st.neck_radius and un.volume < st.volume
    for sol, sign in ((st, 1.0), (un, -1.0)):
        again = bridge_fixed_volume(sol.volume, gap, theta)
        assert again.neck_radius == pytest.approx(sol.neck_radius, rel=1e-7)
        h = 1e-3 * sol.volume
        slope = (
            bridge_fixed_volume(sol.volume + h, gap, theta).laplace_pressure
            - bridge_fixed_volume(sol.volume - h, gap, theta).laplace_pressure
        ) / (2 * h)
        assert sign * slope > 0


def test_no_stable_bridge_message_and_type():
    with pytest.raises(NoBridgeError, match="no stable bridge"):
        bridge_fixed_pressure(-10.0, 0.1, 0.0)  # a 'none' row of the reference table
    with pytest.raises(ValueError, match="rupture gap"):
        bridge_fixed_volume(0.001, 0.2, 0.0)
    assert issubclass(NoBridgeError, ValueError)


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(volume=-1e-3, gap=0.1, contact_angle=0.0),
        dict(volume=1e-3, gap=-0.1, contact_angle=0.0),
        dict(volume=1e-3, gap=0.1, contact_angle=90.0),
        dict(volume=1e-3, gap=0.1, contact_angle=-5.0),
        dict(volume=1e-3, gap=0.1, contact_angle=0.0, radius=0.0),
        dict(volume=1e-3, gap=0.1, contact_angle=0.0, surface_tension=-1.0),
        dict(volume=float("nan"), gap=0.1, contact_angle=0.0),
    ],
)
def test_invalid_input(kwargs):
    with pytest.raises(PhasefieldError):
        bridge_fixed_volume(**kwargs)


# --------------------------------------------------------------------------- #
# 4. scaling                                                                  #
# --------------------------------------------------------------------------- #
@pytest.mark.slow
def test_scaling_with_radius_and_surface_tension():
    R, sigma = 2.5e-3, 0.072
    ref = _fv(0.05, 0.2, 30.0)
    sol = bridge_fixed_volume(0.05 * R**3, 0.2 * R, 30.0, radius=R, surface_tension=sigma)
    assert sol.gap == pytest.approx(ref.gap * R, rel=1e-12)
    assert sol.volume == pytest.approx(ref.volume * R**3, rel=1e-12)
    for name, factor in (
        ("laplace_pressure", sigma / R),
        ("force", sigma * R),
        ("neck_radius", R),
        ("contact_radius", R),
        ("contact_height", R),
        ("liquid_gas_area", R * R),
        ("wetted_area", R * R),
        ("surface_energy", sigma * R * R),
        ("force_contact_line", sigma * R),
    ):
        assert getattr(sol, name) == pytest.approx(getattr(ref, name) * factor, rel=1e-8), name
    assert sol.half_filling_angle == pytest.approx(ref.half_filling_angle, rel=1e-8)
    assert sol.force_over_2piRsigma == pytest.approx(ref.force_over_2piRsigma, rel=1e-8)
    r, z = sol.profile(21)
    r1, z1 = ref.profile(21)
    np.testing.assert_allclose(r, r1 * R, rtol=1e-8)
    np.testing.assert_allclose(z, z1 * R, rtol=1e-8, atol=1e-14)

    p = bridge_fixed_pressure(ref.laplace_pressure * sigma / R, 0.2 * R, 30.0, radius=R, surface_tension=sigma)
    assert p.volume == pytest.approx(0.05 * R**3, rel=1e-7)
    assert p.force == pytest.approx(ref.force * sigma * R, rel=1e-7)

    rup_ref = _rup(0.01, 20.0)
    rup = rupture_gap(0.01 * R**3, 20.0, radius=R, surface_tension=sigma)
    assert rup.gap == pytest.approx(rup_ref.gap * R, rel=1e-6)
    assert rup.force == pytest.approx(rup_ref.force * sigma * R, rel=1e-4)

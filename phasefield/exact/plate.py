r"""Exact axisymmetric bridge between a sphere and a flat plate.

The sphere (radius R, Young angle :math:`\theta_s`) sits above the plate z = 0 (Young angle
:math:`\theta_p`) with its centre at :math:`c = R + D`, D the gap; surface tension 1.  The meridian
:math:`(r(s), z(s))`, liquid on the axis side, tangent :math:`(\cos a, \sin a)`,

.. math:: \frac{dr}{ds} = \cos a,\quad \frac{dz}{ds} = \sin a,\quad \frac{da}{ds} = \Delta p - \frac{\sin a}{r},

starts on the plate at the contact radius :math:`r_0` going up at :math:`a = \pi - \theta_p` (Young's
condition on a plate: the limit of :mod:`phasefield.exact.unequal`'s sphere of infinite radius) and is
integrated until it meets the sphere at the filling angle :math:`\beta` (polar angle about c from -z).  The
two unknowns :math:`(r_0, \Delta p)` solve

.. math:: a_{hit} - \beta - \theta_s = 0,\qquad \int \pi r^2 \sin a\,ds - \frac{\pi h^2 (3R - h)}{3} = V,
          \quad h = R(1 - \cos\beta).

The force is the first integral :math:`F = 2\pi r\sin a - \pi r^2\Delta p` (attractive positive), the same at
both contact lines: the plate is pulled up by what pulls the sphere down.  With :math:`\theta_p = 90°` the
bridge is half of the mirror-symmetric bridge between two spheres at gap 2D holding 2V
(:func:`phasefield.exact.bridge_fixed_volume`), which the solver starts from; it then follows the plate's
angle to the one asked by continuation (the tests check the identity and the first integral).

Pulled off the plate at fixed volume the bridge ends at the fold of its family, the largest gap at which it
exists (:func:`plate_rupture`, by pseudo-arclength continuation in :math:`(r_0, D, \Delta p)`); at
:math:`\theta_p = 90°` that is half the pair's rupture gap.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import fsolve

from phasefield.errors import PhasefieldError

from .unequal import first_integral, meridian_to_sphere
from .young_laplace import bridge_fixed_volume

MIN_ANGLE, MAX_ANGLE = 5.0, 175.0


@dataclass(frozen=True)
class PlateBridge:
    """A sphere-plate bridge (angles in degrees, sigma = 1): ``force`` the attractive axial force (on the
    sphere towards the plate, on the plate towards the sphere), ``force_spread`` the largest difference of
    the first integral along the meridian (a check of the integration)."""

    gap: float
    contact_angles: tuple[float, float]  # (sphere, plate)
    radius: float
    volume: float
    laplace_pressure: float
    force: float
    half_filling_angle: float  # on the sphere, about its lowest point
    contact_radii: tuple[float, float]  # (sphere, plate)
    wetted_areas: tuple[float, float]  # (sphere, plate)
    neck_radius: float
    force_spread: float


def _shoot(r0, dp, gap, th_s, th_p, radius):
    c = radius + gap
    if not r0 > 0 or math.hypot(r0, c) <= radius:
        return None
    # from the plate's contact line, going up at pi - theta_p; lost below the plate
    out = meridian_to_sphere(
        [r0, 0.0, math.pi - th_p, 0.0], dp, c, radius, radius, 4.0 * radius + 4.0 * r0, z_floor=-1e-9
    )
    if out is None:
        return None
    sol, s_end, beta, a, vol = out
    h = radius * (1 - math.cos(beta))
    return sol, s_end, beta, a - beta - th_s, vol - math.pi * h * h * (3 * radius - h) / 3


def _solve(x0, volume, gap, th_s, th_p, radius):
    def f(x):
        out = _shoot(x[0], x[1], gap, th_s, th_p, radius)
        return [1.0, 1.0] if out is None else [out[3], (out[4] - volume) / volume]

    x, _, ier, _ = fsolve(f, x0, full_output=True, xtol=1e-12)
    return (float(x[0]), float(x[1])) if ier == 1 and max(abs(v) for v in f(x)) <= 1e-9 else None


def bridge_sphere_plate(volume, gap, theta_sphere, theta_plate, radius=1.0, steps=8) -> PlateBridge:
    """The bridge of ``volume`` between a sphere of ``radius`` at ``gap`` above a plate; contact angles in
    degrees, surface tension 1 (module docstring).  Raises PhasefieldError where no bridge is found (past
    its rupture, or angles outside [MIN_ANGLE, MAX_ANGLE])."""
    for name, th in (("theta_sphere", theta_sphere), ("theta_plate", theta_plate)):
        if not MIN_ANGLE <= th <= MAX_ANGLE:
            raise PhasefieldError(f"{name} must lie in [{MIN_ANGLE}, {MAX_ANGLE}] degrees, got {th}")
    if radius <= 0 or volume <= 0 or gap < 0:
        raise PhasefieldError("radius and volume must be > 0 and the gap >= 0")
    # the start: half of the symmetric two-sphere bridge (gap 2D, volume 2V), whose mid-plane is a plate at 90 deg
    half = bridge_fixed_volume(2 * volume / radius**3, 2 * gap / radius, theta_sphere)
    x = (half.neck_radius * radius, half.laplace_pressure / radius)
    ths = math.radians(theta_sphere)
    t, dt = 0.0, 1.0 / steps
    while t < 1.0:
        dt = min(dt, 1.0 - t)
        angle = 90.0 + (t + dt) * (theta_plate - 90.0)
        new = _solve(x, volume, gap, ths, math.radians(angle), radius)
        if new is None:
            dt *= 0.5
            if dt < 1e-3:
                raise PhasefieldError(
                    f"sphere-plate bridge not found (continuation stalled at plate angle {angle:.4g} deg)"
                )
            continue
        x, t = new, t + dt
        dt *= 1.5
    r0, dp = x
    sol, s_end, beta, _, _ = _shoot(r0, dp, gap, ths, math.radians(theta_plate), radius)
    r, _, _, first = first_integral(sol, s_end, dp)
    return PlateBridge(
        gap=float(gap),
        contact_angles=(float(theta_sphere), float(theta_plate)),
        radius=float(radius),
        volume=float(volume),
        laplace_pressure=float(dp),
        force=float(first[0]),
        half_filling_angle=math.degrees(beta),
        contact_radii=(radius * math.sin(beta), r0),
        wetted_areas=(2 * math.pi * radius * radius * (1 - math.cos(beta)), math.pi * r0 * r0),
        neck_radius=float(np.min(r)),
        force_spread=float(np.ptp(first)),
    )


def _residual(y, volume, th_s, th_p, radius):
    """The two conditions of a bridge (the angle at the sphere, the volume) at y = (r0, gap, dp / 10)."""
    out = _shoot(y[0], 10.0 * y[2], y[1], th_s, th_p, radius)
    return None if out is None else np.array([out[3], (out[4] - volume) / volume])


def _corrected(y_pred, t, volume, th_s, th_p, radius):
    """The bridge nearest the prediction ``y_pred`` on the hyperplane normal to the tangent ``t`` (the
    corrector of pseudo-arclength continuation), or None."""

    def f(y):
        r = _residual(y, volume, th_s, th_p, radius)
        return [1.0, 1.0, 1.0] if r is None else [r[0], r[1], float((y - y_pred) @ t)]

    y, _, ier, _ = fsolve(f, y_pred, full_output=True, xtol=1e-13)
    return y if ier == 1 and max(abs(v) for v in f(y)) <= 1e-10 else None


def plate_rupture(volume, theta_sphere, theta_plate, radius=1.0, start_gap=0.02, tol=1e-7) -> float:
    r"""The rupture gap of a sphere-plate bridge of fixed ``volume`` pulled off the plate: the fold of the
    family (the largest gap at which a bridge exists), where the bridge at fixed volume loses its stability
    (no mirror symmetry leaves an earlier mode, as between two equal spheres).

    Neither the gap, the contact radius :math:`r_0` nor the pressure is monotonic along the family, so it
    is followed by pseudo-arclength continuation in :math:`y = (r_0, D, \Delta p/10)` from the bridge at
    ``start_gap`` (:func:`bridge_sphere_plate`); where the gap starts to fall the continuation goes back to
    the last point before its maximum with a step ten times smaller, until the step is below ``tol``."""
    ths, thp = math.radians(theta_sphere), math.radians(theta_plate)
    b = bridge_sphere_plate(volume, start_gap, theta_sphere, theta_plate, radius)
    y = np.array([b.contact_radii[1], float(start_gap), 0.1 * b.laplace_pressure])
    # the first tangent: along growing gap (a finite-difference step of the family)
    nxt = bridge_sphere_plate(volume, start_gap + 1e-4, theta_sphere, theta_plate, radius)
    t = np.array([nxt.contact_radii[1], start_gap + 1e-4, 0.1 * nxt.laplace_pressure]) - y
    t /= np.linalg.norm(t)
    ds = 0.01 * radius
    bracketed = False
    while ds > tol:
        z = _corrected(y + ds * t, t, volume, ths, thp, radius)
        if z is None or np.linalg.norm(z - y) > 2.0 * ds:
            ds *= 0.5
            continue
        t_new = (z - y) / np.linalg.norm(z - y)
        if z[1] < y[1]:
            bracketed = True
            ds *= 0.1  # past the maximum of the gap: back to y, finer
            continue
        y, t = z, t_new
        ds = min(1.5 * ds, 0.05 * radius)
    if not bracketed:
        raise PhasefieldError(f"the sphere-plate family could not be followed to its fold (stalled at gap {y[1]:.6g})")
    return float(y[1])

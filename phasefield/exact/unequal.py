r"""Exact axisymmetric bridge between two equal spheres with *different* contact angles.

A reference for the sharp shape measures (:mod:`phasefield.analysis.contact`)
where :func:`phasefield.exact.bridge_fixed_volume` (one contact angle, mirror
symmetric) does not apply.  Same conventions as
:mod:`phasefield.exact.young_laplace`: spheres of radius R with centres at
:math:`z = \mp(R + D/2)`, sphere 0 below with Young angle :math:`\theta_0`,
sphere 1 above with :math:`\theta_1`; meridian :math:`(r(s), z(s))` with tangent
:math:`(\cos a, \sin a)`, liquid on the axis side,

.. math:: \frac{dr}{ds} = \cos a,\quad \frac{dz}{ds} = \sin a,\quad
          \frac{da}{ds} = \frac{\Delta p}{\sigma} - \frac{\sin a}{r}.

Shooting.  The meridian starts on sphere 0 at the filling angle
:math:`\beta_0` (polar angle about :math:`c_0` from +z),
:math:`(r, z) = (R\sin\beta_0, -R - D/2 + R\cos\beta_0)`, going up at
:math:`a = \pi - \beta_0 - \theta_0` (Young's condition, the mirror image of
the upper-sphere condition :math:`a_c = \beta + \theta`), and is integrated
until it meets sphere 1, at filling angle :math:`\beta_1` (about :math:`c_1`
from -z).  The two unknowns :math:`(\beta_0, \Delta p)` solve

.. math:: a_{hit} - \beta_1 - \theta_1 = 0,\qquad
          \int \pi r^2 \sin a\,ds - \sum_s \frac{\pi h_s^2 (3R - h_s)}{3} = V,
          \quad h_s = R(1 - \cos\beta_s)

(Newton from the mirror-symmetric bridge of the mean angle).  The axial force
on each sphere is the first integral :math:`F = 2\pi\sigma r\sin a - \pi r^2\Delta p`
(attractive positive), the same at both contact lines and at every section.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import fsolve

from phasefield.errors import PhasefieldError

from .young_laplace import bridge_fixed_volume


MIN_ANGLE = 5.0


@dataclass(frozen=True)
class UnequalBridge:
    """Bridge between equal spheres of different contact angles (angles in degrees).

    Per-sphere tuples are (sphere 0 below, sphere 1 above).  ``force`` is the
    attractive axial force on each sphere, ``force_spread`` the largest
    difference of the first integral along the meridian (a check of the
    integration).
    """

    gap: float
    contact_angles: tuple[float, float]
    volume: float
    laplace_pressure: float
    force: float
    half_filling_angles: tuple[float, float]
    contact_radii: tuple[float, float]
    contact_line_lengths: tuple[float, float]
    wetted_areas: tuple[float, float]
    neck_radius: float
    force_spread: float


def _shoot(beta0, dp, gap, th0, th1):
    c0, c1 = -(1.0 + gap / 2), 1.0 + gap / 2
    y0 = [math.sin(beta0), c0 + math.cos(beta0), math.pi - beta0 - th0, 0.0]

    def rhs(s, y):
        r, z, a, _ = y
        return [math.cos(a), math.sin(a), dp - math.sin(a) / max(r, 1e-12), math.pi * r * r * math.sin(a)]

    def hit(s, y):
        return math.hypot(y[0], y[1] - c1) - 1.0
    hit.terminal, hit.direction = True, -1

    def lost(s, y):            # reached the axis, turned back or left the box: no bridge
        return min(y[0] - 1e-3, 2.0 - y[0], y[2] + 0.5 * math.pi, 1.5 * math.pi - y[2], c1 + 1.0 - y[1])
    lost.terminal = True

    sol = solve_ivp(rhs, (0.0, 4.0), y0, events=(hit, lost), rtol=1e-11, atol=1e-13, dense_output=True,
                    max_step=0.01)
    if not len(sol.t_events[0]):
        return None
    s_end = sol.t_events[0][0]
    r, z, a, vol = sol.y_events[0][0]
    beta1 = math.atan2(r, c1 - z)
    caps = sum(math.pi * hh * hh * (3.0 - hh) / 3.0 for hh in (1 - math.cos(beta0), 1 - math.cos(beta1)))
    return sol, s_end, beta1, a - beta1 - th1, vol - caps


def bridge_unequal_angles(volume, gap, theta0, theta1):
    """The stable bridge of ``volume`` at ``gap`` between unit spheres (sigma = 1) with
    contact angles ``theta0`` (lower) and ``theta1`` (upper), in degrees.

    Near 0 degrees the meridian meets the sphere tangentially and the shooting
    event is no longer a sign change, hence the lower bound ``MIN_ANGLE``."""
    if not (MIN_ANGLE <= theta0 < 90 and MIN_ANGLE <= theta1 < 90):
        raise PhasefieldError(f"contact angles must lie in [{MIN_ANGLE}, 90) degrees, got {theta0}, {theta1}")
    th0, th1 = math.radians(theta0), math.radians(theta1)
    guess = bridge_fixed_volume(volume, gap, 0.5 * (theta0 + theta1))
    x0 = [math.radians(guess.half_filling_angle), guess.laplace_pressure]

    def f(x):
        out = _shoot(x[0], x[1], gap, th0, th1)
        if out is None:
            return [1.0, 1.0]
        return [out[3], (out[4] - volume) / volume]

    x, info, ier, msg = fsolve(f, x0, full_output=True, xtol=1e-12)
    if ier != 1 or max(abs(v) for v in f(x)) > 1e-9:
        raise PhasefieldError(f"unequal-angle bridge not found: {msg}")
    beta0, dp = float(x[0]), float(x[1])
    sol, s_end, beta1, _, _ = _shoot(beta0, dp, gap, th0, th1)
    s = np.linspace(0.0, s_end, 2001)
    r, z, a, _ = sol.sol(s)
    first = 2 * math.pi * r * np.sin(a) - math.pi * r * r * dp
    betas = (beta0, beta1)
    return UnequalBridge(
        gap=gap, contact_angles=(theta0, theta1), volume=volume, laplace_pressure=dp,
        force=float(first[0]), half_filling_angles=tuple(math.degrees(b) for b in betas),
        contact_radii=tuple(math.sin(b) for b in betas),
        contact_line_lengths=tuple(2 * math.pi * math.sin(b) for b in betas),
        wetted_areas=tuple(2 * math.pi * (1 - math.cos(b)) for b in betas),
        neck_radius=float(np.min(r)), force_spread=float(np.ptp(first)))

r"""Exact axisymmetric bridge between two spheres of different radii and contact angles.

A reference where :func:`phasefield.exact.bridge_fixed_volume` (equal spheres,
one contact angle below 90 degrees, mirror symmetric) does not apply: the
sharp shape measures (:mod:`phasefield.analysis.contact`), non-wetting
spheres (convex bridges, repulsive forces), spheres of very different radii
and slightly overlapping spheres (the hard cases of ``tests/test_hard_cases.py``).

Conventions as in :mod:`phasefield.exact.young_laplace`, generalised: sphere 0
(radius :math:`R_0`, Young angle :math:`\theta_0`) below with its centre at
:math:`z = c_0 = -(R_0 + D/2)`, sphere 1 (:math:`R_1`, :math:`\theta_1`) above at
:math:`c_1 = R_1 + D/2`; D is the surface gap, negative for overlapping spheres.
Surface tension 1.  The meridian :math:`(r(s), z(s))` has tangent
:math:`(\cos a, \sin a)`, liquid on the axis side,

.. math:: \frac{dr}{ds} = \cos a,\quad \frac{dz}{ds} = \sin a,\quad
          \frac{da}{ds} = \Delta p - \frac{\sin a}{r}.

Shooting.  The meridian starts on sphere 0 at the filling angle
:math:`\beta_0` (polar angle about :math:`c_0` from +z),
:math:`(r, z) = (R_0\sin\beta_0, c_0 + R_0\cos\beta_0)`, going up at
:math:`a = \pi - \beta_0 - \theta_0` (Young's condition), and is integrated
until it meets sphere 1, at filling angle :math:`\beta_1` (about :math:`c_1`
from -z).  The two unknowns :math:`(\beta_0, \Delta p)` solve

.. math:: a_{hit} - \beta_1 - \theta_1 = 0,\qquad
          \int \pi r^2 \sin a\,ds - \sum_s \frac{\pi h_s^2 (3R_s - h_s)}{3} + V_{lens} = V,
          \quad h_s = R_s(1 - \cos\beta_s),

where :math:`V_{lens}` is the volume common to two overlapping spheres
(counted twice by the two caps; zero for D >= 0).  Newton (``fsolve``) is
started from the equal-sphere, mirror-symmetric bridge of
:func:`~phasefield.exact.bridge_fixed_volume` at a wetting angle and carried
to the asked radii and angles by continuation.  The axial force on each
sphere is the first integral :math:`F = 2\pi r\sin a - \pi r^2\Delta p`
(attractive positive), the same at both contact lines and at every section;
for overlapping spheres the liquid does not press on the disk of radius
:math:`a` inside their intersection circle (solid-solid contact), so the
force the liquid exerts is :math:`F + \pi a^2\Delta p`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, fsolve

from phasefield.errors import PhasefieldError

from .young_laplace import NoBridgeError, bridge_fixed_volume, rupture_gap

MIN_ANGLE = 5.0
MAX_ANGLE = 175.0
#: the angle the continuation starts from when the asked angles are not wetting
START_ANGLE = 60.0


@dataclass(frozen=True)
class UnequalBridge:
    """Axisymmetric bridge between two spheres (angles in degrees, sigma = 1).

    Per-sphere tuples are (sphere 0 below, sphere 1 above).  ``force`` is the
    attractive axial force on each sphere (negative: repulsive), ``force_spread``
    the largest difference of the first integral along the meridian (a check
    of the integration; 0 under gravity, where it does not hold).  ``neck_radius`` is the smallest radius of the
    meridian, ``bulge_radius`` the largest (equal to a contact radius when the
    meridian has no interior extremum).
    """

    gap: float
    contact_angles: tuple[float, float]
    radii: tuple[float, float]
    volume: float
    laplace_pressure: float
    force: float
    half_filling_angles: tuple[float, float]
    contact_radii: tuple[float, float]
    contact_line_lengths: tuple[float, float]
    wetted_areas: tuple[float, float]
    neck_radius: float
    bulge_radius: float
    force_spread: float
    #: the force on each sphere (sphere 0, sphere 1): both ``force`` without gravity
    forces: tuple[float, float] = (0.0, 0.0)
    #: the height of the neck (z of the smallest radius; 0 is the middle of the gap)
    neck_height: float = 0.0
    #: the area of the liquid-gas surface, 2 pi int r ds along the meridian
    liquid_gas_area: float = 0.0
    #: rho g_z, and the height at which ``laplace_pressure`` holds (:func:`bridge_axisymmetric`)
    weight: float = 0.0
    reference_height: float = 0.0


def lens_volume(r0, r1, d):
    """Volume common to two balls of radii r0, r1 with centres d apart (0 if disjoint)."""
    if d >= r0 + r1:
        return 0.0
    if d <= abs(r0 - r1):
        return 4.0 / 3.0 * math.pi * min(r0, r1) ** 3
    return math.pi * (r0 + r1 - d) ** 2 * (d * d + 2 * d * (r0 + r1) - 3 * (r0 - r1) ** 2) / (12 * d)


def _lens_radius(r0, r1, d):
    """Radius of the circle where two overlapping spheres intersect (0 if they do not)."""
    if d >= r0 + r1:
        return 0.0
    x0 = (d * d + r0 * r0 - r1 * r1) / (2 * d)
    return math.sqrt(max(r0 * r0 - x0 * x0, 0.0))


def meridian_to_sphere(y0, dp, c1, r1, scale, size, weight=0.0, z_ref=0.0, z_floor=-math.inf):
    r"""Integrate the meridian :math:`y = (r, z, a, \int \pi r^2 \sin a\, ds)` from ``y0`` until it meets the
    sphere of radius ``r1`` centred on the axis at ``c1``: (solution, arc length there, the filling angle
    :math:`\beta_1` about c1 from -z, the inclination there, the integral), or None when it reaches the axis,
    turns back, leaves the box (r beyond ``size``, z above the sphere or below ``z_floor``) first.  The
    Laplace pressure is ``dp`` + ``weight`` (z - ``z_ref``) (hydrostatic; uniform without weight); steps of at
    most 0.01 ``scale``.  The one integrator of the shooting solvers (free, pinned, sphere-plate)."""

    def rhs(s, y):
        r, z, a, _ = y
        local = dp + weight * (z - z_ref)  # the hydrostatic Laplace pressure at height z
        return [math.cos(a), math.sin(a), local - math.sin(a) / max(r, 1e-12), math.pi * r * r * math.sin(a)]

    def hit(s, y):
        return math.hypot(y[0], y[1] - c1) - r1

    hit.terminal, hit.direction = True, -1

    def lost(s, y):  # reached the axis, turned back or left the box: no bridge
        return min(
            y[0] - 1e-3 * scale, size - y[0], y[2] + 0.5 * math.pi, 1.5 * math.pi - y[2], c1 + r1 - y[1], y[1] - z_floor
        )

    lost.terminal = True
    sol = solve_ivp(
        rhs, (0.0, 4.0 * size), y0, events=(hit, lost), rtol=1e-11, atol=1e-13, dense_output=True, max_step=0.01 * scale
    )
    if not len(sol.t_events[0]):
        return None
    r, z, a, vol = sol.y_events[0][0]
    return sol, sol.t_events[0][0], math.atan2(r, c1 - z), a, vol


def first_integral(sol, s_end, dp, samples=2001):
    """The meridian of ``sol`` sampled at ``samples`` points up to ``s_end`` as (r, z, a), and the axial
    force of its first integral there, 2 pi r sin a - pi r^2 dp (constant along it without gravity)."""
    r, z, a, _ = sol.sol(np.linspace(0.0, s_end, samples))
    return r, z, a, 2 * math.pi * r * np.sin(a) - math.pi * r * r * dp


def _caps(r0, beta0, r1, beta1):
    """The volume of the two spherical caps the wetted filling angles cut off."""
    return sum(
        math.pi * hh * hh * (3.0 * rr - hh) / 3.0
        for hh, rr in ((r0 * (1 - math.cos(beta0)), r0), (r1 * (1 - math.cos(beta1)), r1))
    )


def _shoot(beta0, dp, gap, th0, th1, r0=1.0, r1=1.0, weight=0.0, z_ref=0.0):
    c0, c1 = -(r0 + gap / 2), r1 + gap / 2
    y0 = [r0 * math.sin(beta0), c0 + r0 * math.cos(beta0), math.pi - beta0 - th0, 0.0]
    if not 0.0 < beta0 < math.pi or math.hypot(y0[0], y0[1] - c1) <= r1:
        return None  # off the sphere, or inside sphere 1 (overlap lens)
    out = meridian_to_sphere(y0, dp, c1, r1, min(r0, r1), 4.0 * max(r0, r1), weight, z_ref)
    if out is None:
        return None
    sol, s_end, beta1, a, vol = out
    return sol, s_end, beta1, a - beta1 - th1, vol - _caps(r0, beta0, r1, beta1) + lens_volume(r0, r1, r0 + r1 + gap)


def _solve(x0, volume, gap, th0, th1, r0, r1, weight=0.0, z_ref=0.0):
    def f(x):
        out = _shoot(x[0], x[1], gap, th0, th1, r0, r1, weight, z_ref)
        if out is None:
            return [1.0, 1.0]
        return [out[3], (out[4] - volume) / volume]

    x, info, ier, msg = fsolve(f, x0, full_output=True, xtol=1e-12)
    ok = ier == 1 and max(abs(v) for v in f(x)) <= 1e-9
    return (float(x[0]), float(x[1])) if ok else None


def bridge_axisymmetric(
    volume, gap, theta0, theta1, radius0=1.0, radius1=1.0, steps=8, *, weight=0.0, reference_height=None
):
    r"""The bridge of ``volume`` at surface ``gap`` (>= -5% of the smaller radius) between
    spheres of radii ``radius0`` (lower) and ``radius1`` (upper) with contact angles
    ``theta0`` and ``theta1`` in degrees; surface tension 1.

    The solution is followed by continuation from the equal-sphere bridge at
    (min(mean angle, 60 degrees), unit radii, gap max(gap, 0), no gravity) to the asked
    parameters in ``steps`` steps (halved where Newton fails), so the branch found is
    the one connected to the ordinary pendular bridge.  Near 0 degrees the meridian
    meets the sphere tangentially and the shooting event is no longer a sign change,
    hence the bounds [MIN_ANGLE, MAX_ANGLE].

    Gravity along the axis: ``weight`` is :math:`w = \rho g_z`, the component along +z (from sphere 0
    to sphere 1) of the liquid's weight per unit volume (negative when sphere 1 is above: the Bond
    number is :math:`|w| R^2/\sigma`).  The Laplace pressure is then hydrostatic,
    :math:`\Delta p(z) = \Delta p_{ref} + w (z - z_{ref})`, in the meridian's equation, and
    ``laplace_pressure`` is :math:`\Delta p_{ref}` at ``reference_height`` :math:`z_{ref}` (default: the
    midpoint of the two centres, :math:`(R_1 - R_0)/2`).  The first integral no longer holds; the force
    the liquid exerts on each sphere is its contact line's tension plus the pressure on its wetted cap
    (:math:`n` the sphere's outward normal, attractive positive),

    .. math:: F_0 = 2\pi r_0\sin a_0 - \int_{cap_0}\Delta p\,n_z\,dA,\qquad
              F_1 = 2\pi r_1\sin a_1 + \int_{cap_1}\Delta p\,n_z\,dA ,

    integrated in closed form over the caps (``forces``), and the liquid's weight is carried by the
    two: :math:`F_0 - F_1 = w V` (checked by the tests).  ``force`` is then their mean.
    """
    for name, th in (("theta0", theta0), ("theta1", theta1)):
        if not MIN_ANGLE <= th <= MAX_ANGLE:
            raise PhasefieldError(f"{name} must lie in [{MIN_ANGLE}, {MAX_ANGLE}] degrees, got {th}")
    if radius0 <= 0 or radius1 <= 0 or volume <= 0:
        raise PhasefieldError("radii and volume must be > 0")
    if gap < -0.05 * min(radius0, radius1):
        raise PhasefieldError(f"gap {gap} overlaps the spheres by more than 5% of the smaller radius")
    z_ref = 0.5 * (radius1 - radius0) if reference_height is None else float(reference_height)
    start_angle = min(0.5 * (theta0 + theta1), START_ANGLE)
    start_gap = max(gap, 0.0)
    guess = bridge_fixed_volume(volume, start_gap, start_angle)
    x = (math.radians(guess.half_filling_angle), guess.laplace_pressure)
    start = np.array([start_angle, start_angle, 0.0, 0.0, start_gap, 0.0])
    target = np.array([theta0, theta1, math.log(radius0), math.log(radius1), gap, float(weight)])
    t, dt = 0.0, 1.0 / steps
    while t < 1.0:
        dt = min(dt, 1.0 - t)
        p = start + (t + dt) * (target - start)
        new = _solve(
            x, volume, p[4], math.radians(p[0]), math.radians(p[1]), math.exp(p[2]), math.exp(p[3]), p[5], z_ref
        )
        if new is None:
            dt *= 0.5
            if dt < 1e-3:
                raise PhasefieldError(
                    f"axisymmetric bridge not found (continuation stalled at "
                    f"angles {p[0]:.4g}, {p[1]:.4g}, radii {math.exp(p[2]):.4g}, "
                    f"{math.exp(p[3]):.4g}, gap {p[4]:.4g})"
                )
            continue
        x, t = new, t + dt
        dt *= 1.5
    beta0, dp = x
    th0, th1 = math.radians(theta0), math.radians(theta1)
    sol, s_end, beta1, _, _ = _shoot(beta0, dp, gap, th0, th1, radius0, radius1, weight, z_ref)
    r, z, a, first = first_integral(sol, s_end, dp)
    betas = (beta0, beta1)
    radii = (radius0, radius1)
    # Overlapping spheres: the liquid presses on each sphere only outside the intersection circle
    # (radius a); the disk inside it is solid-solid contact, through which the first integral passes.
    lens = _lens_radius(radius0, radius1, radius0 + radius1 + gap)
    if weight == 0.0:
        forces = (float(first[0] + math.pi * lens * lens * dp),) * 2
        spread = float(np.ptp(first))
    else:
        if lens > 0.0:
            raise PhasefieldError("gravity is solved for spheres that do not overlap (gap >= 0)")
        forces = _hydrostatic_forces(r, z, a, dp, weight, z_ref, gap, radius0, radius1, betas)
        spread = 0.0
    neck = int(np.argmin(r))
    # the liquid-gas area, 2 pi int r ds over the meridian (the samples of first_integral, 2001 of them:
    # the trapezoid rule is good to 1e-7 of it)
    s_samples = np.linspace(0.0, s_end, r.size)
    area = float(2 * math.pi * np.sum(0.5 * (r[1:] + r[:-1]) * np.diff(s_samples)))
    return UnequalBridge(
        gap=gap,
        contact_angles=(theta0, theta1),
        radii=radii,
        volume=volume,
        laplace_pressure=dp,
        force=float(0.5 * (forces[0] + forces[1])),
        half_filling_angles=tuple(math.degrees(b) for b in betas),
        contact_radii=tuple(R * math.sin(b) for R, b in zip(radii, betas)),
        contact_line_lengths=tuple(2 * math.pi * R * math.sin(b) for R, b in zip(radii, betas)),
        wetted_areas=tuple(2 * math.pi * R * R * (1 - math.cos(b)) for R, b in zip(radii, betas)),
        neck_radius=float(r[neck]),
        bulge_radius=float(np.max(r)),
        force_spread=spread,
        forces=forces,
        neck_height=float(z[neck]),
        liquid_gas_area=area,
        weight=float(weight),
        reference_height=z_ref,
    )


def _hydrostatic_forces(r, z, a, dp, weight, z_ref, gap, r0, r1, betas):
    """(F_0, F_1) of :func:`bridge_axisymmetric` under gravity: each sphere's contact-line tension and the
    hydrostatic pressure on its cap, the caps' integrals in closed form (u = cos of the polar angle)."""
    c0, c1 = -(r0 + gap / 2), r1 + gap / 2
    u0, u1 = math.cos(betas[0]), math.cos(betas[1])
    # cap 0: z = c0 + R0 u, n_z = u;  cap 1: z = c1 - R1 u, n_z = -u;  dA = 2 pi R^2 du
    a0, b0 = dp + weight * (c0 - z_ref), weight * r0
    a1, b1 = dp + weight * (c1 - z_ref), weight * r1
    cap0 = 2 * math.pi * r0 * r0 * (a0 * (1 - u0 * u0) / 2 + b0 * (1 - u0**3) / 3)
    cap1 = -2 * math.pi * r1 * r1 * (a1 * (1 - u1 * u1) / 2 - b1 * (1 - u1**3) / 3)
    f0 = 2 * math.pi * r[0] * math.sin(a[0]) - cap0
    f1 = 2 * math.pi * r[-1] * math.sin(a[-1]) + cap1
    return (float(f0), float(f1))


def bridge_unequal_angles(volume, gap, theta0, theta1):
    """The bridge between unit spheres with contact angles ``theta0`` (lower) and
    ``theta1`` (upper); :func:`bridge_axisymmetric` with equal radii."""
    return bridge_axisymmetric(volume, gap, theta0, theta1)


def _symmetric_jacobian_det(volume, gap, theta, rel=1e-6):
    """det of d(residuals)/d(beta0, dp) of the two-sphere shooting problem (both contact lines free)
    at the mirror-symmetric bridge of ``volume`` at ``gap`` (equal unit spheres, angle ``theta``)."""
    sym = bridge_fixed_volume(volume, gap, theta)
    th = math.radians(theta)
    x = np.array([math.radians(sym.half_filling_angle), sym.laplace_pressure])
    steps = np.array([rel, rel * max(1.0, abs(x[1]))])

    def residual(y):
        out = _shoot(y[0], y[1], gap, th, th)
        if out is None:
            raise PhasefieldError(f"the bridge at gap {gap} could not be shot through")
        return np.array([out[3], (out[4] - volume) / volume])

    cols = [(residual(x + e) - residual(x - e)) / (2 * e[k]) for k, e in enumerate(np.diag(steps))]
    return float(np.linalg.det(np.array(cols).T))


def antisymmetric_onset(volume, theta, samples=24):
    r"""The smallest gap at which the mirror-symmetric bridge between two equal unit spheres loses
    stability to an axisymmetric mode that moves liquid from one sphere to the other, or None
    when it stays stable up to its fold.

    Without the mirror, a bridge of given volume and gap solves the two shooting conditions in the
    two unknowns :math:`(\beta_0, \Delta p)` of :func:`_shoot`.  Along the symmetric family the
    Jacobian of those conditions is regular until a second solution branches off (a pitchfork into
    unequal bridges, where the second variation of the energy at fixed volume gains a zero
    eigenvalue on an antisymmetric perturbation) or the family folds.  Its determinant is followed
    from half the fold gap to just below the fold (``samples`` points) and its first sign change is
    located by Brent's method.  (Non-axisymmetric modes are not examined.)
    """
    fold = rupture_gap(volume, theta).gap
    gaps = np.linspace(0.5 * fold, 0.998 * fold, samples)
    dets = [_symmetric_jacobian_det(volume, g, theta) for g in gaps]
    for (g0, d0), (g1, d1) in zip(zip(gaps, dets), zip(gaps[1:], dets[1:])):
        if d0 == 0.0:
            return float(g0)
        if d0 * d1 < 0:
            return float(brentq(lambda g: _symmetric_jacobian_det(volume, g, theta), g0, g1, xtol=1e-7))
    return None


@dataclass(frozen=True)
class PinnedBridge:
    """An axisymmetric bridge whose contact lines are pinned at given filling angles (degrees): the
    apparent contact angle each line then makes (through the liquid), the Laplace pressure and the force
    (the first integral, attractive positive)."""

    gap: float
    radii: tuple[float, float]
    volume: float
    half_filling_angles: tuple[float, float]
    contact_angles: tuple[float, float]
    laplace_pressure: float
    force: float
    force_spread: float


def _shoot_pinned(a0, dp, gap, beta0, r0, r1):
    """The meridian from the pinned line of sphere 0 (filling angle ``beta0``) leaving at inclination a0:
    (solution, end, filling angle and inclination where it meets sphere 1, volume), or None."""
    c0, c1 = -(r0 + gap / 2), r1 + gap / 2
    y0 = [r0 * math.sin(beta0), c0 + r0 * math.cos(beta0), a0, 0.0]
    out = meridian_to_sphere(y0, dp, c1, r1, min(r0, r1), 4.0 * max(r0, r1))
    if out is None:
        return None
    sol, s_end, beta1, a, vol = out
    return sol, s_end, beta1, a, vol - _caps(r0, beta0, r1, beta1)


def bridge_pinned(volume, gap, filling_angles, radius0=1.0, radius1=1.0, guess_angle=30.0, start=None) -> PinnedBridge:
    r"""The bridge of ``volume`` at ``gap`` whose contact lines are pinned at the ``filling_angles``
    (beta_0, beta_1) in degrees (polar angles about each centre from the other sphere), surface tension 1:
    the state of a contact line held between its receding and advancing angles.

    The unknowns are the meridian's inclination at the line of sphere 0, :math:`a_0`, and
    :math:`\Delta p`; the meridian must meet sphere 1 at :math:`\beta_1` and hold ``volume``.  The
    apparent angles are :math:`\theta_0 = \pi - \beta_0 - a_0` and :math:`\theta_1 = a_{hit} - \beta_1`
    (Young's condition of :func:`bridge_axisymmetric` read backwards), so pinning a free bridge's lines
    gives back its Young angle.  Newton starts from the free bridge of ``guess_angle`` at this volume and
    gap, with its pressure and its inclination at the pinned line, or from ``start`` (a
    :class:`PinnedBridge` or a :class:`HysteresisState` at a nearby gap, its angle and pressure: a
    continuation, which also reaches gaps beyond the free bridge's fold).
    """
    b0, b1 = (math.radians(float(b)) for b in filling_angles)
    if start is not None:
        angle = start.contact_angles[0] if hasattr(start, "contact_angles") else start.contact_angle
        x0 = (math.pi - b0 - math.radians(angle), start.laplace_pressure)
    else:
        guess = bridge_axisymmetric(volume, gap, guess_angle, guess_angle, radius0, radius1)
        x0 = (math.pi - b0 - math.radians(guess_angle), guess.laplace_pressure)

    def f(x):
        out = _shoot_pinned(x[0], x[1], gap, b0, radius0, radius1)
        if out is None:
            return [1.0, 1.0]
        return [out[2] - b1, (out[4] - volume) / volume]

    x, _, ier, _ = fsolve(f, x0, full_output=True, xtol=1e-12)
    if ier != 1 or max(abs(v) for v in f(x)) > 1e-9:
        raise PhasefieldError(
            f"pinned bridge not found (volume {volume:g}, gap {gap:g}, filling angles {filling_angles})"
        )
    a0, dp = float(x[0]), float(x[1])
    sol, s_end, beta1, a_hit, _ = _shoot_pinned(a0, dp, gap, b0, radius0, radius1)
    _, _, _, first = first_integral(sol, s_end, dp)
    return PinnedBridge(
        gap=float(gap),
        radii=(float(radius0), float(radius1)),
        volume=float(volume),
        half_filling_angles=(math.degrees(b0), math.degrees(beta1)),
        contact_angles=(math.degrees(math.pi - b0 - a0), math.degrees(a_hit - beta1)),
        laplace_pressure=dp,
        force=float(first[0]),
        force_spread=float(np.ptp(first)),
    )


@dataclass(frozen=True)
class HysteresisState:
    """One state of the quasi-static path of :func:`hysteresis_path`: how its lines sit (``"advancing"``,
    ``"pinned"`` or ``"receding"``), the angle they make (degrees), their filling angle (degrees), the
    Laplace pressure and the force (attractive positive), at ``gap``."""

    gap: float
    contact_lines: str
    contact_angle: float
    half_filling_angle: float
    laplace_pressure: float
    force: float


#: the gap step of the path through a step too long for one Newton solve of the pinned bridge
PINNED_SUBSTEP = 0.005


def _path_step(volume, last, gap, advancing, receding, radius):
    """The state of the hysteresis path at ``gap`` after the state ``last`` (:func:`hysteresis_path`).  A step
    whose pinned bridge Newton cannot reach from ``last`` (a long step, or one past the pinned family's fold)
    is taken as the quasi-static path through it, in steps of PINNED_SUBSTEP: the line may recede or advance
    on the way; where a sub-step has no bridge the path ends (:class:`NoBridgeError`)."""
    try:
        return _path_state(volume, last, gap, advancing, receding, radius)
    except NoBridgeError:
        if abs(gap - last.gap) <= PINNED_SUBSTEP * (1 + 1e-9):
            raise
    state, g = last, float(last.gap)
    while abs(gap - g) > 1e-15:
        g = g + max(-PINNED_SUBSTEP, min(PINNED_SUBSTEP, gap - g))
        state = _path_state(volume, state, g, advancing, receding, radius)
    return state


def _path_state(volume, last, gap, advancing, receding, radius):
    """One step of the path: the pinned bridge at ``last``'s filling angle, or the free bridge at the bound its
    angle passes."""
    beta = last.half_filling_angle
    try:
        # continued from the last state: its angle and pressure start Newton (past the free fold too)
        pin = bridge_pinned(volume, gap, (beta, beta), radius, radius, guess_angle=last.contact_angle, start=last)
    except PhasefieldError as exc:
        raise NoBridgeError(f"no pinned bridge at gap {gap:g} (filling angle {beta:.4g} deg): {exc}") from None
    angle = pin.contact_angles[0]
    if receding <= angle <= advancing:
        return HysteresisState(float(gap), "pinned", angle, beta, pin.laplace_pressure, pin.force)
    bound, kind = (receding, "receding") if angle < receding else (advancing, "advancing")
    free = bridge_axisymmetric(volume, gap, bound, bound, radius, radius)
    return HysteresisState(float(gap), kind, bound, free.half_filling_angles[0], free.laplace_pressure, free.force)


def hysteresis_path(volume, gaps, advancing, receding, radius=1.0) -> list[HysteresisState]:
    r"""The exact quasi-static path of a bridge of ``volume`` between two equal spheres whose contact lines
    pin between the ``receding`` and the ``advancing`` angle (degrees), through ``gaps`` in order.

    The first state is the free bridge at the advancing angle (liquid come to rest on a dry sphere).  Each
    next one keeps the filling angle :math:`\beta` of the one before (:func:`bridge_pinned`) if the angle the
    pinned line then makes lies in [receding, advancing]; below the receding angle the line recedes, above
    the advancing one it advances: the state is the free bridge at that bound (:func:`bridge_axisymmetric`),
    whose :math:`\beta` the next state pins.  Both spheres alike, by symmetry.  A step too long for the pinned
    bridge's Newton solve is followed through in steps of PINNED_SUBSTEP (the quasi-static path: a line can
    recede on the way).  Raises :class:`NoBridgeError` where the state a gap asks for does not exist (beyond
    its rupture)."""
    a0 = bridge_axisymmetric(volume, gaps[0], advancing, advancing, radius, radius)
    out = [
        HysteresisState(
            float(gaps[0]), "advancing", advancing, a0.half_filling_angles[0], a0.laplace_pressure, a0.force
        )
    ]
    for gap in gaps[1:]:
        out.append(_path_step(volume, out[-1], gap, advancing, receding, radius))
    return out


def hysteresis_rupture(volume, gap, advancing, receding, step=0.002, tol=1e-5, radius=1.0) -> float:
    """The largest gap the quasi-static path of :func:`hysteresis_path` reaches from ``gap`` when the spheres
    are pulled apart: the path followed in steps of ``step``, the last interval bisected to ``tol`` from its
    last state (where its lines are pinned: the fold of the pinned bridge, which can lie beyond the fold of
    the free bridge at the angle the line makes).  Only the fold is sought: the stability of the path's
    states to modes that move a line is not examined (a pinned line does not move)."""
    last = hysteresis_path(volume, [gap], advancing, receding, radius)[0]
    g = float(gap)
    while True:
        try:
            nxt = _path_step(volume, last, g + step, advancing, receding, radius)
        except PhasefieldError:
            break
        last, g = nxt, g + step
        if g > 4.0 * radius:
            raise PhasefieldError("the hysteresis path did not end within 4 radii")
    lo, hi = g, g + step
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        try:
            _path_step(volume, last, mid, advancing, receding, radius)
            lo = mid
        except PhasefieldError:
            hi = mid
    return 0.5 * (lo + hi)

r"""Exact axisymmetric Young-Laplace liquid bridge between two equal coaxial spheres.

This is the sharp-interface reference that the phase-field simulator is validated
against.  Gravity is neglected (small Bond number), the contact angle is uniform.

Geometry and conventions
------------------------
Spheres of radius :math:`R` with centres on the :math:`z` axis at
:math:`z = \pm (R + D/2)`, :math:`D` = ``gap`` = surface-to-surface distance
(:math:`D = 0`: touching).  The bridge is mirror symmetric about :math:`z = 0`,
where its meridian has a radial extremum :math:`r_0` (a neck for concave
bridges, a belly for convex ones).  Internally everything is solved in units
:math:`R = 1`, :math:`\sigma = 1` and scaled on output: lengths :math:`\times R`,
areas :math:`\times R^2`, volume :math:`\times R^3`, pressure :math:`\times
\sigma/R`, force :math:`\times \sigma R`, energy :math:`\times \sigma R^2`.

Meridian :math:`(r(s), z(s))`, arc length :math:`s` measured from the neck
:math:`(r_0, 0)`, tangent :math:`(\cos a, \sin a)`, :math:`a(0) = \pi/2`.  The
liquid lies on the axis side; its outward normal is
:math:`n_{lg} = (\sin a, -\cos a)`.  Young-Laplace with
:math:`\Delta p = p_{liquid} - p_{gas}`:

.. math::

    \frac{dr}{ds} = \cos a,\qquad \frac{dz}{ds} = \sin a,\qquad
    \frac{da}{ds} = \frac{\Delta p}{\sigma} - \frac{\sin a}{r}.

(Checks: the cylinder :math:`r = c` has :math:`\Delta p = \sigma/c`; a concave neck
has :math:`da/ds < 0`, negative meridional curvature.)  First integral
(axial force balance on any cross-section, :math:`d/ds` of it vanishes by the ODE):

.. math::

    F = 2\pi\sigma r\sin a - \pi r^2 \Delta p
      = 2\pi\sigma r_0 - \pi r_0^2\Delta p ,

the attractive (:math:`F > 0`) force on each sphere; it is evaluated both at the
neck and at the contact line (surface-tension pull plus the pressure on the
wetted cap, projected area :math:`\pi r_c^2`) and the two must agree.

Contact line
------------
At the half-filling angle :math:`\beta` (polar angle at the sphere centre from
the axis) the contact point of the upper sphere is
:math:`(r_c, z_c) = (R\sin\beta,\; R + D/2 - R\cos\beta)`, the sphere's outward
normal there is :math:`n_s = (\sin\beta, -\cos\beta)` and Young's condition
:math:`\cos\theta = n_{lg}\cdot n_s = \cos(a_c - \beta)` with the meridian entering
the sphere gives :math:`a_c = \beta + \theta`.

Shooting in the free-gap chart
------------------------------
For given :math:`(r_0, \Delta p)` the meridian is integrated from the neck
(``solve_ivp``, DOP853, rtol 1e-11) and the contact line is sought among the
zeros of

.. math::  \varphi(s) = a(s) - \arcsin r(s) - \theta ,

the points at which *some* unit sphere centred on the axis meets the meridian
at the contact angle :math:`\theta`; that sphere is then placed there,
:math:`\beta = \arcsin r_c`, and the gap follows explicitly,
:math:`D = 2(z_c + \cos\beta - 1)`.  Unlike shooting against a sphere at a
prescribed position (where :math:`\theta = 0` is a tangency, not a sign change),
the zeros of :math:`\varphi` are transversal for every :math:`\theta`,
including 0.  :math:`\varphi` is integrated piecewise between its extrema
(events on :math:`\varphi' = \Delta p - \sin a/r - \cos a/\sqrt{1-r^2} = 0`), so
that each piece holds at most one zero and no zero is lost when two of them lie
within one integration step.  The zero on piece 1 ("sheet 1": concave
bridges, small gaps) and the zero on piece 2 ("sheet 2") are both physical
bridges; the two merge where :math:`\varphi` has a double zero, a fold of the
chart (not of the physical family).  Near rupture at
:math:`\theta \gtrsim 30^\circ` the fixed-volume family passes through that fold
onto sheet 2 (the meridian then has an inflection near the contact line).
Other singular points of the chart are the cylinder
:math:`(r_0, \Delta p) = (\cos\theta, 1/\cos\theta)`, a solution for every
gap, crossed smoothly by the fixed-volume family (e.g. :math:`\theta = 60^\circ`,
:math:`V \approx 0.2`), and the line :math:`r_0 = \cos\theta`, where a zero of
:math:`\varphi` enters at :math:`s = 0`.

Integrated along the meridian with the same ODE:

.. math::

    V = 2\Big[\int_0^{s_c}\pi r^2\sin a\,ds - \frac{\pi h^2(3R - h)}{3}\Big],
    \quad h = R(1-\cos\beta)

(solid of revolution between the contact planes minus the two spherical caps
inside it), :math:`A_{lg} = 2\int_0^{s_c} 2\pi r\,ds`, wetted area per sphere
:math:`A_{wet} = 2\pi R^2(1-\cos\beta)`, sharp interfacial energy (solid-gas
energy as reference) :math:`E = \sigma(A_{lg} - 2\cos\theta\,A_{wet})`.
Equilibria are stationary points of :math:`E` at fixed volume and gap:
:math:`\partial E/\partial V|_D = \Delta p` and the attractive force
:math:`F = +\partial E/\partial D|_V` (pulling the spheres apart against an
attraction raises :math:`E`; the generalized force conjugate to :math:`D`,
i.e. the repulsive force, is :math:`-\partial E/\partial D`).

Solution branches
-----------------
* Fixed volume: at fixed :math:`V` the bridges form a one-parameter family;
  the gap along it has a maximum, the rupture gap (fold).
  :func:`bridge_fixed_volume` returns the branch with :math:`dD/dr_0|_V < 0`
  (the thicker neck), which is the branch continuous with :math:`D = 0` and the
  one stable under volume control; the thin-neck branch beyond the fold is
  unstable.  Fast path: Newton in the arc-length chart :math:`(r_0, \Delta p,
  S)` (contact line at arc length :math:`S`, equations :math:`\varphi(S) = 0`,
  :math:`D`, :math:`V`; regular at the cylinder and across the chart folds)
  from the toroidal (circular meridian) approximation, accepted only on the
  stable branch.  Fallback: the family parametrised by :math:`r_0`
  (:math:`\Delta p(r_0)` and the sheet found so that the volume matches; it
  grows monotonically along sheet 1, through the chart fold and on along
  sheet 2), walked from the thick-neck side with bracketing + Brent, which
  also decides whether the gap exceeds the rupture gap.  Last resort:
  pseudo-arclength continuation of the family in the arc-length chart from
  touching spheres (needed at :math:`\theta \gtrsim 80^\circ`, where
  :math:`r_0` turns back along the family: the bridge grows a central belly
  between two necks, and ``neck_radius`` is then the belly radius).
* Fixed pressure: at fixed :math:`\Delta p < 0` the gap along the fixed-pressure
  family rises from ~0 (vanishing neck) to a maximum and falls again, so a given
  gap below that maximum has two bridges.  ``branch="stable"`` is the one with
  :math:`d\Delta p/dV|_D > 0` (and volume-stable): the thicker one, stable
  under pressure control (reservoir), continuous with the touching
  configuration, and the one tabulated in ``pendular_exact_fixed_pressure.tsv``.
  ``branch="unstable"`` returns the other (thin neck,
  :math:`d\Delta p/dV|_D < 0`).  Above the maximum gap no bridge exists
  (:class:`NoBridgeError`).  For :math:`\Delta p > 0` a pressure-stable bridge
  often does not exist at all (then only ``branch="unstable"`` succeeds).
  :func:`bridge_fixed_pressure_all` lists every bridge found.
* Rupture: :func:`rupture_gap` returns the fold of the fixed-volume family
  (maximum of :math:`D(r_0)` by bounded Brent, checked to be a smooth maximum;
  continuation in the arc-length chart where that fails).  This is the limit
  for mirror-symmetric bridges; for long bridges (:math:`\theta \gtrsim 80^\circ`
  with :math:`V \gtrsim 0.1 R^3`, gaps above ~R) asymmetric perturbations may
  destabilise the bridge earlier, which is not checked (the fold gap is not even
  monotonic in :math:`V` there).

Scope: :math:`0 \le \theta < 90^\circ`, :math:`\beta < 90^\circ`,
:math:`0 < a < \pi` along the meridian, one neck or belly at the symmetry plane
(plus at most the interior necks reached by continuation).  Validated against
the reference tables for :math:`\theta \le 40^\circ`, :math:`V \le 0.05`, and by
internal consistency checks for :math:`\theta \le 80^\circ`,
:math:`10^{-6} \le V/R^3 \le 0.2`, from touching to rupture.
:class:`BridgeNotResolvedError` (a ``ValueError``) is raised where the solver
cannot follow the family, instead of returning a wrong answer.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, minimize_scalar

from phasefield.errors import PhasefieldError

__all__ = [
    "BridgeSolution",
    "NoBridgeError",
    "BridgeNotResolvedError",
    "bridge_fixed_volume",
    "bridge_fixed_pressure",
    "bridge_fixed_pressure_all",
    "rupture_gap",
]

_PI = math.pi
_RTOL = 1e-11
_ATOL = 1e-13
_S_MAX = 8.0  # meridian arc length (units of R) beyond which no contact is sought
_Z_MAX = 3.0  # contact height beyond which no contact is sought (gap > ~4 R)
_R0_MAX = 0.9999  # beta < 90 degrees needs r < 1


class NoBridgeError(PhasefieldError):
    """No (stable) liquid bridge exists for the requested parameters."""


class BridgeNotResolvedError(PhasefieldError):
    """The solver could not follow the bridge family to the requested point.

    Raised instead of returning an unverified answer; not expected inside the
    validated range (see the module docstring).
    """


# --------------------------------------------------------------------------- #
# Shooting in the free-gap chart (r0, dp, sheet) -> bridge                    #
# --------------------------------------------------------------------------- #
@dataclass(frozen=True)
class _Shot:
    r0: float
    dp: float
    theta: float  # radians
    sheet: int  # piece of phi holding the contact line (1, 2; 0: from the arc-length chart)
    s_c: float
    r_c: float
    z_c: float
    a_c: float
    beta: float  # radians
    gap: float
    volume: float
    area: float  # total liquid-gas area (both halves)
    force_neck: float
    force_contact: float


def _rhs(s, y, dp):
    r = y[0]
    a = y[2]
    sa = math.sin(a)
    return [math.cos(a), sa, dp - sa / r, _PI * r * r * sa, 2.0 * _PI * r]


def _cap_volume(h):
    return _PI * h * h * (3.0 - h) / 3.0


def _phi_state(y, th):
    return y[2] - math.asin(min(y[0], 1.0)) - th


def _dphi_state(y, dp):
    r, a = y[0], y[2]
    return dp - math.sin(a) / r - math.cos(a) / math.sqrt(max(1.0 - r * r, 1e-300))


def _events(th):
    def ev_contact(s, y, dp):
        return y[2] - math.asin(min(y[0], 1.0)) - th

    def ev_out(s, y, dp):
        # leaves the admissible set: a outside (0, pi), r >= 1, z too large
        return min(y[2], _PI - y[2], 1.0 - y[0], _Z_MAX - y[1])

    def ev_ext(s, y, dp):
        # d(phi)/ds = 0: extremum of phi
        return _dphi_state(y, dp)

    ev_contact.terminal = True
    ev_out.terminal = True
    ev_ext.terminal = True
    return ev_contact, ev_out, ev_ext


def _phi0(r0, th):
    return _PI / 2 - math.asin(r0) - th


def _integrate(y0, s0, s1, dp, events, dense=False):
    return solve_ivp(
        _rhs, (s0, s1), y0, args=(dp,), method="DOP853", rtol=_RTOL, atol=_ATOL, events=events, dense_output=dense
    )


def _contact(r0, dp, th, sheet):
    """Arc length and state at the contact line of the given sheet, or None.

    phi is integrated piecewise between its extrema (events on phi' = 0), so
    that it is monotone on each piece.  Sheet k is defined by one zero of phi
    on each of the first k pieces; its contact line is the zero on piece k.  A
    zero that the step-wise event detection may miss (two zeros of phi within
    one step near a chart fold) is recovered from the sign of phi at the ends
    of the piece.  Beyond a fold (no zero on piece 1) there is no bridge.
    """
    ev_contact, ev_out, ev_ext = _events(th)
    y = [r0, 0.0, _PI / 2, 0.0, 0.0]
    s0 = 0.0
    ext_dir = 1.0 if _dphi_state(y, dp) < 0 else -1.0
    for piece in range(1, sheet + 1):
        ev_ext.direction = ext_dir
        sol = _integrate(y, s0, _S_MAX, dp, [ev_contact, ev_ext, ev_out])
        if sol.status == -1:
            return None
        if len(sol.t_events[0]):
            s_hit = float(sol.t_events[0][0])
            y_hit = sol.y_events[0][0]
            if piece == sheet:
                return s_hit, y_hit
            # go on to the end of this piece (the next extremum of phi)
            sol = _integrate(list(y_hit), s_hit, _S_MAX, dp, [ev_ext, ev_out])
            if sol.status != 1 or not len(sol.t_events[0]):
                return None
        else:
            s_end = float(sol.t[-1])
            y_end = sol.y[:, -1]
            if _phi_state(y, th) * _phi_state(y_end, th) >= 0:
                return None  # no zero of phi on this piece
            # zero missed by the step-wise detection: locate it on the dense output
            sold = _integrate(y, s0, s_end, dp, None, dense=True)

            def phi_s(s):
                return _phi_state(sold.sol(s), th)

            if phi_s(s0) * phi_s(s_end) >= 0:
                return None
            s_hit = brentq(phi_s, s0, s_end, xtol=1e-15, rtol=4e-15, maxiter=200)
            if piece == sheet:
                return s_hit, sold.sol(s_hit)
            if not len(sol.t_events[1]):
                return None  # left the admissible set within this piece
        y, s0 = list(sol.y[:, -1]), float(sol.t[-1])
        ext_dir = -ext_dir
    return None


def _shoot(r0, dp, th, sheet=1):
    """Bridge whose contact line is the zero of phi on piece ``sheet``, or None."""
    r0 = float(r0)
    dp = float(dp)
    if not (0.0 < r0 < 1.0) or not math.isfinite(dp):
        return None
    if abs(_phi0(r0, th)) < 1e-13:  # exactly on the cylinder line: contact at s = 0
        return None
    hit = _contact(r0, dp, th, int(sheet))
    if hit is None:
        return None
    s_c, yc = hit
    r, z, a, v, area = (float(x) for x in yc)
    if not (0.0 < r < 1.0) or not (0.0 < a < _PI):
        return None
    cb = math.sqrt(1.0 - r * r)
    return _Shot(
        r0=r0,
        dp=dp,
        theta=th,
        sheet=int(sheet),
        s_c=float(s_c),
        r_c=r,
        z_c=z,
        a_c=a,
        beta=math.asin(r),
        gap=2.0 * (z + cb - 1.0),
        volume=2.0 * (v - _cap_volume(1.0 - cb)),
        area=2.0 * area,
        force_neck=2.0 * _PI * r0 - _PI * r0 * r0 * dp,
        force_contact=2.0 * _PI * r * math.sin(a) - _PI * r * r * dp,
    )


def _meridian(shot):
    """Dense solution of the meridian from the neck to the contact line."""
    return _integrate([shot.r0, 0.0, _PI / 2, 0.0, 0.0], 0.0, shot.s_c, shot.dp, None, dense=True)


def _shoot_nudged(r0, dp, th, sheet=1):
    """_shoot, stepping off the measure-zero line r0 = cos(theta) if hit exactly."""
    shot = _shoot(r0, dp, th, sheet)
    if shot is None and 0.0 < r0 < 1.0 and abs(_phi0(r0, th)) < 1e-13:
        shot = _shoot(r0 * (1.0 - 1e-12), dp, th, sheet)
    return shot


def _fold_indicator(r0, dp, th):
    """Smooth indicator of the sheet fold: < 0 where sheet 1 exists, > 0 where not.

    sign(phi(0)) * phi at the first extremum of phi; where phi has no extremum
    before leaving the admissible set, -1 if it has a zero, +1 if not.
    """
    ev_contact, ev_out, ev_ext = _events(th)
    ev_contact.terminal = False
    y = [r0, 0.0, _PI / 2, 0.0, 0.0]
    ev_ext.direction = 1.0 if _dphi_state(y, dp) < 0 else -1.0
    sg = 1.0 if _phi0(r0, th) > 0 else -1.0
    sol = _integrate(y, 0.0, _S_MAX, dp, [ev_contact, ev_out, ev_ext])
    if len(sol.t_events[2]):
        return sg * _phi_state(sol.y_events[2][0], th)
    return -1.0 if len(sol.t_events[0]) else 1.0


def _fold_on_line(point, t_ok, t_bad, th):
    """Locate where sheet 1 ceases to exist on the segment point(t), t_ok -> t_bad.

    Returns (t_f, genuine): t_f on the side where sheet 1 exists, ``genuine``
    when the two first zeros of phi merge there (sheet 2 continues sheet 1).
    """

    def m(t):
        r0, dp = point(t)
        return _fold_indicator(r0, dp, th)

    def exists(t):
        return _shoot_nudged(*point(t), th) is not None

    m_ok, m_bad = m(t_ok), m(t_bad)
    a = None
    if m_ok < 0 < m_bad:
        try:
            t_f = brentq(m, t_ok, t_bad, xtol=1e-15, rtol=4e-15, maxiter=200)
        except ValueError:
            t_f = None
        if t_f is not None:
            # a point with sheet 1 next to the zero of the indicator
            if exists(t_f):
                a = t_f
            else:
                d = 1e-14 * (abs(t_f) + 1.0)
                sgn = 1.0 if t_ok > t_f else -1.0
                for _ in range(25):
                    if abs(d) >= abs(t_ok - t_f):
                        break
                    if exists(t_f + sgn * d):
                        a = t_f + sgn * d
                        break
                    d *= 4.0
    if a is None:
        # plain bisection on the existence of sheet 1
        a, b = t_ok, t_bad
        for _ in range(200):
            if abs(b - a) <= 1e-13 * (abs(a) + 1.0):
                break
            mid = 0.5 * (a + b)
            if exists(mid):
                a = mid
            else:
                b = mid
    # both sheets must exist just inside, with nearly coincident contacts
    sgn = 1.0 if t_ok > a else -1.0
    t_chk = a + sgn * min(1e-8 * (abs(a) + 1.0), 0.5 * abs(t_ok - a))
    s1 = _shoot_nudged(*point(t_chk), th, 1)
    s2 = _shoot_nudged(*point(t_chk), th, 2)
    genuine = s1 is not None and s2 is not None and abs(s2.s_c - s1.s_c) < 1e-2 * max(s1.s_c, 1e-12)
    return a, genuine


def _jacobian(r0, dp, th, sheet=1, rel=1e-6):
    """Finite-difference d(gap, V)/d(r0, dp) at (r0, dp) on a sheet.

    Central differences; one-sided ones where the sheet ends within a step
    (next to a fold of the chart).  None if neither works.
    """
    s0 = None
    cols = []
    for k, h in ((0, rel * r0), (1, rel * max(1.0, abs(dp)))):
        pts = {}
        for sgn in (1.0, -1.0):
            x = (r0 + sgn * h, dp) if k == 0 else (r0, dp + sgn * h)
            pts[sgn] = _shoot_nudged(x[0], x[1], th, sheet)
        if pts[1.0] is not None and pts[-1.0] is not None:
            a, b, d = pts[1.0], pts[-1.0], 2.0 * h
        else:
            if s0 is None:
                s0 = _shoot_nudged(r0, dp, th, sheet)
            if s0 is None:
                return None
            if pts[1.0] is not None:
                a, b, d = pts[1.0], s0, h
            elif pts[-1.0] is not None:
                a, b, d = s0, pts[-1.0], h
            else:
                return None
        cols.append(((a.gap - b.gap) / d, (a.volume - b.volume) / d))
    (g_r, v_r), (g_p, v_p) = cols
    return np.array([[g_r, g_p], [v_r, v_p]])


# --------------------------------------------------------------------------- #
# Toroidal (circular meridian) first guess                                    #
# --------------------------------------------------------------------------- #
_GL_X, _GL_W = np.polynomial.legendre.leggauss(24)


def _toroidal_guess(volume, gap, th):
    """(r0, dp, arc length) of the circular-meridian approximation with this volume and gap.

    The meridian is approximated by the circle through the contact point with
    angle beta + theta and vertical tangent at z = 0; beta is solved for so that
    the volume matches (largest-beta crossing of an increasing part of V(beta)).
    Returns None when the approximation has no solution.
    """
    betas = np.radians(np.linspace(0.2, 85.0, 426))
    a_c = betas + th
    z_c = gap / 2 + 1.0 - np.cos(betas)
    kap = -np.cos(a_c) / z_c  # constant da/ds
    small = np.abs(kap) < 1e-9
    kap_s = np.where(small, 1.0, kap)
    r0 = np.where(small, np.sin(betas), np.sin(betas) - (np.sin(a_c) - 1.0) / kap_s)
    # volume of revolution: int pi r^2 sin a da / kap over a in [pi/2, a_c]
    half = 0.5 * (a_c - _PI / 2)
    mid = 0.5 * (a_c + _PI / 2)
    aa = mid[:, None] + half[:, None] * _GL_X[None, :]
    rr = r0[:, None] + (np.sin(aa) - 1.0) / kap_s[:, None]
    vrev = np.where(
        small,
        _PI * np.sin(betas) ** 2 * z_c,
        (half / kap_s) * np.sum(_GL_W[None, :] * _PI * rr * rr * np.sin(aa), axis=1),
    )
    vol = 2.0 * (vrev - _cap_volume(1.0 - np.cos(betas)))
    valid = (r0 > 0) & np.all(rr > 0, axis=1) & np.isfinite(vol)
    dpt = kap + 1.0 / np.where(r0 > 0, r0, 1.0)
    arc = np.where(small, z_c, (a_c - _PI / 2) / kap_s)
    best = None
    for i in range(len(betas) - 1):
        if valid[i] and valid[i + 1] and vol[i] < volume <= vol[i + 1]:
            t = (volume - vol[i]) / (vol[i + 1] - vol[i])
            best = tuple(float(q[i] + t * (q[i + 1] - q[i])) for q in (r0, dpt, arc))
    return best


# --------------------------------------------------------------------------- #
# Fixed-volume family: r0 -> (dp, sheet) with V(r0, dp) = V                   #
# --------------------------------------------------------------------------- #
class _Inadmissible(Exception):
    pass


def _brentq_adm(f, a, b, xtol=1e-15, rtol=4e-15):
    """brentq on a function returning None outside its domain (-> None)."""

    def fb(x):
        v = f(x)
        if v is None:
            raise _Inadmissible
        return v

    try:
        fa, fbv = fb(a), fb(b)
        x = brentq(fb, a, b, xtol=xtol, rtol=rtol, maxiter=200)
        fx = fb(x)
    except (_Inadmissible, ValueError):
        return None
    # reject convergence onto a jump instead of a zero
    if abs(fx) > 1e-6 * max(abs(fa), abs(fbv)) + 1e-14:
        return None
    return x


def _secant(f, x0, scale, tol_f):
    """Secant iteration from x0 (second point just below it); None unless it converges.

    Steps into the inadmissible region are halved back.
    """
    x1 = x0 - 1e-4 * (abs(x0) + scale)
    f0, f1 = f(x0), f(x1)
    if f0 is None or f1 is None:
        return None
    for _ in range(15):
        if f1 == f0:
            return None
        x2 = x1 - f1 * (x1 - x0) / (f1 - f0)
        if abs(x2 - x1) > 0.5 * (abs(x1) + scale):
            return None
        f2 = f(x2)
        for _ in range(8):
            if f2 is not None:
                break
            x2 = 0.5 * (x1 + x2)
            f2 = f(x2)
        if f2 is None:
            return None
        x0, f0, x1, f1 = x1, f1, x2, f2
        if abs(f1) <= tol_f or abs(x1 - x0) <= 1e-13 * (abs(x1) + scale):
            return x1
    return None


def _walk_up(f1, lo, scale):
    """Step up from ``lo`` with doubling steps until f1 >= 0 (a bracket), f1 is
    inadmissible (None), or the steps run past 1e9 * scale.

    Returns (lo, hi, q_bad): the last admissible point below zero, the bracketing
    point (or None) and the first inadmissible point (or None); None if too far.
    """
    x = lo
    step = 0.1 * (abs(lo) + scale)
    while True:
        xn = x + step
        step *= 2.0
        fxn = f1(xn)
        if fxn is None:
            return lo, None, xn
        if fxn >= 0:
            return lo, xn, None
        lo = x = xn
        if step > 1e9 * scale:
            return None


def _dp_on_volume(r0, volume, th, guess=None):
    """(dp, sheet) of the bridge with neck radius r0 and the given volume, or None.

    In the free-gap chart, with q = sign * dp (sign = +1 for r0 < cos(theta),
    concave start, -1 otherwise), sheet 1 exists for q < q_f(r0) and V grows
    with q on it; at q_f the first two zeros of phi merge (a fold of the chart,
    not of the physical family) and sheet 2 continues the family with V still
    growing as q decreases again.  The volume along this curve is monotone, so
    the solution is unique.
    """
    sg = 1.0 if _phi0(r0, th) > 0 else -1.0
    scale = 1.0 / r0
    tol_f = 2e-13 * volume + 1e-300  # the integration itself is good to ~1e-11

    def fs(sheet):
        def f(q):
            s = _shoot_nudged(r0, sg * q, th, sheet)
            return None if s is None else s.volume - volume

        return f

    f1, f2 = fs(1), fs(2)
    if guess is not None:
        dp_g, sheet_g = guess
        q = _secant(f1 if sheet_g == 1 else f2, sg * dp_g, scale, tol_f)
        if q is not None:
            return sg * q, sheet_g
        start = sg * dp_g
    else:
        start = 0.0
    # --- sheet 1: bracket from below
    step = 0.1 * (abs(start) + scale)
    x = start
    fx = f1(x)
    lo = hi = None
    q_bad = None
    if fx is not None and fx < 0:
        lo = x
    else:
        if fx is not None:
            hi = x
        else:
            q_bad = x
        while lo is None:
            x -= step
            step *= 2.0
            fx = f1(x)
            if fx is None:
                q_bad = x
            elif fx < 0:
                lo = x
            else:
                hi = x
            if step > 1e9 * scale:
                return None
    if hi is None and q_bad is None:
        walk = _walk_up(f1, lo, scale)
        if walk is None:
            return None
        lo, hi, q_bad = walk
    if hi is None and q_bad is not None and q_bad < lo:
        # inadmissible below a valid point: walk up from lo instead
        walk = _walk_up(f1, lo, scale)
        if walk is None:
            return None
        lo, hi, q_bad = walk
    if hi is not None:
        q = _brentq_adm(f1, lo, hi)
        if q is not None:
            return sg * q, 1
        # an inadmissible island inside the bracket: locate the fold instead
        q_bad = hi if f1(hi) is None else None
        if q_bad is None:
            return None
    # --- sheet 1 ends between lo and q_bad: fold of the chart?
    q_f, genuine = _fold_on_line(lambda t: (r0, sg * t), lo, q_bad, th)
    ff = f1(q_f)
    if ff is None:
        return None
    if ff >= 0:
        q = _brentq_adm(f1, lo, q_f)
        return None if q is None else (sg * q, 1)
    if not genuine:
        return None
    # --- sheet 2: V grows as q decreases from q_f
    t_prev = 1e-8 * (abs(q_f) + scale)
    fp = f2(q_f - t_prev)
    if fp is None or fp >= 0:
        return None
    t = max(1e-4 * (abs(q_f) + scale), 2 * t_prev)
    for _ in range(80):
        ft = f2(q_f - t)
        if ft is None:
            # sheet 2 ends: bisect for its end and give up if V is not reached there
            a_, b_ = t_prev, t
            for _ in range(100):
                mid = 0.5 * (a_ + b_)
                fm = f2(q_f - mid)
                if fm is None:
                    b_ = mid
                elif fm >= 0:
                    t = mid
                    ft = fm
                    break
                else:
                    a_ = t_prev = mid
                if b_ - a_ <= 1e-13 * (abs(q_f) + scale):
                    return None
            if ft is None:
                return None
        if ft >= 0:
            q = _brentq_adm(f2, q_f - t, q_f - t_prev)
            return None if q is None else (sg * q, 2)
        t_prev = t
        t *= 2.0
    return None


class _VolumeFamily:
    """Gap along the fixed-volume family as a function of the neck radius."""

    def __init__(self, volume, th):
        self.volume = volume
        self.th = th
        self.cache = {}

    def _nearest(self, r0):
        """Guess (dp, sheet) from the nearest solved neck radii (linear extrapolation)."""
        known = sorted(
            ((abs(math.log(r / r0)), r, sol) for r, sol in self.cache.items() if sol is not None), key=lambda t: t[0]
        )
        if not known:
            return None
        _, r1, (p1, k1) = known[0]
        for _, r2, (p2, k2) in known[1:3]:
            if k2 == k1 and r2 != r1:
                t = math.log(r0 / r1) / math.log(r2 / r1)
                if abs(t) <= 2.0:
                    return p1 + t * (p2 - p1), k1
        return p1, k1

    def dp(self, r0):
        if r0 in self.cache:
            return self.cache[r0]
        guess = self._nearest(r0)
        sol = _dp_on_volume(r0, self.volume, self.th, guess)
        if sol is None and guess is not None:
            sol = _dp_on_volume(r0, self.volume, self.th, None)
        self.cache[r0] = sol
        return sol

    def shot(self, r0):
        sol = self.dp(r0)
        return None if sol is None else _shoot_nudged(r0, sol[0], self.th, sol[1])

    def gap(self, r0):
        s = self.shot(r0)
        return None if s is None else s.gap

    def maximize(self, lo, hi):
        """Maximum of the gap on [lo, hi] (bounded Brent); returns (r0, gap)."""

        def neg(r):
            g = self.gap(r)
            if g is None:
                raise _Inadmissible
            return -g

        try:
            res = minimize_scalar(neg, bounds=(lo, hi), method="bounded", options={"xatol": 1e-10 * hi, "maxiter": 200})
        except _Inadmissible:
            raise BridgeNotResolvedError("the fixed-volume family has gaps in neck radius near its fold") from None
        r = float(res.x)
        return r, self.gap(r)


def _rupture(volume, th):
    """Fold of the fixed-volume family: (family, r0, gap) at the largest gap."""
    fam = _VolumeFamily(volume, th)
    # empirical location of the fold, r0 ~ 0.29 V^(1/3) (1 - 0.3 theta)
    r = min(0.29 * volume ** (1.0 / 3.0) * max(1.0 - 0.3 * th, 0.3), 0.5)
    fac = 1.3
    rs = [r / fac, r, r * fac]
    # evaluate from the thick side first so that warm starts follow the family
    g2 = fam.gap(rs[2])
    g1 = fam.gap(rs[1])
    gs = [fam.gap(rs[0]), g1, g2]

    def val(g):
        return -math.inf if g is None else g

    for _ in range(80):
        if gs[1] is not None and val(gs[1]) >= val(gs[0]) and val(gs[1]) >= val(gs[2]):
            break
        if val(gs[0]) > val(gs[2]):  # maximum towards smaller r0
            rs = [rs[0] / fac] + rs[:2]
            gs = [fam.gap(rs[0])] + gs[:2]
        else:
            if rs[2] * fac >= _R0_MAX:
                raise BridgeNotResolvedError("could not bracket the rupture point of the fixed-volume family")
            rs = rs[1:] + [rs[2] * fac]
            gs = gs[1:] + [fam.gap(rs[2])]
    else:
        raise BridgeNotResolvedError("could not bracket the rupture point of the fixed-volume family")
    r_max, g_max = fam.maximize(rs[0], rs[2])
    _check_fold(fam, r_max, g_max)
    return fam, r_max, g_max


def _check_fold(fam, r_max, g_max):
    """Make sure a maximum of the gap along the family is a smooth fold, not an artefact."""
    shot = fam.shot(r_max)
    near = [fam.gap(r_max * (1.0 + e)) for e in (-1e-3, -1e-4, 1e-4, 1e-3)]
    ok = shot is not None and all(g is not None for g in near)
    if ok:
        # slope of the gap along the family (chart independent) must vanish there
        slope = (near[2] - near[1]) / (2e-4 * r_max)
        ok = all(g <= g_max + 1e-12 for g in near) and abs(slope) < 1e-2 * max(abs(g_max), 1e-3) / r_max
    if not ok:
        raise BridgeNotResolvedError(
            f"cannot resolve the rupture point of the fixed-volume family (volume "
            f"{fam.volume:g} R^3, contact angle {math.degrees(fam.th):g} deg): the family "
            f"cannot be followed in neck radius near r0 = {r_max:.4g} R"
        )


# --------------------------------------------------------------------------- #
# Newton in the arc-length chart (r0, dp, S)                                  #
# --------------------------------------------------------------------------- #
def _state_at(r0, dp, S, th):
    """Bridge data with the contact line placed at arc length S (no zero search), or None.

    The chart (r0, dp, S) with the contact condition phi(S) = 0 as an equation
    is regular at the cylinder and across the folds of the free-gap chart.
    Returns (shot, phi(S)).
    """
    r0, dp, S = float(r0), float(dp), float(S)
    if not (0.0 < r0 < 1.0) or not (S > 0.0) or not math.isfinite(dp):
        return None
    _, ev_out, _ = _events(th)
    sol = _integrate([r0, 0.0, _PI / 2, 0.0, 0.0], 0.0, S, dp, [ev_out])
    if sol.status != 0:
        return None
    r, z, a, v, area = (float(x) for x in sol.y[:, -1])
    if not (0.0 < r < 1.0) or not (0.0 < a < _PI):
        return None
    cb = math.sqrt(1.0 - r * r)
    shot = _Shot(
        r0=r0,
        dp=dp,
        theta=th,
        sheet=0,
        s_c=S,
        r_c=r,
        z_c=z,
        a_c=a,
        beta=math.asin(r),
        gap=2.0 * (z + cb - 1.0),
        volume=2.0 * (v - _cap_volume(1.0 - cb)),
        area=2.0 * area,
        force_neck=2.0 * _PI * r0 - _PI * r0 * r0 * dp,
        force_contact=2.0 * _PI * r * math.sin(a) - _PI * r * r * dp,
    )
    return shot, a - math.asin(r) - th


def _arc_values(x, th):
    out = _state_at(x[0], x[1], x[2], th)
    if out is None:
        return None
    shot, phi = out
    return shot, np.array([phi, shot.gap, shot.volume])


def _arc_jacobian(x, th, central=False, rel=1e-7):
    """d(phi, gap, V)/d(r0, dp, S)."""
    base = None if central else _arc_values(x, th)
    if not central and base is None:
        return None
    cols = []
    for k in range(3):
        h = rel * (max(1.0, abs(x[k])) if k == 1 else x[k])
        xp = np.array(x, dtype=float)
        xp[k] += h
        vp = _arc_values(xp, th)
        if vp is None:
            return None
        if central:
            xm = np.array(x, dtype=float)
            xm[k] -= h
            vm = _arc_values(xm, th)
            if vm is None:
                return None
            cols.append((vp[1] - vm[1]) / (2 * h))
        else:
            cols.append((vp[1] - base[1]) / h)
    return np.array(cols).T


def _arc_volume_slope(x, th):
    """dD/dr0 along the fixed-volume family in the (r0, dp, S) chart."""
    J = _arc_jacobian(x, th, central=True, rel=1e-6)
    if J is None:
        return None
    t = np.cross(J[0], J[2])  # tangent: keeps phi = 0 and V fixed
    if t[0] == 0.0:
        return None
    return float(J[1] @ t / t[0])


def _newton_arclength(volume, gap, th, x0, maxit=20):
    """Newton in (r0, dp, S) for phi(S) = 0, D = gap, V = volume.  Returns a shot or None."""
    x = np.array(x0, dtype=float)
    scale = np.array([1.0, 1.0, 1.0 / volume])
    target = np.array([0.0, gap, volume])

    def resid(vals):
        return (vals - target) * scale

    cur = _arc_values(x, th)
    if cur is None:
        return None
    F = resid(cur[1])
    small_steps = 0
    for _ in range(maxit):
        J = _arc_jacobian(x, th)
        if J is None:
            return None
        try:
            dx = np.linalg.solve(J * scale[:, None], -F)
        except np.linalg.LinAlgError:
            return None
        if not np.all(np.isfinite(dx)):
            return None
        lam = 1.0
        # stay in the admissible box and move by at most half of r0 and S per step
        for k in (0, 2):
            if abs(dx[k]) > 0.5 * x[k]:
                lam = min(lam, 0.5 * x[k] / abs(dx[k]))
        accepted = False
        nF = np.linalg.norm(F)
        for _ in range(10):
            xn = x + lam * dx
            new = _arc_values(xn, th)
            if new is not None:
                Fn = resid(new[1])
                if np.linalg.norm(Fn) < (1.0 - 1e-4 * lam) * nF or np.linalg.norm(Fn) < 1e-13:
                    accepted = True
                    break
            lam *= 0.5
        if not accepted:
            break
        small_steps = small_steps + 1 if lam < 0.05 else 0
        if small_steps >= 3:  # creeping: no solution nearby (e.g. beyond the fold)
            break
        step = np.max(np.abs(xn - x) / np.array([x[0], max(1.0, abs(x[1])), x[2]]))
        x, cur, F = xn, new, Fn
        if np.max(np.abs(F)) < 1e-12 and step < 1e-9:
            break
    if np.max(np.abs(F)) < 1e-10:
        return cur[0]
    return None


def _fixed_volume_robust(volume, gap, th):
    """Walk along the fixed-volume family from the thick-neck side (no first guess needed)."""
    fam = _VolumeFamily(volume, th)
    r = min(1.3 * (2.0 * volume / _PI) ** 0.25, 0.95)
    g = fam.gap(r)
    # start on the thick side, where the gap is below the target
    for _ in range(60):
        if g is not None and g < gap:
            break
        r_new = min(r * 1.15, _R0_MAX)
        if r_new == r:
            raise BridgeNotResolvedError("fixed-volume family not found")
        r = r_new
        g = fam.gap(r)
    else:
        raise BridgeNotResolvedError("fixed-volume family not found")
    hist = [(r, g)]
    while True:
        r_new = r * 0.85
        g_new = fam.gap(r_new)
        if g_new is not None and g_new >= gap:
            lo, hi = r_new, r
            break
        if g_new is None:
            raise BridgeNotResolvedError("fixed-volume family lost in neck radius")
        if g_new < g or r_new < 1e-6:
            # passed the fold (the gap decreases again as r0 decreases)
            upper = hist[-2][0] if len(hist) >= 2 else r
            r_max, g_max = fam.maximize(r_new, upper)
            _check_fold(fam, r_max, g_max)
            if g_max < gap:
                raise NoBridgeError(
                    f"no bridge of volume {volume:g} R^3 at gap {gap:g} R: the rupture gap "
                    f"of this volume is {g_max:.6g} R"
                )
            lo, hi = r_max, None
            for rr, gg in reversed(hist):
                if gg < gap and rr > r_max:
                    hi = rr
                    break
            if hi is None:
                raise BridgeNotResolvedError("fixed-volume family: could not bracket the solution")
            break
        hist.append((r_new, g_new))
        r, g = r_new, g_new
    r_sol = _brentq_adm(
        lambda x: (lambda v: None if v is None else v - gap)(fam.gap(x)), lo, hi, xtol=1e-14, rtol=1e-13
    )
    if r_sol is None:
        raise BridgeNotResolvedError(
            f"cannot follow the fixed-volume family (volume {volume:g} R^3, gap {gap:g} R, "
            f"contact angle {math.degrees(th):g} deg) in neck radius between {lo:.4g} and {hi:.4g} R"
        )
    return fam.shot(r_sol)


# --------------------------------------------------------------------------- #
# Continuation of the fixed-volume family in the arc-length chart             #
# --------------------------------------------------------------------------- #
class _ArcFamily:
    """Pseudo-arclength continuation of the fixed-volume family in the (r0, dp, S) chart.

    Coordinates y = (ln r0, c dp, ln S) with c = r0 of the start point; the curve
    is {phi(S) = 0, V = volume}.  Regular through the cylinder, the folds of the
    free-gap chart and turning points of r0, so it follows the family where the
    neck-radius parametrisation cannot.
    """

    def __init__(self, volume, th, x_start):
        self.volume = volume
        self.th = th
        self.c = x_start[0]
        self.y = self._to_y(x_start)

    def _to_y(self, x):
        return np.array([math.log(x[0]), self.c * x[1], math.log(x[2])])

    def _to_x(self, y):
        return (math.exp(y[0]), y[1] / self.c, math.exp(y[2]))

    def values(self, y):
        """(shot, [phi, V/volume - 1, gap]) or None."""
        out = _arc_values(self._to_x(y), self.th)
        if out is None:
            return None
        shot, v = out
        return shot, np.array([v[0], v[2] / self.volume - 1.0, v[1]])

    def jacobian(self, y, base=None, h=1e-7):
        base = self.values(y) if base is None else base
        if base is None:
            return None
        cols = []
        for k in range(3):
            yp = np.array(y, dtype=float)
            yp[k] += h
            vp = self.values(yp)
            if vp is None:
                return None
            cols.append((vp[1] - base[1]) / h)
        return np.array(cols).T  # rows: phi, V, gap

    @staticmethod
    def tangent(J):
        t = np.cross(J[0], J[1])
        n = np.linalg.norm(t)
        return None if n == 0 else t / n

    def correct(self, y_pred, t, maxit=10):
        """Newton back onto the curve within the hyperplane t.(y - y_pred) = 0."""
        y = np.array(y_pred, dtype=float)
        for _ in range(maxit):
            base = self.values(y)
            if base is None:
                return None
            F = np.array([base[1][0], base[1][1], t @ (y - y_pred)])
            if np.max(np.abs(F)) < 1e-12:
                return y, base
            J = self.jacobian(y, base)
            if J is None:
                return None
            A = np.vstack([J[0], J[1], t])
            try:
                dy = np.linalg.solve(A, -F)
            except np.linalg.LinAlgError:
                return None
            if not np.all(np.isfinite(dy)) or np.linalg.norm(dy) > 0.5:
                return None
            y = y + dy
        base = self.values(y)
        if base is not None and np.max(np.abs(base[1][:2])) < 1e-10:
            return y, base
        return None

    def follow(self, stop_gap=None, h0=0.05, max_steps=400):
        """Walk towards larger gaps until the gap exceeds stop_gap or passes its maximum.

        Returns ("gap", y_a, y_b) with gap(y_a) < stop_gap <= gap(y_b), or
        ("fold", y_a, y_b, t_a) with the maximum of the gap between y_a and y_b.
        """
        y = self.y
        base = self.values(y)
        if base is None:
            return None
        J = self.jacobian(y, base)
        if J is None:
            return None
        t = self.tangent(J)
        if t is None:
            return None
        if J[2] @ t < 0:
            t = -t
        h = h0
        g = base[1][2]
        for _ in range(max_steps):
            res = self.correct(y + h * t, t)
            if res is None:
                h *= 0.5
                if h < 1e-7:
                    return None
                continue
            y_new, base_new = res
            g_new = base_new[1][2]
            J_new = self.jacobian(y_new, base_new)
            if J_new is None:
                h *= 0.5
                continue
            t_new = self.tangent(J_new)
            if t_new is None:
                return None
            if t_new @ t < 0:
                t_new = -t_new
            if stop_gap is not None and g_new >= stop_gap:
                return ("gap", y, y_new)
            if J_new[2] @ t_new < 0 or g_new < g:
                return ("fold", y, y_new, t)
            y, t, g = y_new, t_new, g_new
            h = min(1.5 * h, 0.3)
        return None

    def point_along(self, y_a, t_a, sigma):
        """The curve point on the hyperplane t_a.(y - y_a) = sigma."""
        return self.correct(y_a + sigma * t_a, t_a)


def _arc_start(volume, th):
    """A point of the fixed-volume family at (nearly) touching spheres, in (r0, dp, S)."""
    for g in (0.0, 1e-3, 1e-2):
        guess = _toroidal_guess(volume, g, th)
        if guess is None or guess[0] <= 0 or guess[2] <= 0:
            continue
        shot = _accept_arc(_newton_arclength(volume, g, th, guess), guess, th)
        if shot is not None:
            return (shot.r0, shot.dp, shot.s_c)
    try:
        shot = _fixed_volume_robust(volume, 0.0, th)
    except PhasefieldError:
        return None
    return (shot.r0, shot.dp, shot.s_c)


def _rupture_arc(volume, th):
    """Rupture point by continuation of the fixed-volume family (robust, slower)."""
    x0 = _arc_start(volume, th)
    if x0 is None:
        raise BridgeNotResolvedError("fixed-volume family not found")
    fam = _ArcFamily(volume, th, x0)
    out = fam.follow()
    if out is None or out[0] != "fold":
        raise BridgeNotResolvedError(
            f"cannot follow the fixed-volume family (volume {volume:g} R^3, contact angle "
            f"{math.degrees(th):g} deg) to its rupture point"
        )
    _, y_a, y_b, t_a = out
    best = _fold_maximum(fam, y_a, y_b, t_a)
    res = fam.point_along(y_a, t_a, float(best.x))
    if res is None:
        raise BridgeNotResolvedError("rupture point: corrector failed")
    return res[1][0]


def _fold_maximum(fam, y_a, y_b, t_a):
    """Maximise the gap along the family's tangent t_a past the fold bracketed by
    y_a, y_b; returns the ``minimize_scalar`` result of -gap over the arc parameter."""
    sig_b = float(t_a @ (y_b - y_a))

    def neg_gap(sig):
        res = fam.point_along(y_a, t_a, sig)
        return 1e3 if res is None else -res[1][1][2]

    return minimize_scalar(
        neg_gap, bounds=(0.0, 1.5 * sig_b), method="bounded", options={"xatol": 1e-10, "maxiter": 200}
    )


def _fixed_volume_arc(volume, gap, th):
    """Fixed-volume bridge by continuation from touching spheres (robust, slower)."""
    x0 = _arc_start(volume, th)
    if x0 is None:
        raise BridgeNotResolvedError("fixed-volume family not found")
    fam = _ArcFamily(volume, th, x0)
    if fam.values(fam.y)[1][2] >= gap:
        shot = _newton_arclength(volume, gap, th, x0)
        if shot is None:
            raise BridgeNotResolvedError("fixed-volume family: Newton step failed")
        return shot
    out = fam.follow(stop_gap=gap)
    if out is None:
        raise BridgeNotResolvedError(
            f"cannot follow the fixed-volume family (volume {volume:g} R^3, contact angle "
            f"{math.degrees(th):g} deg) to gap {gap:g} R"
        )
    if out[0] == "fold":
        _, y_a, y_b, t_a = out
        best = _fold_maximum(fam, y_a, y_b, t_a)
        g_max = -best.fun
        if g_max < gap:
            raise NoBridgeError(
                f"no bridge of volume {volume:g} R^3 at gap {gap:g} R: the rupture gap of this volume is {g_max:.6g} R"
            )
        y_b = fam.point_along(y_a, t_a, float(best.x))[0]
    else:
        _, y_a, y_b = out
    # Newton at the target gap from the nearer end of the bracket
    for y in (y_b, y_a):
        x = fam._to_x(y)
        shot = _newton_arclength(volume, gap, th, x)
        if shot is not None:
            return shot
    raise BridgeNotResolvedError("fixed-volume family: final Newton step failed")


# --------------------------------------------------------------------------- #
# Public API                                                                  #
# --------------------------------------------------------------------------- #
@dataclass(frozen=True)
class BridgeSolution:
    """An equilibrium pendular bridge between two equal spheres (dimensional).

    ``force`` is the attractive axial force on each sphere (not normalised;
    ``force_over_2piRsigma`` is the usual F*); ``force_contact_line`` is the same
    force evaluated at the contact line (equal to ``force`` by the first
    integral, kept as a check).  ``neck_radius`` is the meridian radius at the
    symmetry plane (a neck, or a belly for convex bridges); ``contact_radius``
    and ``contact_height`` locate the upper contact line; ``contact_angle`` and
    ``half_filling_angle`` are in degrees.  ``liquid_gas_area`` is the whole
    free surface, ``wetted_area`` that on one sphere, ``surface_energy`` =
    sigma (A_lg - 2 cos(theta) A_wet).
    """

    gap: float
    contact_angle: float
    volume: float
    laplace_pressure: float
    force: float
    neck_radius: float
    half_filling_angle: float
    contact_radius: float
    radius: float = 1.0
    surface_tension: float = 1.0
    contact_height: float = 0.0  # z of the upper contact line (midplane z = 0)
    liquid_gas_area: float = 0.0
    wetted_area: float = 0.0  # per sphere
    surface_energy: float = 0.0  # sigma (A_lg - 2 cos(theta) A_wet)
    force_contact_line: float = 0.0  # same force evaluated at the contact line
    _r0: float = field(default=0.0, repr=False)  # dimensionless neck radius
    _dp: float = field(default=0.0, repr=False)  # dimensionless pressure
    _s_c: float = field(default=0.0, repr=False)  # dimensionless meridian length neck -> contact

    @property
    def force_over_2piRsigma(self) -> float:
        return self.force / (2.0 * _PI * self.radius * self.surface_tension)

    def profile(self, n: int = 200):
        """Meridian ``(r, z)`` of the whole bridge, lower to upper contact line.

        ``n`` points uniform in arc length; z = 0 is the symmetry plane, the
        sphere centres are at z = +-(radius + gap/2).
        """
        n = int(n)
        if n < 2:
            raise ValueError("profile needs n >= 2 points")
        sol = _integrate([self._r0, 0.0, _PI / 2, 0.0, 0.0], 0.0, self._s_c, self._dp, None, dense=True)
        s = np.linspace(-self._s_c, self._s_c, n)
        y = sol.sol(np.abs(s))
        r = y[0] * self.radius
        z = np.sign(s) * y[1] * self.radius
        r[0] = r[-1] = self.contact_radius
        z[0], z[-1] = -self.contact_height, self.contact_height
        return r, z


def _check_common(gap, contact_angle, radius, surface_tension):
    for name, v in (
        ("gap", gap),
        ("contact_angle", contact_angle),
        ("radius", radius),
        ("surface_tension", surface_tension),
    ):
        if not isinstance(v, (int, float, np.floating, np.integer)) or not math.isfinite(float(v)):
            raise PhasefieldError(f"{name} must be a finite number, got {v!r}")
    if radius <= 0:
        raise PhasefieldError(f"radius must be > 0, got {radius!r}")
    if surface_tension <= 0:
        raise PhasefieldError(f"surface_tension must be > 0, got {surface_tension!r}")
    if gap < 0:
        raise PhasefieldError(f"gap must be >= 0 (surface-to-surface distance), got {gap!r}")
    if not (0.0 <= contact_angle < 90.0):
        raise PhasefieldError(f"contact_angle must be in [0, 90) degrees, got {contact_angle!r}")


def _finish(shot, radius, sigma, what):
    """Validate a dimensionless shot and turn it into a dimensional BridgeSolution."""
    if shot is None:
        raise NoBridgeError(f"no bridge found ({what})")
    if abs(shot.force_neck - shot.force_contact) > 1e-7 * max(1.0, abs(shot.force_neck)):
        raise RuntimeError(
            f"internal error: force at neck {shot.force_neck!r} != force at contact line {shot.force_contact!r}"
        )
    if shot.gap < -1e-9:
        raise NoBridgeError(f"no bridge: the solution has overlapping spheres ({what})")
    # the liquid-gas interface must not penetrate the sphere before the contact line
    sol = _meridian(shot)
    ss = np.linspace(0.0, shot.s_c, 201)[:-1]
    y = sol.sol(ss)
    zc0 = 1.0 + shot.gap / 2.0
    if np.any(y[0] ** 2 + (y[1] - zc0) ** 2 < 1.0 - 1e-9):
        raise NoBridgeError(f"no bridge: the interface would cut through the sphere ({what})")
    th = shot.theta
    wet = 2.0 * _PI * (1.0 - math.cos(shot.beta))
    L, L2, L3 = radius, radius * radius, radius**3
    return BridgeSolution(
        gap=max(shot.gap, 0.0) * L,
        contact_angle=math.degrees(th),
        volume=shot.volume * L3,
        laplace_pressure=shot.dp * sigma / radius,
        force=shot.force_neck * sigma * radius,
        neck_radius=shot.r0 * L,
        half_filling_angle=math.degrees(shot.beta),
        contact_radius=shot.r_c * L,
        radius=float(radius),
        surface_tension=float(sigma),
        contact_height=shot.z_c * L,
        liquid_gas_area=shot.area * L2,
        wetted_area=wet * L2,
        surface_energy=sigma * L2 * (shot.area - 2.0 * math.cos(th) * wet),
        force_contact_line=shot.force_contact * sigma * radius,
        _r0=shot.r0,
        _dp=shot.dp,
        _s_c=shot.s_c,
    )


def _cylinder_guess(volume, gap, th):
    """(r0, dp, S) of the cylinder r = cos(theta) that solves the problem at one gap."""
    c = math.cos(th)
    h = 1.0 - math.sin(th)  # 1 - cos(beta), beta = 90 deg - theta
    return (c, 1.0 / c, gap / 2.0 + h)


def _accept_arc(shot, guess, th):
    if shot is None or not (0.5 * guess[0] < shot.r0 < 2.0 * guess[0]):
        return None
    slope = _arc_volume_slope((shot.r0, shot.dp, shot.s_c), th)
    return shot if (slope is not None and slope < 0) else None


def _solve_fixed_volume(V, g, th, robust=False):
    """Stable fixed-volume bridge: fast Newton first, family walk as the fallback."""
    if not robust:
        guess = _toroidal_guess(V, g, th)
        if guess is not None and guess[0] > 0 and guess[2] > 0:
            shot = _accept_arc(_newton_arclength(V, g, th, guess), guess, th)
            if shot is not None:
                return shot
    try:
        return _fixed_volume_robust(V, g, th)
    except BridgeNotResolvedError:
        pass
    # the neck-radius walk is singular at the cylinder r0 = cos(theta) and cannot
    # pass turning points of r0: try the arc-length chart from the cylinder
    # itself, then continuation of the whole family from touching spheres
    if th > 0:
        guess = _cylinder_guess(V, g, th)
        shot = _accept_arc(_newton_arclength(V, g, th, guess), guess, th)
        if shot is not None:
            return shot
    return _fixed_volume_arc(V, g, th)


def bridge_fixed_volume(volume, gap, contact_angle, radius=1.0, surface_tension=1.0, *, robust=False):
    """Stable bridge of prescribed liquid volume at a prescribed gap.

    Returns the branch continuous with the touching configuration (thicker neck,
    ``dD/dr0 < 0`` along the fixed-volume family).  Raises :class:`NoBridgeError`
    (a ``ValueError``) beyond the rupture gap.  The bridge is found by Newton's method in the
    arc-length chart from a toroidal guess, with the walk along the family of neck radii as the
    fallback; ``robust=True`` takes the walk alone (slower; the two agree to 1e-8, which the tests
    check).
    """
    _check_common(gap, contact_angle, radius, surface_tension)
    if not math.isfinite(volume) or volume <= 0:
        raise PhasefieldError(f"volume must be > 0, got {volume!r}")
    V = volume / radius**3
    g = gap / radius
    th = math.radians(contact_angle)
    shot = _solve_fixed_volume(V, g, th, robust=robust)
    return _finish(shot, radius, surface_tension, f"volume={volume:g}, gap={gap:g}")


def rupture_gap(volume, contact_angle, radius=1.0, surface_tension=1.0):
    """Bridge at the rupture point of a fixed volume: the largest gap with a bridge."""
    _check_common(0.0, contact_angle, radius, surface_tension)
    if not math.isfinite(volume) or volume <= 0:
        raise PhasefieldError(f"volume must be > 0, got {volume!r}")
    V = volume / radius**3
    th = math.radians(contact_angle)
    try:
        fam, r_max, _ = _rupture(V, th)
        shot = fam.shot(r_max)
    except BridgeNotResolvedError:
        shot = _rupture_arc(V, th)  # continuation through turning points of r0
    return _finish(shot, radius, surface_tension, f"rupture, volume={volume:g}")


def _pressure_roots(dp, g, th):
    """All bridges at fixed dimensionless pressure dp and gap g (1D problems in r0).

    Scans r0 on both sheets of the free-gap chart, brackets sign changes of
    gap - g, roots hidden around local extrema, and roots on the piece of the
    curve that passes from sheet 1 to sheet 2 through a chart fold.
    """

    def fsheet(sheet):
        def f(r0):
            s = _shoot_nudged(r0, dp, th, sheet)
            return None if s is None else s.gap - g

        return f

    fs = {1: fsheet(1), 2: fsheet(2)}
    ct = math.cos(th)
    if dp <= 0.0:
        # da/ds < 0: a decreases and r increases, so phi decreases strictly; a
        # contact exists only for r0 < cos(theta) and there is no second sheet
        grid = ct * np.geomspace(1e-3, 1.0 - 1e-9, 40)
        sheets = (1,)
    else:
        grid = np.unique(
            np.concatenate(
                [
                    np.geomspace(1e-3, _R0_MAX, 80),
                    ct * np.array([0.98, 0.995, 0.999]),
                    np.minimum(ct * np.array([1.001, 1.005, 1.02]), _R0_MAX),
                ]
            )
        )
        sheets = (1, 2)
    n = len(grid)
    vals = {1: [fs[1](r) for r in grid]}
    # sheet 2 can only exist where sheet 1 does
    vals[2] = [fs[2](r) if (2 in sheets and vals[1][i] is not None) else None for i, r in enumerate(grid)]
    roots = []  # (r0, sheet)

    def add(f, sheet, a, b):
        r = _brentq_adm(f, a, b)
        if r is not None:
            roots.append((r, sheet))

    for sheet in sheets:
        f, v = fs[sheet], vals[sheet]
        for i in range(n - 1):
            va, vb = v[i], v[i + 1]
            if va is None or vb is None:
                continue
            if va == 0.0:
                roots.append((grid[i], sheet))
            elif va * vb < 0:
                add(f, sheet, grid[i], grid[i + 1])
        # pairs of roots hidden between grid points around a local extremum
        for i in range(1, n - 1):
            va, vm, vb = v[i - 1], v[i], v[i + 1]
            if va is None or vm is None or vb is None:
                continue
            if not ((vm >= va and vm >= vb and vb < 0 and va < 0) or (vm <= va and vm <= vb and va > 0 and vb > 0)):
                continue
            sgn = -1.0 if vm >= va else 1.0

            def obj(r, f=f, sgn=sgn):
                x = f(r)
                return 1e3 if x is None else sgn * x

            res = minimize_scalar(obj, bounds=(grid[i - 1], grid[i + 1]), method="bounded", options={"xatol": 1e-12})
            re = float(res.x)
            ve = f(re)
            if ve is not None and ve * vm < 0:
                add(f, sheet, grid[i - 1], re)
                add(f, sheet, re, grid[i + 1])
    # the curve continues from sheet 1 to sheet 2 through a chart fold in r0
    for i in range(n - 1 if 2 in sheets else 0):
        for j, k in ((i, i + 1), (i + 1, i)):
            v1, v2 = vals[1][j], vals[2][j]
            if v1 is None or v2 is None or vals[1][k] is not None or v1 * v2 >= 0:
                continue
            t_f, genuine = _fold_on_line(lambda t: (t, dp), grid[j], grid[k], th)
            if not genuine:
                continue
            w1, w2 = fs[1](t_f), fs[2](t_f)
            if w1 is not None and v1 * w1 < 0:
                add(fs[1], 1, grid[j], t_f)
            elif w2 is not None and v2 * w2 < 0:
                add(fs[2], 2, grid[j], t_f)
    out = []
    seen = set()
    for r, sheet in sorted(roots):
        key = (round(r, 12), sheet)
        if key in seen:
            continue
        seen.add(key)
        s = _shoot_nudged(r, dp, th, sheet)
        if s is None or s.gap < -1e-9:
            continue
        J = _jacobian(s.r0, s.dp, th, sheet)
        if J is None:
            continue
        (g_r, g_p), (v_r, v_p) = J
        # along the fixed-gap family (dr0, ddp) ~ (g_p, -g_r):
        ddp = -g_r
        dV = v_r * g_p - v_p * g_r
        pressure_stable = ddp / dV > 0  # d(dp)/dV at fixed gap
        volume_stable = (g_r * v_p - g_p * v_r) / v_p < 0  # dD/dr0 at fixed volume
        out.append((s, pressure_stable and volume_stable))
    return out


def bridge_fixed_pressure_all(laplace_pressure, gap, contact_angle, radius=1.0, surface_tension=1.0):
    """All bridges found at this Laplace pressure and gap, as ``[(BridgeSolution, stable)]``.

    ``stable`` is True for the bridge stable under pressure control
    (``d dp/dV > 0`` at fixed gap, and volume-stable).  Ordered by neck radius.
    """
    _check_common(gap, contact_angle, radius, surface_tension)
    if not math.isfinite(laplace_pressure):
        raise PhasefieldError(f"laplace_pressure must be finite, got {laplace_pressure!r}")
    dp = laplace_pressure * radius / surface_tension
    g = gap / radius
    th = math.radians(contact_angle)
    out = []
    for s, st in _pressure_roots(dp, g, th):
        try:
            out.append((_finish(s, radius, surface_tension, "fixed pressure"), bool(st)))
        except NoBridgeError:  # e.g. an interface cutting through the sphere
            continue
    return out


def bridge_fixed_pressure(laplace_pressure, gap, contact_angle, radius=1.0, surface_tension=1.0, branch="stable"):
    """Bridge with prescribed Laplace pressure p_liquid - p_gas at a prescribed gap.

    At fixed pressure and gap there are generally two bridges (see the module
    docstring).  ``branch="stable"`` (default) returns the one stable under
    pressure control: ``d dp/dV > 0`` at fixed gap, the thicker neck, continuous
    with the touching configuration; this is the solution tabulated in
    ``pendular_exact_fixed_pressure.tsv``.  ``branch="unstable"`` returns the
    thinner-neck partner.  Raises :class:`NoBridgeError` when none exists.
    """
    if branch not in ("stable", "unstable"):
        raise PhasefieldError(f"branch must be 'stable' or 'unstable', got {branch!r}")
    sols = bridge_fixed_pressure_all(laplace_pressure, gap, contact_angle, radius, surface_tension)
    want = branch == "stable"
    cands = [s for s, st in sols if st == want]
    if not cands:
        raise NoBridgeError(
            f"no {branch} bridge with laplace_pressure={laplace_pressure:g} at gap={gap:g} "
            f"(contact angle {contact_angle:g} deg)"
        )
    if want:
        return max(cands, key=lambda s: s.neck_radius)
    return max(cands, key=lambda s: s.neck_radius)

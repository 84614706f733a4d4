r"""Sharp-interface shape measures of a relaxed diffuse field: contact lines, wetted areas, forces.

The diffuse areas of :mod:`phasefield.analysis.measures` are first-order wrong in
the interface width: near a wall the interface lives inside the diffuse wall,
and the wall-density weighting smears the contact line over a few widths.
Away from the walls the phi = 0 surface is a sharp Young-Laplace meniscus
(mean curvature :math:`\Delta p/\sigma`).  The measures here use only that
outer meniscus and continue it to the sphere as a sharp meniscus would go
(``docs/shape.md``: derivation, measured errors, tolerances).

Contact line of sphere s (:func:`contact_lines`)
------------------------------------------------
* Wet caps: phi sampled on the shell :math:`|x - c_s| = R_s + \delta_c`
  (:math:`\delta_c` = CAP_DELTA wall widths; points nearer than
  :math:`\delta_c` to another sphere masked), wet components labelled
  (periodic in azimuth, joined across the poles); each cap gets the pole
  :math:`p` = its mean direction (none for a belt: "unresolved").
* Crossings: at ``n_azimuth`` azimuths :math:`\varphi` about p, the polar angle
  :math:`\alpha_k(\varphi)` where phi first changes from liquid to gas on
  shells :math:`R_s + \delta_k`, sampled every SHELL_STEP wall widths up to
  ``band[1]``, using only points at least :math:`\max(c, \delta_{lo})` from every
  other sphere (c = ``clearance``).
* Band: the shells fitted run from :math:`\delta_{lo}` to the reach
  :math:`\delta_{hi}`, the farthest shell of the unbroken run on which
  MIN_COVERAGE of the rays have a crossing, with
  :math:`\delta_{lo} = \max(\texttt{band[0]}\,w, \tfrac12\delta_{hi})`
  (:func:`_choose_band`; at least MIN_WIDTH wide; ``band[0]`` is lowered to
  MIN_BAND when the meniscus is too short).  Starting at half the reach keeps
  the band clear of the inner region of the diffuse contact line (a few wall
  widths), whose residue biases the fit, and lets the band move out, in wall
  widths, as the grid is refined.  Clearance from the other spheres of at
  least :math:`\delta_{lo}` keeps their inner regions out the same way.
* The sharp line: in the plane of the ray, a Young-Laplace meridian about the
  cap axis, :math:`dr/ds = \cos a,\ dz/ds = \sin a,\ da/ds = \Delta p/\sigma + c - \sin a/r`
  (the conventions of :mod:`phasefield.exact.young_laplace`), is started on the
  sphere at polar angle :math:`\beta` with :math:`a = \beta + \theta_{pl}`, where
  :math:`\tan\theta_{pl} = \tan\theta_Y\cos\gamma` is Young's angle seen in the
  ray's plane, and integrated outward (RK4); :math:`(\beta, c)` are fitted per
  ray (Gauss-Newton) to the crossings :math:`\alpha_k`, the obliquity
  :math:`\tan\gamma = \beta'(\varphi)/\sin\beta` iterated with the line
  (:func:`_fit_cap_young`).  c corrects the axisymmetric form of the azimuthal
  curvature, exact for a bridge between two spheres and wrong on a line far
  from circular (a funicular body's cap).  Rays whose residual exceeds
  RMS_TOLERANCE wall widths are not trusted.
* Apparent angle: the free fit of :math:`(\beta, \theta_{pl})` with c = 0
  (:func:`_fit_cap`); where it is trusted on at least MIN_RAYS_OK of the rays,
  :math:`\tan\theta_{app} = \tan\theta_{pl}/\cos\gamma` in the plane normal to
  the line; elsewhere it is not given.
* Length :math:`L = \oint R\sqrt{\sin^2\beta + \beta'^2}\,d\varphi`, wetted
  area :math:`A = R^2\oint (1 - \cos\beta)\,d\varphi` (periodic trapezoid rule;
  :func:`line_on_sphere`).  Caps must be star-shaped about their pole.

Liquid-gas area
---------------
:func:`sharp_surfaces`: from the lines, the pressure and the volume of each body,
by Minkowski's identity for a surface of constant mean curvature with a
boundary (``docs/shape.md``, "Liquid-gas area").

Forces
------
* :func:`section_forces`: the stress of a sharp-interface equilibrium is
  divergence-free in the fluid, so the force on sphere s is the flux through any
  closed surface around it in the fluid.  The surface used is the boundary of
  the Laguerre (power) cell of s, whose faces are the radical planes with its
  neighbours (for two equal spheres: the mid-plane); a face between spheres of
  different radii is moved to the mid-gap plane, which keeps it clear of both
  diffuse walls (the cells' faces then need not meet exactly where three
  unequal spheres share one liquid body).  With :math:`p_{gas} = 0`,

  .. math:: F_s = \sum_{faces}\Big[-\Delta p\, A_{liquid}\, n
            + \sigma\oint_{\phi=0} t\,dl\Big],

  n out of the cell, t = n projected on the interface tangent plane, normalised.
  Each face gives equal and opposite contributions to its two spheres.
* :func:`contact_line_forces`: pressure on the sharp wetted cap plus tension
  along the sharp contact line at Young's angle,
  :math:`F_s = -\Delta p\int_{cap} n_s\,dA + \sigma\oint m\,dl`,
  :math:`m = -\cos\theta_Y\,e + \sin\theta_Y\,n_s` (e: outward normal
  of the cap in the sphere surface): it checks the line.

With several liquid bodies (``bodies``), each cap and face takes the Laplace
pressure of its own body (:class:`_Pressures`).
:func:`shape_measures` collects everything per sphere (JSON-able) and
:func:`consistency_warnings` gives the warnings of the consistency checks.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from skimage import measure as skmeasure

from .. import kernels
from ..model import liquid_fraction
from ..solvers.constraints import components
from ..symmetry import NO_MIRRORS
from .measures import sample

DEFAULT_BAND = (2.5, 12.0)  # shells for the contact-line fit, in wall widths (lowest, farthest)
CAP_DELTA = 0.5  # wet caps are found on the shell this many wall widths out
MIN_BAND = 1.5  # the lowest shell used when the meniscus is too short for band[0]
SHELL_STEP = 0.25  # spacing of the sampled shells, in wall widths
POLAR_STEP = 0.5  # sampling step along the shells, in grid spacings
DEFAULT_CLEARANCE = 2.0  # crossings nearer than this (wall widths) to another sphere are not used
DEFAULT_SHELLS = 8
MIN_WIDTH = 1.0  # the band spans at least this many wall widths
FAR_FRACTION = 0.5  # the band starts no nearer than this fraction of its reach
MIN_COVERAGE = 0.75  # a shell is used when this fraction of the rays cross the meniscus on it
#: a cap is measured only when its line fit is trusted on at least this fraction of its rays (the others are
#: filled in from their neighbours), and its apparent angle only when the free fit is: on a line far from
#: circular (the cap of a funicular body) that fit meets about a third of the rays, and filled in it read 30 deg
#: for a prescribed 20
MIN_RAYS_OK = 0.5
DEFAULT_AZIMUTHS = 32
RMS_TOLERANCE = 0.05  # rays whose fit misses the crossings by more (in wall widths) are dropped


@dataclass
class ContactLine:
    """One closed contact line on sphere ``sphere`` (arrays over the rays, angles in radians).

    ``points`` are the sharp contact points; ``beta`` their polar angle about
    ``pole``; ``theta`` the apparent angle (normal section; NaN where it is not
    measured), ``theta_plane`` the angle in the ray's plane of the line's fit;
    ``ok`` marks the rays whose line fit is trusted (``beta`` of the others is
    interpolated); ``rms`` is the fit residual in units of the wall width.
    """

    sphere: int
    pole: np.ndarray
    azimuth: np.ndarray
    beta: np.ndarray
    theta: np.ndarray
    theta_plane: np.ndarray
    ok: np.ndarray
    rms: np.ndarray
    points: np.ndarray
    dl: np.ndarray  # line element at each point
    length: float
    area: float  # of the cap it encloses
    vector_area: np.ndarray  # int_cap n_s dA
    tension: np.ndarray  # oint m dl (times sigma: the tension force)
    normal_moment: np.ndarray | None = None  # int_cap n_s n_s^T dA (the hydrostatic pressure's share)
    band: tuple = (0.0, 0.0)  # shells used, in wall widths
    n_shells: int = 0
    laplace_pressure: float = (
        0.0  # of the liquid body the line bounds (in the fit and the force; with gravity, at the sphere's centre)
    )
    #: how ``beta`` was fitted: "young" (the meniscus continued at Young's angle, a curvature correction per
    #: ray) or "axisymmetric" (beta and the angle fitted, the azimuthal curvature about the pole)
    model: str = "young"
    #: the angle along the line that its tension force and the sharp surface identity use (radians)
    tension_angle: np.ndarray | None = None


# --------------------------------------------------------------------------- #
# helpers                                                                      #
# --------------------------------------------------------------------------- #
def _frame(p):
    """Two unit vectors completing p to a right-handed orthonormal frame."""
    p = np.asarray(p, float)
    a = np.array([1.0, 0.0, 0.0]) if abs(p[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = np.cross(p, a)
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(p, e1)


def full_box(grid, mirrors=NO_MIRRORS):
    """(lo, hi) of the full scene's box (the reduced box unfolded at the mirror planes; a grid that
    samples itself, :class:`phasefield.axisymmetric.RevolvedView`, spans the full scene already)."""
    lo = np.asarray(grid.origin, float).copy()
    hi = lo + np.array(grid.shape) * grid.spacing
    if hasattr(grid, "sample_points"):
        return lo, hi
    for a in mirrors.axes:
        lo[a] = 2 * mirrors.planes[a] - hi[a]
    return lo, hi


def _gradient(grid, phi, points, mirrors):
    """Central-difference gradient of the interpolated phi at ``points`` (..., 3)."""
    step = 0.5 * grid.spacing
    out = np.empty(np.shape(points))
    for i in range(3):
        e = np.zeros(3)
        e[i] = step
        out[..., i] = (sample(grid, phi, points + e, mirrors) - sample(grid, phi, points - e, mirrors)) / (2 * step)
    return out


def _neighbours(scene, s, reach):
    """The other solids (spheres, then walls: solid n + k is wall k) within ``reach`` of sphere s."""
    c, r = scene.centers, scene.radii
    d = np.linalg.norm(c - c[s], axis=1) - r - r[s]
    near = [j for j in range(len(r)) if j != s and d[j] < reach]
    walls = getattr(scene, "walls", ())
    return near + [len(r) + k for k, w in enumerate(walls) if float(w.distance(c[s])) - r[s] < reach]


def _solid_distance(scene, j, points):
    """The signed distance of ``points`` to solid j (a sphere, or wall j - n)."""
    n = len(scene.spheres)
    if j >= n:
        return scene.walls[j - n].distance(points)
    return np.linalg.norm(points - scene.centers[j], axis=-1) - scene.radii[j]


def _clear_of(scene, others, points, delta):
    """True where ``points`` are more than ``delta`` outside every solid in ``others``."""
    ok = np.ones(np.shape(points)[:-1], bool)
    for j in others:
        ok &= _solid_distance(scene, j, points) > delta
    return ok


def _representatives(n, mirrors):
    """For every sphere, (t, R): a sphere t <= s it is the mirror image of and the reflection."""
    rep = [(s, np.eye(3)) for s in range(n)]
    for r, perm in mirrors.images(n) if mirrors.axes else []:
        for s in range(n):
            t = perm[s]
            if t < rep[s][0]:
                rep[s] = (t, r)
    return rep


# --------------------------------------------------------------------------- #
# wet caps                                                                     #
# --------------------------------------------------------------------------- #
def wet_caps(scene, grid, phi, s, mirrors=NO_MIRRORS, delta=None, n_polar=90):
    """Wet components (phi > 0) on the shell R_s + delta of sphere s (default
    CAP_DELTA wall widths: close to the wall, so that a meniscus too short for
    the fitting band is still seen), ignoring points within delta of another
    sphere: a list of (pole, angular extent about the pole, fully wet?); the pole
    is None for a fully wet sphere and for a wet region with no mean direction
    (a belt), which is not star-shaped about any pole."""
    w = grid.wall_width
    delta = CAP_DELTA * w if delta is None else delta
    c, R = scene.centers[s], scene.radii[s]
    n_az = 2 * n_polar
    pol = (np.arange(n_polar) + 0.5) * np.pi / n_polar
    az = (np.arange(n_az) + 0.5) * 2 * np.pi / n_az
    P, A = np.meshgrid(pol, az, indexing="ij")
    dirs = np.stack([np.sin(P) * np.cos(A), np.sin(P) * np.sin(A), np.cos(P)], axis=-1)
    pts = c + (R + delta) * dirs
    valid = _clear_of(scene, _neighbours(scene, s, 2 * R + delta), pts, delta)
    ph = sample(grid, phi, pts, mirrors)
    wet = valid & (ph > 0)
    if not wet.any():
        return []
    labels, n = kernels.label(wet)
    pairs = [(labels[i, 0], labels[i, -1]) for i in range(n_polar) if wet[i, 0] and wet[i, -1]]
    for row in (0, n_polar - 1):
        ls = np.unique(labels[row][wet[row]])
        pairs += [(ls[0], l_) for l_ in ls[1:]]
    labels = components(n + 1, [(int(a), int(b)) for a, b in pairs])[labels]  # 0 stays 0: it has no pairs
    if not (valid & ~wet).any():
        return [(None, np.pi, True)]
    caps = []
    weight = np.sin(P) * (2 * np.pi / n_az) * (np.pi / n_polar)
    for lab in np.unique(labels[wet]):
        m = labels == lab
        if weight[m].sum() * R * R < (2 * w) ** 2:
            continue  # a speck, not a cap
        v = (dirs[m] * weight[m, None]).sum(axis=0)
        if np.linalg.norm(v) < 0.2 * weight[m].sum():
            caps.append((None, np.pi, False))  # a belt or a ring: no pole to see it from
            continue
        p = v / np.linalg.norm(v)
        extent = float(np.max(np.arccos(np.clip(dirs[m] @ p, -1, 1))))
        caps.append((p, extent, False))
    return caps


# --------------------------------------------------------------------------- #
# the sharp meniscus continued from the sphere                                 #
# --------------------------------------------------------------------------- #
def _meridian_crossings(beta, theta, curvature, R, radii, ds, max_steps):
    r"""Polar angle at which the Young-Laplace meridian started on the sphere at
    (beta, a = beta + theta) and integrated outward crosses each shell radius.

    Vectorised over rays (arrays ``beta``, ``theta``); returns (n, K), NaN
    where a shell is not reached.  ``curvature`` = dp / sigma, one (kappa_0, kappa_r, kappa_z) per ray
    (n, 3) in the frame of the kernel (a number: uniform).  Compiled:
    :func:`phasefield.kernels.meridian_crossings` (its numpy twin in
    :mod:`phasefield.kernels.reference`).
    """
    beta = np.ascontiguousarray(beta, dtype=float)
    out = np.empty((beta.size, np.size(radii)))
    if np.ndim(curvature) == 0:
        curvature = np.array([[float(curvature), 0.0, 0.0]])
    curvature = np.ascontiguousarray(np.broadcast_to(curvature, (beta.size, 3)), dtype=float)
    return kernels.meridian_crossings(
        beta,
        np.ascontiguousarray(theta, dtype=float),
        curvature,
        float(R),
        np.ascontiguousarray(radii, dtype=float),
        float(ds),
        int(max_steps),
        out,
    )


def _fit_rays(crossings, alpha, radii, beta0, p0, step, clip, tol, iterations):
    """Gauss-Newton fit of (beta, p) per ray to the shell crossings ``alpha`` (n, K; NaN = none), where
    ``crossings(beta, p)`` gives the model's polar angle on each shell (n', K) for stacked rays; the Jacobian
    by forward differences of ``step`` (in beta, in p), each update clipped to ``clip``, stopped when it is
    below ``tol``.  Returns beta, p, rms residual (length units; inf with fewer than 3 crossings)."""
    b, p = beta0.copy(), p0.copy()
    n = b.size
    res = np.zeros_like(alpha)
    ok = np.zeros_like(alpha, bool)
    for _ in range(iterations):
        m = crossings(np.concatenate([b, b + step[0], b]), np.concatenate([p, p, p + step[1]]))
        m0, mb, mp = m[:n], m[n : 2 * n], m[2 * n :]
        res = (m0 - alpha) * radii
        jb = (mb - m0) / step[0] * radii
        jp = (mp - m0) / step[1] * radii
        ok = np.isfinite(res) & np.isfinite(jb) & np.isfinite(jp)
        res = np.where(ok, res, 0.0)
        jb = np.where(ok, jb, 0.0)
        jp = np.where(ok, jp, 0.0)
        a11, a12, a22 = (jb * jb).sum(1), (jb * jp).sum(1), (jp * jp).sum(1)
        g1, g2 = (jb * res).sum(1), (jp * res).sum(1)
        lam = 1e-9 * (a11 + a22) + 1e-30
        a11, a22 = a11 + lam, a22 + lam
        det = a11 * a22 - a12 * a12
        db = np.clip(np.nan_to_num(-(a22 * g1 - a12 * g2) / det), -clip[0], clip[0])
        dp = np.clip(np.nan_to_num(-(a11 * g2 - a12 * g1) / det), -clip[1], clip[1])
        b, p = b + db, p + dp
        if np.all(np.abs(db) < tol[0]) and np.all(np.abs(dp) < tol[1]):
            break
    cnt = ok.sum(1)
    rms = np.sqrt((res**2).sum(1) / np.maximum(cnt, 1))
    rms[cnt < 3] = np.inf
    return b, p, rms


def _fit_meridians(alpha, radii, curvature, R, ds, max_steps, beta0, theta0, iterations=20):
    """Fit of (beta, theta) per ray to the shell crossings ``alpha`` (:func:`_fit_rays`), the curvature
    ``curvature`` (a number, or one per ray (n, 3)).  Returns beta, theta, rms residual (length units)."""
    tiled = curvature if np.ndim(curvature) == 0 else np.concatenate([curvature] * 3)

    def crossings(b, t):
        return _meridian_crossings(b, t, tiled, R, radii, ds, max_steps)

    return _fit_rays(crossings, alpha, radii, beta0, theta0, (1e-6, 1e-6), (0.05, 0.2), (1e-9, 1e-8), iterations)


def _fit_meridians_young(alpha, radii, curvature, R, ds, max_steps, beta0, theta, extra0, iterations=30):
    r"""Fit of (beta, c) per ray to the shell crossings ``alpha`` (n, K) (:func:`_fit_rays`), the angle in each
    ray's plane held at ``theta`` and the meridian's curvature :math:`da/ds = \kappa + c - \sin a / r`
    (``curvature`` kappa per ray, (n, 3)): c takes up what the axisymmetric form of the azimuthal
    curvature misses on a line that is not circular.

    Returns beta, c, rms residual (length units)."""
    t3 = np.concatenate([theta] * 3)
    curv = np.concatenate([curvature] * 3)

    def crossings(b, c):
        shifted = curv.copy()
        shifted[:, 0] += c
        return _meridian_crossings(b, t3, shifted, R, radii, ds, max_steps)

    return _fit_rays(crossings, alpha, radii, beta0, extra0, (1e-6, 1e-4), (0.05, 2.0), (1e-9, 1e-6), iterations)


# --------------------------------------------------------------------------- #
# contact lines                                                                #
# --------------------------------------------------------------------------- #
def _periodic_fill(x, ok):
    """Fill x where not ok by periodic linear interpolation over the index."""
    if ok.all() or not ok.any():
        return x.copy()
    n = x.size
    i = np.arange(n)
    good = i[ok]
    return np.interp(i, np.concatenate([good - n, good, good + n]), np.tile(x[ok], 3))


class _ShellSamples:
    """phi sampled along ``ray`` x polar angle on shells R_s + deltas[k] about ``pole``, and
    the distance of each sample to the nearest other sphere."""

    def __init__(self, scene, grid, phi, mirrors, s, pole, ray, extent, deltas):
        c, R = scene.centers[s], scene.radii[s]
        a_max = min(np.pi, extent + 0.3 + 3 * deltas[-1] / R)
        self.dal = POLAR_STEP * grid.spacing / R
        self.al = np.arange(0.0, a_max + self.dal, self.dal)
        dirs = np.cos(self.al)[None, :, None] * pole + np.sin(self.al)[None, :, None] * ray[:, None, :]
        pts = c + (R + deltas)[:, None, None, None] * dirs[None]  # (K, n_az, n_al, 3)
        self.ph = sample(grid, phi, pts, mirrors)
        self.dist = np.full(self.ph.shape, np.inf)
        for j in _neighbours(scene, s, 2 * R + deltas[-1]):
            self.dist = np.minimum(self.dist, _solid_distance(scene, j, pts))

    def crossings(self, clearance):
        """alpha (n_az, K): the polar angle at which phi first changes from liquid to gas
        along each ray on each shell, among samples at least ``clearance`` from every other
        sphere (linear interpolation); NaN where there is none."""
        ph, valid = self.ph, self.dist > clearance
        cross = valid[..., :-1] & valid[..., 1:] & (ph[..., :-1] > 0) & (ph[..., 1:] <= 0)
        has = cross.any(axis=-1)
        k = np.argmax(cross, axis=-1)
        p0 = np.take_along_axis(ph, k[..., None], -1)[..., 0]
        p1 = np.take_along_axis(ph, k[..., None] + 1, -1)[..., 0]
        return np.where(has, self.al[k] + self.dal * p0 / np.where(has, p0 - p1, 1.0), np.nan).T


def _reach(good, first):
    """Last index of the run of True in ``good`` that starts at ``first`` (None if good[first] is False)."""
    if first >= len(good) or not good[first]:
        return None
    last = first
    while last + 1 < len(good) and good[last + 1]:
        last += 1
    return last


def _choose_band(samples, dense, lo, lo_min, clearance, min_width):
    r"""The shells to fit (module docstring, *Band*).

    For a start :math:`\delta_{lo}` the usable crossings are those at least
    :math:`\max(c, \delta_{lo})` from every other sphere, and the reach is the
    farthest shell of the unbroken run, from :math:`\delta_{lo}` out, on which
    MIN_COVERAGE of the rays have one; then :math:`\delta_{lo} \leftarrow
    \max(lo, f\,\delta_{reach})` (f = FAR_FRACTION), keeping the band at least
    ``min_width`` wide, until it no longer moves.  Where no band of that width
    exists from ``lo``, ``lo`` is lowered in shell steps down to ``lo_min``.
    Returns (alpha (n_az, K_dense), first, last) or None.
    """
    tol = 1e-9 * (dense[-1] - dense[0] + 1.0)
    step = dense[1] - dense[0] if len(dense) > 1 else 1.0
    while lo >= lo_min - tol:
        best = None
        d_lo = lo
        seen = set()
        for _ in range(16):
            seen.add(round(d_lo / step))
            alpha = samples.crossings(max(clearance, d_lo))
            good = np.isfinite(alpha).mean(axis=0) >= MIN_COVERAGE
            first = int(np.searchsorted(dense, d_lo - tol))
            last = _reach(good, first)
            if last is None or dense[last] - dense[first] < min_width - tol:
                break
            best = (alpha, first, last)
            target = min(max(lo, FAR_FRACTION * dense[last]), dense[last] - min_width)
            d_new = dense[int(np.searchsorted(dense, target - tol))]
            if round(d_new / step) in seen:
                break
            d_lo = d_new
        if best is not None:
            return best
        lo -= step
    return None


def _fit_cap(alpha, deltas, curvature, R, w):
    """Fit (beta, theta_plane) per ray to the crossings ``alpha`` (n_az, K) on shells R + deltas."""
    n_azimuth = alpha.shape[0]
    beta0, theta0 = _initial_lines(alpha, deltas, R)
    fit = np.isfinite(beta0)
    beta = np.full(n_azimuth, np.nan)
    theta_pl = np.full(n_azimuth, np.nan)
    rms = np.full(n_azimuth, np.inf)
    if fit.any():
        ds = max(w / 8, deltas[-1] / 48)
        max_steps = int(40 * deltas[-1] / ds) + 100
        kappa = curvature if np.ndim(curvature) == 0 else curvature[fit]
        b, t, r_ = _fit_meridians(alpha[fit], R + deltas, kappa, R, ds, max_steps, beta0[fit], theta0[fit])
        beta[fit], theta_pl[fit], rms[fit] = b, t, r_ / w
    return beta, theta_pl, rms, _trusted(beta, theta_pl, rms)


def _initial_lines(alpha, deltas, R):
    """beta and the angle in each ray's plane of the straight line through the two lowest crossings of each
    ray with at least three (NaN elsewhere): the start of the fits."""
    n_azimuth = alpha.shape[0]
    beta0 = np.full(n_azimuth, np.nan)
    theta0 = np.full(n_azimuth, np.nan)
    for i in range(n_azimuth):
        kk = np.nonzero(np.isfinite(alpha[i]))[0]
        if len(kk) < 3:
            continue
        k0, k1 = kk[0], kk[1]
        slope = (alpha[i, k1] - alpha[i, k0]) * R / (deltas[k1] - deltas[k0])
        beta0[i] = alpha[i, k0] - slope * deltas[k0] / R
        theta0[i] = math.atan2(1.0, -slope)
    return beta0, theta0


def _trusted(beta, theta_pl, rms):
    """The rays whose fit is trusted: a residual below RMS_TOLERANCE wall widths and a line on the sphere."""
    return (
        np.isfinite(beta)
        & (rms < RMS_TOLERANCE)
        & (beta > 0)
        & (beta < np.pi)
        & (theta_pl > -0.5)
        & (theta_pl < np.pi + 0.5)
    )


def _obliquity(beta):
    r""":math:`\cos\gamma` of each ray's plane to the contact line, :math:`\tan\gamma = \beta'(\varphi)/\sin\beta`
    (central differences over the periodic azimuth), and :math:`\beta'`."""
    dphi = 2 * np.pi / beta.size
    dbeta = (np.roll(beta, -1) - np.roll(beta, 1)) / (2 * dphi)
    return 1.0 / np.sqrt(1.0 + (dbeta / np.sin(beta)) ** 2), dbeta


def _fit_cap_young(alpha, deltas, curvature, R, w, theta_young, outer=8):
    r"""Fit the sharp contact line of a cap: per ray (beta, c) of :func:`_fit_meridians_young`, the angle in
    the ray's plane that of Young's angle in the plane normal to the line,
    :math:`\tan\theta_{pl} = \tan\theta_Y\cos\gamma` (:func:`_obliquity`), iterated with the line (for a
    circular line gamma = 0 and c fits to the noise; on a line far from circular c takes up what the
    axisymmetric form of the azimuthal curvature misses).

    ``curvature`` is dp / sigma per ray (n, 3) or a number.  Returns beta, theta_pl, rms (wall widths), ok."""
    n_azimuth = alpha.shape[0]
    if np.ndim(curvature) == 0:
        curvature = np.column_stack([np.full(n_azimuth, float(curvature)), np.zeros(n_azimuth), np.zeros(n_azimuth)])
    beta0, _ = _initial_lines(alpha, deltas, R)
    fit = np.isfinite(beta0)
    beta = np.full(n_azimuth, np.nan)
    theta_pl = np.full(n_azimuth, np.nan)
    rms = np.full(n_azimuth, np.inf)
    ok = np.zeros(n_azimuth, bool)
    if fit.sum() < 3:
        return beta, theta_pl, rms, ok
    ds = max(w / 8, deltas[-1] / 48)
    max_steps = int(40 * deltas[-1] / ds) + 100
    b, c = beta0[fit], np.zeros(fit.sum())
    t_full = np.full(n_azimuth, float(theta_young))
    for _ in range(outer):
        b_old = b
        b, c, r_ = _fit_meridians_young(alpha[fit], R + deltas, curvature[fit], R, ds, max_steps, b, t_full[fit], c)
        beta[fit], rms[fit] = b, r_ / w
        ok = _trusted(beta, t_full, rms)
        if ok.sum() < 3:
            break
        cos_g, _ = _obliquity(_periodic_fill(beta, ok))
        t_full = np.arctan2(np.sin(theta_young) * cos_g, np.cos(theta_young))
        if np.max(np.abs(b - b_old)) < 1e-7:
            break
    theta_pl = t_full
    return beta, theta_pl, rms, _trusted(beta, theta_pl, rms)


def _cap_line(
    scene,
    grid,
    phi,
    mirrors,
    s,
    pole,
    extent,
    curvature,
    band,
    n_shells,
    n_azimuth,
    clearance,
    sigma,
    gradient=None,
    model_choice="young",
):
    """The :class:`ContactLine` of the cap of sphere s about ``pole`` (module docstring), None when
    no band can be fitted or the fit is trusted on fewer than MIN_RAYS_OK of the rays.  ``curvature`` = dp / sigma
    at the sphere's centre, and ``gradient`` (with gravity) its gradient, rho g / sigma: each ray's meniscus then
    has the hydrostatic curvature of its own plane."""
    w = grid.wall_width
    R = scene.radii[s]
    e1, e2 = _frame(pole)
    phis = 2 * np.pi * np.arange(n_azimuth) / n_azimuth
    ray = np.cos(phis)[:, None] * e1 + np.sin(phis)[:, None] * e2  # (n_az, 3)
    centre_pressure = float(curvature * sigma)
    if gradient is not None:
        # the kernel's frame: the sphere's centre at the origin, the pole along -z, r along the ray
        curvature = np.column_stack(
            [np.full(n_azimuth, curvature), ray @ gradient, np.full(n_azimuth, -float(gradient @ pole))]
        )
    # dense shells every SHELL_STEP wall widths from MIN_BAND to band[1]
    b_min = min(MIN_BAND, band[0])
    dense = np.arange(b_min, band[1] + 1e-9, SHELL_STEP) * w
    samples = _ShellSamples(scene, grid, phi, mirrors, s, pole, ray, extent, dense)
    chosen = _choose_band(samples, dense, band[0] * w, b_min * w, clearance * w, MIN_WIDTH * w)
    if chosen is None:
        return None
    alpha, first, last = chosen
    idx = np.unique(np.round(np.linspace(first, last, min(n_shells, last - first + 1))).astype(int))
    deltas = dense[idx]
    young = math.radians(float(scene.spheres[s].contact_angle))
    # the apparent angle: the free fit of (beta, theta) with the axisymmetric curvature, trusted where it meets
    # the crossings (all rays of a two-sphere bridge; a minority on a line far from circular)
    beta_ax, theta_pl_ax, rms_ax, ok_ax = _fit_cap(alpha[:, idx], deltas, curvature, R, w)
    angle_measured = ok_ax.mean() >= MIN_RAYS_OK
    if model_choice == "axisymmetric":
        beta, theta_pl, rms, ok = beta_ax, theta_pl_ax, rms_ax, ok_ax
    else:
        # the sharp line: the meniscus continued at Young's angle, its curvature corrected per ray
        beta, theta_pl, rms, ok = _fit_cap_young(alpha[:, idx], deltas, curvature, R, w, young)
    if ok.mean() < MIN_RAYS_OK:
        return None
    beta = _periodic_fill(beta, ok)
    cos_g, _ = _obliquity(beta)  # of each ray's plane to the contact line
    if model_choice == "axisymmetric":
        theta = np.arctan2(np.sin(theta_pl), np.cos(theta_pl) * cos_g)
        theta[~ok] = np.nan
        tension_angle = np.where(
            ok, theta, np.interp(np.arange(n_azimuth), np.nonzero(ok)[0], theta[ok], period=n_azimuth)
        )
    else:
        theta = np.full(n_azimuth, np.nan)
        if angle_measured:
            cos_ax, _ = _obliquity(_periodic_fill(beta_ax, ok_ax))
            theta = np.where(ok_ax, np.arctan2(np.sin(theta_pl_ax), np.cos(theta_pl_ax) * cos_ax), np.nan)
        tension_angle = np.full(n_azimuth, young)
    return line_on_sphere(
        scene,
        s,
        pole,
        beta,
        tension_angle,
        theta=theta,
        theta_plane=theta_pl,
        ok=ok,
        rms=rms,
        band=(float(deltas[0] / w), float(deltas[-1] / w)),
        n_shells=len(deltas),
        laplace_pressure=centre_pressure,
        model="axisymmetric" if model_choice == "axisymmetric" else "young",
    )


def line_on_sphere(scene, s, pole, beta, tension_angle, **fields) -> ContactLine:
    r"""The :class:`ContactLine` on sphere s at polar angles ``beta`` about ``pole`` (one per azimuth
    :math:`\varphi_k = 2\pi k/n` of the frame :func:`_frame` gives ``pole``), its tension at the angles
    ``tension_angle`` (radians, through the liquid): the points, line elements
    :math:`R\sqrt{\sin^2\beta + \beta'^2}\,d\varphi`, length, cap area :math:`R^2\oint(1 - \cos\beta)\,d\varphi`,
    vector area :math:`\int_{cap} n\,dA`, normal moment :math:`\int_{cap} n n^T dA` and tension
    :math:`\oint m\,dl` (periodic trapezoid rule; each ray's cap integrated exactly in the polar angle).
    ``fields`` fill the fit's own entries (``theta``, ``ok``, ``rms``, ``band``, ...)."""
    c, R = scene.centers[s], scene.radii[s]
    beta = np.asarray(beta, float)
    n_azimuth = beta.size
    e1, e2 = _frame(pole)
    phis = 2 * np.pi * np.arange(n_azimuth) / n_azimuth
    ray = np.cos(phis)[:, None] * e1 + np.sin(phis)[:, None] * e2
    tension_angle = np.broadcast_to(np.asarray(tension_angle, float), beta.shape)
    dphi = 2 * np.pi / n_azimuth
    _, dbeta = _obliquity(beta)
    nrm = np.cos(beta)[:, None] * pole + np.sin(beta)[:, None] * ray  # sphere normals
    pts_line = c + R * nrm
    dl = R * np.sqrt(np.sin(beta) ** 2 + dbeta**2) * dphi  # |dx/dphi| dphi
    vec_area = (
        R
        * R
        * dphi
        * (np.sum(0.5 * np.sin(beta) ** 2) * pole + ((0.5 * beta - 0.25 * np.sin(2 * beta))[:, None] * ray).sum(axis=0))
    )
    # int_cap n n^T dA, n = cos b pole + sin b ray, dA = R^2 sin b db dphi, each ray's cap integrated in b
    cb = np.cos(beta)
    pp, rr, pr = (1 - cb**3) / 3, 2.0 / 3.0 - cb + cb**3 / 3, np.sin(beta) ** 3 / 3
    moment = (
        np.sum(pp) * np.outer(pole, pole)
        + np.einsum("k,ki,kj->ij", rr, ray, ray)
        + np.einsum("k,i,kj->ij", pr, pole, ray)
        + np.einsum("k,ki,j->ij", pr, ray, pole)
    ) * (R * R * dphi)
    tangent = np.roll(pts_line, -1, axis=0) - np.roll(pts_line, 1, axis=0)
    e = np.cross(tangent, nrm)
    u_beta = np.cos(beta)[:, None] * ray - np.sin(beta)[:, None] * pole
    e *= np.sign(np.sum(e * u_beta, axis=1))[:, None]
    e /= np.linalg.norm(e, axis=1, keepdims=True)
    m = -np.cos(tension_angle)[:, None] * e + np.sin(tension_angle)[:, None] * nrm
    defaults = {
        "theta": np.full(n_azimuth, np.nan),
        "theta_plane": np.full(n_azimuth, np.nan),
        "ok": np.ones(n_azimuth, bool),
        "rms": np.zeros(n_azimuth),
    }
    return ContactLine(
        sphere=s,
        pole=np.asarray(pole, float),
        azimuth=phis,
        beta=beta,
        points=pts_line,
        dl=dl,
        length=float(dl.sum()),
        area=float(R * R * np.sum(1 - np.cos(beta)) * dphi),
        vector_area=vec_area,
        tension=(m * dl[:, None]).sum(axis=0),
        normal_moment=moment,
        tension_angle=np.array(tension_angle),
        **{**defaults, **fields},
    )


class _Pressures:
    """The Laplace pressure of the liquid at a cap or a face: that of the body
    wetting the sphere(s) (``bodies``: dicts with ``spheres`` and
    ``laplace_pressure``), ``default`` where no body says."""

    def __init__(self, scene, default, bodies=None):
        self.scene, self.default = scene, float(default)
        self.bodies = [b for b in (bodies or []) if b.get("laplace_pressure") is not None]

    def cap(self, s, pole):
        """Pressure of the body holding the cap of sphere s facing ``pole``: among the
        bodies wetting s, the one with a partner sphere nearest that direction."""
        k = self.cap_body(s, pole)
        return self.default if k is None else float(self.bodies[k]["laplace_pressure"])

    def cap_body(self, s, pole):
        """Index in ``bodies`` of the body holding the cap of sphere s facing ``pole`` (as :meth:`cap`), or
        None where no body says."""
        cand = [k for k, b in enumerate(self.bodies) if s in b["spheres"]]
        if not cand:
            return None
        c = self.scene.centers
        walls = getattr(self.scene, "walls", ())

        def alignment(k):
            others = [t for t in self.bodies[k]["spheres"] if t != s]
            # a wall partner lies along its normal, reversed, from the sphere
            towards = [-np.asarray(walls[w].normal, float) for w in self.bodies[k].get("walls", ())]
            if not others and not towards:
                return -2.0
            return max(
                [float(pole @ (c[t] - c[s])) / float(np.linalg.norm(c[t] - c[s])) for t in others]
                + [float(pole @ u) for u in towards]
            )

        return max(cand, key=alignment)

    def face(self, i, j):
        """Pressure of the body bridging spheres i and j (or sphere i and wall j - n, n spheres)."""
        n = len(self.scene.spheres)
        for b in self.bodies:
            held = b["spheres"] + [n + k for k in b.get("walls", ())]
            if i in held and j in held:
                return float(b["laplace_pressure"])
        return self.default


def contact_lines(
    scene,
    grid,
    phi,
    mirrors=NO_MIRRORS,
    laplace_pressure=0.0,
    surface_tension=None,
    *,
    spheres=None,
    band=DEFAULT_BAND,
    n_shells=DEFAULT_SHELLS,
    n_azimuth=DEFAULT_AZIMUTHS,
    clearance=DEFAULT_CLEARANCE,
    bodies=None,
    model="young",
):
    """The sharp contact lines of each sphere (module docstring).

    Returns a list over ``spheres`` (default: all): for each sphere a list with
    one :class:`ContactLine` per wet cap (None for a cap whose meniscus could
    not be fitted; an empty list for a dry sphere), or the string
    ``"fully wet"``.  ``band`` (lowest start, farthest shell) and ``clearance``
    are in wall widths.  ``bodies`` (optional, as in ``Result.clusters``: each
    with ``spheres`` and ``laplace_pressure``) gives each liquid body its own
    pressure; otherwise every line uses ``laplace_pressure``.  ``model``: how the line is found,
    ``"young"`` (the meniscus continued at Young's angle, the default) or ``"axisymmetric"`` (the angle
    fitted too, about the cap's pole: exact for a two-sphere bridge, the older method).
    """
    if model not in ("young", "axisymmetric"):
        raise ValueError(f"model: expected 'young' or 'axisymmetric', not {model!r}")
    sigma = scene.surface_tension if surface_tension is None else surface_tension
    pressure = _Pressures(scene, laplace_pressure, bodies)
    spheres = range(len(scene.spheres)) if spheres is None else spheres
    gravity = getattr(scene, "gravity", None)
    potential = None if gravity is None else _hydrostatic_potential(gravity)

    gradient = None if gravity is None else gravity.vector / sigma

    def curvature(s, pole):
        """dp / sigma of the cap's body at the sphere's centre (with gravity dp - G(c), G linear)."""
        dp = pressure.cap(s, pole)
        if potential is not None:
            dp -= float(potential(scene.centers[s]))
        return dp / sigma

    out = []
    for s in spheres:
        caps = wet_caps(scene, grid, phi, s, mirrors)
        if any(full for _, _, full in caps):
            out.append("fully wet")
            continue
        out.append(
            [
                None
                if pole is None
                else _cap_line(
                    scene,
                    grid,
                    phi,
                    mirrors,
                    s,
                    pole,
                    extent,
                    curvature(s, pole),
                    band,
                    n_shells,
                    n_azimuth,
                    clearance,
                    sigma,
                    gradient,
                    model,
                )
                for pole, extent, _ in caps
            ]
        )
    return out


def contact_line_forces(scene, lines, surface_tension=None) -> np.ndarray:
    r"""Contact-line force of each entry of ``lines`` (as returned by :func:`contact_lines`):

    .. math:: F_s = -\int_{cap} \Delta p\, n_s\,dA + \sigma \oint m\,dl ,

    summed over the sphere's caps, with the Laplace pressure of each line's
    body (hydrostatic with gravity, :math:`\Delta p(x) = \Delta p_{ref} - G(x)`); zero for a dry sphere,
    NaN for a fully wet one or one with an unfitted cap.
    """
    sigma = scene.surface_tension if surface_tension is None else surface_tension
    gravity = getattr(scene, "gravity", None)
    f = np.zeros((len(lines), 3))
    for s, ls in enumerate(lines):
        if isinstance(ls, str) or any(ln is None for ln in ls):
            f[s] = np.nan
            continue
        for ln in ls:
            f[s] += -ln.laplace_pressure * ln.vector_area + sigma * ln.tension
            if gravity is not None:
                # the line's pressure is that at the sphere's centre c; on the cap x = c + R n, so the
                # hydrostatic pressure is dp_c + R rho g.n and adds -R (int n n^T dA) rho g
                f[s] -= scene.radii[ln.sphere] * (ln.normal_moment @ gravity.vector)
    return f


# --------------------------------------------------------------------------- #
# section forces through the Laguerre cells                                    #
# --------------------------------------------------------------------------- #
def _wall_cuts(scene):
    """For every wall k, (k, h_k): the plane d_k = h_k that closes the spheres' cells on the wall's side, at half
    the smallest sphere-wall gap (so that it cuts no sphere and lies midway where a sphere is nearest)."""
    walls = getattr(scene, "walls", ())
    return [
        (k, 0.5 * max(min(float(w.distance(sp.center)) - float(sp.radius) for sp in scene.spheres), 0.0))
        for k, w in enumerate(walls)
    ]


def _face_contribution(scene, grid, phi, mirrors, i, j, dp, sigma, box, resolution, potential=None):
    """-int dp n dA + sigma oint t dl on the face of the power cells of i and j (n from i to j); with
    ``potential`` (G(x) of gravity, a function of points) the pressure is dp - G(x) across the face.  With
    walls the face stops at each wall's cut (:func:`_wall_cuts`)."""
    c, r = scene.centers, scene.radii
    dvec = c[j] - c[i]
    dist = float(np.linalg.norm(dvec))
    n = dvec / dist
    if np.isclose(r[i], r[j], rtol=1e-9):
        t0 = 0.5 * dist  # the radical plane
    else:
        # Mid-gap plane.  The radical plane of very unequal spheres runs within a few interface widths
        # of the larger sphere's surface (1:10, gap 0.05: 0.004 from it), where the meniscus is hidden
        # by the diffuse wall; the section theorem holds on any plane, so cut the bridge mid-gap.
        t0 = 0.5 * (dist + r[i] - r[j])
    others = [k for k in range(len(r)) if k not in (i, j)]
    cuts = _wall_cuts(scene)

    def face(pts):
        pw_i = np.sum((pts - c[i]) ** 2, axis=-1) - r[i] ** 2
        inside = np.ones(pts.shape[:2], bool)
        for k in others:
            inside &= pw_i <= np.sum((pts - c[k]) ** 2, axis=-1) - r[k] ** 2
        for k, cut in cuts:
            inside &= scene.walls[k].distance(pts) >= cut
        return inside, pw_i >= 0

    return _section(scene, grid, phi, mirrors, c[i] + t0 * n, n, face, dp, sigma, box, resolution, potential)


def _wall_face_contribution(scene, grid, phi, mirrors, i, k, dp, sigma, box, resolution, potential=None):
    """The face of sphere i's cell on wall k's cut (:func:`_wall_cuts`), as :func:`_face_contribution` (n from
    the sphere into the wall): the part of the cut plane where sphere i has the least power."""
    c, r = scene.centers, scene.radii
    wall = scene.walls[k]
    cuts = dict(_wall_cuts(scene))
    normal = np.asarray(wall.normal, float)
    o = c[i] - (float(wall.distance(c[i])) - cuts[k]) * normal
    others = [t for t in range(len(r)) if t != i]

    def face(pts):
        pw_i = np.sum((pts - c[i]) ** 2, axis=-1) - r[i] ** 2
        inside = np.ones(pts.shape[:2], bool)
        for t in others:
            inside &= pw_i <= np.sum((pts - c[t]) ** 2, axis=-1) - r[t] ** 2
        for q, cut in cuts.items():
            if q != k:
                inside &= scene.walls[q].distance(pts) >= cut
        return inside, pw_i >= 0

    return _section(scene, grid, phi, mirrors, o, -normal, face, dp, sigma, box, resolution, potential)


def _section(scene, grid, phi, mirrors, o, n, face_of, dp, sigma, box, resolution, potential=None):
    """-int (dp - G) n dA + sigma oint t dl over the part of the plane through ``o`` normal to ``n`` where
    ``face_of(points)`` says (it returns (on the face, in the fluid)): the pressure's push on the face and the
    pull of the liquid-gas curves crossing it."""
    e1, e2 = _frame(n)
    lo, hi = box
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]) - o
    if np.all(corners @ n > 0) or np.all(corners @ n < 0):
        return np.zeros(3)
    h = grid.spacing

    def plane(u0, u1, v0, v1, step):
        u = np.arange(u0 + 0.5 * step, u1, step)
        v = np.arange(v0 + 0.5 * step, v1, step)
        pts = o + u[:, None, None] * e1 + v[None, :, None] * e2
        return (u, v, pts, *face_of(pts))

    uu, vv = corners @ e1, corners @ e2
    step = 2 * h
    u, v, pts, face, fluid = plane(uu.min(), uu.max(), vv.min(), vv.max(), step)
    ph = sample(grid, phi, pts, mirrors)
    wet = face & fluid & (ph > -0.9)
    if not wet.any() or np.max(ph[face & fluid]) <= 0:
        return np.zeros(3)
    iu, iv = np.nonzero(wet)
    pad = 2 * step + 3 * grid.interface_width
    step = resolution * h
    u, v, pts, face, fluid = plane(u[iu.min()] - pad, u[iu.max()] + pad, v[iv.min()] - pad, v[iv.max()] + pad, step)
    ph = sample(grid, phi, pts, mirrors)
    gu, gv = np.gradient(ph, step)
    frac = np.clip(0.5 + ph / np.maximum(np.hypot(gu, gv) * step, 1e-300), 0.0, 1.0)
    area = float(np.sum(frac[face & fluid])) * step * step
    # with gravity, -int (dp - G) n dA = -dp A n + (int G dA) n
    lifted = 0.0 if potential is None else float(np.sum((frac * potential(pts))[face & fluid])) * step * step
    # the liquid-gas curves, away from the solids (where only solid-liquid boundaries are)
    n_solids = len(scene.spheres) + len(getattr(scene, "walls", ()))
    away = face & _clear_of(scene, range(n_solids), pts, grid.wall_width)
    tvec = np.zeros(3)
    for cnt in skmeasure.find_contours(ph, 0.0, mask=away):
        p = (
            o
            + np.interp(cnt[:, 0], np.arange(len(u)), u)[:, None] * e1
            + np.interp(cnt[:, 1], np.arange(len(v)), v)[:, None] * e2
        )
        seg = np.diff(p, axis=0)
        dl = np.linalg.norm(seg, axis=1)
        mid = 0.5 * (p[1:] + p[:-1])
        g = _gradient(grid, phi, mid, mirrors)
        nu = g / np.maximum(np.linalg.norm(g, axis=1, keepdims=True), 1e-300)
        t = n - (nu @ n)[:, None] * nu
        t /= np.maximum(np.linalg.norm(t, axis=1, keepdims=True), 1e-300)
        tvec += (t * dl[:, None]).sum(axis=0)
    return (lifted - dp * area) * n + sigma * tvec


def _hydrostatic_potential(gravity):
    """G(x) = rho g.(x_ref - x) of points (..., 3)."""
    w, ref = gravity.vector, np.asarray(gravity.reference_point, float)
    return lambda pts: (ref - pts) @ w


def cell_liquid_volumes(scene, grid, phi, mirrors=NO_MIRRORS) -> np.ndarray:
    r"""The liquid volume in each sphere's power (Laguerre) cell of the full scene, shape (n_spheres,):
    the cells' volumes :math:`\psi h(\phi)\,dV` assigned to the sphere of least power distance
    :math:`|x - c_s|^2 - R_s^2`, the mirror images of a reduced box included.  On an (r, z) field
    (``grid`` a :class:`~phasefield.axisymmetric.RevolvedView`) each ring of the (r, z) grid is one cell.
    (Between spheres of unequal radii :func:`section_forces` cuts mid-gap, not on the radical plane: the
    liquid between the two planes is then counted in the other sphere's cell.  The liquid beyond a wall's cut,
    :func:`_wall_cuts`, is in no sphere's cell.)"""
    c, r = scene.centers, scene.radii
    n = len(r)
    out = np.zeros(n)
    rz = getattr(grid, "grid", None)
    if rz is not None and hasattr(grid, "frame"):
        ra, za = rz.axes()
        vol = np.where(rz.active.astype(bool), rz.cell_volume * rz.psi * liquid_fraction(phi), 0.0)
        pts = grid.frame.to_scene(np.broadcast_to(ra[:, None], vol.shape), np.broadcast_to(za[None, :], vol.shape))
        images = [(np.eye(3), list(range(n)))]
    else:
        vol = np.where(grid.active.astype(bool), grid.spacing**3 * grid.psi * liquid_fraction(phi), 0.0)
        pts = grid.points()
        images = mirrors.images(n)
    wet = vol > 0
    pts, vol = pts[wet], vol[wet]
    planes = np.asarray(mirrors.planes, float)
    cuts = _wall_cuts(scene)
    for refl, _ in images:
        flip = np.diag(refl) < 0
        image = np.where(flip, 2.0 * planes - pts, pts)
        power = np.stack([np.sum((image - c[k]) ** 2, axis=-1) - r[k] ** 2 for k in range(n)])
        # the liquid beyond a wall's cut lies outside every sphere's cell (section_forces): it is the wall's
        held = np.ones(len(vol), bool)
        for k, cut in cuts:
            held &= scene.walls[k].distance(image) >= cut
        out += np.bincount(np.argmin(power, axis=0)[held], weights=vol[held], minlength=n)
    return out


def section_forces(
    scene, grid, phi, mirrors=NO_MIRRORS, laplace_pressure=0.0, surface_tension=None, *, resolution=0.5, bodies=None
) -> np.ndarray:
    """Sharp-interface force on every sphere from its Laguerre cell's faces (module docstring).

    ``resolution`` is the sampling step on the faces in grid spacings.
    """
    sigma = scene.surface_tension if surface_tension is None else surface_tension
    nsph = len(scene.spheres)
    box = full_box(grid, mirrors)
    pressure = _Pressures(scene, laplace_pressure, bodies)
    gravity = getattr(scene, "gravity", None)
    potential = None if gravity is None else _hydrostatic_potential(gravity)
    f = np.zeros((nsph, 3))
    for i in range(nsph):
        for j in range(i + 1, nsph):
            cij = _face_contribution(
                scene, grid, phi, mirrors, i, j, pressure.face(i, j), sigma, box, resolution, potential
            )
            f[i] += cij
            f[j] -= cij
        for k in range(len(getattr(scene, "walls", ()))):
            f[i] += _wall_face_contribution(
                scene, grid, phi, mirrors, i, k, pressure.face(i, nsph + k), sigma, box, resolution, potential
            )
    if gravity is not None:
        # the liquid of a sphere's cell is held by the sphere and its faces: its weight is the sphere's too
        f += np.outer(cell_liquid_volumes(scene, grid, phi, mirrors), gravity.vector)
    return f


# --------------------------------------------------------------------------- #
# entry point                                                                  #
# --------------------------------------------------------------------------- #
def sharp_surfaces(scene, lines, reflections, bodies, laplace_pressure, volume, surface_tension=None) -> list:
    r"""Sharp liquid-gas area of each liquid body, from its contact lines.

    For a surface :math:`\Sigma` of constant mean curvature :math:`H = \Delta p/2\sigma`, bounded by contact
    lines on spheres, the surface divergence of the position vector gives (Minkowski's identity with a
    boundary, the caps closing the liquid's volume V by the divergence theorem, and the tension force of each
    cap :math:`F_c = -\Delta p\int_{cap} n_s\,dA + \sigma\oint m\,dl`)

    .. math:: A_{lg} = \frac{\Delta p}{2\sigma}\Big(3V + \sum_c R_c A_c\Big)
              - \sum_c \Big[\frac{(c_c - \bar c)\cdot F_c}{2\sigma} + \frac{R_c}{2}\oint\sin\theta\,dl\Big],

    summed over the body's caps c (sphere centre :math:`c_c`, radius :math:`R_c`, area :math:`A_c`, the angle
    :math:`\theta` of the line's tension), :math:`\bar c` the centroid of the body's spheres (the result does not
    depend on it where the forces balance).  It needs only the lines, the pressure and the volume, so it is
    as accurate as the sharp line (``docs/shape.md``), not first order in the interface width like the
    isosurface's area.  (The sharp surface energy :math:`\sigma(A_{lg} - \sum_c\cos\theta_Y A_c)` is not
    given: at small angles its error is about three times the wetted area's, larger on a trimer than the
    diffuse energy's.)

    ``lines``: per sphere of the full scene, a list of :class:`ContactLine` of its representative (or a
    string), ``reflections`` the matrix taking each representative's vectors to the sphere's; ``bodies``
    as in ``Result.clusters`` (each ``volume``, ``spheres``, ``laplace_pressure``), or None for one body of
    ``volume`` at ``laplace_pressure``.  Returns one dict per body, ``{"liquid_gas_area_sharp": A}``: None
    where a cap of the body is not resolved, a sphere is fully wet, the body wets a wall (no line is measured
    on a wall), or with gravity, whose pressure is not uniform.
    """
    sigma = scene.surface_tension if surface_tension is None else surface_tension
    if bodies is None:
        if volume is None:
            return []
        bodies = [{"spheres": list(range(len(scene.spheres))), "volume": volume, "laplace_pressure": laplace_pressure}]
    out = [{"liquid_gas_area_sharp": None} for _ in bodies]
    if getattr(scene, "gravity", None) is not None:
        return out
    pressure = _Pressures(scene, laplace_pressure, bodies)
    index = {id(b): k for k, b in enumerate(bodies)}
    caps = [[] for _ in bodies]
    broken = set()
    for s, ls in enumerate(lines):
        if isinstance(ls, str):  # fully wet
            broken.update(k for k, b in enumerate(bodies) if s in b["spheres"])
            continue
        for ln in ls:
            if ln is None:
                broken.update(k for k, b in enumerate(bodies) if s in b["spheres"])
                continue
            pole = reflections[s] @ ln.pole
            k = pressure.cap_body(s, pole)
            k = 0 if k is None and len(bodies) == 1 else (None if k is None else index[id(pressure.bodies[k])])
            if k is not None:
                caps[k].append((s, ln))
    c, radii = scene.centers, scene.radii
    for k, b in enumerate(bodies):
        if k in broken or not caps[k] or b.get("volume") is None or b.get("walls"):
            continue  # (on a wall: its flat wetted patch has no measured contact line to close the surface)
        dp = pressure.default if b.get("laplace_pressure") is None else float(b["laplace_pressure"])
        centroid = c[sorted({s for s, _ in caps[k]})].mean(axis=0)
        area = 1.5 * dp / sigma * float(b["volume"])
        for s, ln in caps[k]:
            force = reflections[s] @ (-dp * ln.vector_area + sigma * ln.tension)
            area += 0.5 * dp / sigma * radii[s] * ln.area
            area -= float((c[s] - centroid) @ force) / (2 * sigma)
            area -= 0.5 * radii[s] * float(np.sum(np.sin(ln.tension_angle) * ln.dl))
        out[k] = {"liquid_gas_area_sharp": float(area)}
    return out


def _line_stats(lines):
    """Length-weighted mean, standard deviation and [min, max] of the apparent angle (degrees)
    over the rays of ``lines`` where it is measured (Nones where it is nowhere), and the fraction of the rays
    whose line is trusted."""
    frac = float(np.concatenate([ln.ok for ln in lines]).mean())
    th = np.degrees(np.concatenate([ln.theta for ln in lines]))
    has = np.isfinite(th)
    if not has.any():
        return None, None, None, frac
    th = th[has]
    wgt = np.concatenate([ln.dl for ln in lines])[has]
    mean = float(np.sum(th * wgt) / np.sum(wgt))
    std = float(np.sqrt(np.sum(wgt * (th - mean) ** 2) / np.sum(wgt)))
    return mean, std, [float(th.min()), float(th.max())], frac


SHAPE_KEYS = (
    "contact_lines",
    "n_contact_lines",
    "contact_line_length",
    "wetted_area_sharp",
    "contact_angle_mean",
    "contact_angle_std",
    "contact_angle_range",
    "contact_fit_rays_ok",
    "contact_fit_band",
    "force_contact_line",
    "force_sharp",
)


def shape_measures(
    scene,
    grid,
    phi,
    mirrors=NO_MIRRORS,
    laplace_pressure=0.0,
    surface_tension=None,
    *,
    band=DEFAULT_BAND,
    n_shells=DEFAULT_SHELLS,
    n_azimuth=DEFAULT_AZIMUTHS,
    clearance=DEFAULT_CLEARANCE,
    bodies=None,
    volume=None,
) -> dict:
    """Sharp-interface measures of every sphere of the full scene, JSON-able.

    Returns ``{"spheres": [...], "settings": {...}}``.  Each sphere's entry
    (keys :data:`SHAPE_KEYS`):

    * ``contact_lines``: ``"dry"``, ``"fully wet"``, ``"ok"`` or ``"unresolved"``
      (a wet cap whose meniscus could not be fitted: too short or too far from
      the axisymmetric model); ``n_contact_lines``;
    * ``contact_line_length`` L, ``wetted_area_sharp`` A (0 for a dry sphere,
      4 pi R^2 for a fully wet one);
    * ``contact_angle_mean``, ``contact_angle_std``, ``contact_angle_range``
      ([min, max]): the apparent angle along the line(s), degrees through the
      liquid, length-weighted; ``contact_fit_rays_ok`` (fraction of rays whose
      fit is trusted) and ``contact_fit_band`` ([first, last] shell, wall widths);
    * ``force_contact_line`` ([fx, fy, fz], :func:`contact_line_forces`) and
      ``force_sharp`` (the section force, :func:`section_forces`; None where a wall's cut, :func:`_wall_cuts`,
      lies within a wall width of the wall); with gravity both take the pressure as hydrostatic, and the
      section force adds the weight of the liquid in the sphere's cell.

    Measures that do not apply are None.  Mirror images of a sphere are not
    recomputed: scalars are copied, vectors reflected.
    """
    sigma = scene.surface_tension if surface_tension is None else surface_tension
    n = len(scene.spheres)
    rep = _representatives(n, mirrors)
    todo = sorted({t for t, _ in rep})
    lines = dict(
        zip(
            todo,
            contact_lines(
                scene,
                grid,
                phi,
                mirrors,
                laplace_pressure,
                sigma,
                spheres=todo,
                band=band,
                n_shells=n_shells,
                n_azimuth=n_azimuth,
                clearance=clearance,
                bodies=bodies,
            ),
        )
    )
    f_sec = None
    # a wall's cut within a wall width of it lies in the diffuse walls, where the meniscus is not seen (a
    # sphere touching the wall): no section is measured there
    if all(cut >= grid.wall_width for _, cut in _wall_cuts(scene)):
        f_sec = section_forces(scene, grid, phi, mirrors, laplace_pressure, sigma, bodies=bodies)
    surfaces = sharp_surfaces(
        scene,
        [lines[rep[s][0]] for s in range(n)],
        [rep[s][1] for s in range(n)],
        bodies,
        laplace_pressure,
        volume,
        sigma,
    )
    per = {}
    for t in todo:
        ls = lines[t]
        entry = dict.fromkeys(SHAPE_KEYS)
        entry["n_contact_lines"] = 0
        if isinstance(ls, str):
            entry.update(
                contact_lines="fully wet",
                contact_line_length=0.0,
                wetted_area_sharp=float(4 * np.pi * scene.radii[t] ** 2),
            )
        elif not ls:
            entry.update(
                contact_lines="dry", contact_line_length=0.0, wetted_area_sharp=0.0, force_contact_line=[0.0, 0.0, 0.0]
            )
        elif any(ln is None for ln in ls):
            entry.update(contact_lines="unresolved", n_contact_lines=len(ls))
        else:
            mean, std, rng, frac = _line_stats(ls)
            fcl = contact_line_forces(scene, [ls], sigma)[0]
            entry.update(
                contact_lines="ok",
                n_contact_lines=len(ls),
                contact_line_length=float(sum(ln.length for ln in ls)),
                wetted_area_sharp=float(sum(ln.area for ln in ls)),
                contact_angle_mean=mean,
                contact_angle_std=std,
                contact_angle_range=rng,
                contact_fit_rays_ok=frac,
                contact_fit_band=[min(ln.band[0] for ln in ls), max(ln.band[1] for ln in ls)],
                force_contact_line=[float(x) for x in fcl],
            )
        per[t] = entry
    out = []
    for s in range(n):
        t, refl = rep[s]
        e = dict(per[t])
        if e["force_contact_line"] is not None:
            e["force_contact_line"] = [float(x) for x in refl @ np.asarray(e["force_contact_line"])]
        e["force_sharp"] = None if f_sec is None else [float(x) for x in f_sec[s]]
        out.append(e)
    return {
        "spheres": out,
        "bodies": surfaces,
        "settings": {
            "band_wall_widths": [float(band[0]), float(band[1])],
            "clearance_wall_widths": float(clearance),
            "n_shells": int(n_shells),
            "n_azimuth": int(n_azimuth),
            "face_sampling_spacing": 0.5 * grid.spacing,
            "ray_sampling_spacing": POLAR_STEP * grid.spacing,
        },
    }


ANGLE_TOLERANCE = 3.0  # degrees: |mean apparent angle - Young's angle| that raises a warning
ANGLE_CHECK_MIN = 15.0  # degrees: below this Young angle the apparent angle is not checked
FORCE_TOLERANCE = 0.01  # relative: |section force - virtual-work force| that raises a warning


def consistency_warnings(scene, shape, forces, tolerance_angle=ANGLE_TOLERANCE, tolerance_force=FORCE_TOLERANCE):
    r"""Warnings of the internal consistency checks (see ``docs/shape.md``).

    * apparent vs Young angle: :math:`|\bar\theta_{app} - \theta_s| >` ``tolerance_angle``
      degrees, for Young angles in [ANGLE_CHECK_MIN, 180 - ANGLE_CHECK_MIN] (near 0
      and 180 degrees the meniscus meets the wall almost tangentially and the
      fitted angle is ill-conditioned); also a wet cap that could not be fitted;
    * section vs virtual-work force: :math:`|F_{sharp} - F_{vw}| >` ``tolerance_force``
      :math:`\cdot\max(|F_{vw}|, 0.1\cdot 2\pi\sigma R_s)` (the floor keeps
      spheres without a bridge, where both vanish, from tripping it).

    ``shape`` is the output of :func:`shape_measures`, ``forces`` the
    virtual-work forces (n_spheres, 3).
    """
    out = []
    sigma = scene.surface_tension
    for s, (sph, e) in enumerate(zip(scene.spheres, shape["spheres"])):
        th = sph.contact_angle
        if e["contact_lines"] == "unresolved":
            out.append(
                f"sphere {s}: a contact line could not be fitted (its meniscus is too short for the fitting band, "
                f"within about 3 wall widths of the solid surfaces: refine the grid); its sharp shape measures are not given"
            )
        elif (
            e["contact_angle_mean"] is not None
            and ANGLE_CHECK_MIN <= th <= 180 - ANGLE_CHECK_MIN
            and abs(e["contact_angle_mean"] - th) > tolerance_angle
        ):
            out.append(
                f"sphere {s}: the mean apparent contact angle {e['contact_angle_mean']:.2f} deg differs from "
                f"the prescribed {th:g} deg by more than {tolerance_angle:g} deg (refine the grid)"
            )
        if e["force_sharp"] is None:
            continue  # not given (gravity): nothing to compare
        f_vw = np.asarray(forces[s], float)
        f_sh = np.asarray(e["force_sharp"], float)
        scale = max(float(np.linalg.norm(f_vw)), 0.1 * 2 * np.pi * sigma * float(sph.radius))
        diff = float(np.linalg.norm(f_sh - f_vw))
        if not np.isfinite(diff) or diff > tolerance_force * scale:
            out.append(
                f"sphere {s}: the sharp section force differs from the virtual-work force by "
                f"{100 * diff / scale:.2f}% (> {100 * tolerance_force:g}%; refine the grid)"
            )
    return out

r"""Spheres on a Cartesian grid: signed distances, solid indicators, wall densities.

Each sphere ``s`` is embedded by its own smooth solid indicator

.. math::  S_s(x) = \tfrac12\big[1 - \tanh(d_s(x)/(\sqrt2\,\epsilon_w))\big],
           \qquad d_s(x) = |x - c_s| - R_s ,

(1 inside, 0 outside, 1/2 on the surface), the same tanh profile as the
liquid-gas interface.  The indicators are *superposed*, as the volume fractions
of disjoint solids add:

.. math::  \psi(x) = \max\Big(0,\; 1 - \sum_s S_s(x)\Big),

and sphere ``s`` carries the wall density :math:`g_s = |\nabla S_s| = -S_s'(d_s)`,
which integrates to the sphere's area.  For spheres that do not overlap,
:math:`1 - \sum_s S_s \ge 0` everywhere (a point at depth delta inside one
sphere is at least delta away from any other), so the clip only acts inside
overlapping spheres.

Why superpose.  Where two diffuse walls overlap (a narrow gap, or touching
spheres) each wall keeps its full weight and the fluid fraction vanishes at
the contact point as it does in the sharp geometry.  Two other constructions
were tried and fail there: the distance to the *union* of the spheres drops
part of each wall and adds a spurious repulsion of about
2 pi sigma cos(theta)[1 - psi(gap/2)]; the *product*
:math:`\prod_s(1 - S_s)` leaves a spurious fluid fraction
:math:`S_1 S_2` (1/4 at the contact point) in the overlap, on which the
Laplace pressure acts: at contact it made the force 4-5% too weak.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

#: sqrt(2), the width factor of the equilibrium profile tanh(d / (sqrt(2) eps))
SQRT2 = float(np.sqrt(2.0))


def solid_indicator(d, width):
    r"""S(d) = (1 - tanh(d / (sqrt2 eps))) / 2."""
    return 0.5 * (1.0 - np.tanh(np.asarray(d) / (SQRT2 * width)))


def solid_indicator_prime(d, width):
    r"""S'(d) = -sech^2(d / (sqrt2 eps)) / (2 sqrt2 eps)."""
    t = np.tanh(np.asarray(d) / (SQRT2 * width))
    return -(1.0 - t * t) / (2.0 * SQRT2 * width)


def solid_indicator_second(d, width):
    r"""S''(d) = sech^2(u) tanh(u) / (2 eps^2), u = d / (sqrt2 eps)."""
    t = np.tanh(np.asarray(d) / (SQRT2 * width))
    return (1.0 - t * t) * t / (2.0 * width * width)


def sphere_distance(points, center, radius):
    """Signed distance d = |x - c| - R (negative inside) of ``points`` (..., 3)."""
    return np.linalg.norm(points - np.asarray(center), axis=-1) - radius


def profile_tanh(distances, width):
    r"""tanh(d / (sqrt2 eps)) of every solid's signed ``distances`` (n_solids, ...): what
    :func:`fluid_indicator` and :func:`wall_energy_density` are made of, computed once for both."""
    return np.tanh(np.asarray(distances) / (SQRT2 * width))


def fluid_indicator(distances, width, tanh=None):
    r"""psi = max(0, 1 - sum_s S_s(d_s)) for ``distances`` of shape (n_spheres, ...); ``tanh`` is their
    :func:`profile_tanh` when the caller has it."""
    t = profile_tanh(distances, width) if tanh is None else tanh
    psi = np.ones(distances.shape[1:])
    for ts in t:
        psi -= 0.5 * (1.0 - ts)  # S_s (solid_indicator)
    return np.maximum(psi, 0.0)


def wall_energy_density(distances, cos_thetas, surface_tension, width, tanh=None):
    r"""w(x) = -sigma sum_s cos(theta_s) g_s(x), the coefficient of h(phi) in the wall energy, with
    g_s = -S_s'(d_s); ``tanh`` is the distances' :func:`profile_tanh` when the caller has it."""
    t = profile_tanh(distances, width) if tanh is None else tanh
    w = np.zeros(distances.shape[1:])
    for ts, c in zip(t, cos_thetas):
        w -= surface_tension * c * ((1.0 - ts * ts) / (2.0 * SQRT2 * width))  # -S_s' (solid_indicator_prime)
    return w


def surface_gap(centers, radii, i, j) -> float:
    """The surface-to-surface distance |c_i - c_j| - R_i - R_j of spheres i and j (negative where they
    overlap)."""
    return float(np.linalg.norm(np.asarray(centers[i]) - np.asarray(centers[j])) - radii[i] - radii[j])


def surface_gaps(centers, radii) -> dict[tuple[int, int], float]:
    """The :func:`surface_gap` of every pair (i, j), i < j."""
    n = len(radii)
    return {(i, j): surface_gap(centers, radii, i, j) for i in range(n) for j in range(i + 1, n)}


def sphere_pairs_within(centers, radii, reach):
    """Index pairs (i, j), i < j, whose surface gap is below ``reach``."""
    return [pair for pair, gap in surface_gaps(centers, radii).items() if gap < reach]


def solid_gaps(scene) -> dict[tuple[int, int], float]:
    r"""The gap of every pair of solids (i, j), i < j, that liquid can bridge: the sphere pairs of
    :func:`surface_gaps` and every sphere i with every wall k (solid n + k, n spheres),
    :math:`\mathbf n_k\cdot(\mathbf c_i - \mathbf p_k) - R_i`.  Two walls are not a pair: their gap is
    not a length of the scene (parallel walls' separation is bridged through the spheres between them)."""
    gaps = surface_gaps(scene.centers, scene.radii)
    n = len(scene.spheres)
    for k, w in enumerate(getattr(scene, "walls", ())):
        for i, s in enumerate(scene.spheres):
            gaps[(i, n + k)] = float(w.distance(s.center)) - float(s.radius)
    return gaps


def labelled_gaps(scene) -> dict[str, float]:
    """:func:`solid_gaps` keyed as the tables write them: "i-j" for spheres i < j, "i-wk" for sphere i and
    wall k."""
    n = len(scene.spheres)
    return {(f"{i}-{j}" if j < n else f"{i}-w{j - n}"): gap for (i, j), gap in solid_gaps(scene).items()}


def solid_pairs_within(scene, reach):
    """The solid pairs (i, j) of :func:`solid_gaps` whose gap is below ``reach``."""
    return [pair for pair, gap in solid_gaps(scene).items() if gap < reach]


def plane_lattice_distance(axes, point, normal):
    """Signed distance d = n . (x - p) (negative inside the solid) to a wall on the lattice of the 1-D
    coordinate ``axes`` (x, y, z), shape (len(x), len(y), len(z))."""
    terms = [float(n) * (np.asarray(a, float) - float(p)) for a, p, n in zip(axes, point, normal)]
    return (terms[0][:, None, None] + terms[1][None, :, None]) + terms[2][None, None, :]


def solid_distances(axes, scene) -> np.ndarray:
    """The signed distances to every solid of ``scene`` on the lattice of ``axes``: the spheres'
    (:func:`lattice_distance`), then the walls' (:func:`plane_lattice_distance`), shape
    (n_solids, len(x), len(y), len(z))."""
    walls = getattr(scene, "walls", ())
    out = np.empty((len(scene.spheres) + len(walls), *(len(a) for a in axes)))
    for k, s in enumerate(scene.spheres):
        lattice_distance(axes, s.center, s.radius, out=out[k])
    for k, w in enumerate(walls):
        out[len(scene.spheres) + k] = plane_lattice_distance(axes, w.point, w.normal)
    return out


def lattice_distance(axes, center, radius, out=None):
    """Signed distance d = |x - c| - R (negative inside) on the lattice of the 1-D coordinate ``axes``
    (x, y, z), shape (len(x), len(y), len(z)): :func:`sphere_distance` of the lattice's points, summed
    axis by axis by broadcasting instead of through an (..., 3) array of points (in place in ``out`` when
    given: the grid's distances are its largest set-up arrays)."""
    sq = [(np.asarray(a, float) - float(c)) ** 2 for a, c in zip(axes, center)]
    if out is None:
        out = np.empty((len(sq[0]), len(sq[1]), len(sq[2])))
    d = np.add(sq[0][:, None, None], sq[1][None, :, None], out=out)
    d += sq[2][None, None, :]
    np.sqrt(d, out=d)
    d -= float(radius)
    return d


# -- the frame of coaxial spheres -------------------------------------------


@dataclass(frozen=True)
class CoaxialFrame:
    """The symmetry axis of a coaxial scene: a point ``origin`` on it, the unit vector ``axis``
    (from the first sphere to the last), and a unit vector ``normal`` perpendicular to it."""

    origin: np.ndarray
    axis: np.ndarray
    normal: np.ndarray

    def to_scene(self, r, z):
        """Scene coordinates (..., 3) of the points at radius r in the direction ``normal``, height z."""
        r, z = np.asarray(r, float), np.asarray(z, float)
        return self.origin + z[..., None] * self.axis + r[..., None] * self.normal

    def canonical(self, scene):
        """The same scene with the axis on z and the origin at 0 (spheres at (0, 0, z_s)); gravity, which
        the (r, z) grid holds only along the axis, becomes its component along z, and its reference point
        the height of that point's projection on the axis."""
        spheres = tuple(
            dataclasses.replace(s, center=(0.0, 0.0, float((np.asarray(s.center) - self.origin) @ self.axis)))
            for s in scene.spheres
        )
        # a wall normal to the axis: its plane's height, and its normal +z or -z
        walls = tuple(
            dataclasses.replace(
                w,
                point=(0.0, 0.0, float((np.asarray(w.point) - self.origin) @ self.axis)),
                normal=(0.0, 0.0, float(np.sign(np.asarray(w.normal) @ self.axis))),
            )
            for w in getattr(scene, "walls", ())
        )
        if walls:
            scene = dataclasses.replace(scene, walls=walls)
        gravity = getattr(scene, "gravity", None)
        if gravity is None:
            return dataclasses.replace(scene, spheres=spheres)
        along = float(np.asarray(gravity.acceleration, float) @ self.axis)
        height = float((np.asarray(gravity.reference_point, float) - self.origin) @ self.axis)
        gravity = dataclasses.replace(gravity, acceleration=(0.0, 0.0, along), reference_point=(0.0, 0.0, height))
        return dataclasses.replace(scene, spheres=spheres, gravity=gravity)


def coaxial_frame(scene, tol: float = 1e-9) -> CoaxialFrame | None:
    """The common axis of the sphere centres and every wall's normal, or None when there is none: the
    centres do not lie on one line, a wall is not normal to it, or there are fewer than two spheres and
    no wall (one sphere and walls: the axis is the first wall's normal through the sphere's centre)."""
    c = scene.centers
    walls = getattr(scene, "walls", ())
    if walls:
        normals = np.array([w.normal for w in walls], float)
        u = normals[0]
        if np.max(np.linalg.norm(np.cross(normals, u), axis=1)) > tol:
            return None
        rel = c - c[0]
        off = rel - np.outer(rel @ u, u)
        if np.max(np.linalg.norm(off, axis=1)) > tol * max(float(np.max(np.abs(rel))), float(scene.radii.max())):
            return None
        a = np.array([1.0, 0.0, 0.0]) if abs(u[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        n = np.cross(u, a)
        n /= np.linalg.norm(n)
        return CoaxialFrame(origin=np.array(c[int(np.argmin(rel @ u))], float), axis=u, normal=n)
    if len(c) < 2:
        return None
    far = int(np.argmax(np.linalg.norm(c - c[0], axis=1)))
    length = float(np.linalg.norm(c[far] - c[0]))
    if length == 0.0:
        return None
    u = (c[far] - c[0]) / length
    off = (c - c[0]) - np.outer((c - c[0]) @ u, u)
    if np.max(np.linalg.norm(off, axis=1)) > tol * max(length, float(scene.radii.max())):
        return None
    # orient the axis from the lowest to the highest centre along it
    order = np.argsort((c - c[0]) @ u)
    u = (c[order[-1]] - c[order[0]]) / np.linalg.norm(c[order[-1]] - c[order[0]])
    a = np.array([1.0, 0.0, 0.0]) if abs(u[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    n = np.cross(u, a)
    n /= np.linalg.norm(n)
    return CoaxialFrame(origin=np.array(c[order[0]], float), axis=u, normal=n)

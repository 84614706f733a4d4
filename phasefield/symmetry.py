r"""Mirror symmetries of a scene: simulate one half, quarter or octant.

A scene is mirror-symmetric about the plane :math:`x_a = m_a` when reflecting
every sphere (centre, radius, contact angle) gives the same set of spheres.  The
equilibrium of a symmetric scene is then found on the reduced box
:math:`x_a \ge m_a`, whose face at the plane is a cell face: the discrete
energy's no-flux face is exactly the mirror condition, so the reduced problem
is the full one restricted to symmetric fields.  (A symmetry-breaking
equilibrium, if one exists, is not found; set ``grid.symmetry: false`` to
simulate the whole box.)

The full-scene measures follow from the reduced ones: energy and volume are
multiplied by :math:`2^k` (k mirrors); the Laplace pressure is unchanged; the
force on sphere s is

.. math:: F_s = \sum_{T} R_T\, F^{D}_{T(s)} ,

summed over the :math:`2^k` combinations T of the reflections, with
:math:`R_T` the reflection matrix, :math:`T(s)` the image of sphere s and
:math:`F^D` the virtual-work force from the reduced box alone: the image
:math:`T(D)` of the reduced box contributes to sphere s what D contributes to
sphere T(s), reflected.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from . import geometry


@dataclass(frozen=True)
class Mirrors:
    """The mirror planes in use: ``axes`` and the plane position on each."""

    axes: tuple[int, ...]
    planes: tuple[float, float, float]
    permutations: tuple[tuple[int, ...], ...]  # sphere map of each mirror, aligned with axes

    @property
    def factor(self) -> int:
        return 2 ** len(self.axes)

    def images(self, n_spheres: int, with_axes=False):
        """(reflection matrix, sphere map) for every combination of mirrors (identity first);
        with ``with_axes``, (matrix, map, frozenset of mirrored axes)."""
        n = n_spheres
        out = []
        for k in range(len(self.axes) + 1):
            for combo in itertools.combinations(range(len(self.axes)), k):
                r = np.eye(3)
                perm = list(range(n))
                for c in combo:
                    r[self.axes[c], self.axes[c]] = -1.0
                    perm = [self.permutations[c][p] for p in perm]
                axes = frozenset(self.axes[c] for c in combo)
                out.append((r, perm, axes) if with_axes else (r, perm))
        return out

    def clip_box(self, lo, hi):
        """Cut the box at each mirror plane, keeping the upper side."""
        lo = np.array(lo, float)
        hi = np.array(hi, float)
        for a in self.axes:
            lo[a] = self.planes[a]
            hi[a] = max(hi[a], self.planes[a] + 1e-12)
        return lo, hi

    def symmetrize_forces(self, reduced: np.ndarray) -> np.ndarray:
        """F_s = sum_T R_T F^D_{T(s)} (module docstring)."""
        if not self.axes:
            return np.array(reduced, copy=True)
        full = np.zeros_like(reduced)
        for r, perm in self.images(len(reduced)):
            for s in range(len(reduced)):
                full[s] += r @ reduced[perm[s]]
        return full

    def symmetrize_scalars(self, reduced: np.ndarray) -> np.ndarray:
        """A_s = sum_T A^D_{T(s)} for per-sphere scalars such as the wetted area."""
        if not self.axes:
            return np.array(reduced, copy=True)
        full = np.zeros_like(reduced)
        for _, perm in self.images(len(reduced)):
            for s in range(len(reduced)):
                full[s] += reduced[perm[s]]
        return full

    def fold_points(self, points: np.ndarray) -> np.ndarray:
        """Reflect points of the full scene into the reduced box (x_a -> m_a + |x_a - m_a|)."""
        pts = np.array(points, dtype=float, copy=True)
        for a in self.axes:
            pts[..., a] = self.planes[a] + np.abs(pts[..., a] - self.planes[a])
        return pts

    def describe(self) -> dict:
        return {
            "mirror_axes": ["xyz"[a] for a in self.axes],
            "mirror_planes": [float(self.planes[a]) for a in self.axes],
            "factor": self.factor,
        }


NO_MIRRORS = Mirrors(axes=(), planes=(0.0, 0.0, 0.0), permutations=())


def detect_mirrors(scene, tol: float = 1e-9) -> Mirrors:
    """The coordinate mirror planes of ``scene`` (through the centre of its
    bounding box), with the sphere map of each."""
    c = scene.centers
    r = scene.radii
    # spheres that map onto each other wet alike: the same angle (and receding angle, -1 for none)
    th = np.array([s.contact_angle for s in scene.spheres])
    th_r = np.array([-1.0 if s.receding_angle is None else s.receding_angle for s in scene.spheres])
    scale = float(np.max(np.abs(c)) + np.max(r))
    axes, planes, perms = [], [0.0, 0.0, 0.0], []
    for a in range(3):
        m = 0.5 * (np.min(c[:, a] - r) + np.max(c[:, a] + r))
        perm = []
        for s in range(len(r)):
            img = c[s].copy()
            img[a] = 2 * m - img[a]
            match = [
                t
                for t in range(len(r))
                if np.all(np.abs(c[t] - img) <= tol * scale)
                and abs(r[t] - r[s]) <= tol * scale
                and abs(th[t] - th[s]) <= 1e-9
                and abs(th_r[t] - th_r[s]) <= 1e-9
            ]
            if not match:
                break
            perm.append(match[0])
        else:
            axes.append(a)
            planes[a] = float(m)
            perms.append(tuple(perm))
    return Mirrors(axes=tuple(axes), planes=tuple(planes), permutations=tuple(perms))


def scene_mirrors(scene) -> Mirrors:
    """The mirrors a run of ``scene`` uses: none with ``grid.symmetry: false``; with
    ``grid.mirror_swaps: false``, only those that map every sphere onto itself (a plane that swaps
    two spheres forbids liquid moving from one to the other, the mode through which a pulled
    symmetric bridge can break before its fold; sweeps drop such planes by default); with walls, only the
    planes that contain every wall's normal; with gravity, only the planes that contain its direction."""
    if not scene.grid.symmetry:
        return NO_MIRRORS
    m = detect_mirrors(scene)
    keep = list(range(len(m.axes)))
    if not scene.grid.mirror_swaps:
        keep = [k for k in keep if all(t == s for s, t in enumerate(m.permutations[k]))]
    # a plane maps a wall onto itself only when the wall's normal lies in it (a wall on the plane itself
    # would be mapped onto its other side)
    for wall in getattr(scene, "walls", ()):
        keep = [k for k in keep if abs(wall.normal[m.axes[k]]) <= 1e-12]
    gravity = getattr(scene, "gravity", None)
    if gravity is not None:
        # a plane is a symmetry of the hydrostatic energy only when g lies in it (g . normal = 0)
        keep = [k for k in keep if gravity.acceleration[m.axes[k]] == 0.0]
    rings = getattr(scene, "ring_volumes", None)
    if rings is not None and getattr(scene, "initial_morphology", "auto") == "rings":
        # rings of given volumes: a plane that maps one close pair onto another of a different volume
        # is not a symmetry of the liquid
        keep = [k for k in keep if _keeps_ring_volumes(scene, m.permutations[k], rings)]
    if len(keep) == len(m.axes):
        return m
    return Mirrors(
        axes=tuple(m.axes[k] for k in keep), planes=m.planes, permutations=tuple(m.permutations[k] for k in keep)
    )


def _keeps_ring_volumes(scene, perm, rings) -> bool:
    """Whether the sphere permutation ``perm`` maps every close pair of a rings start onto a pair of the
    same ring volume.  The close pairs are not known before the initial reach is chosen; the pairs are
    taken in the order of ``liquid.ring_volumes`` among all pairs, so that a permutation that keeps the
    volumes of all pairs keeps those of the close ones."""
    n = len(scene.spheres)
    # every solid pair, in the order of the rings (two spheres, then each sphere with each wall); a mirror
    # in use maps a wall onto itself
    pairs = list(geometry.solid_gaps(scene)) if getattr(scene, "walls", ()) else None
    if pairs is None:
        pairs = [(i, j) for i in range(n) for j in range(i + 1, n)]
    full = list(perm) + list(range(n, n + len(getattr(scene, "walls", ()))))
    if len(rings) != len(pairs):
        return all(t == s for s, t in enumerate(perm))  # which pairs are close is not known here: be safe
    volume = dict(zip(pairs, rings))
    return all(abs(volume[tuple(sorted((full[i], full[j])))] - v) <= 1e-12 * abs(v) for (i, j), v in volume.items())

r"""Measures of an equilibrium field: wetted areas, neck radii.

All are functionals of the diffuse field on the grid, consistent with the
energy that was minimised:

* wetted area of sphere (or wall) s: :math:`A_{wet,s} = \sum_c h^3 g_s(x_c)\,h(\phi_c)`
  (its wall density times the liquid fraction), so that the wall energy is
  exactly :math:`-\sigma\sum_s\cos\theta_s A_{wet,s}`;
* neck radius of a two-sphere bridge: where :math:`\phi = 0` on rays from the
  axis in the plane midway between the two surfaces (trilinear interpolation,
  averaged over 16 directions).
"""

from __future__ import annotations

import numpy as np

from .. import geometry, kernels
from ..model import liquid_fraction
from ..symmetry import NO_MIRRORS


def wetted_areas(scene, grid, phi, mirrors=NO_MIRRORS) -> np.ndarray:
    """A_wet,s for every sphere of the full scene (see module docstring)."""
    act = grid.active.astype(bool)
    hp = np.where(act, liquid_fraction(phi), 0.0)
    hp = hp * grid.cell_volume  # h^3, or the ring volumes of an axisymmetric grid
    d = grid.distances(scene)[: len(scene.spheres)]
    reduced = np.array([float(np.sum(-geometry.solid_indicator_prime(ds, grid.wall_width) * hp)) for ds in d])
    return mirrors.symmetrize_scalars(reduced)


def wall_wetted_areas(scene, grid, phi, mirrors=NO_MIRRORS) -> np.ndarray:
    """A_wet,w of every wall of the full scene, as :func:`wetted_areas` (a mirror in use maps a wall onto
    itself: the full area is the mirrors' factor times the reduced box's)."""
    act = grid.active.astype(bool)
    hp = np.where(act, liquid_fraction(phi), 0.0) * grid.cell_volume
    d = grid.distances(scene)[len(scene.spheres) :]
    return np.array(
        [mirrors.factor * float(np.sum(-geometry.solid_indicator_prime(dw, grid.wall_width) * hp)) for dw in d]
    )


def sample(grid, phi, points, mirrors=NO_MIRRORS) -> np.ndarray:
    """phi at arbitrary points of the full scene (as :meth:`phasefield.grid.Grid.sample`: trilinear, gas
    outside the box, points folded into the reduced box first; compiled, :func:`phasefield.kernels.trilinear`).  A ``grid`` with a ``sample_points``
    method (an (r, z) field seen in 3-D, :class:`phasefield.axisymmetric.RevolvedView`) samples itself."""
    if hasattr(grid, "sample_points"):
        return grid.sample_points(phi, points)
    idx = np.ascontiguousarray(grid.sample_indices(points, mirrors))
    out = np.empty(len(idx))
    return kernels.trilinear(np.ascontiguousarray(phi, dtype=float), idx, -1.0, False, out).reshape(
        np.shape(points)[:-1]
    )


def neck_radius(scene, grid, phi, i, j, n_dirs=16, mirrors=NO_MIRRORS) -> float | None:
    """Radius of the phi = 0 contour in the mid-gap plane of spheres i, j (None if no liquid on the axis)."""
    ci, cj = scene.centers[i], scene.centers[j]
    ri, rj = scene.radii[i], scene.radii[j]
    dist = np.linalg.norm(cj - ci)
    axis = (cj - ci) / dist
    gap = dist - ri - rj
    mid = ci + axis * (ri + 0.5 * gap)
    return _contour_radius(grid, phi, mid, axis, n_dirs, mirrors)


def wall_neck_radius(scene, grid, phi, i, k, n_dirs=16, mirrors=NO_MIRRORS) -> float | None:
    """Radius of the phi = 0 contour about the normal through sphere i's centre, in the plane parallel to
    wall k midway between the sphere's surface and the wall (None if no liquid on that normal)."""
    wall = scene.walls[k]
    normal = np.asarray(wall.normal, float)
    c = scene.centers[i]
    gap = float(wall.distance(c)) - scene.radii[i]
    mid = c - normal * (scene.radii[i] + 0.5 * gap)
    return _contour_radius(grid, phi, mid, normal, n_dirs, mirrors)


def _contour_radius(grid, phi, mid, axis, n_dirs, mirrors) -> float | None:
    """The mean radius of the phi = 0 contour about ``mid`` in the plane normal to ``axis`` (None when
    phi <= 0 at ``mid``, or a ray meets no gas)."""
    if sample(grid, phi, mid[None, :], mirrors)[0] <= 0:
        return None
    a = np.array([1.0, 0, 0]) if abs(axis[0]) < 0.9 else np.array([0, 1.0, 0])
    e1 = np.cross(axis, a)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(axis, e1)
    rmax = float(np.max(grid.shape) * grid.spacing) * (2 if mirrors.axes else 1)
    r = np.arange(0.0, rmax, 0.25 * grid.spacing)
    radii = []
    for ang in np.linspace(0, 2 * np.pi, n_dirs, endpoint=False):
        direction = np.cos(ang) * e1 + np.sin(ang) * e2
        vals = sample(grid, phi, mid + r[:, None] * direction, mirrors)
        neg = np.nonzero(vals <= 0)[0]
        if len(neg) == 0:
            return None
        k = neg[0]
        # linear interpolation of the crossing between samples k-1 and k
        v0, v1 = vals[k - 1], vals[k]
        radii.append(r[k - 1] + (r[k] - r[k - 1]) * v0 / (v0 - v1))
    return float(np.mean(radii))


def axial_force(result, axis=(0.0, 0.0, 1.0)) -> float:
    """Attractive force of a two-sphere result along ``axis``: (F_0 - F_1) . u / 2."""
    u = np.asarray(axis, float)
    u = u / np.linalg.norm(u)
    f0, f1 = (np.asarray(s["force"], float) for s in result.spheres[:2])
    return float(0.5 * (f0 - f1) @ u)

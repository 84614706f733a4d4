r"""Carry a relaxed field onto a scene whose spheres have moved (warm start of a sweep step).

When sphere s moves by :math:`\Delta_s`, the liquid attached to it moves with
it while the liquid in a bridge is stretched between its spheres.  The field is
carried along the smooth displacement field

.. math::  u(x) = \frac{\sum_s w_s(x)\,\Delta_s}{\sum_s w_s(x)},\qquad
           w_s(x) = \frac{1}{(\max(d_s(x), 0) + \epsilon)^2},

(:math:`d_s` the signed distance to solid s of the *new* scene; a wall's :math:`\Delta` is 0), i.e.
:math:`\phi_{new}(x) = \phi_{old}(x - u(x))`.  Inside and next to a sphere
:math:`u \approx \Delta_s`; midway between two spheres it is their mean.  The
volume is not exactly that of the old field; the fixed-volume solver projects
it back onto the constraint before its first step.
"""

from __future__ import annotations

import numpy as np

from . import grid as gridmod
from . import kernels
from .analysis import measures


def displacement_field(
    scene, points: np.ndarray, displacements: np.ndarray, eps: float, tilt: float = 0.0, distances=None
) -> np.ndarray:
    r"""u(x) at ``points`` (..., 3) for sphere displacements (n_spheres, 3); see the module docstring.  A
    wall is a solid of displacement 0.  ``distances`` (n_solids, ...), when given, are the signed distances
    d_s at the points (a grid's own, :meth:`phasefield.grid.Grid.distances`), which saves computing them
    again.

    ``tilt`` adds :math:`\mathrm{tilt}\sum_{a<b}(\Delta_b - \Delta_a)\,4 w_a w_b / (\sum_s w_s)^2`:
    1 midway between spheres a and b (:math:`w_a = w_b`), 0 at either sphere, so the liquid midway
    between two spheres that move apart is moved on by tilt times their relative displacement, the
    perturbation that lets a sweep leave a symmetric saddle (:data:`phasefield.scene.SWEEP_TILT`).
    """
    walls = getattr(scene, "walls", ())
    # a wall does not move: the liquid on it stays, and a bridge to it is stretched
    disp = np.vstack([np.asarray(displacements, float).reshape(-1, 3), np.zeros((len(walls), 3))])
    shape = np.shape(points)[:-1]
    if distances is None:
        n = len(scene.spheres)
        distances = [np.linalg.norm(points - np.asarray(s.center), axis=-1) - s.radius for s in scene.spheres] + [
            walls[k].distance(points) for k in range(len(disp) - n)
        ]
    d = np.ascontiguousarray(np.reshape(distances, (len(disp), -1)), dtype=float)
    u = np.empty((d.shape[1], 3))
    kernels.displacement_field(d, disp, float(eps), float(tilt), u)
    return u.reshape(shape + (3,))


def needed_box(scene_old, grid, phi, mirrors, displacements, h, eps):
    """Box [lo, hi] (full-scene coordinates) for the moved scene: the old liquid
    (phi > -0.9) and the diffuse wall beneath it (``solid_margin`` widths into
    the solids), unfolded across the mirrors, shifted by the sphere
    displacements and padded by ``box_margin`` widths plus 15% of the liquid's extent.
    """
    act = grid.active.astype(bool)
    liquid = act & (phi > -0.9)
    if not liquid.any():
        raise ValueError("no liquid left to carry")
    dmin = grid.distances(scene_old).min(axis=0)
    depth = scene_old.grid.solid_margin * eps
    # the cells within depth + h of the liquid, by the distance transform of the liquid's bounding box
    # grown by that reach (no cell beyond it is that near; the transform of the whole box cost 0.4 s)
    reach = int(np.ceil(depth / grid.spacing)) + 2
    idx_l = np.argwhere(liquid)
    crop = tuple(
        slice(max(int(a) - reach, 0), min(int(b) + reach + 1, n))
        for a, b, n in zip(idx_l.min(axis=0), idx_l.max(axis=0), liquid.shape)
    )
    near = np.zeros_like(liquid)
    # imported on use: scipy.ndimage adds 0.2 s to start-up; only a carry needs it
    from scipy import ndimage

    near[crop] = ndimage.distance_transform_edt(~liquid[crop]) * grid.spacing <= depth + grid.spacing
    region = liquid | (near & (dmin < 0) & (dmin > -depth - grid.spacing))
    idx = np.argwhere(region)
    lo = grid.origin + (idx.min(axis=0)) * grid.spacing
    hi = grid.origin + (idx.max(axis=0) + 1) * grid.spacing
    extent = (idx_l.max(axis=0) - idx_l.min(axis=0) + 1) * grid.spacing
    for a in mirrors.axes:
        m = mirrors.planes[a]
        lo[a] = min(lo[a], 2 * m - hi[a])
        extent[a] = 2 * (grid.origin[a] + (idx_l[:, a].max() + 1) * grid.spacing - m)
    disp = np.asarray(displacements, float)
    lo = lo + np.minimum(disp.min(axis=0), 0.0)
    hi = hi + np.maximum(disp.max(axis=0), 0.0)
    pad = scene_old.grid.box_margin * eps + 0.15 * float(extent.max()) + 2 * h
    return lo - pad, hi + pad


def carry(state, scene_new, displacements, h, eps, mirrors_new, tilt=0.0):
    """(grid, phi) for ``scene_new`` = the state's scene with spheres moved by
    ``displacements``: a box from :func:`needed_box`, cut at the new mirror
    planes, and the old field carried along u(x) (with ``tilt``, :func:`displacement_field`)."""
    lo, hi = needed_box(state.scene, state.grid, state.phi, state.mirrors, displacements, h, eps)
    lo, hi = mirrors_new.clip_box(lo, hi)
    g = gridmod.build_grid(scene_new, h, eps, lo, hi)
    pts = g.points()
    u = displacement_field(scene_new, pts, displacements, eps, tilt, distances=g.distances(scene_new))
    np.subtract(pts, u, out=pts)
    phi = measures.sample(state.grid, state.phi, pts, state.mirrors)
    phi[g.active == 0] = -1.0
    return g, phi

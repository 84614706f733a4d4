r"""The liquid-gas surface of an axisymmetric field, from its meridian: area and topology without a mesh.

An equilibrium on the (r, z) grid (:mod:`phasefield.axisymmetric`) is a surface of revolution, so
its liquid-gas surface is the :math:`\phi = 0` curve of the (r, z) plane revolved about the axis.
:func:`meridian_curves` extracts that curve by marching squares on the field extended to negative
r (:math:`\phi(-r, z) = \phi(r, z)`, so that a curve through the axis comes out whole) and padded
with one layer of gas (a liquid touching the box boundary still gives a closed curve, as the 3-D
isosurface of :func:`phasefield.analysis.surface.isosurface` does), and keeps its part in the
fluid, outside the sharp spheres, cut exactly where a segment enters a sphere (the root of a
quadratic, :func:`phasefield.analysis.surface.clip_outside_spheres` in the plane of the axis).

The surface of revolution of a polyline is a chain of conical frusta, so its area is exact for
the polyline (Pappus):

.. math:: A = \pi \sum_{segments} (|r_a| + |r_b|)\,\ell_{ab},

a segment through the axis being split there.  The curve is second-order accurate in the spacing
(linear interpolation of the crossings), as the 3-D isosurface is, but on the (r, z) grid's
spacing rather than the coarser lattice the field would be revolved onto.

Topology of each piece (:func:`surface_topology`, the keys of
:func:`phasefield.analysis.surface.surface_topology`): a piece of the meridian in r > 0 revolves
into an annulus when it ends on spheres (a pendular ring: Euler characteristic 0, two boundary
loops, the contact lines) or a torus when it is closed (0, none, genus 1); a piece through the
axis revolves into a disk when it ends on spheres (a cap: 1, one loop) or a sphere when it is
closed (a droplet: 2, none).  Pieces in r < 0 are the mirror images and are not counted again.
"""

from __future__ import annotations

import numpy as np

from .surface import _segment_exit, _sphere_clearance

__all__ = ["meridian_curves", "revolved_area", "surface_topology", "surface_measures"]


def _in_space(rz) -> np.ndarray:
    """Points (n, 2) = (r, z) of the meridian plane as points (r, 0, z) of the canonical frame."""
    return np.stack([rz[:, 0], np.zeros(len(rz)), rz[:, 1]], axis=1)


def _clearance(canonical, rz) -> np.ndarray:
    """min_s (distance to sphere s's surface) of meridian points (n, 2)."""
    return _sphere_clearance(canonical, _in_space(rz))


def _exit(canonical, a, b) -> np.ndarray:
    """For segments a -> b (n, 2) with a in the fluid: the point where each first meets a sphere."""
    t = _segment_exit(canonical, _in_space(a), _in_space(b))
    return a + t[:, None] * (b - a)


def _clip(canonical, curve, closed, tol):
    """The runs of ``curve`` (n, 2) in the fluid, each extended to the exact points where the curve
    leaves it: a list of (points, closed?)."""
    fluid = _clearance(canonical, curve) >= -tol
    if fluid.all():
        return [(curve, closed)]
    if not fluid.any():
        return []
    n = len(curve)
    if closed:
        # start the walk at a vertex inside a sphere, so that no run wraps around the end
        start = int(np.argmin(fluid))
        curve, fluid = np.roll(curve, -start, axis=0), np.roll(fluid, -start)
        curve, fluid = np.concatenate([curve, curve[:1]]), np.concatenate([fluid, fluid[:1]])
        n += 1
    pieces = []
    i = 0
    while i < n:
        if not fluid[i]:
            i += 1
            continue
        j = i
        while j + 1 < n and fluid[j + 1]:
            j += 1
        run = [curve[i : j + 1]]
        if i > 0:
            run.insert(0, _exit(canonical, curve[i : i + 1], curve[i - 1 : i]))
        if j + 1 < n:
            run.append(_exit(canonical, curve[j : j + 1], curve[j + 1 : j + 2]))
        pts = np.concatenate(run)
        if len(pts) >= 2:
            pieces.append((pts, False))
        i = j + 1
    return pieces


def meridian_curves(canonical, grid, phi):
    r"""The pieces of the :math:`\phi = 0` curve of an (r, z) field in the fluid (module docstring).

    ``canonical`` is the (r, z) run's canonical scene (the axis is z), ``grid`` its
    :class:`~phasefield.axisymmetric.AxisymmetricGrid`.  Returns a list of (points (n, 2) as
    (r, z), closed?) in the plane extended to r < 0: a piece off the axis appears twice, once on
    each side.
    """
    # imported on use: scikit-image costs 0.3 s to import; only the shape and surface measures need it
    from skimage import measure

    h = float(grid.spacing)
    nr = grid.shape[0]
    field = np.concatenate([np.flip(phi, axis=0), phi], axis=0)
    field = np.pad(np.asarray(field, float), 1, mode="constant", constant_values=-1.0)
    if not (field.max() > 0.0 > field.min()):
        return []
    out = []
    for c in measure.find_contours(field, 0.0):
        # padded index 1 is the cell at r = -(nr - 1/2) h; index (1 + nr) the cell at r = h/2
        rz = np.stack([(c[:, 0] - 1 - nr + 0.5) * h, grid.z0 + (c[:, 1] - 1 + 0.5) * h], axis=1)
        closed = len(rz) > 2 and np.array_equal(c[0], c[-1])
        if closed:
            rz = rz[:-1]
        out.extend(_clip(canonical, rz, closed, 1e-10 * h))
    return out


def _split_at_axis(pts, closed):
    """Segments (a, b) of the polyline, those crossing r = 0 split there."""
    a = pts
    b = np.roll(pts, -1, axis=0) if closed else pts[1:]
    a = a if closed else pts[:-1]
    cross = (a[:, 0] * b[:, 0]) < 0
    if cross.any():
        t = a[cross, 0] / (a[cross, 0] - b[cross, 0])
        m = a[cross] + t[:, None] * (b[cross] - a[cross])
        a = np.concatenate([a[~cross], a[cross], m])
        b = np.concatenate([b[~cross], m, b[cross]])
    return a, b


def revolved_area(pts, closed=False) -> float:
    r"""Area of the surface swept by the polyline ``pts`` (n, 2) = (r, z) about the axis r = 0:
    :math:`\pi\sum(|r_a| + |r_b|)\ell_{ab}` (exact for the polyline; a piece through the axis
    sweeps each point twice, and is counted once)."""
    a, b = _split_at_axis(np.asarray(pts, float), closed)
    area = float(np.pi * np.sum((np.abs(a[:, 0]) + np.abs(b[:, 0])) * np.hypot(*(b - a).T)))
    through = pts[:, 0].min() < 0 < pts[:, 0].max()
    return 0.5 * area if through else area


def surface_topology(canonical, grid, phi) -> list[dict]:
    """Topology of each piece of the revolved liquid-gas surface, largest area first (JSON-able; the
    keys of :func:`phasefield.analysis.surface.surface_topology`, with ``meridian_points`` in place of
    the mesh counts, which are None)."""
    out = []
    for pts, closed in meridian_curves(canonical, grid, phi):
        r = pts[:, 0]
        through = r.min() < 0 < r.max()
        if not through and r.mean() < 0:
            continue  # the mirror image of a piece in r > 0
        if through:
            chi, loops, genus = (2, 0, 0) if closed else (1, 1, 0)
        else:
            chi, loops, genus = (0, 0, 1) if closed else (0, 2, 0)
        out.append(
            {
                "euler_characteristic": chi,
                "boundary_loops": loops,
                "genus": genus,
                "area": revolved_area(pts, closed),
                "closed": loops == 0,
                "manifold": True,
                "oriented": True,
                "vertices": None,
                "edges": None,
                "triangles": None,
                "meridian_points": int(len(pts)),
            }
        )
    out.sort(key=lambda d: -d["area"])
    return out


def surface_measures(canonical, grid, phi) -> dict:
    """``liquid_gas_area`` and ``pieces`` (:func:`surface_topology`) of the revolved surface."""
    pieces = surface_topology(canonical, grid, phi)
    return {"liquid_gas_area": float(sum(p["area"] for p in pieces)), "pieces": pieces}

r"""The liquid-gas surface of an equilibrium field as a triangle mesh.

:func:`liquid_surface` extracts the :math:`\phi = 0` isosurface by marching
cubes on the cell-centred field and keeps only its part in the fluid, outside
the sharp spheres :math:`|x - c_s| \ge R_s`.  Why that restriction:

* inside the solids the field carries no physics.  Inactive cells (deeper than
  ``solid_margin`` widths) hold :math:`\phi = -1`, and within the diffuse wall
  :math:`\phi` takes whatever value minimises the wall energy, so the raw
  isosurface has spurious sheets there (a wetting liquid keeps
  :math:`\phi > 0` under its caps, which closes against the inactive core);
* the sharp sphere surface is where the sharp-interface model this one
  approximates puts the wall, so the clipped mesh ends on it and its boundary
  edges are the contact lines, lying on the spheres;
* the clip is exact in the geometry: each triangle edge that crosses a
  sphere is cut at its exact intersection with it (the root of a quadratic in
  the edge parameter, :func:`clip_outside_spheres`), not where a linear
  interpolation of the distance vanishes (which puts the cut up to
  :math:`\ell^2/8R` inside the sphere for an edge of length :math:`\ell`), and
  no grid quantity such as :math:`\psi = 1/2` (which moves off the surface
  where two walls overlap, in a narrow gap) decides where the liquid ends.

The mesh is of the full scene: a mirror-reduced field is first reflected
across each mirror plane (the reduced box starts at the plane with a cell
face, so the cell next to the plane is its own image and concatenating the
flipped array is exact).  The field is padded with one layer of gas so that a
liquid touching the box boundary still gives a closed surface there.  Point
normals point out of the liquid (along :math:`-\nabla\phi`; liquid is
:math:`\phi > 0`), and every triangle is wound to agree with them.

Accuracy (docs/rendering.md, ``validation/validate_surface.py``): for an analytic
tanh droplet the area and enclosed volume are within 0.2 % and 0.4 % at 12.5
cells per radius (second order).  For a relaxed bridge the surface away from
the walls is the exact Young-Laplace meniscus to 0.2 cells, but inside the
diffuse wall (width ~eps) the :math:`\phi = 0` surface does not follow the
sharp meniscus and meets the sphere short of the exact contact line, so the
area has a deficit that vanishes with eps: first order at 30-60 degrees
(about -4 eps/R relative at 30 degrees, -0.6 to -1 eps/R at 60), slower
(roughly as eps^0.4) at 0 degrees, where the meniscus meets the sphere
tangentially: -28 % at the default resolution.

Topology (:func:`surface_topology`): per connected piece the Euler
characteristic, the boundary loops (contact lines) and the genus; a pendular
ring is an annulus (chi 0, two loops, genus 0).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .. import kernels
from ..symmetry import NO_MIRRORS

if TYPE_CHECKING:
    import pyvista as pv

__all__ = [
    "full_field",
    "isosurface",
    "clip_outside_spheres",
    "liquid_surface",
    "liquid_gas_area",
    "enclosed_volume",
    "sphere_meshes",
    "euler_characteristic",
    "boundary_loops",
    "surface_topology",
]


def full_field(grid, phi, mirrors=NO_MIRRORS):
    """(phi on the full box, its origin): ``phi`` reflected across each mirror plane.

    The reduced box of a mirror axis a starts at the plane (``origin[a]`` is
    the plane position), so the full box along a is the flipped array followed
    by the array itself.
    """
    full = np.asarray(phi, dtype=float)
    origin = np.array(grid.origin, dtype=float)
    h = float(grid.spacing)
    for a in mirrors.axes:
        if not np.isclose(origin[a], mirrors.planes[a], rtol=0.0, atol=1e-9 * max(1.0, h)):
            raise ValueError(
                f"the grid does not start at the mirror plane x{'xyz'[a]} = {mirrors.planes[a]} "
                f"(origin {origin[a]}): is it the reduced box of these mirrors?"
            )
        full = np.concatenate([np.flip(full, axis=a), full], axis=a)
        origin[a] -= full.shape[a] // 2 * h
    return full, origin


def _isosurface_arrays(field, origin, spacing, level=0.0, pad_value=-1.0):
    """(vertices (n, 3), triangles (m, 3), unit point normals (n, 3)) of :func:`isosurface`; None
    where the field does not cross ``level``."""
    # imported on use: scikit-image adds to start-up; only this step needs it
    from skimage import measure

    h = float(spacing)
    padded = np.pad(np.asarray(field, dtype=float), 1, mode="constant", constant_values=pad_value)
    if not (padded.max() > level > padded.min()):
        return None
    # Only the cells the level crosses make triangles, and their normals need central differences one
    # cell further: the box of those cells, grown by two, gives the same surface as the whole field
    # (which is mostly bulk) at a fraction of the cost.
    above = padded > level
    lo, hi = [], []
    for a in range(3):
        crossed = np.flatnonzero(np.diff(above, axis=a).any(axis=tuple(b for b in range(3) if b != a)))
        lo.append(max(int(crossed[0]) - 2, 0))
        hi.append(min(int(crossed[-1]) + 4, padded.shape[a]))
    padded = padded[lo[0] : hi[0], lo[1] : hi[1], lo[2] : hi[2]]
    corner = np.asarray(origin, float) - 0.5 * h + h * np.array(lo)
    verts, faces, _, _ = measure.marching_cubes(padded, level=level, spacing=(h, h, h), allow_degenerate=False)
    # the padded array's index 0 is the pad layer, one cell below the first cell centre
    verts = verts + corner
    # -grad(field) at the vertices (central differences, trilinear interpolation)
    grads = np.gradient(padded, h)
    idx = (verts - corner) / h
    idx = np.ascontiguousarray(idx)
    normals = -np.stack([kernels.trilinear(g, idx, 0.0, True, np.empty(len(idx))) for g in grads], axis=1)
    norm = np.linalg.norm(normals, axis=1, keepdims=True)
    normals = np.divide(normals, norm, out=np.zeros_like(normals), where=norm > 0)
    # wind every triangle so that its geometric normal agrees with the field's
    tri = verts[faces]
    geometric = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    flip = np.einsum("ij,ij->i", geometric, normals[faces].sum(axis=1)) < 0
    faces = faces.astype(np.int64)
    faces[flip] = faces[flip][:, ::-1]
    return verts, faces, normals


def isosurface(field, origin, spacing, level=0.0, pad_value=-1.0) -> pv.PolyData:
    r"""The ``level`` isosurface of a cell-centred ``field`` (cell (i,j,k) at origin + (ijk + 1/2) h).

    Marching cubes (Lewiner) on the field padded with one layer of
    ``pad_value``; the triangles are wound and the point normals set along
    :math:`-\nabla` field, i.e. pointing from values above ``level`` to values
    below.  An empty PolyData if the field does not cross ``level``.
    """
    # imported on use: pyvista and VTK take about a second to import; only rendering and export need them
    import pyvista as pv

    made = _isosurface_arrays(field, origin, spacing, level, pad_value)
    if made is None:
        return pv.PolyData()
    return triangle_mesh(*made)


def _sphere_clearance(scene, points) -> np.ndarray:
    """min_s (|x - c_s| - R_s), and of n.(x - p) over the walls: positive in the fluid, negative inside any
    solid."""
    pts = np.asarray(points, dtype=float)
    walls = getattr(scene, "walls", ())
    if not scene.spheres and not walls:
        return np.full(len(pts), np.inf)
    d = [np.linalg.norm(pts - np.asarray(s.center, float), axis=1) - s.radius for s in scene.spheres]
    d += [w.distance(pts) for w in walls]
    return np.min(d, axis=0)


def _segment_exit(scene, a, b) -> np.ndarray:
    r"""For segments a -> b with a in the fluid, the first t in [0, 1] where a + t (b - a) meets a solid.

    Exact: the smaller root of :math:`|a - c_s + t(b - a)|^2 = R_s^2`, minimised
    over the spheres, and :math:`t = -d_w(a)/\mathbf n\cdot(b - a)` for a wall (1 where no solid is met,
    which a segment ending inside a solid does not allow but round-off might).
    """
    u = b - a
    uu = np.einsum("ij,ij->i", u, u)
    t = np.ones(len(a))
    for sph in scene.spheres:
        q = a - np.asarray(sph.center, float)
        bq = np.einsum("ij,ij->i", q, u)
        cq = np.maximum(np.einsum("ij,ij->i", q, q) - float(sph.radius) ** 2, 0.0)
        disc = bq * bq - uu * cq
        ok = (disc >= 0) & (bq < 0)
        root = np.full(len(a), np.inf)
        # the smaller root, in the cancellation-free form c / (-b + sqrt(disc))
        denom = -bq[ok] + np.sqrt(disc[ok])
        root[ok] = np.divide(cq[ok], denom, out=np.zeros_like(denom), where=denom > 0)
        t = np.minimum(t, np.where(root <= 1.0, root, np.inf))
    for wall in getattr(scene, "walls", ()):
        # a plane: d(a) + t n.u = 0, met where the segment goes towards it
        n = np.asarray(wall.normal, float)
        da, nu = np.maximum(wall.distance(a), 0.0), u @ n
        root = np.divide(da, -nu, out=np.full(len(a), np.inf), where=nu < 0)
        t = np.minimum(t, np.where(root <= 1.0, root, np.inf))
    return np.clip(t, 0.0, 1.0)


def clip_outside_spheres(scene, points, faces, normals=None, tol=None):
    r"""The part :math:`\min_s(|x - c_s| - R_s) \ge 0` of a triangle mesh, cut exactly at the spheres.

    ``points`` (n, 3), ``faces`` (m, 3) vertex indices, optional point
    ``normals`` (n, 3).  A triangle with all vertices in the fluid is kept,
    one with none is dropped, and a triangle crossing a sphere is cut along
    its edges at the exact intersection of each edge with the sphere (root of
    a quadratic, not a linear interpolation of the distance, so the new
    vertices lie on the sphere to round-off).  The new vertex of an edge is
    shared by the two triangles of that edge, so the result stays a
    connected mesh whose boundary edges are the contact lines.  A vertex
    within ``tol`` (default :math:`10^{-10}` of the mesh size) of a sphere
    counts as on it.  The winding of the triangles is kept.

    Returns (points, faces, normals or None); unused vertices are dropped.
    """
    pts = np.asarray(points, dtype=float)
    faces = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    nrm = None if normals is None else np.asarray(normals, dtype=float)
    if tol is None:
        tol = 1e-10 * max(float(np.ptp(pts, axis=0).max()) if len(pts) else 0.0, 1e-300)
    inside = _sphere_clearance(scene, pts) >= -tol
    n_in = inside[faces].sum(axis=1)
    kept = [faces[n_in == 3]]
    mixed = faces[(n_in == 1) | (n_in == 2)]
    new_pts, new_nrm = [], []
    if len(mixed):
        m_in = inside[mixed]
        # cut edges: one vertex in, one out; keyed by the (in, out) pair
        ends = np.concatenate([mixed[:, [0, 1]], mixed[:, [1, 2]], mixed[:, [2, 0]]])
        ends_in = np.concatenate([m_in[:, [0, 1]], m_in[:, [1, 2]], m_in[:, [2, 0]]])
        cut = ends_in[:, 0] != ends_in[:, 1]
        pairs = ends[cut]
        pairs = np.where(ends_in[cut][:, :1], pairs, pairs[:, ::-1])  # (inside vertex, outside vertex)
        n = len(pts)
        keys, first = np.unique(pairs[:, 0] * n + pairs[:, 1], return_index=True)
        a_idx, b_idx = pairs[first, 0], pairs[first, 1]
        t = _segment_exit(scene, pts[a_idx], pts[b_idx])
        length = np.linalg.norm(pts[b_idx] - pts[a_idx], axis=1)
        at_a = t * length <= tol  # the inside vertex is on the sphere already
        index = np.where(at_a, a_idx, -1)
        fresh = ~at_a
        index[fresh] = n + np.arange(int(fresh.sum()))
        new_pts.append(pts[a_idx[fresh]] + t[fresh, None] * (pts[b_idx[fresh]] - pts[a_idx[fresh]]))
        if nrm is not None:
            na, nb = nrm[a_idx[fresh]], nrm[b_idx[fresh]]
            new_nrm.append(na + t[fresh, None] * (nb - na))

        def cut_point(i, j):
            """Index of the new vertex on edge (i, j), i inside, j outside."""
            return index[np.searchsorted(keys, i * n + j)]

        # rotate every mixed triangle to (i, j, k) with i the lone inside vertex (one in)
        # or k the lone outside vertex (two in), keeping its winding
        lone = np.where(
            n_in[(n_in == 1) | (n_in == 2)] == 1, np.argmax(m_in, axis=1), (np.argmin(m_in, axis=1) + 1) % 3
        )
        rot = mixed[np.arange(len(mixed))[:, None], (lone[:, None] + np.arange(3)) % 3]
        one = n_in[(n_in == 1) | (n_in == 2)] == 1
        i, j, k = rot[one].T
        kept.append(np.stack([i, cut_point(i, j), cut_point(i, k)], axis=1))
        i, j, k = rot[~one].T
        cjk, cik = cut_point(j, k), cut_point(i, k)
        kept.append(np.stack([i, j, cjk], axis=1))
        kept.append(np.stack([i, cjk, cik], axis=1))
    tri = np.concatenate(kept) if kept else np.zeros((0, 3), np.int64)
    tri = tri[(tri[:, 0] != tri[:, 1]) & (tri[:, 1] != tri[:, 2]) & (tri[:, 2] != tri[:, 0])]
    all_pts = np.concatenate([pts] + new_pts) if new_pts else pts
    all_nrm = None if nrm is None else (np.concatenate([nrm] + new_nrm) if new_nrm else nrm)
    used, tri = np.unique(tri, return_inverse=True)
    tri = tri.reshape(-1, 3)
    return all_pts[used], tri, (None if all_nrm is None else all_nrm[used])


def triangle_mesh(points, faces, normals=None) -> pv.PolyData:
    """A triangle PolyData (with unit point normals ``"Normals"`` if given)."""
    # imported on use: pyvista and VTK take about a second to import; only rendering and export need them
    import pyvista as pv

    faces = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    if len(faces) == 0:
        return pv.PolyData()
    mesh = pv.PolyData(np.asarray(points, float), np.hstack([np.full((len(faces), 1), 3), faces]).ravel())
    if normals is not None:
        n = np.asarray(normals, float)
        norm = np.linalg.norm(n, axis=1, keepdims=True)
        mesh.point_data["Normals"] = np.divide(n, norm, out=np.zeros_like(n), where=norm > 0)
        mesh.point_data.active_normals_name = "Normals"
    return mesh


#: cells kept beyond the last liquid cell by :func:`_liquid_crop`: the surface's vertices lie within one
#: cell of a liquid cell, and their normals' central differences reach one cell further
CROP_MARGIN = 3


class _Box:
    """The origin and spacing of a box of cells (what :func:`full_field` reads of a grid)."""

    def __init__(self, origin, spacing):
        self.origin, self.spacing = origin, spacing


def _liquid_crop(grid, phi, mirrors=NO_MIRRORS, level=0.0):
    r"""(box, field): ``phi`` cut to the cells above ``level`` grown by :data:`CROP_MARGIN` cells, and that
    box's origin and spacing; along a mirror axis the cut keeps the plane's side, so that the crop still
    unfolds (:func:`full_field`).  Outside it every cell is below ``level``, as the pad of
    :func:`_isosurface_arrays` is, so the isosurface is that of the whole field; the unfolding and the
    marching cubes then walk the liquid's box instead of the whole one (a trimer's is a tenth of it)."""
    phi = np.asarray(phi)
    above = phi > level
    if not above.any():
        return grid, phi
    lo, hi = [], []
    for a in range(phi.ndim):
        hit = np.flatnonzero(above.any(axis=tuple(b for b in range(phi.ndim) if b != a)))
        lo.append(0 if a in mirrors.axes else max(int(hit[0]) - CROP_MARGIN, 0))
        hi.append(min(int(hit[-1]) + CROP_MARGIN + 1, phi.shape[a]))
    h = float(grid.spacing)
    origin = np.array(grid.origin, dtype=float) + h * np.array(lo)
    return _Box(origin, h), phi[tuple(slice(a, b) for a, b in zip(lo, hi))]


def surface_arrays(scene, grid, phi, mirrors=NO_MIRRORS):
    """(points (n, 3), triangles (m, 3), point normals (n, 3) or None) of :func:`liquid_surface`,
    as plain arrays (no pyvista)."""
    field, origin = full_field(*_liquid_crop(grid, phi, mirrors), mirrors)
    made = _isosurface_arrays(field, origin, grid.spacing, level=0.0, pad_value=-1.0)
    if made is None:
        return np.zeros((0, 3)), np.zeros((0, 3), np.int64), None
    return clip_outside_spheres(scene, *made, tol=1e-10 * float(grid.spacing))


def liquid_surface(scene, grid, phi, mirrors=NO_MIRRORS) -> pv.PolyData:
    r"""The liquid-gas surface of the full scene: the :math:`\phi = 0` isosurface outside the spheres.

    ``grid`` and ``phi`` may be a mirror-reduced box (``mirrors`` as used by
    the simulation, e.g. ``result.state.mirrors``); the mesh is of the full
    scene.  The isosurface is clipped at the sharp sphere surfaces
    :math:`|x - c_s| \ge R_s` (module docstring: why; :func:`clip_outside_spheres`:
    how), so the boundary edges of the mesh are the contact lines and their
    vertices lie on the spheres.  Triangles only, vertices shared; point
    normals (``"Normals"``) point out of the liquid; point data
    ``"clearance"`` is the distance to the nearest sphere surface (>= 0 up to
    round-off).
    An empty PolyData where there is no interface.
    """
    out = triangle_mesh(*surface_arrays(scene, grid, phi, mirrors))
    if out.n_points:
        out.point_data["clearance"] = _sphere_clearance(scene, out.points)
    return out


def _mesh_arrays(mesh):
    """(points, triangles) of a pyvista mesh (other cells are triangulated)."""
    if mesh.n_cells == 0:
        return np.zeros((0, 3)), np.zeros((0, 3), np.int64)
    tri = mesh if mesh.is_all_triangles else mesh.triangulate()
    return np.asarray(tri.points, float), np.asarray(tri.faces, dtype=np.int64).reshape(-1, 4)[:, 1:]


def _triangles(mesh) -> np.ndarray:
    """(n, 3, 3) vertex coordinates of the mesh's triangles (other cells are triangulated)."""
    points, faces = _mesh_arrays(mesh)
    return points[faces]


def triangle_area(points, faces) -> float:
    """Sum of the areas of the triangles ``faces`` (m, 3) over ``points`` (n, 3)."""
    t = np.asarray(points, float)[np.asarray(faces, np.int64).reshape(-1, 3)]
    return float(0.5 * np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1).sum())


def liquid_gas_area(mesh) -> float:
    """Sum of the triangle areas of ``mesh`` (e.g. :func:`liquid_surface`)."""
    return triangle_area(*_mesh_arrays(mesh))


def enclosed_volume(mesh) -> float:
    r"""Signed volume :math:`\tfrac16\sum (v_0 \cdot v_1 \times v_2)` enclosed by a closed mesh.

    Positive for a closed surface whose triangles are wound with outward
    normals, as those of :func:`liquid_surface` around a free droplet.
    Meaningless for an open surface (a clipped bridge).
    """
    t = _triangles(mesh)
    return float(np.einsum("ij,ij->i", t[:, 0], np.cross(t[:, 1], t[:, 2])).sum() / 6.0)


def sphere_meshes(scene, resolution: int = 96) -> list[pv.PolyData]:
    """A triangulated sphere of each of the scene's spheres (``resolution`` points around)."""
    # imported on use: pyvista and VTK take about a second to import; only rendering and export need them
    import pyvista as pv

    return [
        pv.Sphere(
            radius=float(s.radius),
            center=tuple(float(c) for c in s.center),
            theta_resolution=int(resolution),
            phi_resolution=max(int(resolution) // 2, 8),
        )
        for s in scene.spheres
    ]


def wall_meshes(scene, size: float | None = None) -> list[pv.PolyData]:
    """A square patch of each wall, centred under the spheres' centroid, of side ``size`` (default three times
    the extent of the spheres), its normal the wall's."""
    # imported on use, as above
    import pyvista as pv

    c, r = scene.centers, scene.radii
    if size is None:
        size = 3.0 * float(np.ptp(np.vstack([c - r[:, None], c + r[:, None]]), axis=0).max())
    out = []
    for w in getattr(scene, "walls", ()):
        n = np.asarray(w.normal, float)
        centre = c.mean(axis=0) - w.distance(c.mean(axis=0)) * n
        out.append(pv.Plane(center=tuple(centre), direction=tuple(n), i_size=size, j_size=size))
    return out


# --------------------------------------------------------------------------
# Topology
# --------------------------------------------------------------------------


def _merged_faces(mesh, tol=None):
    """(points, triangles) of ``mesh`` with coincident points (within ``tol``) merged into one vertex."""
    return _merge_points(*_mesh_arrays(mesh), tol=tol)


def _merge_points(pts, faces, tol=None):
    """(points, triangles) with coincident points (within ``tol``) merged into one vertex.

    ``tol`` defaults to 1e-9 of the mesh size.  Triangles that collapse
    (two corners merged) are dropped; unused points are removed.
    """
    # imported on use: scipy.sparse adds to start-up; only this step needs it
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    pts, faces = np.asarray(pts, float), np.asarray(faces, np.int64).reshape(-1, 3)
    if len(faces) == 0:
        return np.zeros((0, 3)), np.zeros((0, 3), np.int64)
    if tol is None:
        tol = 1e-9 * max(float(np.ptp(pts, axis=0).max()), 1e-300)
    pairs = cKDTree(pts).query_pairs(r=tol, output_type="ndarray")
    if len(pairs):
        graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(pts), len(pts)))
        _, rep = connected_components(graph, directed=False)
        faces = rep[faces]
        merged = np.zeros((rep.max() + 1, 3))  # each merged vertex at the mean of its points
        np.add.at(merged, rep, pts)
        pts = merged / np.bincount(rep)[:, None]
    faces = faces[(faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 2] != faces[:, 0])]
    used, faces = np.unique(faces, return_inverse=True)
    return pts[used], faces.reshape(-1, 3)


def _unique_pairs(pairs):
    """``np.unique(pairs, axis=0, return_inverse=True, return_counts=True)`` for pairs of non-negative
    integers, by one integer key per pair (the same lexicographic order; a sort of structured rows is
    several times slower)."""
    pairs = np.asarray(pairs, np.int64)
    base = int(pairs.max(initial=0)) + 1
    keys, inverse, counts = np.unique(pairs[:, 0] * base + pairs[:, 1], return_inverse=True, return_counts=True)
    return np.column_stack([keys // base, keys % base]), inverse.ravel(), counts


def _edges(faces):
    """(unique undirected edges (e, 2), number of triangles on each, edge index of each triangle side)."""
    sides = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    edges, inverse, counts = _unique_pairs(np.sort(sides, axis=1))
    return edges, counts, inverse


def _count_loops(edges, n_points) -> int:
    """Connected components of the graph formed by ``edges`` (isolated points not counted)."""
    # imported on use: scipy.sparse adds to start-up; only this step needs it
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    if len(edges) == 0:
        return 0
    graph = coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(n_points, n_points))
    _, labels = connected_components(graph, directed=False)
    return int(len(np.unique(labels[np.unique(edges)])))


def euler_characteristic(mesh) -> int:
    r"""V - E + F of the triangle mesh (coincident points merged first; all its components together)."""
    pts, faces = _merged_faces(mesh)
    if len(faces) == 0:
        return 0
    edges, _, _ = _edges(faces)
    return int(len(pts) - len(edges) + len(faces))


def boundary_loops(mesh) -> int:
    """Number of closed boundary curves of the mesh: chains of edges used by one triangle only.

    For :func:`liquid_surface` these are the contact lines.  (Coincident
    points are merged first, so a mesh cut into pieces that share their
    cut edges has no boundary there.)
    """
    pts, faces = _merged_faces(mesh)
    if len(faces) == 0:
        return 0
    edges, counts, _ = _edges(faces)
    return _count_loops(edges[counts == 1], len(pts))


def surface_topology(mesh) -> list[dict]:
    """:func:`mesh_topology` of a pyvista mesh."""
    return mesh_topology(*_mesh_arrays(mesh))


def mesh_topology(points, faces) -> list[dict]:
    r"""Topology of each connected piece of a triangle mesh, largest area first (JSON-able).

    For every connected component (coincident points merged first):
    ``euler_characteristic`` :math:`\chi = V - E + F`; ``boundary_loops`` b,
    the closed boundary curves (contact lines for :func:`liquid_surface`);
    ``genus`` :math:`g = (2 - \chi - b)/2`, the number of handles, for an
    orientable surface (None where the piece is not a consistently oriented
    2-manifold, or the formula gives no integer); ``area``; ``closed``
    (b = 0); ``manifold`` (every edge on one or two triangles);
    ``oriented`` (the two triangles of every inner edge traverse it in
    opposite directions).  A free droplet is a sphere (chi 2, b 0, g 0), a
    pendular ring an annulus (chi 0, b 2, g 0), a torus has chi 0, b 0, g 1.
    """
    # imported on use: scipy.sparse adds to start-up; only this step needs it
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    pts, faces = _merge_points(points, faces)
    if len(faces) == 0:
        return []
    edges, counts, side_edge = _edges(faces)
    graph = coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(len(pts), len(pts)))
    _, vertex_label = connected_components(graph, directed=False)
    face_label = vertex_label[faces[:, 0]]
    edge_label = vertex_label[edges[:, 0]]
    # orientation: no directed side (u, v) may occur in two triangles
    sides = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    _, side_inverse, side_counts = _unique_pairs(sides)
    directed_dup = np.zeros(len(edges), bool)
    directed_dup[side_edge[side_counts[side_inverse] > 1]] = True
    t = pts[faces]
    areas = 0.5 * np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1)
    out = []
    for lab in np.unique(face_label):
        fsel = face_label == lab
        esel = edge_label == lab
        n_v = int(np.count_nonzero(vertex_label[np.unique(faces[fsel])] == lab))
        n_e, n_f = int(esel.sum()), int(fsel.sum())
        chi = n_v - n_e + n_f
        b = _count_loops(edges[esel & (counts == 1)], len(pts))
        manifold = bool(np.all(counts[esel] <= 2))
        oriented = bool(manifold and not np.any(directed_dup[esel]))
        twice_g = 2 - chi - b
        genus = twice_g // 2 if (manifold and oriented and twice_g >= 0 and twice_g % 2 == 0) else None
        out.append(
            {
                "euler_characteristic": int(chi),
                "boundary_loops": int(b),
                "genus": None if genus is None else int(genus),
                "area": float(areas[fsel].sum()),
                "closed": b == 0,
                "manifold": manifold,
                "oriented": oriented,
                "vertices": n_v,
                "edges": n_e,
                "triangles": n_f,
            }
        )
    out.sort(key=lambda d: -d["area"])
    return out

"""Connected liquid bodies and the spheres each one wets.

A body is a connected set of liquid cells: phi > 0 on the fluid side of the
sharp sphere surfaces (psi > 1/2), after a morphological opening by one cell
(3x3x3).  The opening removes the wall layers that adsorption raises to
phi > 0 on strongly wetting solids (at 0 deg a layer thinner than the
interface): they are not liquid bodies, and would otherwise join every body on
a sphere into one and report spurious droplets.  A body thicker than about two
interface widths (every resolved neck, ring or drop) survives the opening.
(Requiring cells clear of the diffuse wall instead, psi > 0.9, loses the thin
liquid of a ring between nearly touching spheres at coarse resolution and
breaks it into fragments.)  Each liquid-carrying cell (h(phi) > 0) outside
the bodies is given to the nearest body, so that the body volumes add up to
the total.  A sphere is wetted by a body when the body comes within 3
interface widths plus 2 cells of its surface.
"""

from __future__ import annotations

import numpy as np

from .. import kernels, lattice
from ..model import liquid_fraction
from ..symmetry import NO_MIRRORS

MORPHOLOGIES = {0: "free droplet", 1: "isolated drop", 2: "pendular ring", 3: "trimer"}


def morphology(n_spheres: int) -> str:
    """The name of a liquid body by the number of solids (spheres and walls) it binds:
    free droplet (0), isolated drop (1), pendular ring (2), trimer (3), cluster (4 or more)."""
    return MORPHOLOGIES.get(n_spheres, "cluster")


def body_labels(scene, grid, phi):
    """The liquid bodies of the box ``grid`` (no mirror images), without their regions: (core, wets).

    ``core`` labels the body cells (0 = none, b + 1 = body b): the liquid cells (phi > 0, psi > 1/2)
    after a morphological opening, grouped by the components of their dilation, so that two cores
    one cell apart are one body; ``wets[b]`` is the sorted list of solids body b wets (a core cell
    within 3 interface widths + 2 cells of the solid's surface; solid indices as the grid's distances
    have them: the spheres, then the walls).  The cheap part of
    :func:`body_regions`, for a test that needs only which spheres are bound together.
    """
    act = grid.active.astype(bool)
    liquid = act & (phi > 0) & (grid.psi > 0.5)
    labels = np.zeros(phi.shape, dtype=np.int32)
    box = _padded_box(liquid, 3)
    if box is None:
        return labels, []
    # face, edge and corner neighbours (3x3x3; the same rule on the (r, z) plane of an axisymmetric grid,
    # whose connected sets revolve into bodies), on the box of the liquid cells padded by 3: the opening
    # (2 cells) and the joining dilation (1) see nothing beyond it, so the labels are those of the whole
    # grid at a fraction of the cost
    core = lattice.opening(liquid[box], box=True)
    joined, n = kernels.label(lattice.dilate(core, box=True), box=True)
    inner = np.where(core, joined, 0).astype(np.int32)
    if n == 0:
        return labels, []
    # labels of the dilated components that hold no core cell are dropped
    present = np.unique(inner[inner > 0])
    if len(present) < n:
        remap = np.zeros(n + 1, dtype=inner.dtype)
        remap[present] = np.arange(1, len(present) + 1)
        inner = remap[inner]
        n = len(present)
    labels[box] = inner
    reach = 3.0 * grid.interface_width + 2.0 * grid.spacing
    d = grid.distances(scene)
    wets = [[s for s in range(len(d)) if np.any(d[s][box][inner == b + 1] < reach)] for b in range(n)]
    return labels, wets


def _padded_box(mask, pad):
    """The slices of the smallest box holding every True cell of ``mask``, widened by ``pad`` cells on
    each side (clipped to the array), or None when ``mask`` has no True cell."""
    box = []
    for axis in range(mask.ndim):
        other = tuple(a for a in range(mask.ndim) if a != axis)
        hit = np.flatnonzero(np.any(mask, axis=other))
        if hit.size == 0:
            return None
        box.append(slice(max(int(hit[0]) - pad, 0), min(int(hit[-1]) + pad + 1, mask.shape[axis])))
    return tuple(box)


#: cells around the bodies' box within which :func:`nearest_labels` is the exact nearest-body rule
REGION_PAD = 16


def nearest_labels(labels, pad=REGION_PAD) -> np.ndarray:
    """The label of the nearest labelled cell (Euclidean, between cell centres) of every cell of ``labels``
    (0 = none).  The distance transform runs on the box of the labelled cells grown by ``pad`` cells: it holds
    every labelled cell, so inside it the rule is exact.  A cell beyond it takes the label of the box's cell
    nearest to it (its indices clamped into the box), the body nearest to that cell.  Such cells lie ``pad``
    cells or more from every body: what liquid they hold (none but a film the bodies' opening dropped) goes to
    a body near them rather than the nearest; the transform of the whole box, which would place the boundaries
    between their regions exactly, cost 0.6-0.8 s per call on a trimer's box."""
    # imported on use: scipy.ndimage adds 0.2 s to start-up; only several bodies need it
    from scipy import ndimage

    box = _padded_box(labels > 0, pad)
    if box is None:
        return np.zeros_like(labels)
    sub = labels[box]
    _, nearest = ndimage.distance_transform_edt(sub == 0, return_indices=True)
    inner = sub[tuple(nearest)]
    if inner.shape == labels.shape:
        return inner
    clamp = [np.clip(np.arange(n) - s.start, 0, s.stop - s.start - 1) for n, s in zip(labels.shape, box)]
    return inner[np.ix_(*clamp)]


def body_regions(scene, grid, phi):
    r"""Bodies of the box ``grid`` itself (no mirror images): (regions, volumes, wets, core).

    ``regions`` is an int array over the grid, the index 0..n-1 of the body
    each cell belongs to (its own body for cells of a body, the nearest body
    for every other cell, so the regions tile the box); ``volumes[b]`` is the
    liquid volume :math:`\sum_{c \in b} V_c\psi_c h(\phi_c)` of region b (V_c = h^3, or the ring
    volume on an axisymmetric grid);
    ``wets[b]`` the sorted spheres body b wets; ``core`` the labelled body
    cells (0 = none, b + 1 = body b) of :func:`body_labels`.  ``regions`` is None when there is no body.
    """
    labels, wets = body_labels(scene, grid, phi)
    n = len(wets)
    if n == 0:
        return None, np.zeros(0), [], labels
    if n == 1:
        regions = np.zeros(labels.shape, dtype=labels.dtype)  # one body: every cell is nearest to it
    else:
        regions = nearest_labels(labels) - 1
    act = grid.active.astype(bool)
    dv = np.where(act, grid.cell_volume * grid.psi * liquid_fraction(phi), 0.0)
    volumes = np.bincount(regions.ravel(), weights=dv.ravel(), minlength=n)
    return regions, volumes, wets, labels


def liquid_bodies(scene, grid, phi, mirrors=NO_MIRRORS) -> list[dict]:
    """[{"volume": V_b, "spheres": [indices], "morphology": name}, ...] of the full scene, largest body first
    (and ``walls``, the walls it wets, in a scene with walls; the morphology counts the solids it binds:
    a body between a sphere and a wall is a pendular ring).

    On a reduced (mirror) box, a body that touches a mirror plane is joined to
    its image across it; every other image is a body of its own.  A body
    touching the planes K stands for 2^(k - |K|) bodies of the full scene,
    each of volume 2^|K| V_b.  Each entry also has ``region``, the index of
    the body in :func:`body_regions` of the box (shared by its images).
    """
    regions, volumes, wets, labels = body_regions(scene, grid, phi)
    if regions is None:
        return []
    bodies = []
    n = len(scene.spheres)
    images = mirrors.images(n, with_axes=True)
    for b in range(len(volumes)):
        cells = labels == b + 1
        touched = frozenset(a for a in mirrors.axes if np.any(np.take(cells, 0, axis=a)))
        full = {}
        for _, perm, axes in images:
            key = axes - touched  # images differing by touched planes are one body
            # a mirror in use maps every wall onto itself (phasefield.symmetry)
            full.setdefault(key, set()).update(perm[s] if s < n else s for s in wets[b])
        for solids in full.values():
            body = {
                "volume": float(volumes[b]) * 2 ** len(touched),
                "spheres": sorted(s for s in solids if s < n),
                "morphology": morphology(len(solids)),
                "region": b,
            }
            if getattr(scene, "walls", ()):
                body["walls"] = sorted(s - n for s in solids if s >= n)
            bodies.append(body)
    bodies.sort(key=lambda x: -x["volume"])
    return bodies


def neck_partition(scene, grid, phi, groups) -> np.ndarray:
    r"""Regions that cut the liquid of ``phi`` at its necks into pieces, one per group of spheres.

    Used when a bridge ruptures: ``groups`` are the sets of spheres that stay
    together (e.g. [[0], [1]] when the bridge 0-1 breaks).  The neck of a bridge
    is where the liquid is thinnest, i.e. a saddle of the inscribed distance
    :math:`d(x)` (distance from a liquid cell to the nearest gas cell): the
    liquid is split by a watershed of :math:`-d` flooded from the cells next
    to each group's spheres, so the boundary between two pieces runs through
    the narrowest section between them.  Every other cell goes to the nearest
    piece.  Returns an int array over the grid, the group index of each cell.
    """
    # imported on use: scikit-image adds about 0.3 s to start-up, scipy.ndimage 0.2 s; only a split needs them
    from scipy import ndimage
    from skimage.segmentation import watershed

    act = grid.active.astype(bool)
    liquid = act & (phi > 0)
    gas = act & (phi <= 0) & (grid.psi > 0.5)
    depth = ndimage.distance_transform_edt(~gas)
    d = grid.distances(scene)
    reach = 3.0 * grid.interface_width + 2.0 * grid.spacing
    owner = np.argmin(d, axis=0)  # nearest sphere of every cell
    markers = np.zeros(phi.shape, dtype=np.int32)
    for k, group in enumerate(groups):
        for s in group:
            markers[liquid & (owner == s) & (d[s] < reach)] = k + 1
    if not markers.any():
        return np.zeros(phi.shape, dtype=np.intp)
    pieces = watershed(-depth, markers, mask=liquid | (markers > 0))
    _, nearest = ndimage.distance_transform_edt(pieces == 0, return_indices=True)
    return (pieces[tuple(nearest)] - 1).astype(np.intp)


def cut_at_region_boundaries(grid, phi, regions, width, within=None) -> np.ndarray:
    """``phi`` with gas (-1) within ``width`` of every boundary between two regions (a copy);
    with ``within`` (another region array), only of boundaries inside one of its regions."""
    boundary = np.zeros(phi.shape, dtype=bool)
    for a in range(3):
        lo = [slice(None)] * 3
        hi = [slice(None)] * 3
        lo[a], hi[a] = slice(0, -1), slice(1, None)
        diff = regions[tuple(lo)] != regions[tuple(hi)]
        if within is not None:
            diff &= within[tuple(lo)] == within[tuple(hi)]
        boundary[tuple(lo)] |= diff
        boundary[tuple(hi)] |= diff
    if not boundary.any():
        return np.array(phi, copy=True)
    n = max(1, int(np.ceil(width / grid.spacing)))
    band = lattice.dilate(boundary, iterations=n)
    return np.where(band & grid.active.astype(bool), -1.0, phi)

r"""One volume per liquid body: the constraints of a warm-started fixed-volume relaxation.

A sweep step starts from the previous equilibrium carried onto the moved
spheres.  Each liquid body keeps its own volume from step to step
(:class:`~phasefield.solvers.constraints.BodyVolumes`, one region of space per
body); bodies about to touch share one volume (:func:`pool_close_bodies`);
bodies that merged during a relaxation pool their volumes
(:func:`merged_body_volumes`); when a bridge breaks, each piece keeps the
liquid on its side of the neck (:func:`split_body_volumes`).  The total is
always rescaled to the scene's volume, so it is conserved to round-off.
"""

from __future__ import annotations

import numpy as np

from .analysis import topology
from .solvers.constraints import BodyVolumes, components, match_bodies, volume_density


def carried_body_volumes(scene, g, phi, mirrors, previous, total=None):
    """One volume constraint per liquid body of the carried field ``phi`` on ``g``
    (:mod:`phasefield.solvers.constraints`): each body keeps the volume of the
    body of ``previous`` (full-scene bodies) it continues.  Targets are scaled
    to add up to the scene's volume exactly.  None when there is at most one body.
    """
    regions, volumes, _, labels = topology.body_regions(scene, g, phi)
    if regions is None or len(volumes) < 2:
        return None
    carried = topology.liquid_bodies(scene, g, phi, mirrors)
    matched = match_bodies(previous or [], carried)
    targets = np.array(volumes, dtype=float)
    images: dict[int, list[float]] = {}
    for b, target in zip(carried, matched):
        if target is not None and b["volume"] > 0:
            # a full-scene body is 2^|touched mirrors| times its region in the reduced box
            images.setdefault(b["region"], []).append(target * volumes[b["region"]] / b["volume"])
    for r, ts in images.items():
        targets[r] = float(np.mean(ts))
    total = scene.volume / mirrors.factor if total is None else total
    targets *= total / targets.sum()
    regions, targets = pool_close_bodies(g, regions, targets, labels, 2.0 * g.interface_width + 2.0 * g.spacing)
    return BodyVolumes(regions, targets) if len(targets) > 1 else None


def pool_close_bodies(g, regions, targets, labels, reach):
    """Bodies closer than ``reach`` share one volume constraint.

    A constraint region is a fixed piece of space; a body that grows across
    the boundary into its neighbour's region would be held back by a spurious
    pressure jump there.  That can only happen to bodies about to touch, which
    coalesce within the step anyway, so they are given one volume (and one
    pressure) before they do.
    """
    # imported on use: scipy.ndimage adds 0.2 s to start-up; only several bodies need it
    from scipy import ndimage

    n = len(targets)
    edges = []
    pad = int(np.ceil(reach / g.spacing)) + 1
    for a in range(n):
        # the cells within reach of body a, by the distance transform of its box grown by the reach (no cell
        # beyond it is that near)
        box = topology._padded_box(labels == a + 1, pad)
        if box is None:
            continue
        sub = labels[box]
        near = ndimage.distance_transform_edt(sub != a + 1) * g.spacing <= reach
        edges.extend((a, int(b) - 1) for b in np.unique(sub[near & (sub > 0)]) if b - 1 != a)
    mapping = components(n, edges)
    if mapping.max() + 1 == n:
        return regions, targets
    return mapping[regions], np.bincount(mapping, weights=targets, minlength=int(mapping.max()) + 1)


def topology_signature(scene, g, phi):
    """(number of bodies, pairs of spheres bridged, spheres of each body) of the box ``g`` itself."""
    _, wets = topology.body_labels(scene, g, phi)  # the bodies without their regions: the cheap part
    pairs = {(i, j) for w in wets for i in w for j in w if i < j}
    return len(wets), frozenset(pairs), [list(w) for w in wets]


def axis_bridged(scene, g, phi, mirrors) -> frozenset:
    """The pairs (i, j) of spheres with liquid (phi > 0) at the middle of their gap on the line of their
    centres, and of a sphere i and wall k (j = n + k) on the wall's normal through the centre: the pairs the
    measures call bridged (a neck radius, :func:`phasefield.analysis.measures.neck_radius`,
    :func:`~phasefield.analysis.measures.wall_neck_radius`), one sample each."""
    n = len(scene.spheres)
    walls = getattr(scene, "walls", ())
    pairs = [(i, j) for i in range(n) for j in range(i + 1, n)]
    # a sphere and wall k (solid n + k): the middle of the gap on the wall's normal through the centre
    pairs += [(i, n + k) for k in range(len(walls)) for i in range(n)]
    if not pairs:
        return frozenset()
    c, r = scene.centers, scene.radii
    mids = []
    for i, j in pairs:
        if j >= n:
            normal = np.asarray(walls[j - n].normal, float)
            gap = float(walls[j - n].distance(c[i])) - r[i]
            mids.append(c[i] - normal * (r[i] + 0.5 * gap))
            continue
        axis = (c[j] - c[i]) / np.linalg.norm(c[j] - c[i])
        gap = np.linalg.norm(c[j] - c[i]) - r[i] - r[j]
        mids.append(c[i] + axis * (r[i] + 0.5 * gap))
    values = g.sample(phi, np.array(mids), mirrors)
    return frozenset(p for p, v in zip(pairs, values) if v > 0)


def ruptures(before, after) -> bool:
    """A body split or a bridged pair lost between two signatures."""
    return after[0] > before[0] or bool(before[1] - after[1])


def split_body_volumes(scene, g, carried, before, after, constraint, total):
    """(constraint, old regions) for the pieces of the bodies that broke, or None if none did.

    ``before`` and ``after`` are topology signatures of the carried field and
    of the field that showed the rupture.  Each body of ``carried`` whose
    bridges were lost is cut by :func:`~phasefield.analysis.topology.neck_partition`
    into the groups of its spheres that stay joined; each piece gets the share
    of the body's volume that lies on its side of the neck.  Other bodies keep
    their regions and volumes.
    """
    regions, volumes, wets, _ = topology.body_regions(scene, g, carried)
    if regions is None:
        return None
    density = volume_density(carried, g.psi, g.active.astype(bool), g.spacing)
    old = constraint.targets if constraint is not None and constraint.count == len(volumes) else volumes
    kept = before[1] & after[1]
    new = regions.copy()
    targets = [float(v) for v in old]
    for b, spheres in enumerate(wets):
        groups = joined_groups(spheres, kept)
        if len(groups) < 2:
            continue
        inside = regions == b
        sub = topology.neck_partition(scene, g, np.where(inside, carried, -1.0), groups)
        share = np.bincount(sub[inside], weights=density[inside], minlength=len(groups))
        if np.count_nonzero(share > 0) < 2:
            continue
        body_target = targets[b]
        for k in range(len(groups)):
            if k == 0:
                targets[b] = body_target * share[0] / share.sum()
            else:
                new[inside & (sub == k)] = len(targets)
                targets.append(body_target * share[k] / share.sum())
    if len(targets) == len(volumes):
        return None
    targets = np.array(targets)
    return BodyVolumes(new, targets * (total / targets.sum())), regions


def joined_groups(spheres, pairs) -> list[list[int]]:
    """Connected components of ``spheres`` under the bridged ``pairs``."""
    index = {s: k for k, s in enumerate(spheres)}
    label = components(len(spheres), [(index[i], index[j]) for i, j in pairs if i in index and j in index])
    groups: dict[int, list[int]] = {}
    for s, lab in zip(spheres, label):
        groups.setdefault(int(lab), []).append(s)
    return sorted(groups.values())


def merged_body_volumes(scene, g, phi, constraint):
    """The constraint for the relaxed field if bodies merged across constraint regions (else None).

    Regions joined by a body become one group holding the sum of their
    volumes; a group holding several bodies (a split in the same relaxation)
    shares its volume among them in proportion to their present volumes.
    """
    regions, volumes, _, labels = topology.body_regions(scene, g, phi)
    if regions is None:
        return None
    spans = [np.unique(constraint.regions[labels == k + 1]) for k in range(len(volumes))]
    if all(len(sp) <= 1 for sp in spans):
        return None
    group = components(constraint.count, [(int(sp[0]), int(r)) for sp in spans for r in sp[1:]])
    group_target = np.bincount(group, weights=constraint.targets, minlength=int(group.max()) + 1)
    group_of_body = [int(group[sp[0]]) if len(sp) else None for sp in spans]
    targets = np.array(volumes, dtype=float)
    for grp, tot in enumerate(group_target):
        members = [k for k, gk in enumerate(group_of_body) if gk == grp]
        held = sum(volumes[k] for k in members)
        for k in members:
            targets[k] = tot * volumes[k] / held if held > 0 else tot / len(members)
    targets *= constraint.total / targets.sum()
    return BodyVolumes(regions, targets)

"""Connected liquid bodies and the spheres each one wets.

A body is a connected set of liquid cells, phi > 0, clear of the diffuse walls (psi > 0.9, i.e. more than
about 1.5 wall widths from every solid).  Inside the walls phi is raised by
adsorption on wetting solids (at 0 deg a wall layer thinner than the interface
reaches phi > 0); such layers are not liquid bodies, and counting them would
report spurious droplets.  Each liquid-carrying cell (h(phi) > 0) outside the
bodies is given to the nearest body, so that the body volumes add up to the
total.  A sphere is wetted by a body when the body comes within 3 interface
widths plus 2 cells of its surface.
"""
from __future__ import annotations

import numpy as np
from scipy import ndimage

from ..model import liquid_fraction
from ..symmetry import NO_MIRRORS

STRUCTURE = ndimage.generate_binary_structure(3, 3)   # face, edge and corner neighbours

MORPHOLOGIES = {0: "free droplet", 1: "isolated drop", 2: "pendular ring", 3: "trimer"}


def morphology(n_spheres: int) -> str:
    """The name of a liquid body by the number of spheres it binds:
    free droplet (0), isolated drop (1), pendular ring (2), trimer (3), cluster (4 or more)."""
    return MORPHOLOGIES.get(n_spheres, "cluster")


def liquid_bodies(scene, grid, phi, mirrors=NO_MIRRORS) -> list[dict]:
    """[{"volume": V_b, "spheres": [indices], "morphology": name}, ...] of the full scene, largest body first.

    On a reduced (mirror) box, a body that touches a mirror plane is joined to
    its image across it; every other image is a body of its own.  A body
    touching the planes K stands for 2^(k - |K|) bodies of the full scene,
    each of volume 2^|K| V_b.
    """
    act = grid.active.astype(bool)
    core = act & (phi > 0) & (grid.psi > 0.9)
    joined, n = ndimage.label(ndimage.binary_dilation(core, structure=STRUCTURE), structure=STRUCTURE)
    labels = np.where(core, joined, 0)
    if n == 0:
        return []
    _, nearest = ndimage.distance_transform_edt(labels == 0, return_indices=True)
    owner = labels[tuple(nearest)]
    dv = np.where(act, grid.spacing ** 3 * grid.psi * liquid_fraction(phi), 0.0)
    volumes = ndimage.sum(dv, owner, index=np.arange(1, n + 1))
    reach = 3.0 * grid.interface_width + 2.0 * grid.spacing
    d = grid.distances(scene)
    bodies = []
    images = mirrors.images(len(scene.spheres), with_axes=True)
    for b in range(1, n + 1):
        cells = labels == b
        wets = [s for s in range(len(scene.spheres)) if np.any(d[s][cells] < reach)]
        touched = frozenset(a for a in mirrors.axes if np.any(np.take(cells, 0, axis=a)))
        full = {}
        for _, perm, axes in images:
            key = axes - touched          # images differing by touched planes are one body
            full.setdefault(key, set()).update(perm[s] for s in wets)
        for spheres in full.values():
            bodies.append({"volume": float(volumes[b - 1]) * 2 ** len(touched), "spheres": sorted(spheres),
                           "morphology": morphology(len(spheres))})
    bodies.sort(key=lambda x: -x["volume"])
    return bodies

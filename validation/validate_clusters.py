"""Clusters of four and five spheres, and three on a floor: pendular rings against exact bridges, and the
funicular bodies of configs/tetrahedron.yaml, configs/pyramid.yaml and configs/spheres_on_wall.yaml with what
they cost.

A regular tetrahedron (4 spheres, 6 close pairs), a square pyramid (5 spheres, 8 close pairs; the base's
diagonals are not close) and a sphere resting on two spheres on a floor (3 close pairs and 2 sphere-floor
pairs, 0.1 above it) of unit spheres, every neighbour's surface 0.05 away, contact angle 20 degrees:

* rings: 0.02 of water per close pair, started as rings (``liquid.initial: rings``), at ``--rings-cells``
  cells per meniscus; each ring should be the exact bridge of 0.02 (two spheres at gap 0.05,
  phasefield.exact; a sphere 0.1 above the floor, phasefield.exact.plate), so the force on every sphere the
  vector sum of its rings' exact forces, and the floor's the sum of its rings';
* funicular: the configs' bodies (0.4, 1.2 and 0.6, ``liquid.initial: funicular``) at the default
  resolution, with the morphology found, the pressure, the force on each sphere (and on the floor), the
  iterations and the wall time of the relaxation (``simulate``, kernels cached).

    python validation/validate_clusters.py     # docs/validation.md, "Larger clusters" (printed)

Cost on 2 cores: about 3 minutes.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from phasefield import load_scene, simulate
from phasefield.builders import cluster, on_wall_centers, pyramid_centers, tetrahedron_centers
from phasefield.exact import bridge_fixed_volume
from phasefield.exact.plate import bridge_sphere_plate
from phasefield.geometry import surface_gaps

ROOT = Path(__file__).resolve().parents[1]
THETA, GAP, RING, WALL_GAP = 20.0, 0.05, 0.02, 0.1
SHAPES = {
    "tetrahedron": tetrahedron_centers,
    "pyramid": pyramid_centers,
    "spheres_on_wall": lambda gap: on_wall_centers(gap, WALL_GAP),
}
FLOOR = [{"point": [0, 0, 0], "normal": [0, 0, 1], "contact_angle": THETA}]


def rings(name, cells):
    centers = SHAPES[name](GAP)
    pairs = sorted(p for p, g in surface_gaps(centers, np.ones(len(centers))).items() if g < GAP + 1e-9)
    walls = FLOOR if name == "spheres_on_wall" else None
    on_floor = [i for i, c in enumerate(centers) if walls and c[2] - 1.0 < WALL_GAP + 1e-9]
    t = time.perf_counter()
    res = simulate(
        cluster(
            centers,
            THETA,
            volume=RING * (len(pairs) + len(on_floor)),
            initial="rings",
            grid={"cells_per_meniscus": cells},
            walls=walls,
        )
    )
    wall = time.perf_counter() - t
    bridge = bridge_fixed_volume(RING, GAP, THETA)
    exact = np.zeros((len(centers), 3))
    for i, j in pairs:
        u = (centers[j] - centers[i]) / np.linalg.norm(centers[j] - centers[i])
        exact[i] += bridge.force * u
        exact[j] -= bridge.force * u
    plate = bridge_sphere_plate(RING, WALL_GAP, THETA, THETA) if on_floor else None
    for i in on_floor:
        exact[i, 2] -= plate.force
    forces = np.array([s["force"] for s in res.spheres])
    err = np.linalg.norm(forces - exact, axis=1).max() / np.linalg.norm(exact, axis=1).max()
    dp = max(
        abs(b["laplace_pressure"] / (plate if b.get("walls") else bridge).laplace_pressure - 1) for b in res.clusters
    )
    floor = ""
    if on_floor:
        floor = f"  floor force error {100 * (res.walls[0]['force'][2] / (len(on_floor) * plate.force) - 1):+5.2f}%"
    print(
        f"{name:<12} rings {len(res.clusters)}/{len(pairs) + len(on_floor)}  |F| exact {np.linalg.norm(exact[0]):7.4f}  "
        f"force error {100 * err:5.2f}%  pressure error {100 * dp:5.2f}%{floor}  its {res.iterations:4d}  "
        f"wall {wall:5.1f} s",
        flush=True,
    )


def funicular(name):
    scene = load_scene(ROOT / "configs" / f"{name}.yaml")
    t = time.perf_counter()
    res = simulate(scene)
    wall = time.perf_counter() - t
    forces = np.array([s["force"] for s in res.spheres] + [w["force"] for w in res.walls])
    bodies = "; ".join(
        f"{b['morphology']} over {b['spheres']}" + (f" and walls {b['walls']}" if b.get("walls") else "")
        for b in res.clusters
    )
    body = res.clusters[0]
    wall_forces = ", ".join(f"{np.linalg.norm(w['force']):.3f}" for w in res.walls)
    on = f" (walls: |F| {wall_forces})" if res.walls else ""
    print(
        f"{name:<12} V {scene.volume:g}: {len(res.clusters)} bodies ({bodies}), "
        f"dp {body['laplace_pressure']:.4f}, |F| "
        f"{', '.join(f'{f:.3f}' for f in np.linalg.norm(forces[: len(res.spheres)], axis=1))}{on}, "
        f"sum of forces {np.linalg.norm(forces.sum(axis=0)):.1e}, {res.settings['active_cells']:,} active cells, "
        f"its {res.iterations}, wall {wall:.1f} s",
        flush=True,
    )


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rings-cells", type=float, default=12.0)
    ap.add_argument("--shapes", nargs="*", default=list(SHAPES), choices=list(SHAPES))
    args = ap.parse_args(argv)
    for name in args.shapes:
        rings(name, args.rings_cells)
    for name in args.shapes:
        funicular(name)


if __name__ == "__main__":
    main()

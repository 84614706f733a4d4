"""Clusters of four and five spheres: pendular rings against exact two-sphere bridges, and the funicular
bodies of configs/tetrahedron.yaml and configs/pyramid.yaml with what they cost.

A regular tetrahedron (4 spheres, 6 close pairs) and a square pyramid (5 spheres, 8 close pairs; the base's
diagonals are not close) of unit spheres, every neighbour's surface 0.05 away, contact angle 20 degrees:

* rings: 0.02 of water per close pair, started as rings (``liquid.initial: rings``), at ``--rings-cells``
  cells per meniscus; each ring should be the exact bridge of 0.02 at gap 0.05 (phasefield.exact), so the
  force on every sphere the vector sum of its rings' exact forces;
* funicular: the configs' bodies (0.4 and 1.2, ``liquid.initial: funicular``) at the default resolution,
  with the morphology found, the pressure, the force on each sphere, the iterations and the wall time of
  the relaxation (``simulate``, kernels cached).

    python validation/validate_clusters.py     # docs/validation.md, "Larger clusters" (printed)

Cost on 2 cores: about 2 minutes.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from phasefield import load_scene, simulate
from phasefield.builders import cluster, pyramid_centers, tetrahedron_centers
from phasefield.exact import bridge_fixed_volume
from phasefield.geometry import surface_gaps

ROOT = Path(__file__).resolve().parents[1]
THETA, GAP, RING = 20.0, 0.05, 0.02
SHAPES = {"tetrahedron": tetrahedron_centers, "pyramid": pyramid_centers}


def rings(name, cells):
    centers = SHAPES[name](GAP)
    pairs = sorted(p for p, g in surface_gaps(centers, np.ones(len(centers))).items() if g < GAP + 1e-9)
    t = time.perf_counter()
    res = simulate(
        cluster(centers, THETA, volume=RING * len(pairs), initial="rings", grid={"cells_per_meniscus": cells})
    )
    wall = time.perf_counter() - t
    bridge = bridge_fixed_volume(RING, GAP, THETA)
    exact = np.zeros((len(centers), 3))
    for i, j in pairs:
        u = (centers[j] - centers[i]) / np.linalg.norm(centers[j] - centers[i])
        exact[i] += bridge.force * u
        exact[j] -= bridge.force * u
    forces = np.array([s["force"] for s in res.spheres])
    err = np.linalg.norm(forces - exact, axis=1).max() / np.linalg.norm(exact, axis=1).max()
    dp = max(abs(b["laplace_pressure"] / bridge.laplace_pressure - 1) for b in res.clusters)
    print(
        f"{name:<12} rings {len(res.clusters)}/{len(pairs)}  |F| exact {np.linalg.norm(exact[0]):7.4f}  "
        f"force error {100 * err:5.2f}%  pressure error {100 * dp:5.2f}%  its {res.iterations:4d}  "
        f"wall {wall:5.1f} s",
        flush=True,
    )


def funicular(name):
    scene = load_scene(ROOT / "configs" / f"{name}.yaml")
    t = time.perf_counter()
    res = simulate(scene)
    wall = time.perf_counter() - t
    forces = np.array([s["force"] for s in res.spheres])
    body = res.clusters[0]
    print(
        f"{name:<12} V {scene.volume:g}: {len(res.clusters)} body ({body['morphology']} over {body['spheres']}), "
        f"dp {body['laplace_pressure']:.4f}, |F| {', '.join(f'{f:.3f}' for f in np.linalg.norm(forces, axis=1))}, "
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

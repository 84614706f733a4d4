"""What a sweep costs on the 3-D grid, with one volume per liquid body relaxed on the narrow band (the
default) and on the whole box (the baseline), or with the bulk-Hessian preconditioner (the default) and the
diagonal metric (``--ways band diagonal``), in the same process after a warm-up that compiles every kernel.

Two sweeps at the default resolution (22 cells per meniscus), each run both ways:

* pull-off: two unit spheres, contact angle 30 deg, V 0.05, gap 0.1 at the start, the upper sphere pulled
  along the axis in steps of 0.05 to the fold (``grid.axisymmetric: false``, the 3-D grid; the rupture located
  by bisection to step/8);
* trimer: three unit spheres on an equilateral triangle (gaps 0.05), contact angle 20 deg, V 0.3 (one
  funicular body), spheres 1 and 2 pulled radially away from the centroid in steps of 0.05 until the first
  rupture (located to step/8).

A sweep's states after a rupture hold one volume per piece: those relaxations are where the two ways differ.
Printed per sweep and way: the states relaxed, the wall time, the rupture displacement, and the force on sphere
0 and the pressure at the last state; then the ratio of the times and the differences of the results.

    python benchmarks/bench_sweeps_3d.py                  # both sweeps (about 10 min on 2 cores)
    python benchmarks/bench_sweeps_3d.py --sweeps pull-off --cells 14
    python benchmarks/bench_sweeps_3d.py --ways diagonal band   # the preconditioner against the diagonal
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time

import numpy as np

from phasefield import relaxation
from phasefield.builders import three_spheres, two_spheres
from phasefield.studies.sweep import run_sweep


def pull_off(cells):
    return two_spheres(
        30.0,
        0.1,
        volume=0.05,
        grid={"axisymmetric": False, "cells_per_meniscus": cells},
        sweep={
            "move": [1],
            "direction": [0, 0, 1],
            "step": 0.05,
            "max_displacement": 0.6,
            "rupture_tolerance": 0.05 / 8,
        },
    )


def trimer(cells):
    return three_spheres(
        20.0,
        0.05,
        volume=0.3,
        grid={"cells_per_meniscus": cells},
        sweep={
            "move": [1, 2],
            "direction": "radial",
            "step": 0.05,
            "max_displacement": 0.6,
            "rupture_tolerance": 0.05 / 8,
        },
    )


SWEEPS = {"pull-off": pull_off, "trimer": trimer}


#: the ways a sweep is run: (bodies held on the band, solver.preconditioner); the first given is the baseline
WAYS = {"whole box": (False, "bulk_hessian"), "band": (True, "bulk_hessian"), "diagonal": (True, "diagonal")}


def timed(scene, bodies_on_band, preconditioner):
    relaxation.BODIES_ON_BAND = bodies_on_band
    scene = dataclasses.replace(scene, solver=dataclasses.replace(scene.solver, preconditioner=preconditioner))
    try:
        t = time.perf_counter()
        result = run_sweep(scene)
        return result, time.perf_counter() - t
    finally:
        relaxation.BODIES_ON_BAND = True


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sweeps", nargs="+", choices=list(SWEEPS), default=list(SWEEPS))
    ap.add_argument("--cells", type=float, default=22.0, help="cells per meniscus (default 22, the default)")
    ap.add_argument(
        "--ways",
        nargs=2,
        choices=list(WAYS),
        default=["whole box", "band"],
        help="the baseline and the way compared with it (whole box: bodies on the whole box; band: the defaults; "
        "diagonal: the defaults with solver.preconditioner: diagonal)",
    )
    args = ap.parse_args(argv)
    # warm-up: compile or load every kernel the sweeps use
    run_sweep(pull_off(6.0))
    print(
        f"{'sweep':9s} {'bodies':11s} {'states':>6s} {'wall s':>8s} {'rupture':>10s} {'F0 last':>12s} {'dp last':>12s}"
    )
    for name in args.sweeps:
        scene = SWEEPS[name](args.cells)
        runs = {}
        for way in args.ways:
            res, wall = timed(scene, *WAYS[way])
            last = res.steps[-1]
            runs[way] = (res, wall)
            print(
                f"{name:9s} {way:11s} {len(res.steps):6d} {wall:8.1f} {res.rupture_displacement!s:>10.8s} "
                f"{np.linalg.norm(last['forces'][0]):12.7f} {last['laplace_pressure']:12.7f}"
            )
        (a, ta), (b, tb) = runs[args.ways[0]], runs[args.ways[1]]
        fa, fb = np.linalg.norm(a.steps[-1]["forces"][0]), np.linalg.norm(b.steps[-1]["forces"][0])
        print(
            f"{name:9s} {args.ways[1]} / {args.ways[0]}: time {tb / ta:.2f}; rupture differs by "
            f"{abs((b.rupture_displacement or 0) - (a.rupture_displacement or 0)):.2g} "
            f"(tolerance {scene.sweep.rupture_tolerance:.2g}); last force by {abs(fb / fa - 1):.1e} relative"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())

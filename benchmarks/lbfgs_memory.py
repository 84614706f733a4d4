"""What the L-BFGS memory (``solver.history``) costs and buys: the 12 exact two-sphere cases of
benchmarks/accuracy_cost.py at one resolution, relaxed with each memory, on the 3-D grid.

Each iteration's two-loop recursion streams 2m grid-sized vectors (m = the memory): on a 3-D grid of
10^5-10^6 cells it, not the stencil, dominates an iteration.  A longer memory gives a better search
direction (fewer iterations); this measures which wins.

    python benchmarks/lbfgs_memory.py                       # memories 4 6 10, 22 cells per meniscus
    python benchmarks/lbfgs_memory.py --memories 3 5 8 --level 14

It prints the table of docs/lbfgs_memory.txt, behind the default ``solver.history`` of 4.  Cost: about
2 min on 2 cores (28-37 s of solves per memory there).
"""

from __future__ import annotations

import argparse
import sys
import time

from phasefield import exact, simulate
from phasefield.builders import two_spheres

CASES = [(th, v, gap) for th in (0.0, 30.0, 60.0) for v in (0.01, 0.1) for gap in (0.0, 0.1)]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--memories", type=int, nargs="+", default=[4, 6, 10])
    ap.add_argument("--level", type=float, default=22.0, help="cells per meniscus length")
    args = ap.parse_args(argv)
    simulate(
        two_spheres(30.0, 0.1, volume=0.05, grid={"cells_per_meniscus": 8, "axisymmetric": False})
    )  # compile / load the cache
    print(
        f"{'theta':>5s} {'V':>5s} {'gap':>4s} "
        + " ".join(f"{'m=' + str(m) + ' its':>9s} {'time s':>7s} {'F err':>8s}" for m in args.memories)
    )
    totals = {m: [0.0, 0] for m in args.memories}
    worst = {m: 0.0 for m in args.memories}
    for th, v, gap in CASES:
        exact_force = exact.bridge_fixed_volume(v, gap, th).force
        cols = []
        for m in args.memories:
            sc = two_spheres(
                th, gap, volume=v, grid={"cells_per_meniscus": args.level, "axisymmetric": False}, solver={"history": m}
            )
            t = time.perf_counter()
            r = simulate(sc)
            t = time.perf_counter() - t
            err = abs(r.spheres[0]["force"][2]) / exact_force - 1.0
            totals[m][0] += r.convergence["solve_time_s"]
            totals[m][1] += r.iterations
            worst[m] = max(worst[m], abs(err))
            cols.append(f"{r.iterations:9d} {r.convergence['solve_time_s']:7.2f} {err:+8.3%}")
        print(f"{th:5.0f} {v:5.2f} {gap:4.1f} " + " ".join(cols), flush=True)
    print("total solve time / iterations, worst |force error|:")
    for m in args.memories:
        print(f"  m = {m:2d}: {totals[m][0]:7.2f} s, {totals[m][1]:5d} iterations, {worst[m]:.3%}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

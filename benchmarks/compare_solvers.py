#!/usr/bin/env python
"""Benchmark the two relaxation schemes on the same scenes.

For each case, runs ``lbfgs`` (the default) and ``cahn-hilliard`` from the same
initial field and prints iterations, energy evaluations, solve time (JIT
excluded: a warm-up runs first) and how far apart their equilibria are, with
the force error against the exact Young-Laplace bridge.  It reproduces the
table of docs/performance.md, "The two solvers" (14 cells per meniscus).

    python benchmarks/compare_solvers.py          # 14 cells per meniscus
    python benchmarks/compare_solvers.py 22       # another resolution

Cost: about a minute on 2 cores at 14 cells per meniscus (docs/performance.md, "The two solvers": 0.2-2.4 s a case with
lbfgs, 2-35 s with cahn-hilliard).
"""

from __future__ import annotations

import argparse
import sys

from phasefield.analysis.measures import axial_force
from phasefield.api import simulate
from phasefield.builders import two_spheres
from phasefield.exact import young_laplace as yl

CASES = [
    dict(contact_angle=30.0, gap=0.1, volume=0.05),
    dict(contact_angle=0.0, gap=0.05, volume=0.05),
    dict(contact_angle=60.0, gap=0.05, volume=0.01),
    dict(contact_angle=30.0, gap=0.05, pressure=-5.0),
]
METHODS = ("lbfgs", "cahn-hilliard")


def solve(contact_angle, gap, *, volume=None, pressure=None, level=14.0, method="lbfgs"):
    """The simulated Result of one two-sphere case with one relaxation scheme."""
    return simulate(
        two_spheres(
            contact_angle,
            gap,
            volume=volume,
            pressure=pressure,
            grid={"cells_per_meniscus": level, "axisymmetric": False},
            solver={"method": method},
        )
    )


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("level", type=float, nargs="?", default=14.0, help="cells per meniscus length (default 14)")
    level = ap.parse_args(argv).level
    for method in METHODS:
        solve(30.0, 0.05, volume=0.05, level=8, method=method)  # JIT warm-up
    print(f"cells per meniscus: {level:g}")
    print(f"{'case':<34} {'method':<14} {'iters':>6} {'evals':>6} {'time_s':>7} {'force':>9} {'dp':>9} {'F_err%':>7}")
    for case in CASES:
        if "volume" in case:
            exact = yl.bridge_fixed_volume(case["volume"], case["gap"], case["contact_angle"])
        else:
            exact = yl.bridge_fixed_pressure(case["pressure"], case["gap"], case["contact_angle"])
        out = {}
        for method in METHODS:
            res = solve(**case, level=level, method=method)
            force = axial_force(res)
            out[method] = (force, res.laplace_pressure)
            label = ", ".join(f"{k}={v:g}" for k, v in case.items())
            print(
                f"{label:<34} {method:<14} {res.iterations:>6} {res.convergence['evaluations']:>6} "
                f"{res.convergence['solve_time_s']:>7.2f} {force:>9.5f} {res.laplace_pressure:>9.5f} "
                f"{100 * (force / exact.force - 1):>7.2f}",
                flush=True,
            )
        (fa, pa), (fb, pb) = out["lbfgs"], out["cahn-hilliard"]
        print(f"{'':<34} {'difference':<14} force {100 * (fb / fa - 1):+.3f}%  pressure {100 * (pb / pa - 1):+.3f}%")
    return 0


if __name__ == "__main__":
    sys.exit(main())

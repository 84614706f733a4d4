#!/usr/bin/env python
"""Benchmark the two relaxation schemes on the same scenes.

For each case, runs ``lbfgs`` (the default) and ``cahn-hilliard`` from the same
initial field and prints iterations, energy evaluations, solve time (JIT
excluded: a warm-up runs first) and how far apart their equilibria are.

    python scripts/compare_solvers.py
"""
from __future__ import annotations

import sys

from validate_pendular import run_case

CASES = [dict(contact_angle=30.0, gap=0.1, volume=0.05), dict(contact_angle=0.0, gap=0.05, volume=0.05),
         dict(contact_angle=60.0, gap=0.05, volume=0.01), dict(contact_angle=30.0, gap=0.05, pressure=-5.0)]


def main(argv=None):
    level = float(argv[0]) if argv else 14.0
    for method in ("lbfgs", "cahn-hilliard"):
        run_case(30.0, 0.05, volume=0.05, cells_per_meniscus=8, method=method)   # JIT warm-up
    print(f"cells per meniscus: {level:g}")
    print(f"{'case':<34} {'method':<14} {'iters':>6} {'evals':>6} {'time_s':>7} {'force':>9} {'dp':>9} {'F_err%':>7}")
    for case in CASES:
        out = {}
        for method in ("lbfgs", "cahn-hilliard"):
            exact, res, sim = run_case(**case, cells_per_meniscus=level, method=method)
            out[method] = sim
            label = ", ".join(f"{k}={v:g}" for k, v in case.items())
            print(f"{label:<34} {method:<14} {res.iterations:>6} {res.convergence['evaluations']:>6} "
                  f"{res.convergence['solve_time_s']:>7.2f} {sim['force']:>9.5f} {sim['laplace_pressure']:>9.5f} "
                  f"{100 * (sim['force'] / exact.force - 1):>7.2f}", flush=True)
        a, b = out["lbfgs"], out["cahn-hilliard"]
        print(f"{'':<34} {'difference':<14} force {100 * (b['force'] / a['force'] - 1):+.3f}%  "
              f"pressure {100 * (b['laplace_pressure'] / a['laplace_pressure'] - 1):+.3f}%")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

#!/usr/bin/env python
"""Validate the simulator against the exact Young-Laplace pendular bridge.

For each case (contact angle, volume or pressure, gap) and each resolution
(cells per meniscus length), prints exact vs simulated force, Laplace
pressure, neck radius and volume, the errors in %, iterations and solve time
(JIT compilation excluded: one warm-up case runs first).

    python validation/validate_pendular.py --levels 22      # the table of docs/validation.md (about 2 min)
    python validation/validate_pendular.py                  # default matrix, default and fine resolution
    python validation/validate_pendular.py --levels 14 22 32 --csv out.csv

Cost on 2 cores: at 22 cells per meniscus the 33 cases take about 2 min (median solve 1.7 s, touching
spheres at V = 0.01 up to 18 s; docs/validation.md).  The default adds 32 cells, where each V = 0.01
case took over 6 minutes: the full default matrix runs for hours.
"""

from __future__ import annotations

import argparse
import csv
import itertools
import sys

import numpy as np

from phasefield.analysis.measures import axial_force
from phasefield.api import simulate
from phasefield.builders import two_spheres
from phasefield.exact import young_laplace as yl


def run_case(contact_angle, gap, *, volume=None, pressure=None, cells_per_meniscus=22.0, method="lbfgs"):
    """(exact BridgeSolution, simulated Result, measured dict) for one case."""
    if volume is not None:
        exact = yl.bridge_fixed_volume(volume, gap, contact_angle)
    else:
        exact = yl.bridge_fixed_pressure(pressure, gap, contact_angle)
    res = simulate(
        two_spheres(
            contact_angle,
            gap,
            volume=volume,
            pressure=pressure,
            grid={"cells_per_meniscus": cells_per_meniscus, "axisymmetric": False},
            solver={"method": method},
        )
    )
    sim = {
        "force": axial_force(res),  # attractive, averaged over the two spheres
        "laplace_pressure": res.laplace_pressure,
        "volume": res.volume,
        "neck_radius": res.bridges[0]["neck_radius"] if res.bridges else float("nan"),
    }
    return exact, res, sim


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument(
        "--levels",
        type=float,
        nargs="+",
        default=[22.0, 32.0],
        help="resolutions: cells per meniscus length (default: 22 = default setting, 32 = fine)",
    )
    ap.add_argument("--angles", type=float, nargs="+", default=[0.0, 30.0, 60.0])
    ap.add_argument("--volumes", type=float, nargs="+", default=[0.01, 0.05, 0.1])
    ap.add_argument("--gaps", type=float, nargs="+", default=[0.0, 0.05, 0.1])
    ap.add_argument(
        "--pressures",
        type=float,
        nargs="*",
        default=[-10.0, -5.0, -2.0],
        help="fixed-pressure cases (at gap 0.02 and angles 0, 30)",
    )
    ap.add_argument("--method", default="lbfgs")
    ap.add_argument("--csv", help="also write the rows to this CSV file")
    args = ap.parse_args(argv)

    run_case(30.0, 0.05, volume=0.05, cells_per_meniscus=10)  # compile / load the JIT cache
    cases = [
        dict(contact_angle=a, gap=g, volume=v) for a, v, g in itertools.product(args.angles, args.volumes, args.gaps)
    ]
    cases += [dict(contact_angle=a, gap=0.02, pressure=p) for a in (0.0, 30.0) for p in args.pressures]
    header = (
        "theta",
        "V_or_dp",
        "gap",
        "cells/men",
        "h",
        "F_exact",
        "F_sim",
        "F_err%",
        "dp_exact",
        "dp_sim",
        "dp_err%",
        "neck_exact",
        "neck_sim",
        "neck_err%",
        "V_exact",
        "V_sim",
        "V_err%",
        "iters",
        "time_s",
        "conv",
    )
    rows = []
    print(" ".join(f"{h:>10}" for h in header))

    def err(a, b):
        return 100.0 * (a / b - 1.0)

    for case, level in itertools.product(cases, args.levels):
        try:
            exact, res, sim = run_case(**case, cells_per_meniscus=level, method=args.method)
        except ValueError as exc:
            print(f"{case}: {exc}", file=sys.stderr)
            continue
        row = (
            case["contact_angle"],
            case.get("volume", case.get("pressure")),
            case["gap"],
            level,
            res.settings["spacing"],
            exact.force,
            sim["force"],
            err(sim["force"], exact.force),
            exact.laplace_pressure,
            sim["laplace_pressure"],
            err(sim["laplace_pressure"], exact.laplace_pressure),
            exact.neck_radius,
            sim["neck_radius"],
            err(sim["neck_radius"], exact.neck_radius),
            exact.volume,
            sim["volume"],
            err(sim["volume"], exact.volume),
            res.iterations,
            res.convergence["solve_time_s"],
            res.converged,
        )
        rows.append(row)
        print(" ".join(f"{v:>10.4g}" if isinstance(v, float) else f"{v!s:>10}" for v in row), flush=True)
    if rows:
        a = np.array([[r[7], r[10], r[13]] for r in rows], dtype=float)
        print(
            f"\nmax |error| %: force {np.nanmax(np.abs(a[:, 0])):.2f}, pressure {np.nanmax(np.abs(a[:, 1])):.2f}, "
            f"neck {np.nanmax(np.abs(a[:, 2])):.2f}; median solve time {np.median([r[18] for r in rows]):.2f} s"
        )
    if args.csv:
        with open(args.csv, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(header)
            w.writerows(rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Quasi-static pull-off sweeps of two-sphere bridges against the exact Young-Laplace solution.

For each (contact angle, volume) the upper sphere is pulled away along the
axis from a starting gap; every step is compared with the exact fixed-volume
bridge at the same gap (force, Laplace pressure, neck radius), and the located
rupture gap with the exact fold (:func:`phasefield.exact.rupture_gap`).

    python validation/validate_rupture.py                       # default cases, 22 cells per meniscus
    python validation/validate_rupture.py --levels 14 22 --csv rupture.csv
    python validation/validate_rupture.py --cases 60:0.05 --levels 10     # docs/validate_rupture_60deg_tilt.txt

The 60 deg run wrote docs/validate_rupture_60deg_tilt.txt (the default sweep.tilt) and
docs/validate_rupture_60deg_no_tilt.txt (tilt 0); tests/test_rupture.py quotes its 30 deg errors.
Cost on 2 cores, on the 3-D grid: ``--cases 60:0.05 --levels 10`` takes 80-95 s; at the default 22 cells
each pull-off takes several minutes (the post-rupture relaxations alone took over 4 minutes at 30 deg,
V 0.05), so the four default cases take the better part of an hour.
"""

from __future__ import annotations

import argparse
import csv
import sys
import time

from phasefield import sweep as run_sweep
from phasefield.exact import bridge_fixed_volume, rupture_gap
from phasefield.io.config import load_scene

CASES = [(30.0, 0.05), (60.0, 0.05), (30.0, 0.01), (0.0, 0.05)]


def pull_off_scene(theta, volume, start_gap, step, level, tolerance):
    return load_scene(
        {
            "spheres": [
                {"center": [0, 0, -1 - start_gap / 2], "radius": 1, "contact_angle": theta},
                {"center": [0, 0, 1 + start_gap / 2], "radius": 1, "contact_angle": theta},
            ],
            "liquid": {"volume": volume},
            "grid": {"cells_per_meniscus": level, "axisymmetric": False},
            "sweep": {
                "move": [1],
                "direction": [0, 0, 1],
                "step": step,
                "max_displacement": 2.0,
                "rupture_tolerance": tolerance,
            },
        }
    )


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--levels", type=float, nargs="+", default=[22.0], help="cells per meniscus")
    ap.add_argument("--start", type=float, default=0.6, help="starting gap as a fraction of the exact rupture gap")
    ap.add_argument("--steps", type=int, default=4, help="steps from the start to the exact rupture gap")
    ap.add_argument("--csv", help="write the per-step comparison here")
    ap.add_argument("--cases", nargs="*", help="theta:volume pairs, e.g. 30:0.05")
    args = ap.parse_args(argv)
    cases = [tuple(map(float, c.split(":"))) for c in args.cases] if args.cases else CASES
    rows = []
    print(
        f"{'theta':>5} {'V':>6} {'level':>5} {'gap':>7} {'F err %':>8} {'dp err %':>8} {'neck err %':>10} {'|dV|/V':>8}"
    )
    summary = []
    for level in args.levels:
        for theta, volume in cases:
            exact_rupture = rupture_gap(volume, theta).gap
            g0 = args.start * exact_rupture
            step = (exact_rupture - g0) / args.steps
            t0 = time.perf_counter()
            res = run_sweep(pull_off_scene(theta, volume, g0, step, level, step / 32))
            wall = time.perf_counter() - t0
            for rec in res.steps:
                gap = rec["gaps"]["0-1"]
                ex = bridge_fixed_volume(volume, gap, theta) if gap < exact_rupture else None
                f = -rec["forces"][1][2]  # attraction pulls the upper sphere down
                row = {
                    "theta": theta,
                    "volume": volume,
                    "level": level,
                    "kind": rec["kind"],
                    "gap": gap,
                    "gap_over_rupture": gap / exact_rupture,
                    "force": f,
                    "laplace_pressure": rec["laplace_pressure"],
                    "bridged": any(len(b["spheres"]) == 2 for b in rec["bodies"]),
                    "neck_radius": rec["bridges"][0]["neck_radius"] if rec["bridges"] else None,
                    "volume_error": rec["volume"] / volume - 1,
                }
                if ex is not None and row["bridged"]:
                    row.update(
                        force_exact=ex.force,
                        force_error=f / ex.force - 1,
                        pressure_exact=ex.laplace_pressure,
                        pressure_error=rec["laplace_pressure"] / ex.laplace_pressure - 1,
                        neck_exact=ex.neck_radius,
                        neck_error=(row["neck_radius"] / ex.neck_radius - 1) if row["neck_radius"] else None,
                    )
                    print(
                        f"{theta:5.0f} {volume:6.3f} {level:5.0f} {gap:7.4f} {100 * row['force_error']:8.2f} "
                        f"{100 * row['pressure_error']:8.2f} "
                        f"{100 * row['neck_error'] if row['neck_error'] is not None else float('nan'):10.2f} "
                        f"{abs(row['volume_error']):8.1e}"
                    )
                rows.append(row)
            g = res.rupture_gaps["0-1"] if res.rupture_gaps else None
            err = (g / exact_rupture - 1) if g is not None else None
            summary.append((theta, volume, level, g, exact_rupture, err, res.rupture_uncertainty, wall))
            sys.stdout.flush()
    print()
    print(f"{'theta':>5} {'V':>6} {'level':>5} {'rupture gap':>11} {'exact':>8} {'err %':>7} {'+-':>7} {'time s':>7}")
    for theta, volume, level, g, ex, err, unc, wall in summary:
        print(
            f"{theta:5.0f} {volume:6.3f} {level:5.0f} {g if g is not None else float('nan'):11.4f} {ex:8.4f} "
            f"{100 * err if err is not None else float('nan'):7.2f} {unc if unc else float('nan'):7.4f} {wall:7.1f}"
        )
    if args.csv:
        keys = sorted({k for r in rows for k in r})
        with open(args.csv, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=keys)
            w.writeheader()
            w.writerows(rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The hard-case matrix: does the simulator stay right where naive phase-field codes break?

Runs the cases of tests/test_hard_cases.py (and a pull-off sweep past rupture) and prints one row
per case: converged, energy monotone along the relaxation, volume drift, force error against the
exact axisymmetric Young-Laplace bridge where one exists, the warnings raised, wall time.

    python validation/stress.py                 # 14 cells per meniscus (the tests' resolution)
    python validation/stress.py --level 22 --csv stress.csv
    python validation/stress.py --slow          # adds a cold start past the diffuse fold (about 5 min)

A warning in a row is the simulator saying what it cannot vouch for (under-resolution, a symmetry
that may hold an unstable state); "expected" says what the physics is, so a row is judged by
whether the number or the warning is right, not by being silent.

It prints the table of docs/validation.md, "Hard cases".  Cost on 2 cores at 14 cells per meniscus: about
2.5 min (the static cases 0.5-6.5 s each, the pull-off sweep about 100 s; ``--no-sweep`` leaves it
out); ``--slow`` adds about 5.5 min.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import time

from phasefield import simulate
from phasefield import sweep as run_sweep
from phasefield.analysis.measures import axial_force
from phasefield.builders import two_spheres
from phasefield.exact import young_laplace as yl
from phasefield.exact.unequal import bridge_axisymmetric


def _pair(
    label,
    theta,
    gap,
    volume,
    *,
    exact=None,
    radii=(1.0, 1.0),
    axis=(0, 0, 1),
    grid=None,
    solver=None,
    expected="",
    slow=False,
):
    return dict(
        label=label,
        theta=theta,
        gap=gap,
        volume=volume,
        exact=exact,
        radii=radii,
        axis=axis,
        grid=grid or {},
        solver=solver or {},
        expected=expected,
        slow=slow,
    )


def cases():
    fold = yl.rupture_gap(0.05, 30.0).gap
    ax30 = (0.0, math.sin(math.radians(30)), math.cos(math.radians(30)))
    sym = lambda th, g, v: lambda: yl.bridge_fixed_volume(v, g, th)  # noqa: E731
    axi = lambda th, g, v, r=(1.0, 1.0): lambda: bridge_axisymmetric(v, g, th[0], th[1], r[0], r[1])  # noqa: E731
    return [
        _pair("complete wetting 0 deg, touching", 0.0, 0.0, 0.05, exact=sym(0.0, 0.0, 0.05)),
        _pair(
            "non-wetting 120 deg",
            120.0,
            0.02,
            0.05,
            exact=axi((120, 120), 0.02, 0.05),
            expected="convex, repulsive; mirror-held saddle (warned)",
        ),
        _pair(
            "non-wetting 150 deg",
            150.0,
            0.02,
            0.05,
            exact=axi((150, 150), 0.02, 0.05),
            expected="convex, repulsive; mirror-held saddle (warned)",
        ),
        _pair("nearly drying 170 deg", 170.0, 0.02, 0.05, expected="squeezed out: free droplets, no force"),
        _pair("angles 10 / 80 deg", (10.0, 80.0), 0.05, 0.05, exact=axi((10, 80), 0.05, 0.05)),
        _pair(
            "tiny volume 1e-4, spacing 0.02",
            30.0,
            0.0,
            1e-4,
            exact=sym(30.0, 0.0, 1e-4),
            grid={"spacing": 0.02},
            expected="under-resolved (warned, spacing suggested)",
        ),
        _pair(
            "meniscus of 3 widths, spacing 0.02",
            30.0,
            0.1,
            0.01,
            exact=sym(30.0, 0.1, 0.01),
            grid={"spacing": 0.02},
            expected="under-resolved (warned, spacing suggested)",
        ),
        _pair("overlap 2%", 30.0, -0.02, 0.05, exact=axi((30, 30), -0.02, 0.05)),
        _pair("overlap 5%", 30.0, -0.05, 0.05, exact=axi((30, 30), -0.05, 0.05)),
        _pair("gap 0.3 cells", 30.0, 0.002, 0.01, exact=sym(30.0, 0.002, 0.01)),
        _pair("radii 1 : 10", 30.0, 0.05, 0.05, radii=(1.0, 10.0), exact=axi((30, 30), 0.05, 0.05, (1.0, 10.0))),
        # the diffuse fold is first order in the interface width: 3.7% early at 14 cells, 1.3% at 22
        _pair(
            "97% of the fold gap, 22 cells",
            30.0,
            0.97 * fold,
            0.05,
            exact=sym(30.0, 0.97 * fold, 0.05),
            grid={"cells_per_meniscus": 22.0},
            expected="bridge held; force of the 1.3% early diffuse fold",
        ),
        _pair(
            "99% of the fold gap, 22 cells",
            30.0,
            0.99 * fold,
            0.05,
            exact=sym(30.0, 0.99 * fold, 0.05),
            grid={"cells_per_meniscus": 22.0},
            slow=True,
            expected="past the diffuse fold (1.3% early): ruptures; remnants drift, box grows (warned)",
        ),
        _pair("axis 30 deg to the grid", 30.0, 0.05, 0.05, axis=ax30, exact=sym(30.0, 0.05, 0.05)),
        _pair(
            "Cahn-Hilliard, first step 1e6",
            30.0,
            0.05,
            0.05,
            exact=sym(30.0, 0.05, 0.05),
            solver={"method": "cahn-hilliard", "time_step": 1e6},
            expected="energy monotone, any rising step rejected",
        ),
    ]


def run_case(case, level):
    grid = {"cells_per_meniscus": level, **case["grid"]}
    scene = two_spheres(
        case["theta"],
        case["gap"],
        volume=case["volume"],
        radii=case["radii"],
        axis=case["axis"],
        grid=grid,
        solver=case["solver"],
    )
    exact = case["exact"]() if case["exact"] else None
    t0 = time.perf_counter()
    res = simulate(scene)
    wall = time.perf_counter() - t0
    force = axial_force(res, case["axis"])
    return {
        "case": case["label"],
        "converged": res.converged,
        "energy_monotone": res.convergence["energy_monotone"],
        "volume_drift": res.volume / case["volume"] - 1.0,
        "force": force,
        "force_exact": exact.force if exact else None,
        "force_error": (force / exact.force - 1.0) if exact else None,
        "bridged": bool(res.bridges),
        "warnings": len(res.warnings),
        "first_warning": res.warnings[0] if res.warnings else "",
        "expected": case["expected"],
        "time_s": wall,
    }


def sweep_row(level):
    """Pull-off past the rupture: the volume drift is the worst over every relaxed state."""
    fold = yl.rupture_gap(0.05, 30.0)
    start, step = 0.85 * fold.gap, 0.1 * fold.gap
    scene = two_spheres(
        30.0,
        start,
        volume=0.05,
        grid={"cells_per_meniscus": level},
        sweep={
            "move": [1],
            "direction": [0, 0, 1],
            "step": step,
            "max_displacement": 2 * step,
            "rupture_tolerance": 0.004 * fold.gap,
            "stop_at_rupture": False,
        },
    )
    t0 = time.perf_counter()
    res = run_sweep(scene)
    wall = time.perf_counter() - t0
    drift = max(abs(r["volume"] / 0.05 - 1.0) for r in res.steps)
    gap = (res.rupture_gaps or {}).get("0-1")
    return {
        "case": "pull-off sweep past rupture",
        "converged": all(r["converged"] for r in res.steps),
        "energy_monotone": None,
        "volume_drift": drift,
        "force": None,
        "force_exact": None,
        "force_error": (gap / fold.gap - 1.0) if gap else None,
        "bridged": None,
        "warnings": len(res.warnings),
        "first_warning": res.warnings[0] if res.warnings else "",
        "expected": "rupture gap error in the force column",
        "time_s": wall,
    }


def _fmt(v, spec):
    return "-" if v is None else format(v, spec)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--level", type=float, default=14.0, help="cells per meniscus length")
    ap.add_argument("--csv", help="also write the rows to this CSV file")
    ap.add_argument("--no-sweep", action="store_true", help="skip the pull-off sweep")
    ap.add_argument(
        "--slow",
        action="store_true",
        help="add the cold start at 99%% of the fold (about 5 min: the ruptured remnants drift)",
    )
    args = ap.parse_args(argv)
    rows = []
    head = (
        f"{'case':36s} {'conv':>5s} {'E mono':>6s} {'dV/V':>9s} {'force':>9s} {'exact':>9s} "
        f"{'error':>8s} {'warn':>4s} {'time':>7s}  expected / first warning"
    )
    print(f"hard-case matrix, {args.level:g} cells per meniscus length")
    print(head)
    print("-" * len(head))
    todo = [lambda c=c: run_case(c, args.level) for c in cases() if args.slow or not c["slow"]]
    if not args.no_sweep:
        todo.append(lambda: sweep_row(22.0 if args.level < 22 else args.level))
    for job in todo:
        r = job()
        rows.append(r)
        note = r["expected"] or r["first_warning"]
        if r["expected"] and r["first_warning"]:
            note += f" | {r['first_warning'][:70]}"
        print(
            f"{r['case']:36s} {str(r['converged']):>5s} {_fmt(r['energy_monotone'], ''):>6s} "
            f"{r['volume_drift']:9.1e} {_fmt(r['force'], '9.4f'):>9s} {_fmt(r['force_exact'], '9.4f'):>9s} "
            f"{_fmt(None if r['force_error'] is None else 100 * r['force_error'], '+7.2f'):>7s}% {r['warnings']:4d} "
            f"{r['time_s']:6.1f}s  {note}",
            flush=True,
        )
    if args.csv:
        with open(args.csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())

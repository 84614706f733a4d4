"""What accuracy costs in time: the error of force, pressure, neck and volume against the exact
Young-Laplace bridge, with the iterations, wall time, peak memory and grid cells each setting costs.

Cases: two equal spheres, contact angle 0, 30, 60 deg, volume 0.01 and 0.1 R^3, gap 0 and 0.1 R
(12 exact bridges).  Settings are varied one at a time around the default (22 cells per meniscus
length, interface width 1.5 cells, force_tol 1e-3):

* spacing: ``cells_per_meniscus`` in --levels (interface width 1.5 cells, so the width shrinks too);
* interface width at fixed spacing: ``cells_per_width`` in --widths (at --base-level, default 22);
* solver tolerance: ``force_tol`` in --tolerances (pressure_tol 10x it, at --base-level).

    python benchmarks/accuracy_cost.py                         # the map (about 40 min on 2 cores)
    python benchmarks/accuracy_cost.py --levels 10 14 22 --base-level 14 \
        --csv docs/accuracy_cost.csv --plot docs/accuracy_cost.png   # the first map: 84 runs, 9-15 min
    python benchmarks/accuracy_cost.py --quick                 # 4 cases, 3 levels (about 2 min)
    python benchmarks/accuracy_cost.py --csv map.csv --plot map.png

It writes the CSV and the plot (error against time, Pareto front marked) of docs/performance.md, "What accuracy costs",
docs/accuracy_cost.csv and docs/accuracy_cost.png (by default into the current
folder).  It prints one row per run, then per setting the median and worst force error over the cases, and
marks the Pareto front (no other setting is both faster and more accurate in median force error).
Pressure errors are relative to max(|dp|, sigma/R).  Peak memory is the tracemalloc peak of the run (numpy arrays included), not the process RSS.
"""

from __future__ import annotations

import argparse
import csv
import itertools
import sys
import time
import tracemalloc

import numpy as np

from phasefield import simulate
from phasefield.analysis.measures import axial_force
from phasefield.builders import two_spheres
from phasefield.exact import young_laplace as yl

ANGLES = (0.0, 30.0, 60.0)
VOLUMES = (0.01, 0.1)
GAPS = (0.0, 0.1)
DEFAULT = {"level": 22.0, "width": 1.5, "tol": 1e-3}


def settings_grid(levels, widths, tolerances, base_level=DEFAULT["level"]):
    """One-at-a-time variations around DEFAULT (width and tolerance at ``base_level``), without repeats."""
    out = []
    for lv in levels:
        out.append(dict(DEFAULT, level=lv))
    base = dict(DEFAULT, level=base_level)
    for w in widths:
        out.append(dict(base, width=w))
    for t in tolerances:
        out.append(dict(base, tol=t))
    seen, unique = set(), []
    for s in out:
        key = (s["level"], s["width"], s["tol"])
        if key not in seen:
            seen.add(key)
            unique.append(s)
    return unique


def run(theta, volume, gap, setting):
    exact = yl.bridge_fixed_volume(volume, gap, theta)
    scene = two_spheres(
        theta,
        gap,
        volume=volume,
        grid={"cells_per_meniscus": setting["level"], "cells_per_width": setting["width"], "axisymmetric": False},
        solver={"force_tol": setting["tol"], "pressure_tol": 10 * setting["tol"]},
    )
    tracemalloc.start()
    t0 = time.perf_counter()
    res = simulate(scene)
    wall = time.perf_counter() - t0
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    neck = res.bridges[0]["neck_radius"] if res.bridges else float("nan")

    def rel(a, b):
        return a / b - 1.0

    return {
        "theta": theta,
        "volume": volume,
        "gap": gap,
        "cells_per_meniscus": setting["level"],
        "cells_per_width": setting["width"],
        "force_tol": setting["tol"],
        "spacing": res.settings["spacing"],
        "interface_width": res.settings["interface_width"],
        "force_error": rel(axial_force(res), exact.force),
        # relative to max(|dp|, sigma/R): near-zero pressures (theta 60, large V) would divide by ~0
        "pressure_error": (res.laplace_pressure - exact.laplace_pressure) / max(abs(exact.laplace_pressure), 1.0),
        "pressure_error_abs": res.laplace_pressure - exact.laplace_pressure,
        "neck_error": rel(neck, exact.neck_radius),
        "volume_error": rel(res.volume, volume),
        "iterations": res.iterations,
        "wall_time_s": wall,
        "solve_time_s": res.convergence["solve_time_s"],
        "peak_memory_mb": peak / 2**20,
        "cells": int(np.prod(res.state.grid.shape)),
        "active_cells": int(res.state.grid.n_active),
        "converged": res.converged,
    }


def pareto(points):
    """Indices of the (time, error) points that no other point beats in both."""
    front = []
    for i, (t, e) in enumerate(points):
        if not any((t2 <= t and e2 <= e) and (t2 < t or e2 < e) for t2, e2 in points):
            front.append(i)
    return front


def summarise(rows, settings):
    summary = []
    for s in settings:
        mine = [
            r
            for r in rows
            if (r["cells_per_meniscus"], r["cells_per_width"], r["force_tol"]) == (s["level"], s["width"], s["tol"])
        ]
        if not mine:
            continue
        f = np.abs([r["force_error"] for r in mine])
        p = np.abs([r["pressure_error"] for r in mine])
        summary.append(
            {
                **s,
                "median_force_error": float(np.median(f)),
                "max_force_error": float(f.max()),
                "median_pressure_error": float(np.median(p)),
                "max_pressure_error": float(p.max()),
                "median_time_s": float(np.median([r["wall_time_s"] for r in mine])),
                "max_memory_mb": float(max(r["peak_memory_mb"] for r in mine)),
            }
        )
    # a setting with a failed case (not converged, or any force error above 10%) is no candidate:
    # its median would hide the failure
    for s in summary:
        mine = [
            r
            for r in rows
            if (r["cells_per_meniscus"], r["cells_per_width"], r["force_tol"]) == (s["level"], s["width"], s["tol"])
        ]
        s["failed"] = sum(1 for r in mine if not r["converged"] or not abs(r["force_error"]) < 0.1)
    ok = [i for i, s in enumerate(summary) if not s["failed"]]
    front = {ok[j] for j in pareto([(summary[i]["median_time_s"], summary[i]["median_force_error"]) for i in ok])}
    for i, s in enumerate(summary):
        s["pareto"] = i in front
    return summary


def plot(rows, summary, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 5.5))
    cases = sorted({(r["theta"], r["volume"], r["gap"]) for r in rows})
    colours = plt.get_cmap("tab20")(np.linspace(0, 1, max(len(cases), 2)))
    markers = {0.0: "o", 30.0: "s", 60.0: "^"}
    for n_case, case in enumerate(cases):
        mine = sorted(
            (
                r
                for r in rows
                if (r["theta"], r["volume"], r["gap"]) == case
                and r["cells_per_width"] == DEFAULT["width"]
                and r["force_tol"] == DEFAULT["tol"]
            ),
            key=lambda r: r["wall_time_s"],
        )
        ax.loglog(
            [r["wall_time_s"] for r in mine],
            [max(abs(r["force_error"]), 1e-5) for r in mine],
            "-",
            marker=markers.get(case[0], "o"),
            color=colours[n_case],
            lw=0.8,
            ms=3,
            label=f"θ={case[0]:g}°, V={case[1]:g}, D={case[2]:g}",
        )
    t = [s["median_time_s"] for s in summary]
    e = [s["median_force_error"] for s in summary]
    ax.loglog(t, e, "ks", ms=5, mfc="none", label="median over cases, per setting")
    front = sorted((s for s in summary if s["pareto"]), key=lambda s: s["median_time_s"])
    ax.loglog(
        [s["median_time_s"] for s in front],
        [s["median_force_error"] for s in front],
        "k-",
        lw=2,
        label="Pareto front (median)",
    )
    ax.set_xlabel("wall time per solve [s] (2 cores)")
    ax.set_ylabel("|force error| vs exact Young-Laplace")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    ax.set_title("What accuracy costs: spacing refinement (lines), all settings (squares)")
    fig.tight_layout()
    fig.savefig(path, dpi=130)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--levels", type=float, nargs="+", default=[10.0, 14.0, 22.0, 30.0])
    ap.add_argument("--widths", type=float, nargs="+", default=[1.0, 1.5, 2.0])
    ap.add_argument("--tolerances", type=float, nargs="+", default=[1e-2, 1e-3, 1e-4])
    ap.add_argument(
        "--base-level",
        type=float,
        default=DEFAULT["level"],
        help="cells per meniscus at which width and tolerance are varied",
    )
    ap.add_argument("--quick", action="store_true", help="4 cases, levels 10 14 22, no width/tolerance variations")
    ap.add_argument("--csv", default="accuracy_cost.csv")
    ap.add_argument("--plot", default="accuracy_cost.png")
    args = ap.parse_args(argv)
    cases = list(itertools.product(ANGLES, VOLUMES, GAPS))
    settings = settings_grid(args.levels, args.widths, args.tolerances, args.base_level)
    if args.quick:
        cases = [(0.0, 0.1, 0.0), (30.0, 0.01, 0.1), (60.0, 0.1, 0.1), (30.0, 0.1, 0.0)]
        settings = settings_grid([10.0, 14.0, 22.0], [], [])
    run(30.0, 0.05, 0.05, dict(DEFAULT, level=8.0))  # load the JIT cache outside the timings
    rows = []
    head = (
        f"{'theta':>5s} {'V':>5s} {'gap':>4s} {'c/men':>5s} {'c/w':>4s} {'tol':>6s} {'cells':>9s} "
        f"{'F err':>8s} {'dp err':>8s} {'neck err':>8s} {'V err':>8s} {'iters':>6s} {'time':>7s} {'MB':>6s}"
    )
    print(head)
    for (theta, volume, gap), s in itertools.product(cases, settings):
        r = run(theta, volume, gap, s)
        rows.append(r)
        print(
            f"{theta:5g} {volume:5g} {gap:4g} {s['level']:5g} {s['width']:4g} {s['tol']:6.0e} {r['cells']:9d} "
            f"{100 * r['force_error']:+7.2f}% {100 * r['pressure_error']:+7.2f}% {100 * r['neck_error']:+7.2f}% "
            f"{r['volume_error']:8.0e} {r['iterations']:6d} {r['wall_time_s']:6.2f}s {r['peak_memory_mb']:6.0f}",
            flush=True,
        )
    summary = summarise(rows, settings)
    print("\nper setting, over the cases (|errors| in %):")
    print(
        f"{'c/men':>5s} {'c/w':>4s} {'tol':>6s} {'F med':>7s} {'F max':>7s} {'dp med':>7s} {'dp max':>7s} "
        f"{'time med':>9s} {'MB max':>7s}  Pareto (x: a case failed)"
    )
    for s in summary:
        print(
            f"{s['level']:5g} {s['width']:4g} {s['tol']:6.0e} {100 * s['median_force_error']:7.2f} "
            f"{100 * s['max_force_error']:7.2f} {100 * s['median_pressure_error']:7.2f} "
            f"{100 * s['max_pressure_error']:7.2f} {s['median_time_s']:8.2f}s {s['max_memory_mb']:7.0f}  "
            f"{'*' if s['pareto'] else ''}{'x' * bool(s['failed'])}"
        )
    with open(args.csv, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    plot(rows, summary, args.plot)
    print(f"\nwrote {args.csv} and {args.plot}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

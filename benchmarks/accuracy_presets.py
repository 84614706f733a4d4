"""The accuracy knob measured: each preset (`accuracy: fast | default | accurate`) on the 12
two-sphere cases with exact answers, its force and pressure errors, its error estimate, whether
the estimate brackets the exact answer, and its wall time.

    python benchmarks/accuracy_presets.py --csv docs/accuracy_presets_rz.csv      # (r, z) grid, all presets
    python benchmarks/accuracy_presets.py --3d --presets fast default --csv docs/accuracy_presets_3d.csv
    python benchmarks/accuracy_presets.py --3d --presets accurate --angles 60     # the 60 degree cases

These wrote docs/accuracy_presets_rz.txt and .csv, docs/accuracy_presets_3d.txt and .csv and
docs/accuracy_presets_3d_accurate.txt (docs/validation.md, "The accuracy presets").  Cost on 2 cores: the (r, z) run
about 3 min (its solves add up to 178 s, the ``accurate`` rows 2-51 s each); the 3-D fast and default
run a few minutes (79 s of solves, plus compiling the 3-D kernels on a cold cache; this docstring said
about 10 min before); the 3-D ``accurate`` preset takes 9-280 s a case, about an hour for all 12.

Pressure errors are relative to max(|dp|, sigma/R).  A case is "bracketed" when |value - exact| is
at most the reported error estimate.
"""

from __future__ import annotations

import argparse
import csv
import itertools
import sys
import time

import numpy as np

from phasefield import simulate
from phasefield.exact import young_laplace as yl
from phasefield.io.config import load_scene

ANGLES = (0.0, 30.0, 60.0)
VOLUMES = (0.01, 0.1)
GAPS = (0.0, 0.1)


def scene(theta, volume, gap, preset, axisymmetric):
    return load_scene(
        {
            "spheres": [
                {"center": [0, 0, -1 - gap / 2], "radius": 1, "contact_angle": theta},
                {"center": [0, 0, 1 + gap / 2], "radius": 1, "contact_angle": theta},
            ],
            "liquid": {"volume": volume},
            "grid": {"axisymmetric": axisymmetric},
            "accuracy": preset,
        }
    )


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--3d", dest="three_d", action="store_true", help="solve on the 3-D grid")
    ap.add_argument("--presets", nargs="+", default=["fast", "default", "accurate"])
    ap.add_argument("--angles", nargs="+", type=float, default=list(ANGLES), help="contact angles to run")
    ap.add_argument("--csv", default=None)
    args = ap.parse_args(argv)
    simulate(scene(30.0, 0.1, 0.1, "fast", True))  # load the JIT cache before timing
    rows = []
    print(
        f"{'theta':>5} {'V':>5} {'gap':>4} {'preset':>8} {'F err %':>8} {'F est %':>8} {'br':>3} "
        f"{'dp err %':>8} {'dp est %':>8} {'br':>3} {'time s':>7}"
    )
    for (th, v, gap), preset in itertools.product(itertools.product(args.angles, VOLUMES, GAPS), args.presets):
        ex = yl.bridge_fixed_volume(v, gap, th)
        t0 = time.perf_counter()
        r = simulate(scene(th, v, gap, preset, not args.three_d))
        wall = time.perf_counter() - t0
        f = 0.5 * (r.spheres[0]["force"][2] - r.spheres[1]["force"][2])
        est = r.accuracy["error_estimate"]
        f_est = max(est["force"])
        p_scale = max(abs(ex.laplace_pressure), 1.0)
        row = {
            "theta": th,
            "volume": v,
            "gap": gap,
            "preset": preset,
            "force_error": f / ex.force - 1,
            "force_estimate": f_est / ex.force,
            "force_bracketed": abs(f - ex.force) <= f_est,
            "pressure_error": (r.laplace_pressure - ex.laplace_pressure) / p_scale,
            "pressure_estimate": est["laplace_pressure"] / p_scale,
            "pressure_bracketed": abs(r.laplace_pressure - ex.laplace_pressure) <= est["laplace_pressure"],
            "wall_time_s": wall,
            "warnings": len(r.warnings),
        }
        rows.append(row)
        print(
            f"{th:5g} {v:5g} {gap:4g} {preset:>8} {100 * row['force_error']:+8.3f} {100 * row['force_estimate']:8.3f} "
            f"{'y' if row['force_bracketed'] else 'n':>3} {100 * row['pressure_error']:+8.3f} "
            f"{100 * row['pressure_estimate']:8.3f} {'y' if row['pressure_bracketed'] else 'n':>3} {wall:7.2f}",
            flush=True,
        )
    print(
        f"\n{'preset':>8} {'F max %':>8} {'F median %':>10} {'F bracketed':>11} {'dp max %':>8} "
        f"{'dp bracketed':>12} {'time median s':>13}"
    )
    for preset in args.presets:
        sel = [r for r in rows if r["preset"] == preset]
        fe = np.abs([r["force_error"] for r in sel])
        pe = np.abs([r["pressure_error"] for r in sel])
        print(
            f"{preset:>8} {100 * fe.max():8.2f} {100 * np.median(fe):10.2f} "
            f"{sum(r['force_bracketed'] for r in sel):>5d} / {len(sel):<3d} {100 * pe.max():8.2f} "
            f"{sum(r['pressure_bracketed'] for r in sel):>6d} / {len(sel):<3d} "
            f"{np.median([r['wall_time_s'] for r in sel]):13.2f}"
        )
    if args.csv:
        with open(args.csv, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())

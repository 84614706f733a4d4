"""What one state costs on the 3-D grid, with and without the narrow band, against resolution.

Two scenes, each relaxed at ``--levels`` cells per meniscus with ``solver.narrow_band`` false (the whole box,
the baseline) and true, in the same process after a warm-up that compiles every kernel:

* pendular: two unit spheres on the z axis, contact angle 30 deg, gap 0.1, V 0.05, forced onto the 3-D grid
  (``grid.axisymmetric: false``; an eighth of the box by mirror symmetry);
* trimer: three unit spheres on an equilateral triangle (``builders.triangle_centers``), contact angle 20 deg,
  gaps 0.05, V 0.3: one funicular body (a quarter of the box).

For each run it prints the L-BFGS iterations, band rebuilds, box cells and unknowns (the band's cells, or the
active cells), the solve time (the relaxations) and the whole state's wall time (set-up and measures too),
the force on sphere 0, the Laplace pressure and the energy; then, per scene and level, the band's relative
differences from the whole box and the ratio of the solve times.  Times depend on the machine and on what else
runs on it: compare the ratios of one run, not times across runs.

    python benchmarks/bench_3d.py                      # levels 10 14 22 (about 3 min on 2 cores)
    python benchmarks/bench_3d.py --levels 10 --scenes trimer
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from phasefield.builders import triangle_centers
from phasefield.equilibrium import relax_scene
from phasefield.io.config import load_scene


def pendular(level: float, band: bool):
    z = 1.05
    return load_scene(
        {
            "spheres": [
                {"center": [0, 0, -z], "radius": 1.0, "contact_angle": 30.0},
                {"center": [0, 0, z], "radius": 1.0, "contact_angle": 30.0},
            ],
            "liquid": {"volume": 0.05},
            "grid": {"cells_per_meniscus": level, "axisymmetric": False},
            "solver": {"narrow_band": band},
        }
    )


def trimer(level: float, band: bool):
    return load_scene(
        {
            "spheres": [
                {"center": [float(v) for v in c], "radius": 1.0, "contact_angle": 20.0} for c in triangle_centers(0.05)
            ],
            "liquid": {"volume": 0.3},
            "grid": {"cells_per_meniscus": level},
            "solver": {"narrow_band": band},
        }
    )


SCENES = {"pendular": pendular, "trimer": trimer}


def run(make, level, band) -> dict:
    r = relax_scene(make(level, band))
    return {
        "iterations": r.iterations,
        "rebuilds": r.settings.get("band_rebuilds", 0),
        "cells": r.settings["cells"],
        "active": r.settings["active_cells"],
        "solve": r.convergence["solve_time_s"],
        "wall": r.wall_time_s,
        "force": float(np.linalg.norm(r.spheres[0]["force"])),
        "pressure": r.laplace_pressure,
        "energy": r.energy,
        "converged": r.converged,
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--levels", type=float, nargs="+", default=[10.0, 14.0, 22.0], help="cells per meniscus")
    ap.add_argument("--scenes", nargs="+", choices=sorted(SCENES), default=["pendular", "trimer"])
    args = ap.parse_args(argv)
    for make in SCENES.values():  # compile every kernel before timing
        run(make, 6.0, False), run(make, 6.0, True)
    print(
        f"{'scene':9s} {'level':>5s} {'band':5s} {'its':>5s} {'rebuilt':>7s} {'cells':>9s} {'solve s':>8s} "
        f"{'wall s':>7s} {'|F0|':>11s} {'dp':>11s} {'E':>12s} conv"
    )
    summary = []
    for name in args.scenes:
        for level in args.levels:
            rows = {}
            for band in (False, True):
                rows[band] = r = run(SCENES[name], level, band)
                print(
                    f"{name:9s} {level:5g} {band!s:5s} {r['iterations']:5d} {r['rebuilds']:7d} {r['cells']:9d} "
                    f"{r['solve']:8.2f} {r['wall']:7.2f} {r['force']:11.7f} {r['pressure']:11.7f} "
                    f"{r['energy']:12.8f} {r['converged']}",
                    flush=True,
                )
            a, b = rows[False], rows[True]
            summary.append(
                (
                    name,
                    level,
                    a["solve"] / b["solve"],
                    a["wall"] / b["wall"],
                    abs(b["force"] / a["force"] - 1),
                    abs(b["pressure"] / a["pressure"] - 1),
                    abs(b["energy"] / a["energy"] - 1),
                )
            )
    print("\nthe band against the whole box (same run): solve-time ratio, wall-time ratio, relative differences")
    print(f"{'scene':9s} {'level':>5s} {'solve x':>8s} {'wall x':>7s} {'dF/F':>9s} {'ddp/dp':>9s} {'dE/E':>9s}")
    for name, level, rs, rw, df, dp, de in summary:
        print(f"{name:9s} {level:5g} {rs:8.2f} {rw:7.2f} {df:9.1e} {dp:9.1e} {de:9.1e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

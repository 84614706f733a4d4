"""What one state costs on the 3-D grid, with and without the narrow band, the coarse start and the bulk-Hessian
preconditioner, against resolution.

Two scenes, each relaxed at ``--levels`` cells per meniscus in up to five ways (``--variants``), in the same
process after a warm-up that compiles every kernel: ``whole`` (``solver.narrow_band: false, coarse_start:
false, preconditioner: diagonal``, the whole box from the initial lens: the baseline, always run), ``band``
(the narrow band, from the lens), ``band+coarse`` (the narrow band, started from the scene relaxed on a grid
twice as coarse where the box is large; the defaults before the preconditioner), ``whole+hessian`` (the whole
box with the preconditioner) and ``default`` (band, coarse start and preconditioner: the defaults):

* pendular: two unit spheres on the z axis, contact angle 30 deg, gap 0.1, V 0.05, forced onto the 3-D grid
  (``grid.axisymmetric: false``; an eighth of the box by mirror symmetry);
* trimer: three unit spheres on an equilateral triangle (``builders.triangle_centers``), contact angle 20 deg,
  gaps 0.05, V 0.3: one funicular body (a quarter of the box).

For each run it prints the L-BFGS iterations (and those of the coarse start), band rebuilds, box cells, the
solve time (the relaxations, the coarse one included) and the whole state's wall time (set-up and measures
too), the force on sphere 0, the Laplace pressure and the energy; then, per scene and level, each variant's
relative differences from the baseline and the ratios of its times to the baseline's.  Times depend on the machine and on what else
runs on it: compare the ratios of one run, not times across runs.

With ``--evolver`` it also times the anchor of the trimer's cost in the same run: Surface Evolver's model of
the same trimer (validation/compare_evolver_trimer.py, levels 0-2, extrapolated) and the whole process of
``python -m phasefield run configs/trimer.yaml`` (the defaults: 22 cells per meniscus), and prints both
whole-process times, phasefield's force and pressure against Evolver's extrapolated ones, and the ratio of
phasefield's time to Evolver's time to 1% in force (its cheapest level within 1% of the extrapolation);
``--rounds N`` repeats both N times, interleaved, and gives the best and the median of each; ``--against
DIR`` times the ``phasefield run`` of another checkout (the code before a change) in the same rounds.

    python benchmarks/bench_3d.py                      # levels 10 14 22 (about 5 min on 2 cores)
    python benchmarks/bench_3d.py --levels 10 14 22 32 --evolver
    python benchmarks/bench_3d.py --levels 10 --scenes trimer
    python benchmarks/bench_3d.py --levels 10 14 22 32 --variants band+coarse default --evolver
    python benchmarks/bench_3d.py --levels 10 --scenes trimer --variants default --evolver --rounds 5
    python benchmarks/bench_3d.py --levels 10 --scenes trimer --variants default --evolver --rounds 9 --against ../old
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from phasefield.builders import triangle_centers
from phasefield.equilibrium import relax_scene
from phasefield.io.config import load_scene

VARIANTS = {
    "whole": {"narrow_band": False, "coarse_start": False, "preconditioner": "diagonal"},
    "band": {"narrow_band": True, "coarse_start": False, "preconditioner": "diagonal"},
    "band+coarse": {"narrow_band": True, "coarse_start": True, "preconditioner": "diagonal"},
    "whole+hessian": {"narrow_band": False, "coarse_start": False, "preconditioner": "bulk_hessian"},
    "default": {"narrow_band": True, "coarse_start": True, "preconditioner": "bulk_hessian"},
}


def pendular(level: float, solver: dict):
    z = 1.05
    return load_scene(
        {
            "spheres": [
                {"center": [0, 0, -z], "radius": 1.0, "contact_angle": 30.0},
                {"center": [0, 0, z], "radius": 1.0, "contact_angle": 30.0},
            ],
            "liquid": {"volume": 0.05},
            "grid": {"cells_per_meniscus": level, "axisymmetric": False},
            "solver": solver,
        }
    )


def trimer(level: float, solver: dict):
    return load_scene(
        {
            "spheres": [
                {"center": [float(v) for v in c], "radius": 1.0, "contact_angle": 20.0} for c in triangle_centers(0.05)
            ],
            "liquid": {"volume": 0.3},
            "grid": {"cells_per_meniscus": level},
            "solver": solver,
        }
    )


SCENES = {"pendular": pendular, "trimer": trimer}
ROOT = Path(__file__).resolve().parents[1]


def _run_trimer(code: Path, out: str) -> float:
    """Seconds of the whole process ``python -m phasefield run configs/trimer.yaml`` of the package in the
    checkout ``code`` (first on the path, run from outside any checkout so that no other copy shadows it)."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}  # as a user's install runs
    env["PYTHONPATH"] = os.pathsep.join([str(code)] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    t0 = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "phasefield", "run", str(ROOT / "configs" / "trimer.yaml"), "--out", out, "--overwrite"],
        check=True,
        capture_output=True,
        cwd=tempfile.gettempdir(),
        env=env,
    )
    return time.perf_counter() - t0


def evolver_anchor(rounds: int = 1, against: Path | None = None) -> int:
    """Surface Evolver and ``phasefield run`` on the trimer of configs/trimer.yaml, each a whole process,
    ``rounds`` times interleaved (one after the other in each round), after a round that is not counted (it
    writes the bytecode and warms the caches): the best and the median of each.  ``against``: another
    checkout (the code before a change) whose ``phasefield run`` joins every round."""
    from phasefield import evolver

    if not evolver.available():
        print("\nSurface Evolver is not installed (apt-get install evolver-nox): no anchor")
        return 0
    t_pf, t_ev, t_against = [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        for n in range(rounds + 1):
            out = Path(tmp) / "evolver.json"
            script = ROOT / "validation" / "compare_evolver_trimer.py"
            subprocess.run(
                [sys.executable, str(script), "--case", "20,0.05,0.3", "--levels", "2", "--json", str(out)],
                check=True,
                capture_output=True,
            )
            case = json.loads(out.read_text())["cases"][0]
            t_other = None
            if against is not None and n % 2:  # the two codes in turn first, so that neither always follows Evolver
                t_other = _run_trimer(against, tmp + "/against")
            t = _run_trimer(ROOT, tmp + "/run")
            if against is not None and not n % 2:
                t_other = _run_trimer(against, tmp + "/against")
            t1 = case["time_to_1pct"]
            if n == 0:
                continue  # the warm-up round
            t_pf.append(t)
            if t_other is not None:
                t_against.append(t_other)
            if t1:
                t_ev.append(t1["wall_s"])
        res = json.loads((Path(tmp) / "run" / "result.json").read_text())
    ex = case["extrapolated"]
    f_ev, dp_ev = ex["force"]["value"], ex["pressure"]["value"]
    f_pf = float(np.mean([np.linalg.norm(s["force"]) for s in res["spheres"]]))
    dp_pf = res["laplace_pressure"]
    print(
        "\nthe trimer (theta 20, gaps 0.05, V 0.3): Surface Evolver against phasefield run at the defaults, each a whole process"
    )
    for r in case["rows"]:
        print(
            f"  Evolver level {r['level']}: {r['facets']} facets, F {r['force']:.5f}, dp {r['pressure']:.5f}, {r['wall']:.2f} s"
        )
    print(
        f"  Evolver extrapolated: F {f_ev:.5f} +- {ex['force']['error']:.1g}, dp {dp_ev:.5f} +- {ex['pressure']['error']:.1g}"
    )
    print(
        f"  phasefield: F {f_pf:.5f} ({f_pf / f_ev - 1:+.2%}), dp {dp_pf:.5f} ({dp_pf / dp_ev - 1:+.2%}), "
        f"best {min(t_pf):.2f} s, median {np.median(t_pf):.2f} s of {rounds}"
    )
    if t_ev:
        print(
            f"  Evolver's time to 1% in force: level {t1['level']}, best {min(t_ev):.2f} s, median {np.median(t_ev):.2f} s; "
            f"ratio {min(t_pf) / min(t_ev):.1f}x best to best, {np.median(t_pf) / np.median(t_ev):.1f}x median to median "
            "(target 10x)"
        )
    if t_against:
        line = f"  {against}: best {min(t_against):.2f} s, median {np.median(t_against):.2f} s"
        if t_ev:
            line += (
                f"; ratio {min(t_against) / min(t_ev):.1f}x best to best, "
                f"{np.median(t_against) / np.median(t_ev):.1f}x median to median"
            )
        print(line)
    return 0


def run(make, level, solver) -> dict:
    r = relax_scene(make(level, solver))
    coarse = r.settings.get("coarse_start") or {}
    return {
        "iterations": r.iterations,
        "coarse": coarse.get("iterations", 0),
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
    ap.add_argument("--variants", nargs="+", choices=list(VARIANTS), default=list(VARIANTS))
    ap.add_argument("--evolver", action="store_true", help="also the Surface Evolver anchor of the trimer's cost")
    ap.add_argument("--rounds", type=int, default=1, help="interleaved rounds of the anchor (default 1)")
    ap.add_argument(
        "--against", type=Path, help="the anchor also times this checkout's phasefield run (the code before a change)"
    )
    args = ap.parse_args(argv)
    if args.rounds < 1:
        ap.error("--rounds must be at least 1")
    if args.against is not None:
        args.against = args.against.resolve()
        if not (args.against / "phasefield" / "__init__.py").is_file():
            ap.error(f"--against: {args.against} is not a checkout of phasefield (no phasefield/__init__.py)")
        if not args.evolver:
            ap.error("--against times the anchor: give --evolver too")
    variants = {k: VARIANTS[k] for k in VARIANTS if k in args.variants or k == "whole"}
    for make in SCENES.values():  # compile every kernel before timing
        for solver in variants.values():
            run(make, 6.0, solver)
    print(
        f"{'scene':9s} {'level':>5s} {'variant':12s} {'its':>5s} {'coarse':>6s} {'rebuilt':>7s} {'cells':>9s} "
        f"{'solve s':>8s} {'wall s':>7s} {'|F0|':>11s} {'dp':>11s} {'E':>12s} conv"
    )
    summary = []
    for name in args.scenes:
        for level in args.levels:
            rows = {}
            for variant, solver in variants.items():
                rows[variant] = r = run(SCENES[name], level, solver)
                print(
                    f"{name:9s} {level:5g} {variant:12s} {r['iterations']:5d} {r['coarse']:6d} {r['rebuilds']:7d} "
                    f"{r['cells']:9d} {r['solve']:8.2f} {r['wall']:7.2f} {r['force']:11.7f} {r['pressure']:11.7f} "
                    f"{r['energy']:12.8f} {r['converged']}",
                    flush=True,
                )
            a = rows["whole"]
            for variant in list(variants)[1:]:
                b = rows[variant]
                summary.append(
                    (
                        name,
                        level,
                        variant,
                        a["solve"] / b["solve"],
                        a["wall"] / b["wall"],
                        abs(b["force"] / a["force"] - 1),
                        abs(b["pressure"] / a["pressure"] - 1),
                        abs(b["energy"] / a["energy"] - 1),
                    )
                )
    print("\neach variant against the whole box from the lens (same run): time ratios, relative differences")
    print(
        f"{'scene':9s} {'level':>5s} {'variant':12s} {'solve x':>8s} {'wall x':>7s} {'dF/F':>9s} {'ddp/dp':>9s} "
        f"{'dE/E':>9s}"
    )
    for name, level, variant, rs, rw, df, dp, de in summary:
        print(f"{name:9s} {level:5g} {variant:12s} {rs:8.2f} {rw:7.2f} {df:9.1e} {dp:9.1e} {de:9.1e}")
    if args.evolver:
        evolver_anchor(args.rounds, args.against)
    return 0


if __name__ == "__main__":
    sys.exit(main())

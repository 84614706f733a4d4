"""What an optional effect costs: scenes without gravity on this checkout against a baseline checkout (an
earlier commit, before the effect existed), and the same scenes with gravity, timed in the same run.

Each case runs in fresh processes, alternately on the two checkouts (``PYTHONPATH``), ``--repeat`` rounds;
each process relaxes its scene once to load the cached kernels and then ``--solves`` times, and reports its
best ``simulate`` wall time (set-up, relaxation, measures; no start-up, no snapshot).  The table gives the
best over the rounds and the ratio new / baseline: 1.00 means a scene that does not ask for gravity runs as
fast as before.  Make the baseline with ``git worktree add /tmp/base <commit>`` and run the script twice (the
first run may compile the kernels of each checkout into numba's cache).

    python benchmarks/bench_effects.py --baseline /tmp/base       # docs/performance.md, "Optional effects"

Cost on 2 cores: about 3 minutes at the defaults.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CASES = {
    "pendular (r, z)": {"axis": "z", "grid": {}},
    "pendular 3-D": {"axis": "z", "grid": {"axisymmetric": False}},
    "trimer 3-D, 14 cells": {"trimer": True, "grid": {"cells_per_meniscus": 14}},
}

CHILD = r"""
import json, sys, time
from phasefield import load_scene, simulate
cfg = json.loads(sys.argv[1]); solves = int(sys.argv[2])
scene = load_scene(cfg)
simulate(scene)
best = float("inf")
for _ in range(solves):
    t = time.perf_counter(); res = simulate(scene); best = min(best, time.perf_counter() - t)
json.dump({"time": best, "force": res.spheres[0]["force"], "iterations": res.iterations}, sys.stdout)
"""


def config(case, gravity):
    spec = CASES[case]
    if spec.get("trimer"):
        spheres = [
            {"center": [0.0, 1.1835681, 0], "radius": 1.0, "contact_angle": 20},
            {"center": [-1.025, -0.591784, 0], "radius": 1.0, "contact_angle": 20},
            {"center": [1.025, -0.591784, 0], "radius": 1.0, "contact_angle": 20},
        ]
        cfg = {"spheres": spheres, "liquid": {"volume": 0.3}, "grid": dict(spec["grid"])}
        g = [0, 0, -1.0]  # normal to the trimer's plane: the mirror z = 0 is lost
    else:
        spheres = [
            {"center": [0, 0, -1.05], "radius": 1.0, "contact_angle": 30},
            {"center": [0, 0, 1.05], "radius": 1.0, "contact_angle": 30},
        ]
        cfg = {"spheres": spheres, "liquid": {"volume": 0.05}, "grid": dict(spec["grid"])}
        g = [0, 0, -1.0]  # along the axis: the mirror z = 0 is lost
    if gravity:
        cfg["gravity"] = {"acceleration": g, "density": 0.5}
    return cfg


def run(path, cfg, solves):
    env = dict(os.environ, PYTHONPATH=str(path))
    out = subprocess.run(
        [sys.executable, "-c", CHILD, json.dumps(cfg), str(solves)],
        capture_output=True,
        text=True,
        check=True,
        env=env,
        cwd=str(path),
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--baseline", type=Path, required=True, help="a checkout of an earlier commit")
    ap.add_argument("--repeat", type=int, default=3, help="rounds of processes per case and checkout")
    ap.add_argument("--solves", type=int, default=3, help="timed solves per process (after one warm-up)")
    ap.add_argument("--cases", nargs="*", default=list(CASES), choices=list(CASES))
    args = ap.parse_args(argv)
    print(
        f"{'case':<22} {'baseline s':>10} {'new s':>8} {'ratio':>6}  {'with gravity s':>14} {'ratio':>6}  "
        f"{'its base/new/grav':>17}"
    )
    for case in args.cases:
        best = {"base": float("inf"), "new": float("inf"), "gravity": float("inf")}
        its = {}
        for _ in range(args.repeat):
            for key, path, gravity in (("base", args.baseline, False), ("new", ROOT, False), ("gravity", ROOT, True)):
                out = run(path, config(case, gravity), args.solves)
                best[key] = min(best[key], out["time"])
                its[key] = out["iterations"]
        print(
            f"{case:<22} {best['base']:10.3f} {best['new']:8.3f} {best['new'] / best['base']:6.2f}  "
            f"{best['gravity']:14.3f} {best['gravity'] / best['new']:6.2f}  "
            f"{its['base']:>5}/{its['new']}/{its['gravity']}",
            flush=True,
        )


if __name__ == "__main__":
    main()

"""What an optional effect costs: scenes without it on this checkout against a baseline checkout (an earlier
commit, before the effect existed), and the same scenes with it, timed in the same run.  ``--effect gravity``
(the default: Bo 0.5), ``--effect hysteresis`` (advancing 50, receding 30 degrees against one angle of 40: the
sweep case only, an approach-retract cycle of 17 states, since hysteresis acts along a sweep) or ``--effect walls``
(the pair's upper sphere above a wall at 90 degrees on the pair's mirror plane holding half the liquid: the same
bridge, its lower half replaced by the wall).

Each case runs in fresh processes, alternately on the two checkouts (``PYTHONPATH``), ``--repeat`` rounds;
each process relaxes its scene once to load the cached kernels and then ``--solves`` times, and reports its
best ``simulate`` (or ``sweep``) wall time (set-up, relaxation, measures; no start-up, no snapshot).  The
table gives the best over the rounds and the ratio new / baseline: 1.00 means a scene that does not ask for the
effect runs as fast as before.  Make the baseline with ``git worktree add /tmp/base <commit>`` and run the script twice (the
first run may compile the kernels of each checkout into numba's cache).

    python benchmarks/bench_effects.py --baseline /tmp/base       # docs/performance.md, "Optional effects"
    python benchmarks/bench_effects.py --baseline /tmp/base --effect hysteresis
    python benchmarks/bench_effects.py --baseline /tmp/base --effect walls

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
    "pull-off and return (r, z)": {"axis": "z", "grid": {}, "sweep": True},
}
#: the cases of each effect
EFFECT_CASES = {
    "gravity": list(CASES)[:3],
    "hysteresis": ["pull-off and return (r, z)"],
    "walls": ["pendular (r, z)", "pendular 3-D", "pull-off and return (r, z)"],
}

CHILD = r"""
import json, sys, time
from phasefield import load_scene, simulate, sweep
cfg = json.loads(sys.argv[1]); solves = int(sys.argv[2])
scene = load_scene(cfg)
run = sweep if "sweep" in cfg else simulate
run(scene)
best = float("inf")
for _ in range(solves):
    t = time.perf_counter(); res = run(scene); best = min(best, time.perf_counter() - t)
if "sweep" in cfg:
    its = sum(r.get("hysteresis", {}).get("iterations", r["iterations"]) for r in res.steps)
    json.dump({"time": best, "force": res.steps[-1]["forces"][0], "iterations": its}, sys.stdout)
else:
    json.dump({"time": best, "force": res.spheres[0]["force"], "iterations": res.iterations}, sys.stdout)
"""


def config(case, effect, on):
    """The case's scene, with ``effect`` ("gravity", "hysteresis" or "walls") when ``on``."""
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
    if spec.get("sweep"):
        cfg["sweep"] = {
            "move": [1],
            "direction": [0, 0, 1],
            "step": 0.01,
            "max_displacement": 0.08,
            "locate_rupture": False,
            "return": True,
        }
        for sp in spheres:
            sp["contact_angle"] = {"advancing": 50, "receding": 30} if effect == "hysteresis" and on else 40
    if effect == "gravity" and on:
        cfg["gravity"] = {"acceleration": g, "density": 0.5}
    if effect == "walls" and on:
        # the upper sphere alone above the pair's mirror plane, a wall at 90 degrees, with half the liquid
        cfg["spheres"] = cfg["spheres"][1:]
        cfg["walls"] = [{"point": [0, 0, 0], "normal": [0, 0, 1], "contact_angle": 90}]
        cfg["liquid"] = {"volume": 0.5 * cfg["liquid"]["volume"]}
        if "sweep" in cfg:
            cfg["sweep"]["move"] = [0]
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
    ap.add_argument("--effect", choices=list(EFFECT_CASES), default="gravity")
    ap.add_argument("--cases", nargs="*", default=None, choices=list(CASES), help="default: the effect's cases")
    args = ap.parse_args(argv)
    with_it = f"with {args.effect} s"
    print(
        f"{'case':<26} {'baseline s':>10} {'new s':>8} {'ratio':>6}  {with_it:>17} {'ratio':>6}  "
        f"{'its base/new/with':>17}"
    )
    for case in args.cases or EFFECT_CASES[args.effect]:
        best = {"base": float("inf"), "new": float("inf"), "with": float("inf")}
        its = {}
        for _ in range(args.repeat):
            for key, path, on in (("base", args.baseline, False), ("new", ROOT, False), ("with", ROOT, True)):
                out = run(path, config(case, args.effect, on), args.solves)
                best[key] = min(best[key], out["time"])
                its[key] = out["iterations"]
        print(
            f"{case:<26} {best['base']:10.3f} {best['new']:8.3f} {best['new'] / best['base']:6.2f}  "
            f"{best['with']:17.3f} {best['with'] / best['new']:6.2f}  "
            f"{its['base']:>5}/{its['new']}/{its['with']}",
            flush=True,
        )


if __name__ == "__main__":
    main()

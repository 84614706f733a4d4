"""Surface Evolver against the funicular states of a sweep: the trimer pulled apart, all three spheres radially.

Physics.  Three equal spheres on an equilateral triangle pulled radially away from their centroid stay on an
equilateral triangle: each state of that sweep, while the liquid is one funicular body with the triangle's
symmetry, is the equilateral trimer of `compare_evolver_trimer.py` at a larger gap, which Surface Evolver
solves on its twelfth (`validation/evolver/trimer_twelfth.fe`), refined and extrapolated.  The states of the
sweep are not fresh relaxations: each is carried from the one before it (at these gaps a fresh start relaxes
into three rings, the lower state), on the sweep's grid, whose spacing is resolved once from the start.  The
check is of the states a study reports, in the form it reports them.

What it does.  It reads a sweep (``DIR/sweep.json`` of a point of ``examples/funicular_study.yaml`` with
``sweep.move: [0, 1, 2]``, or of ``phasefield run``, with its ``scene.yaml`` beside it), takes every grid state
whose liquid is one body over the three spheres and whose three forces agree within ``--symmetry`` (a state
that has begun to lose the triangle's symmetry is not the twelfth's), solves the equilateral trimer at each
state's gap with Evolver and prints the sweep's force (mean magnitude), Laplace pressure and energy against
Evolver's extrapolated values.

    python validation/compare_evolver_sweep_trimer.py --sweep runs/funicular_study/points/<id>/sweep.json
    python validation/compare_evolver_sweep_trimer.py --sweep A/sweep.json --sweep B/sweep.json --levels 4

Surface Evolver is driven through phasefield.evolver (``apt-get install -y --no-install-recommends
evolver-nox``).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))
import compare_evolver_trimer as trimer  # noqa: E402

from phasefield import evolver  # noqa: E402


def funicular_states(sweep: dict, symmetry: float) -> list[dict]:
    """The sweep's grid states of one body over the three spheres whose three forces agree within
    ``symmetry`` (relative), by displacement."""
    out = []
    for s in sorted(sweep["steps"], key=lambda r: r["displacement"]):
        bodies = s["bodies"]
        if s.get("model", "grid") != "grid" or len(bodies) != 1 or sorted(bodies[0]["spheres"]) != [0, 1, 2]:
            continue
        f = np.linalg.norm(np.asarray(s["forces"]), axis=1)
        gaps = list(s["gaps"].values())
        if f.max() - f.min() > symmetry * f.mean() or max(gaps) - min(gaps) > 1e-6:
            continue
        out.append({**s, "force_mean": float(f.mean()), "force_spread": float((f.max() - f.min()) / f.mean())})
    return out


def scene_of(sweep_path: Path) -> tuple[float, float]:
    """(contact angle, volume) of the sweep's scene (``scene.yaml`` beside it), checked to be the all-three
    radial motion of one contact angle at fixed volume."""
    scene = yaml.safe_load((sweep_path.parent / "scene.yaml").read_text(encoding="utf-8"))
    angles = {float(s["contact_angle"]) for s in scene["spheres"]}
    sweep = scene.get("sweep") or {}
    if len(scene["spheres"]) != 3 or len(angles) != 1 or sorted(sweep.get("move", [])) != [0, 1, 2]:
        raise SystemExit(f"{sweep_path}: not a sweep of three spheres of one contact angle, all three moved")
    if sweep.get("direction") != "radial" or "volume" not in scene["liquid"]:
        raise SystemExit(f"{sweep_path}: the motion must be radial and the liquid's volume fixed")
    return angles.pop(), float(scene["liquid"]["volume"])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sweep", type=Path, action="append", required=True, help="a sweep.json (repeatable)")
    ap.add_argument("--levels", type=int, default=4, help="Evolver's refinements (levels 0..LEVELS)")
    ap.add_argument("--ns", type=int, default=10, help="starting quads along the contact line")
    ap.add_argument("--symmetry", type=float, default=1e-3, help="largest relative spread of the three forces")
    ap.add_argument("--json", type=Path, help="write the comparison here")
    args = ap.parse_args(argv)
    if not evolver.available():
        print("Surface Evolver is not installed (apt-get install evolver-nox)")
        return 2
    rows = []
    for path in args.sweep:
        theta, volume = scene_of(path)
        sweep = json.loads(path.read_text(encoding="utf-8"))
        for s in funicular_states(sweep, args.symmetry):
            gap = float(np.mean(list(s["gaps"].values())))
            ex = trimer.run_case(theta, gap, volume, args.levels, args.ns, None)["extrapolated"]
            if not ex:
                print(f"  Evolver gave no extrapolation at gap {gap:.6g}")
                continue
            row = {
                "contact_angle": theta,
                "volume": volume,
                "displacement": s["displacement"],
                "gap": gap,
                "force": s["force_mean"],
                "force_spread": s["force_spread"],
                "pressure": s["laplace_pressure"],
                "energy": s.get("energy"),
                "evolver": ex,
            }
            rows.append(row)
    print(
        f"\n{'θ':>4} {'V':>5} {'displ.':>8} {'gap':>8} {'F sweep':>9} {'F Evolver':>10} {'ΔF':>8} "
        f"{'Δp sweep':>9} {'Δp Evolver':>10} {'ΔΔp':>8} {'E sweep':>9} {'E Evolver':>10} {'ΔE':>8}"
    )
    for r in rows:
        ev = r["evolver"]

        def rel(q, key):
            return r[key] / ev[q]["value"] - 1.0 if r[key] is not None else float("nan")

        print(
            f"{r['contact_angle']:4g} {r['volume']:5g} {r['displacement']:8.5f} {r['gap']:8.5f} {r['force']:9.5f} "
            f"{ev['force']['value']:10.5f} {rel('force', 'force'):+8.2%} {r['pressure']:9.5f} "
            f"{ev['pressure']['value']:10.5f} {rel('pressure', 'pressure'):+8.2%} "
            f"{r['energy'] if r['energy'] is not None else float('nan'):9.5f} {ev['energy']['value']:10.5f} "
            f"{rel('energy', 'energy'):+8.2%}"
        )
    if args.json:
        args.json.write_text(json.dumps({"states": rows}, indent=1) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())

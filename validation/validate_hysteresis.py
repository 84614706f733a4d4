"""Contact-angle hysteresis along a pull-off and return, against the exact quasi-static path.

Two unit spheres, liquid volume ``--volume``, starting gap ``--gap``, advancing angle ``--advancing`` and
receding angle ``--receding`` on both.  Sphere 1 is pulled away in steps of ``--step`` to ``--max`` and
brought back (``sweep.return``).  The exact path (:func:`phasefield.exact.unequal.hysteresis_path`) starts
from the free bridge at the advancing angle and keeps each line's filling angle while the angle it makes
lies between the receding and the advancing angle (:func:`phasefield.exact.unequal.bridge_pinned`), else
moves it at that bound.  For every state the script prints how the lines sit (pinned, receding, advancing)
in the exact path and in phasefield's, the angle, the force on sphere 0 (attractive positive) and the
Laplace pressure, and their errors; then the same loop without hysteresis (one angle, the mean), whose two
legs must agree; then the rupture gap of a pull-off with hysteresis against the end of the exact path
(:func:`phasefield.exact.unequal.hysteresis_rupture`), and those of the receding and of the advancing angle
alone (exact: the onset of the antisymmetric mode, :func:`phasefield.exact.unequal.antisymmetric_onset`, or
the fold, :func:`phasefield.exact.young_laplace.rupture_gap`).

    python validation/validate_hysteresis.py            # docs/validate_hysteresis.txt (the (r, z) grid)
    python validation/validate_hysteresis.py --grid 3d --cells 14 --no-rupture   # the loop on the 3-D grid

Cost on 2 cores: about 1.5 minutes on the (r, z) grid at the default resolution (the exact path's end takes a
minute); the 3-D loop at 14 cells per meniscus about 2 minutes.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from phasefield import load_scene
from phasefield import sweep as run_sweep
from phasefield.errors import PhasefieldError
from phasefield.exact.unequal import antisymmetric_onset, hysteresis_path, hysteresis_rupture
from phasefield.exact.young_laplace import rupture_gap


def scene(angle, volume, gap, sweep, grid):
    """Two unit spheres on the z axis, ``angle`` a number or {advancing, receding}."""
    c = 1.0 + 0.5 * gap
    return load_scene(
        {
            "spheres": [
                {"center": [0, 0, -c], "radius": 1.0, "contact_angle": angle},
                {"center": [0, 0, c], "radius": 1.0, "contact_angle": angle},
            ],
            "liquid": {"volume": volume},
            "grid": grid,
            "sweep": {"move": [1], "direction": [0, 0, 1], **sweep},
        }
    )


def loop(args, grid):
    sweep = {"step": args.step, "max_displacement": args.max, "locate_rupture": False, "return": True}
    angles = {"advancing": args.advancing, "receding": args.receding}
    t = time.perf_counter()
    res = run_sweep(scene(angles, args.volume, args.gap, sweep, grid))
    wall = time.perf_counter() - t
    gaps = [args.gap + r["displacement"] for r in res.steps]
    exact = hysteresis_path(args.volume, gaps, args.advancing, args.receding)
    print(
        f"pull-off and return, advancing {args.advancing:g} deg, receding {args.receding:g} deg, V {args.volume:g}, "
        f"gap {args.gap:g} -> {args.gap + args.max:g} -> {args.gap:g} ({len(res.steps)} states, {wall:.1f} s)"
    )
    head = ("gap", "leg", "exact", "phasefield", "th_ex", "th_pf", "F_ex", "F_pf", "dF%", "dp_ex", "dp_pf", "relax")
    print(" ".join(f"{h:>10}" for h in head))
    worst, agree = 0.0, True
    for r, ex in zip(res.steps, exact):
        h = r["hysteresis"]
        kind = h["contact_lines"][0] if h["contact_lines"] else "none"
        f = r["forces"][0][2]
        err = 100 * (f / ex.force - 1)
        worst = max(worst, abs(err))
        agree &= kind == ex.contact_lines
        row = (
            f"{ex.gap:.3f}",
            r["leg"],
            ex.contact_lines,
            kind,
            f"{ex.contact_angle:.2f}",
            f"{h['wall_angles'][0]:.2f}",
            f"{ex.force:.4f}",
            f"{f:.4f}",
            f"{err:+.2f}",
            f"{ex.laplace_pressure:.4f}",
            f"{r['laplace_pressure']:.4f}",
            str(h["relaxations"]),
        )
        print(" ".join(f"{v:>10}" for v in row))
    print(f"lines as in the exact path: {agree}; largest force error {worst:.2f}%")
    if res.warnings:
        print("warnings:", res.warnings)
    return res


def no_hysteresis(args, grid):
    mean = 0.5 * (args.advancing + args.receding)
    sweep = {"step": args.step, "max_displacement": args.max, "locate_rupture": False, "return": True}
    res = run_sweep(scene(mean, args.volume, args.gap, sweep, grid))
    out = {round(r["displacement"], 9): r["forces"][0][2] for r in res.steps if r["leg"] == "out"}
    back = {round(r["displacement"], 9): r["forces"][0][2] for r in res.steps if r["leg"] == "back"}
    diff = max(abs(back[d] / out[d] - 1) for d in back if d in out)
    print(f"\nwithout hysteresis (one angle, {mean:g} deg): the two legs' forces agree to {100 * diff:.2g}%")


def ruptures(args, grid):
    print("\nrupture gap of a pull-off (located to 1e-3):")
    sweep = {"step": 0.05, "max_displacement": 1.5, "rupture_tolerance": 1e-3}
    path_end = hysteresis_rupture(args.volume, args.gap, args.advancing, args.receding, step=0.005)
    for label, angle, exact, what in (
        (
            "hysteresis",
            {"advancing": args.advancing, "receding": args.receding},
            path_end,
            "the end of the exact path (a pinned bridge's fold)",
        ),
        (f"receding angle alone ({args.receding:g})", args.receding, *_free_rupture(args.volume, args.receding)),
        (f"advancing angle alone ({args.advancing:g})", args.advancing, *_free_rupture(args.volume, args.advancing)),
    ):
        t = time.perf_counter()
        res = run_sweep(scene(angle, args.volume, args.gap, sweep, grid))
        wall = time.perf_counter() - t
        got = args.gap + res.rupture_displacement
        print(
            f"  {label:30s} phasefield {got:.4f}  exact {exact:.4f} ({what})  {100 * (got / exact - 1):+.2f}%  ({wall:.1f} s)"
        )
        for w in res.warnings:
            if "hysteresis" in w:
                print(f"    warning: {w}")
        if isinstance(angle, dict):
            _pinned_states(args, res)


def _pinned_states(args, res):
    """The pull-off's states before its rupture against the exact path through the same gaps: the pinned
    states past the free bridge's fold at the angle they make are the test of holding the line."""
    states = [r for r in res.steps if r["leg"] == "out" and r["bridges"]]
    gaps = [args.gap + r["displacement"] for r in states]
    try:
        exact = hysteresis_path(args.volume, gaps, args.advancing, args.receding)
    except PhasefieldError as exc:
        print(f"    (the exact path ends before the last state: {exc})")
        return
    print(
        f"    {'gap':>8s} {'exact':>10s} {'phasefield':>10s} {'th_ex':>7s} {'th_pf':>7s} {'F_ex':>8s} {'F_pf':>8s} {'dF%':>7s}"
    )
    for r, e, g in zip(states, exact, gaps):
        lines = r["hysteresis"]["contact_lines"] or ["-"]
        f = r["forces"][0][2]
        print(
            f"    {g:8.4f} {e.contact_lines:>10s} {lines[0]:>10s} {e.contact_angle:7.2f} "
            f"{r['hysteresis']['wall_angles'][0]:7.2f} {e.force:8.4f} {f:8.4f} {100 * (f / e.force - 1):+7.2f}"
        )


def _free_rupture(volume, angle):
    """The exact rupture gap of the free symmetric bridge: the onset of the antisymmetric mode, or its fold."""
    onset = antisymmetric_onset(volume, angle)
    if onset is not None:
        return onset, "the onset of the mode that moves liquid to one sphere"
    return rupture_gap(volume, angle).gap, "the fold"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--advancing", type=float, default=50.0)
    ap.add_argument("--receding", type=float, default=30.0)
    ap.add_argument("--volume", type=float, default=0.05)
    ap.add_argument("--gap", type=float, default=0.1)
    ap.add_argument("--step", type=float, default=0.01)
    ap.add_argument("--max", type=float, default=0.08)
    ap.add_argument("--grid", choices=("rz", "3d"), default="rz")
    ap.add_argument("--cells", type=float, default=None, help="cells per meniscus (default: the default preset)")
    ap.add_argument("--no-rupture", action="store_true", help="skip the rupture sweeps")
    args = ap.parse_args(argv)
    grid = {"axisymmetric": args.grid == "rz"}
    if args.cells is not None:
        grid["cells_per_meniscus"] = args.cells
    loop(args, grid)
    no_hysteresis(args, grid)
    if not args.no_rupture:
        ruptures(args, grid)
    return 0


if __name__ == "__main__":
    np.set_printoptions(precision=4)
    sys.exit(main())

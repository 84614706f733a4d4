"""Sweeps to an accuracy target measured: a pull-off of two unit spheres (fixed volume) with
`accuracy: <preset>` on the (r, z) grid, each state's force and its error estimate against the exact
bridge at its gap, and the rupture with its estimate against the exact end of the branch (the fold of
the Young-Laplace family, or the onset of the antisymmetric mode where that comes first).

    python benchmarks/accuracy_sweeps.py                              # default and accurate, 30 and 60 deg
    python benchmarks/accuracy_sweeps.py --presets default --angles 30

Columns: the preset, the angle and volume, the states relaxed (fine sweep) and the states with an
estimate; over the estimated bridged states the largest |force error| and the largest relative estimate
(both relative to the exact force), and how many estimates bracket the exact force; the rupture gap, its
estimate and what governs it, the exact end and its kind, the error of the gap and whether the estimate
brackets it; the wall time of both sweeps.  It prints the table of docs/accuracy_sweeps.txt
(docs/validation.md, "Sweeps to an accuracy target").

Cost on 2 cores (docs/accuracy_sweeps.txt): the ``default`` sweeps about 5 s each; the ``accurate``
sweeps 10-15 min each (160 cells per meniscus, 4-7 s a state), so the default run takes about 30 min.
"""

from __future__ import annotations

import argparse
import sys
import time

from phasefield import sweep as run_sweep
from phasefield.exact import young_laplace as yl
from phasefield.exact.unequal import antisymmetric_onset
from phasefield.io.config import load_scene

#: (contact angle, volume, starting gap, step): pull-offs that end at the fold (30 deg) and at the onset
#: of the antisymmetric mode (60 deg, 12% before its fold)
CASES = ((30.0, 0.01, 0.16, 0.02), (60.0, 0.01, 0.05, 0.02))


def pull_off(theta, volume, gap, step, preset, max_displacement):
    return load_scene(
        {
            "spheres": [
                {"center": [0, 0, -1 - gap / 2], "radius": 1, "contact_angle": theta},
                {"center": [0, 0, 1 + gap / 2], "radius": 1, "contact_angle": theta},
            ],
            "liquid": {"volume": volume},
            "accuracy": preset,
            "sweep": {"move": [1], "direction": [0, 0, 1], "step": step, "max_displacement": max_displacement},
        }
    )


def exact_end(theta, volume):
    """(gap, kind) where the exact fixed-volume branch ends: the onset of the antisymmetric mode when
    it comes before the fold."""
    fold = yl.rupture_gap(volume, theta).gap
    onset = antisymmetric_onset(volume, theta)
    return (onset, "onset") if onset is not None and onset < fold else (fold, "fold")


def measure(theta, volume, gap, step, preset):
    end, kind = exact_end(theta, volume)
    scene = pull_off(theta, volume, gap, step, preset, max_displacement=end - gap + 3 * step)
    t0 = time.perf_counter()
    r = run_sweep(scene)
    wall = time.perf_counter() - t0
    errors, estimates, bracketed = [], [], 0
    for s in r.steps:
        est = s.get("error_estimate")
        if est is None or not s["bridges"]:
            continue
        exact = yl.bridge_fixed_volume(volume, s["gaps"]["0-1"], theta).force
        err = -s["forces"][1][2] - exact
        errors.append(abs(err) / exact)
        estimates.append(est["force"][1] / exact)
        bracketed += abs(err) <= est["force"][1]
    rup = r.accuracy["rupture"] or {}
    g = (rup.get("gaps") or {}).get("0-1")
    e = rup.get("error_estimate")
    return {
        "preset": preset,
        "theta": theta,
        "volume": volume,
        "states": len(r.steps),
        "estimated": len(errors),
        "force_err_max": max(errors, default=None),
        "force_est_max": max(estimates, default=None),
        "bracketed": bracketed,
        "rupture_gap": g,
        "rupture_est": e,
        "governed_by": rup.get("governed_by"),
        "exact_end": end,
        "exact_kind": kind,
        "gap_err": None if g is None else g / end - 1.0,
        "gap_bracketed": None if g is None or e is None else abs(g - end) <= e,
        "time_s": wall,
    }


def _pct(v):
    return "-" if v is None else f"{100 * v:+.2f}%"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--presets", nargs="+", default=["default", "accurate"])
    ap.add_argument("--angles", nargs="+", type=float, default=[c[0] for c in CASES])
    args = ap.parse_args(argv)
    print(
        f"{'preset':9s} {'theta':>5s} {'V':>5s} {'states':>6s} {'est':>4s} {'F err max':>10s} "
        f"{'F est max':>10s} {'br':>5s} {'rupture gap':>12s} {'+-':>7s} {'by':>11s} {'exact':>8s} "
        f"{'':6s} {'gap err':>8s} {'br':>3s} {'time s':>7s}"
    )
    for preset in args.presets:
        for theta, volume, gap, step in CASES:
            if theta not in args.angles:
                continue
            m = measure(theta, volume, gap, step, preset)
            gap_s = "-" if m["rupture_gap"] is None else f"{m['rupture_gap']:.5f}"
            est_s = "-" if m["rupture_est"] is None else f"{m['rupture_est']:.2g}"
            br = "-" if m["gap_bracketed"] is None else ("y" if m["gap_bracketed"] else "n")
            print(
                f"{preset:9s} {theta:5.0f} {volume:5.2f} {m['states']:6d} {m['estimated']:4d} "
                f"{_pct(m['force_err_max']):>10s} {_pct(m['force_est_max']):>10s} "
                f"{m['bracketed']:2d}/{m['estimated']:<2d} {gap_s:>12s} {est_s:>7s} {str(m['governed_by']):>11s} "
                f"{m['exact_end']:8.5f} {m['exact_kind']:6s} {_pct(m['gap_err']):>8s} {br:>3s} {m['time_s']:7.1f}",
                flush=True,
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Flat walls against exact and independent solutions.

1. The sphere-plate bridge (a unit sphere above the plate z = 0) on the (r, z) grid at 14, 22, 32 and 48 cells
   per meniscus against the exact bridge (:func:`phasefield.exact.plate.bridge_sphere_plate`, shot from the
   plate's contact line): force on the sphere (attractive positive), force on the wall, Laplace pressure, and
   the momentum balance |F_sphere + F_wall| / |F_sphere| (the liquid exerts no net force).
2. The same on the 3-D grid at 14 and 22 cells per meniscus, and on a plate tilted by 30 degrees (no mirror
   along the tilt, a box that the wall cuts obliquely).
3. A wall at 90 degrees on the mirror plane of a pair: the sphere-wall bridge at gap D holding V against the
   pair at gap 2D holding 2V, at the same spacing (the field's own agreement, apart from both's error).
4. The rupture of a pull-off from the plate ((r, z), default resolution, located by bisection) against the
   exact fold (:func:`phasefield.exact.plate.plate_rupture`).
5. Hard cases ((r, z), default): sphere angles 0, 30, 60, wall angles 0, 20, 90, 120 (a repulsive plate), and
   (V, gap) = (0.01, 0: touching), (0.05, 0.1), (0.2, 0.05): convergence, status, the force against the exact
   bridge where it has one (angles in [5, 175] degrees) and the momentum balance.

    python validation/validate_walls.py > docs/validate_walls.txt

Cost on 2 cores: about 2 minutes (the exact folds take half of it).  ``--no-rupture`` leaves out part 4.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from phasefield import load_scene
from phasefield import simulate as run
from phasefield import sweep as run_sweep
from phasefield.exact.plate import bridge_sphere_plate, plate_rupture

#: (theta sphere, theta wall, volume, gap)
CASES = [(30.0, 40.0, 0.025, 0.05), (30.0, 90.0, 0.025, 0.05), (10.0, 60.0, 0.05, 0.1), (60.0, 20.0, 0.01, 0.05)]


def config(th_s, th_w, volume, gap, grid, normal=(0.0, 0.0, 1.0), sweep=None):
    n = np.asarray(normal, float)
    return {
        "spheres": [{"center": list((1.0 + gap) * n), "radius": 1.0, "contact_angle": th_s}],
        "walls": [{"point": [0, 0, 0], "normal": list(n), "contact_angle": th_w}],
        "liquid": {"volume": volume},
        "grid": grid,
        **({"sweep": sweep} if sweep else {}),
    }


def pct(a, b):
    return 100.0 * (a / b - 1.0)


def bridge_row(label, cfg, exact, normal=(0.0, 0.0, 1.0)):
    n = np.asarray(normal, float)
    t = time.perf_counter()
    res = run(load_scene(cfg))
    wall = time.perf_counter() - t
    fs = -float(np.asarray(res.spheres[0]["force"]) @ n)
    fw = float(np.asarray(res.walls[0]["force"]) @ n)
    balance = np.linalg.norm(np.add(res.spheres[0]["force"], res.walls[0]["force"])) / abs(fs)
    print(
        f"{label:<22s} {fs:9.5f} {pct(fs, exact.force):+7.2f}% {fw:9.5f} {res.laplace_pressure:10.5f} "
        f"{pct(res.laplace_pressure, exact.laplace_pressure):+7.2f}% {balance:9.1e} "
        f"{res.settings['active_cells']:>9,d} {wall:6.1f}"
    )
    return res


HEADER = f"{'grid':<22s} {'F sphere':>9s} {'err':>8s} {'F wall':>9s} {'dp':>10s} {'err':>8s} {'balance':>9s} {'cells':>9s} {'s':>6s}"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--no-rupture", action="store_true", help="leave out part 4")
    args = ap.parse_args(argv)
    print("# phasefield: flat walls against the exact sphere-plate bridge (validation/validate_walls.py)")
    print("# a unit sphere above the plate z = 0; forces attractive positive, sigma = 1")
    print()
    print("## 1. the (r, z) grid")
    for th_s, th_w, volume, gap in CASES:
        exact = bridge_sphere_plate(volume, gap, th_s, th_w)
        print(
            f"\ntheta sphere {th_s:g}, theta wall {th_w:g}, V {volume:g}, gap {gap:g}: exact F {exact.force:.5f}, "
            f"dp {exact.laplace_pressure:.5f}"
        )
        print(HEADER)
        for cells in (14, 22, 32, 48):
            bridge_row(
                f"(r, z) {cells} cells",
                config(th_s, th_w, volume, gap, {"axisymmetric": True, "cells_per_meniscus": cells}),
                exact,
            )
    print("\n## 2. the 3-D grid")
    th_s, th_w, volume, gap = CASES[0]
    exact = bridge_sphere_plate(volume, gap, th_s, th_w)
    print(f"\ntheta sphere {th_s:g}, theta wall {th_w:g}, V {volume:g}, gap {gap:g}")
    print(HEADER)
    for cells in (14, 22):
        bridge_row(
            f"3-D {cells} cells",
            config(th_s, th_w, volume, gap, {"axisymmetric": False, "cells_per_meniscus": cells}),
            exact,
        )
    tilted = (0.0, 0.5, float(np.sqrt(0.75)))
    bridge_row(
        "3-D 14, tilted 30 deg",
        config(th_s, th_w, volume, gap, {"axisymmetric": False, "cells_per_meniscus": 14}, normal=tilted),
        exact,
        normal=tilted,
    )
    print("\n## 3. a wall at 90 degrees on the mirror plane of a pair, at the same spacing")
    print(
        f"{'spacing':>8s} {'F wall-sphere':>13s} {'F pair':>9s} {'diff':>8s} {'dp wall':>9s} {'dp pair':>9s} {'diff':>8s} {'exact F err':>11s}"
    )
    exact = bridge_sphere_plate(0.025, 0.05, 30.0, 90.0)
    for h in (0.0072, 0.0033):
        w = run(load_scene(config(30.0, 90.0, 0.025, 0.05, {"axisymmetric": True, "spacing": h})))
        p = run(
            load_scene(
                {
                    "spheres": [
                        {"center": [0, 0, 1.05], "radius": 1.0, "contact_angle": 30.0},
                        {"center": [0, 0, -1.05], "radius": 1.0, "contact_angle": 30.0},
                    ],
                    "liquid": {"volume": 0.05},
                    "grid": {"axisymmetric": True, "spacing": h},
                }
            )
        )
        fw, fp = -w.spheres[0]["force"][2], -p.spheres[0]["force"][2]
        print(
            f"{h:8.4f} {fw:13.6f} {fp:9.6f} {pct(fw, fp):+7.3f}% {w.laplace_pressure:9.5f} {p.laplace_pressure:9.5f} "
            f"{pct(w.laplace_pressure, p.laplace_pressure):+7.3f}% {pct(fw, exact.force):+10.2f}%"
        )
    if not args.no_rupture:
        ruptures()
    hard_cases()
    return 0


def ruptures():
    print("\n## 4. the rupture of a pull-off from the plate ((r, z), default resolution, steps of 0.04, bisection)")
    print(
        f"{'theta s':>7s} {'theta w':>7s} {'V':>6s} {'exact fold':>10s} {'phasefield':>10s} {'err':>8s} {'event':>16s} {'s':>6s}"
    )
    for th_s, th_w, volume in ((30.0, 40.0, 0.025), (10.0, 60.0, 0.05)):
        fold = plate_rupture(volume, th_s, th_w)
        sweep = {"move": [0], "direction": [0, 0, 1], "step": 0.04, "max_displacement": 1.0}
        t = time.perf_counter()
        res = run_sweep(load_scene(config(th_s, th_w, volume, 0.05, {"axisymmetric": True}, sweep=sweep)))
        wall = time.perf_counter() - t
        gap = 0.05 + res.rupture_displacement
        what = res.ruptures[0]["events"][0]["what"] if res.ruptures else "-"
        print(
            f"{th_s:7g} {th_w:7g} {volume:6g} {fold:10.5f} {gap:10.5f} {pct(gap, fold):+7.2f}% {what:>16s} {wall:6.1f}"
        )
        if th_w == 40.0:
            # the same sweep to the default accuracy target: a companion at half the resolution, the rupture
            # extrapolated where the fold governs, with its estimate
            cfg = {**config(th_s, th_w, volume, 0.05, {}, sweep={**sweep, "step": 0.1}), "accuracy": "default"}
            t = time.perf_counter()
            res = run_sweep(load_scene(cfg))
            wall = time.perf_counter() - t
            rup = res.accuracy["rupture"]
            gap = 0.05 + rup["displacement"]
            print(
                f"{'':7s} {'':7s} {'':6s} {'':10s} {gap:10.5f} {pct(gap, fold):+7.2f}%  accuracy: default, "
                f"extrapolated {rup['extrapolated']}, estimate {rup['error_estimate']:.2g} ({wall:.1f} s)"
            )


def hard_cases():
    print("\n## 5. hard cases ((r, z), default resolution)")
    print(
        f"{'theta s':>7s} {'theta w':>7s} {'V':>5s} {'gap':>4s} {'F':>9s} {'err':>8s} {'balance':>8s} {'status':>6s} {'s':>5s}"
    )
    for th_s in (0.0, 30.0, 60.0):
        for th_w in (0.0, 20.0, 90.0, 120.0):
            for volume, gap in ((0.01, 0.0), (0.05, 0.1), (0.2, 0.05)):
                t = time.perf_counter()
                res = run(load_scene(config(th_s, th_w, volume, gap, {"axisymmetric": True})))
                wall = time.perf_counter() - t
                f = -res.spheres[0]["force"][2]
                exact = None
                if 5.0 <= min(th_s, th_w) and max(th_s, th_w) <= 175.0:
                    exact = bridge_sphere_plate(volume, gap, th_s, th_w).force
                err = "-" if exact is None else f"{pct(f, exact):+7.2f}%"
                balance = np.linalg.norm(np.add(res.spheres[0]["force"], res.walls[0]["force"])) / abs(f)
                print(
                    f"{th_s:7g} {th_w:7g} {volume:5g} {gap:4g} {f:9.4f} {err:>8s} {balance:8.1e} "
                    f"{res.status:>6d} {wall:5.2f}",
                    flush=True,
                )


if __name__ == "__main__":
    sys.exit(main())

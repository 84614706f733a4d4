"""Does the rupture a pull-off finds hinge on the tilt of its carry?

A sweep starts each state from the previous equilibrium carried onto the moved spheres
(phasefield.axisymmetric.carry), with the neck moved on by ``tilt`` times the step
(``sweep.tilt``, default phasefield.scene.SWEEP_TILT).  Where the symmetric bridge turns into a saddle before its
fold, a perfectly symmetric carry (tilt 0) keeps the relaxation on the symmetric branch past the
onset until round-off seeds the antisymmetric mode.  This runs the (r, z) pull-off
(phasefield.studies.pull_off.pull_off) for several tilts and compares the rupture gap with the exact
onset (or the fold, where there is no onset before it).  It runs without the pull-off's stability
test (``stability=False``), which finds the onset whatever the tilt: what is measured here is when a
relaxation leaves the saddle by itself.

    python validation/sweep_tilt.py                       # tilts 0 0.25 0.5 1, 14 cells per meniscus

It prints the table of docs/sweep_tilt.txt, the measurement behind phasefield.scene.SWEEP_TILT.
Cost: under half a minute on 2 cores (the twelve pull-offs there took 1.1-1.3 s each).
"""

from __future__ import annotations

import argparse
import sys
import time

from phasefield import exact
from phasefield.builders import two_spheres
from phasefield.exact.unequal import antisymmetric_onset
from phasefield.studies.pull_off import pull_off

CASES = [(60.0, 0.01), (30.0, 0.01), (60.0, 0.05)]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--tilts", type=float, nargs="+", default=[0.0, 0.25, 0.5, 1.0])
    ap.add_argument("--level", type=float, default=14.0, help="cells per meniscus length")
    args = ap.parse_args(argv)
    print(
        f"{'theta':>5s} {'V':>5s} {'limit':>14s} {'tilt':>5s} {'rupture gap':>11s} {'error':>8s} {'states':>6s} {'time s':>6s}"
    )
    for theta, volume in CASES:
        fold = exact.rupture_gap(volume, theta).gap
        onset = antisymmetric_onset(volume, theta)
        limit, name = (onset, "onset") if onset is not None else (fold, "fold")
        for tilt in args.tilts:
            t = time.perf_counter()
            res = pull_off(
                two_spheres(theta, 0.05, volume=volume, grid={"cells_per_meniscus": args.level}),
                step=0.02,
                max_displacement=1.0,
                tilt=tilt,
                stability=False,
            )
            t = time.perf_counter() - t
            print(
                f"{theta:5.0f} {volume:5.2f} {name:>6s} {limit:7.4f} {tilt:5.2f} {res.rupture_gap:11.4f} "
                f"{res.rupture_gap / limit - 1:+8.2%} {len(res.steps):6d} {t:6.1f}",
                flush=True,
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())

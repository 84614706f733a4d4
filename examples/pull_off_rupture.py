"""Pulling two spheres apart at fixed liquid volume until the bridge breaks: the rupture gap against the exact one.

Physics.  A pendular bridge of fixed volume V between two spheres (radius R, contact angle theta)
stretches as the spheres separate: its neck thins and its force falls.  At fixed V the Young-Laplace
bridges form a one-parameter family whose gap has a maximum, the fold: beyond that gap no equilibrium
bridge exists and the liquid snaps back onto the spheres.  ``phasefield.exact.young_laplace.rupture_gap``
finds that fold exactly; the empirical rule of Lian, Thornton and Adams (1993),
D_c = (1 + theta/2) V^(1/3) (theta in radians), is printed beside it.  (Above about 33 deg at this
volume the symmetric bridge becomes unstable to liquid running onto one sphere before the fold; at
30 deg the fold governs.)

The pull-off is a quasi-static sweep (``phasefield.studies.sweep.run_sweep``): the upper sphere moves along
the axis in steps, every state starts from the previous equilibrium carried onto the moved spheres and
is relaxed at fixed volume, and once a step breaks the bridge the rupture is bisected between the
last bridged and the first broken state.  Two coaxial spheres need only the meridian plane, so it runs
on the axisymmetric (r, z) grid (``grid.axisymmetric: true``), where a pull-off takes seconds.

What it shows: the force-gap curve against the exact bridges, and the located rupture gap within about
1% of the exact fold at 22 cells per meniscus (the diffuse bridge breaks slightly early, by an amount
first order in the interface width).

Cost on 2 cores: about 10 s at 22 cells per meniscus; ``--smoke`` (8 cells, a coarser bisection,
10% tolerance) a few seconds.

    python examples/pull_off_rupture.py
    python examples/pull_off_rupture.py --smoke
"""

from __future__ import annotations

import argparse
import math
import sys

from phasefield.builders import two_spheres
from phasefield.exact import young_laplace as yl
from phasefield.studies.sweep import run_sweep

THETA = 30.0  # contact angle, degrees
VOLUME = 0.01  # liquid volume, in R^3
START, STEP = 0.15, 0.02


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--smoke", action="store_true", help="a coarse grid and a loose tolerance: a few seconds")
    args = ap.parse_args(argv)
    cells, bisect_to, tolerance = (8, STEP / 4, 0.10) if args.smoke else (22, STEP / 64, 0.02)

    fold = yl.rupture_gap(VOLUME, THETA).gap
    scene = two_spheres(
        THETA,
        START,
        volume=VOLUME,
        grid={"cells_per_meniscus": cells, "axisymmetric": True},
        sweep={
            "move": [1],
            "direction": [0, 0, 1],
            "step": STEP,
            "max_displacement": 0.3,
            "rupture_tolerance": bisect_to,
        },
    )
    res = run_sweep(scene)

    print(f"theta {THETA:g} deg, V {VOLUME:g}, {cells} cells per meniscus, (r, z) grid; F in sigma R")
    print(f"{'gap':>7} {'state':>10} {'bridged':>7} {'F':>8} {'F exact':>8} {'error':>7}")
    for rec in sorted(res.steps, key=lambda r: r["gaps"]["0-1"]):
        gap = rec["gaps"]["0-1"]
        force = -rec["forces"][1][2]  # the attraction pulls the upper sphere down
        bridged = any(len(b["spheres"]) == 2 for b in rec["bodies"])
        exact = yl.bridge_fixed_volume(VOLUME, gap, THETA).force if bridged and gap < fold else None
        err = f"{100 * (force / exact - 1):+6.2f}%" if exact else ""
        print(
            f"{gap:7.4f} {rec['kind']:>10} {'yes' if bridged else 'no':>7} {force:8.4f} "
            f"{exact if exact else float('nan'):8.4f} {err:>7}"
        )
    rupture = res.rupture_gaps["0-1"]
    lian = (1 + math.radians(THETA) / 2) * VOLUME ** (1 / 3)
    error = rupture / fold - 1
    print(
        f"rupture gap {rupture:.4f} +- {res.rupture_uncertainty:.4f}; exact fold {fold:.4f} "
        f"({100 * error:+.2f}%); Lian et al. {lian:.4f}"
    )
    return 0 if abs(error) <= tolerance else 1


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python
"""Measure the lattice surface tension sigma_h / sigma for several eps/h.

Two measures for each cells_per_width = eps/h:
  flat  -- a grid-aligned planar interface (1-D minimisation; the worst orientation),
  drop  -- the Young-Laplace pressure of a free spherical drop, averaged over all
           orientations (R = 15 and 30 eps, to show it does not depend on R).
The drop value is what phasefield.calibration uses: its TABLE holds the values this prints for 1.5 and
2 cells per width.

    python validation/calibrate_lattice.py 1.25 1.5 2 3

Cost: a few minutes on 2 cores, estimated rather than timed: phasefield.calibration gives about a second
for a drop of R = 15 eps; the R = 30 eps drop has 8 times its cells (an octant of 120^3 at 3 cells per
width).  The time column prints the time of both drops, per width.
"""

import argparse
import sys
import time

from phasefield.calibration import drop_surface_tension
from phasefield.grid import discrete_surface_tension


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument(
        "cells_per_width",
        type=float,
        nargs="*",
        default=[1.25, 1.5, 2.0, 3.0],
        help="eps/h values to measure (default: 1.25 1.5 2 3)",
    )
    widths = ap.parse_args(argv).cells_per_width
    print(f"{'eps/h':>6} {'flat':>10} {'drop R=15eps':>14} {'drop R=30eps':>14} {'time_s':>7}")
    for c in widths:
        t = time.perf_counter()
        d15 = drop_surface_tension(c, 15.0)
        d30 = drop_surface_tension(c, 30.0)
        print(f"{c:6.3g} {discrete_surface_tension(c):10.6f} {d15:14.8f} {d30:14.8f} {time.perf_counter() - t:7.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python
"""Measure the lattice surface tension sigma_h / sigma for several eps/h.

Two measures for each cells_per_width = eps/h:
  flat  -- a grid-aligned planar interface (1-D minimisation; the worst orientation),
  drop  -- the Young-Laplace pressure of a free spherical drop, averaged over all
           orientations (R = 15 and 30 eps, to show it does not depend on R).
The drop value is what phasefield.calibration uses (TABLE there).

    python scripts/calibrate_lattice.py 1.25 1.5 2 3
"""
import sys
import time

from phasefield.calibration import drop_surface_tension
from phasefield.grid import discrete_surface_tension


def main(argv):
    widths = [float(a) for a in argv] or [1.25, 1.5, 2.0, 3.0]
    print(f"{'eps/h':>6} {'flat':>10} {'drop R=15eps':>14} {'drop R=30eps':>14} {'time_s':>7}")
    for c in widths:
        t = time.perf_counter()
        d15 = drop_surface_tension(c, 15.0)
        d30 = drop_surface_tension(c, 30.0)
        print(f"{c:6.3g} {discrete_surface_tension(c):10.6f} {d15:14.8f} {d30:14.8f} {time.perf_counter() - t:7.1f}")


if __name__ == "__main__":
    main(sys.argv[1:])

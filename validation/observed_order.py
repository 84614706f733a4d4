"""Observed orders of the force and pressure errors on the (r, z) grid at 3 cells per interface width:
the 12 exact two-sphere cases at 40, 80 and 160 cells per meniscus (the ``accurate`` preset's levels
and one finer), with its tolerances.  Prints the errors against the exact bridge at each level and
the observed order p = log2((Q_40 - Q_80) / (Q_80 - Q_160)) of force and pressure (nan where the
differences change sign: not in the asymptotic range), and the time of the three solves: the table of
docs/observed_order.txt (docs/validation.md, "The accuracy presets").

    python validation/observed_order.py                 # about 5 min on one thread

Cost: the solves of docs/observed_order.txt add up to 258 s (1-76 s a case; the 160-cell level dominates).
"""

import argparse
import itertools
import sys
import time

import numpy as np

from phasefield.axisymmetric import relax_coaxial
from phasefield.builders import two_spheres
from phasefield.exact import young_laplace as yl
from phasefield.presets import PRESETS


def pobs(q):
    """Observed order log2((q0 - q1) / (q1 - q2)) of three values on grids refined by 2 (nan: not monotone)."""
    a, b = q[0] - q[1], q[1] - q[2]
    return np.log2(a / b) if a * b > 0 else float("nan")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.parse_args(argv)
    acc = PRESETS["accurate"]
    print("theta V gap | F: L/2, L, 2L err% | p_obs F | dp err% L/2 L 2L | p_obs dp")
    for th, v, gap in itertools.product((0.0, 30.0, 60.0), (0.01, 0.1), (0.0, 0.1)):
        ex = yl.bridge_fixed_volume(v, gap, th)
        ps = max(abs(ex.laplace_pressure), 1.0)
        vals = []
        t = time.perf_counter()
        for lev in (40.0, 80.0, 160.0):
            sc = two_spheres(
                th,
                gap,
                volume=v,
                grid={"cells_per_meniscus": lev, "cells_per_width": 3.0, "axisymmetric": True},
                solver={"energy_tol": acc.energy_tol, "force_tol": acc.force_tol, "pressure_tol": acc.pressure_tol},
            )
            r = relax_coaxial(sc)
            vals.append((0.5 * (r.axial_forces[0] - r.axial_forces[1]), r.laplace_pressure))
        f = np.array([x[0] for x in vals])
        p = np.array([x[1] for x in vals])
        print(
            f"{th:3.0f} {v:4.2f} {gap:3.1f} | "
            + " ".join(f"{x / ex.force - 1:+.3%}" for x in f)
            + f" | {pobs(f):5.2f} | "
            + " ".join(f"{(x - ex.laplace_pressure) / ps:+.3%}" for x in p)
            + f" | {pobs(p):5.2f}  {time.perf_counter() - t:.1f}s",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())

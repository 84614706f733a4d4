"""The lattice under the interface: the 12 exact two-sphere cases on the (r, z) grid at the interface
width of the ``accurate`` preset (40 cells per meniscus at 1.5 cells per width) with 1.5, 2 or 3 cells
across that width (a finer spacing, the same width), each solved at its resolution L and at L/2 and
Richardson-extrapolated as the accuracy knob does (phasefield.studies.accuracy).  It separates the error of
the interface width (which the extrapolation in L removes) from that of the lattice (which it does not).
Prints, per case and per cells-per-width: force and pressure errors (unextrapolated and
extrapolated) against the exact bridge, and the time of both solves: the table of docs/lattice_width.txt
(docs/validation.md, "The accuracy presets").

    python validation/lattice_width.py 1.5 2 3       # docs/lattice_width.txt: about 1 min on 2 cores
    python validation/lattice_width.py               # 1.5 and 3 cells per width (under a minute)

Cost: the solves of docs/lattice_width.txt add up to 36 s (0.1-5 s a case and width), plus start-up.
"""

import argparse
import itertools
import sys
import time

import numpy as np

from phasefield.axisymmetric import relax_coaxial
from phasefield.builders import two_spheres
from phasefield.exact import young_laplace as yl
from phasefield.presets import PRESETS, richardson


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument(
        "cells_per_width",
        type=float,
        nargs="*",
        default=[1.5, 3.0],
        help="cells across the interface width (default: 1.5 3)",
    )
    args = ap.parse_args(argv)
    acc = PRESETS["accurate"]
    cpws = args.cells_per_width
    print(
        "theta V gap | "
        + " | ".join(f"cpw {c}: F err unextr, F err extr, dp err unextr, dp err extr, time" for c in cpws)
    )
    summ = {c: [] for c in cpws}
    for th, v, gap in itertools.product((0.0, 30.0, 60.0), (0.01, 0.1), (0.0, 0.1)):
        ex = yl.bridge_fixed_volume(v, gap, th)
        ps = max(abs(ex.laplace_pressure), 1.0)
        cols = []
        for c in cpws:
            L = 40.0 * c / 1.5
            t = time.perf_counter()
            out = []
            for lev in (L, L / 2):
                sc = two_spheres(
                    th,
                    gap,
                    volume=v,
                    grid={"cells_per_meniscus": lev, "cells_per_width": c, "axisymmetric": True},
                    solver={"energy_tol": acc.energy_tol, "force_tol": acc.force_tol, "pressure_tol": acc.pressure_tol},
                )
                r = relax_coaxial(sc)
                out.append((0.5 * (r.axial_forces[0] - r.axial_forces[1]), r.laplace_pressure))
            t = time.perf_counter() - t
            (f1, p1), (f2, p2) = out
            fe = f1 / ex.force - 1
            fx = (f1 + richardson(f1, f2)) / ex.force - 1
            pe = (p1 - ex.laplace_pressure) / ps
            px = (p1 + richardson(p1, p2) - ex.laplace_pressure) / ps
            summ[c].append((fe, fx, pe, px, t))
            cols.append(f"{fe:+.3%} {fx:+.3%} {pe:+.3%} {px:+.3%} {t:5.2f}s")
        print(f"{th:3.0f} {v:4.2f} {gap:3.1f} | " + " | ".join(cols), flush=True)
    for c in cpws:
        a = np.array(summ[c])
        print(
            f"cpw {c}: max |F| unextr {np.abs(a[:, 0]).max():.3%} extr {np.abs(a[:, 1]).max():.3%} (median {np.median(np.abs(a[:, 1])):.3%}); max |dp| unextr {np.abs(a[:, 2]).max():.3%} extr {np.abs(a[:, 3]).max():.3%}; median time {np.median(a[:, 4]):.2f}s"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())

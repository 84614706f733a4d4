"""A pendular liquid bridge between two spheres: its force and Laplace pressure against the exact bridge.

Physics.  Two equal spheres of radius R, a gap D apart, hold a small volume V of liquid that wets them
at the contact angle theta: a ring of liquid around their point of closest approach, a pendular
bridge.  At these sizes gravity is negligible (Bond number << 1), so the liquid-gas surface has the
same mean curvature everywhere, set by the Laplace pressure (Young-Laplace),

    dp = p_liquid - p_gas = sigma (1/r_1 + 1/r_2),

and meets each sphere at theta (Young).  The bridge pulls the spheres together with the force carried
across its neck (radius r_n): the surface tension along the neck's circumference and the suction on
its cross-section,

    F = 2 pi sigma r_n - pi r_n^2 dp.

``phasefield.exact.young_laplace`` solves this sharp-interface problem to round-off (shooting along
the meridian).  The simulator relaxes the diffuse-interface model at fixed V and measures F and dp on
the relaxed field; its error is first order in the interface width, so it falls as the grid
(``grid.cells_per_meniscus``) is refined.  Two coaxial spheres need no 3-D grid: ``grid.axisymmetric:
auto`` (the default) solves them on the (r, z) grid of the meridian plane.

What it shows: the same bridge as configs/pendular.yaml (theta = 30 deg, V = 0.05 R^3) at three gaps;
the bridge thins and pulls less as the gap opens, and the simulated force and pressure follow the exact
ones to about 1% at the default resolution (22 cells per meniscus length).

Cost on 2 cores: a few seconds at 22 cells per meniscus on the (r, z) grid, plus about a minute the very
first time, while numba compiles and caches the kernels; ``--smoke`` (8 cells, 10% tolerance, the
largest gap only) about as long as the start-up.

    python examples/pendular_bridge.py
    python examples/pendular_bridge.py --smoke
"""

from __future__ import annotations

import argparse
import sys

from phasefield.analysis.measures import axial_force
from phasefield.api import simulate
from phasefield.exact import young_laplace as yl
from phasefield.io.config import load_scene

THETA = 30.0  # contact angle, degrees
VOLUME = 0.05  # liquid volume, in R^3
GAPS = (0.0, 0.05, 0.1)


def scene(gap, cells_per_meniscus):
    """Two unit spheres on the z axis, ``gap`` apart, holding VOLUME of liquid (as a scene file would)."""
    z = 1.0 + gap / 2
    return load_scene(
        {
            "spheres": [
                {"center": [0, 0, -z], "radius": 1.0, "contact_angle": THETA},
                {"center": [0, 0, z], "radius": 1.0, "contact_angle": THETA},
            ],
            "liquid": {"volume": VOLUME},
            "grid": {"cells_per_meniscus": cells_per_meniscus},
        }
    )


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--smoke", action="store_true", help="a coarse grid and a loose tolerance: a few seconds")
    args = ap.parse_args(argv)
    cells, tolerance, gaps = (8, 0.10, GAPS[-1:]) if args.smoke else (22, 0.02, GAPS)

    print(f"theta {THETA:g} deg, V {VOLUME:g}, {cells} cells per meniscus; F in sigma R, dp in sigma/R")
    print(f"{'gap':>5} {'F':>8} {'F exact':>8} {'error':>7} {'dp':>8} {'dp exact':>8} {'error':>7}")
    worst = 0.0
    for gap in gaps:
        exact = yl.bridge_fixed_volume(VOLUME, gap, THETA)
        res = simulate(scene(gap, cells))
        force = axial_force(res)  # attractive > 0, the mean over the two spheres
        f_err = force / exact.force - 1
        p_err = res.laplace_pressure / exact.laplace_pressure - 1
        worst = max(worst, abs(f_err), abs(p_err))
        print(
            f"{gap:5.2f} {force:8.4f} {exact.force:8.4f} {100 * f_err:+6.2f}% {res.laplace_pressure:8.3f} "
            f"{exact.laplace_pressure:8.3f} {100 * p_err:+6.2f}%"
        )
    print(f"largest error {100 * worst:.2f}% (tolerance {100 * tolerance:g}%)")
    return 0 if worst <= tolerance else 1


if __name__ == "__main__":
    sys.exit(main())

"""A pressure-controlled bridge: two spheres held at a fixed suction, the liquid volume an output.

Physics.  A bridge in contact with a reservoir of liquid (a porous substrate, or a vapour at a fixed
relative humidity, whose Kelvin equation fixes the curvature of any meniscus in equilibrium with it)
has its Laplace pressure dp = p_liquid - p_gas imposed rather than its volume.  Its surface is then the
Young-Laplace surface of mean curvature dp / (2 sigma) that meets both spheres at the contact angle;
the bridge takes up whatever volume that shape holds, and exchanges liquid with the reservoir as the
spheres move.  The simulator minimises the grand potential E - dp V (``liquid.pressure`` in the scene)
instead of E at fixed V; ``phasefield.exact.young_laplace.bridge_fixed_pressure`` gives the exact
bridge (the thicker of the two at a given gap, the one stable under pressure control).

What it shows: configs/pendular_pressure.yaml (unit spheres, theta = 30 deg, dp = -5 sigma/R, a
suction) at three gaps.  As the gap opens at fixed suction the bridge gives liquid back to the
reservoir and its force falls; the volume it holds and the force follow the exact bridge to about 1%.
Unlike a bridge of fixed volume, this one has no equilibrium beyond a gap of about 0.105 (where its
stable and unstable branches meet): the config's own gap 0.1 lies just below it, where the volume is
sensitive to everything, the diffuse interface included (-4% at 22 cells).
Two coaxial spheres need only the meridian plane: the scene is solved on the (r, z) grid
(``grid.axisymmetric: true``).

Cost on 2 cores: a few seconds at 22 cells per meniscus; ``--smoke`` (8 cells, 10% tolerance, two
gaps) about as long as the start-up.

    python examples/pressure_bridge.py
    python examples/pressure_bridge.py --smoke
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from phasefield.analysis.measures import axial_force
from phasefield.api import simulate
from phasefield.exact import young_laplace as yl
from phasefield.io.config import load_scene, read_config_file

CONFIG = Path(__file__).resolve().parents[1] / "configs" / "pendular_pressure.yaml"
GAPS = (0.0, 0.03, 0.06)


def scene(gap, cells_per_meniscus):
    """The scene of CONFIG with its spheres ``gap`` apart, on the (r, z) grid at the given resolution."""
    cfg = read_config_file(CONFIG)
    z = 1.0 + gap / 2
    cfg["spheres"][0]["center"], cfg["spheres"][1]["center"] = [0, 0, -z], [0, 0, z]
    cfg["grid"] = {"cells_per_meniscus": cells_per_meniscus, "axisymmetric": True}
    return load_scene(cfg)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--smoke", action="store_true", help="a coarse grid and a loose tolerance: a few seconds")
    args = ap.parse_args(argv)
    cells, tolerance, gaps = (8, 0.10, GAPS[:2]) if args.smoke else (22, 0.02, GAPS)

    cfg = read_config_file(CONFIG)
    dp, theta = cfg["liquid"]["pressure"], cfg["spheres"][0]["contact_angle"]
    print(f"theta {theta:g} deg, dp {dp:g} sigma/R (fixed), {cells} cells per meniscus; F in sigma R")
    print(f"{'gap':>5} {'V':>8} {'V exact':>8} {'error':>7} {'F':>8} {'F exact':>8} {'error':>7}")
    worst = 0.0
    for gap in gaps:
        exact = yl.bridge_fixed_pressure(dp, gap, theta)
        res = simulate(scene(gap, cells))
        force = axial_force(res)
        v_err, f_err = res.volume / exact.volume - 1, force / exact.force - 1
        worst = max(worst, abs(v_err), abs(f_err))
        print(
            f"{gap:5.2f} {res.volume:8.5f} {exact.volume:8.5f} {100 * v_err:+6.2f}% {force:8.4f} "
            f"{exact.force:8.4f} {100 * f_err:+6.2f}%"
        )
    print(f"largest error {100 * worst:.2f}% (tolerance {100 * tolerance:g}%)")
    return 0 if worst <= tolerance else 1


if __name__ == "__main__":
    sys.exit(main())

"""Sharp shape measures of relaxed bridges against the exact solution (the table of docs/shape.md).

For each case (contact angle(s), V = 0.05, gap 0.1, unit spheres) and resolution
(cells per meniscus) it relaxes the bridge with :func:`phasefield.equilibrium.simulate`
and prints, per sphere, the errors of the contact-line length, the sharp and the
diffuse wetted area (%), of the mean apparent angle (degrees), of the section and
the contact-line force against the exact force and against the virtual-work
force (%), the virtual-work force error, of the sharp liquid-gas area (from the
contact lines) and of the isosurface's (%), the fitting band and the time of the
shape measures against the time of the run.

    python validation/validate_shape.py --levels 10,14,22 --cases 0,30,60,20/60

Cost: under a minute on 2 cores for those 12 runs (1-5 s each in docs/shape.md, plus a warm-up); the
table's 32-cell rows take 3.5-5 s each.
"""

from __future__ import annotations

import argparse
import math
import sys
import time

from phasefield import simulate
from phasefield.exact import young_laplace as yl
from phasefield.exact.unequal import bridge_unequal_angles
from phasefield.io.config import load_scene

VOLUME, GAP = 0.05, 0.1


def scene_of(angles, resolution):
    z = 1.0 + GAP / 2.0
    return load_scene(
        {
            "spheres": [
                {"center": [0, 0, -z], "radius": 1.0, "contact_angle": angles[0]},
                {"center": [0, 0, z], "radius": 1.0, "contact_angle": angles[-1]},
            ],
            "liquid": {"volume": VOLUME},
            "grid": {"cells_per_meniscus": resolution, "axisymmetric": False},
        }
    )


def exact_of(angles):
    """(force, [L_0, L_1], [A_0, A_1], liquid-gas area) of the exact bridge."""
    if len(angles) == 1 or angles[0] == angles[1]:
        ex = yl.bridge_fixed_volume(VOLUME, GAP, angles[0])
        b = math.radians(ex.half_filling_angle)
        return (
            ex.force,
            [2 * math.pi * math.sin(b)] * 2,
            [2 * math.pi * (1 - math.cos(b))] * 2,
            ex.liquid_gas_area,
        )
    ex = bridge_unequal_angles(VOLUME, GAP, *angles)
    return ex.force, list(ex.contact_line_lengths), list(ex.wetted_areas), ex.liquid_gas_area


def _relative(value, exact):
    """100 (value / exact - 1), NaN where the value is not given."""
    return math.nan if value is None else 100 * (value / exact - 1)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--levels", default="10,14,22")
    ap.add_argument("--cases", default="0,30,60,20/60")
    args = ap.parse_args(argv)
    levels = [float(v) for v in args.levels.split(",")]
    cases = [tuple(float(a) for a in c.split("/")) for c in args.cases.split(",")]
    head = (
        "case",
        "cells",
        "sph",
        "dL%",
        "dA_sharp%",
        "dA_diff%",
        "dtheta",
        "th_std",
        "Fsec/ex%",
        "Fsec/vw%",
        "Fcl/ex%",
        "Fcl/vw%",
        "Fvw/ex%",
        "dAlg_sh%",
        "dAlg_iso%",
        "band",
        "t_shape",
        "t_run",
    )
    print(" ".join(f"{h:>9}" for h in head))
    simulate(scene_of((30.0,), 8.0))  # JIT compilation outside the timings
    for angles in cases:
        force, lengths, areas, lg_area = exact_of(angles)
        for level in levels:
            t = time.perf_counter()
            res = simulate(scene_of(angles, level))
            t_run = time.perf_counter() - t
            for s in range(2 if len(angles) > 1 else 1):
                e = res.spheres[s]
                sign = 1 if s == 0 else -1
                theta = angles[min(s, len(angles) - 1)]
                f_vw = sign * e["force"][2]
                row = ["/".join(f"{a:g}" for a in angles), f"{level:g}", str(s)]
                if e["contact_lines"] != "ok":
                    print(" ".join(f"{v:>9}" for v in row), e["contact_lines"])
                    continue
                f_sec, f_cl = sign * e["force_sharp"][2], sign * e["force_contact_line"][2]
                vals = [
                    100 * (e["contact_line_length"] / lengths[s] - 1),
                    100 * (e["wetted_area_sharp"] / areas[s] - 1),
                    100 * (e["wetted_area"] / areas[s] - 1),
                    math.nan if e["contact_angle_mean"] is None else e["contact_angle_mean"] - theta,
                    math.nan if e["contact_angle_std"] is None else e["contact_angle_std"],
                    100 * (f_sec / force - 1),
                    100 * (f_sec / f_vw - 1),
                    100 * (f_cl / force - 1),
                    100 * (f_cl / f_vw - 1),
                    100 * (f_vw / force - 1),
                    _relative(res.surface.get("liquid_gas_area_sharp"), lg_area),
                    _relative(res.surface.get("liquid_gas_area"), lg_area),
                ]
                row += [f"{v:.3f}" for v in vals]
                row += [
                    "{:g}-{:g}".format(*e["contact_fit_band"]),
                    f"{res.settings['shape_measures']['time_s']:.3f}",
                    f"{t_run:.2f}",
                ]
                print(" ".join(f"{v:>9}" for v in row), flush=True)
            if res.warnings:
                print("   warnings:", res.warnings)
    return 0


if __name__ == "__main__":
    sys.exit(main())

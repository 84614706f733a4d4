"""A vertical two-sphere bridge under gravity against the exact axisymmetric bridge, from no gravity to a
Bond number of 2, and what gravity changes at the scale of wet-granular experiments.

The upper sphere sits above the lower one (gravity along -z), both of unit radius, contact angle
``--angle``, liquid volume ``--volume``.  For each Bond number Bo = rho g R^2 / sigma the script prints:

* the exact bridge (:func:`phasefield.exact.unequal.bridge_axisymmetric` with ``weight = -Bo``): the force
  on the lower and the upper sphere, the Laplace pressure at the middle of the centres, the height of the
  neck above the middle of the gap, and the rupture gap, the largest gap at which the exact bridge exists
  (its fold; the continuation is bisected to 1e-4 in gap);
* phasefield at the default resolution on the (r, z) grid: the same quantities, their relative errors,
  and the rupture gap of a pull-off sweep (the upper sphere pulled up, located by bisection).

Water (sigma 0.0728 N/m, rho 998 kg/m^3) on beads of radius R has Bo = 0.116 at R = 0.93 mm (the
reference study's beads), 0.54 at 2 mm and 1.21 at 3 mm.

    python validation/validate_gravity.py             # docs/validate_gravity.txt
    python validation/validate_gravity.py --no-sweep  # the states only (a few seconds)

Cost on 2 cores: about 4.5 minutes (one pull-off sweep per Bond number on the (r, z) grid, 50 s each);
``--no-sweep`` a few seconds.
"""

from __future__ import annotations

import argparse
import math

from phasefield import axisymmetric as ax
from phasefield import load_scene
from phasefield import sweep as run_sweep
from phasefield.analysis import meridian
from phasefield.errors import PhasefieldError
from phasefield.exact.unequal import bridge_axisymmetric

WATER = {"surface_tension": 0.0728, "density": 998.0, "g": 9.81}
BONDS = (0.0, 0.116, 0.538, 1.21, 2.0)


def water_radius_mm(bond):
    """The bead radius (mm) at which water has this Bond number."""
    return 1e3 * math.sqrt(bond * WATER["surface_tension"] / (WATER["density"] * WATER["g"]))


def scene(bond, volume, gap, angle, sweep=None):
    c = 1.0 + 0.5 * gap
    cfg = {
        "spheres": [
            {"center": [0, 0, -c], "radius": 1.0, "contact_angle": angle},
            {"center": [0, 0, c], "radius": 1.0, "contact_angle": angle},
        ],
        "liquid": {"volume": volume},
    }
    if bond:
        # the reference point stays at the middle of the starting centres as the upper sphere moves
        cfg["gravity"] = {"acceleration": [0, 0, -1.0], "density": bond, "reference_point": [0, 0, 0]}
    if sweep:
        cfg["sweep"] = sweep
    return load_scene(cfg)


def exact_rupture(volume, angle, bond, start=0.05, step=0.02, tol=1e-4):
    """The largest gap with an exact bridge: walk up in ``step`` until the continuation fails, then bisect."""

    def exists(gap):
        try:
            bridge_axisymmetric(volume, gap, angle, angle, weight=-bond)
            return True
        except PhasefieldError:
            return False

    lo = start
    while exists(lo + step):
        lo += step
    hi = lo + step
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if exists(mid) else (lo, mid)
    return 0.5 * (lo + hi)


def neck_height(res):
    """The neck's height above the middle of the gap: the vertex of a parabola through the phi = 0 meridian
    near its smallest radius between the spheres."""
    import numpy as np

    z_mid = 0.5 * sum(s.center[2] for s in res.canonical.spheres)
    gap = res.canonical.spheres[1].center[2] - res.canonical.spheres[0].center[2] - 2.0
    pts = np.concatenate([c for c, _ in meridian.meridian_curves(res.canonical, res.grid, res.phi)])
    pts = pts[(np.abs(pts[:, 1] - z_mid) < 0.5 * gap) & (pts[:, 0] > 0.05)]
    k = int(np.argmin(pts[:, 0]))
    near = np.abs(pts[:, 1] - pts[k, 1]) < 0.2 * max(gap, 0.1)
    c2, c1, _ = np.polyfit(pts[near, 1], pts[near, 0], 2)
    return -c1 / (2 * c2) - z_mid


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--angle", type=float, default=30.0)
    ap.add_argument("--volume", type=float, default=0.1)
    ap.add_argument("--gap", type=float, default=0.2)
    ap.add_argument("--no-sweep", action="store_true", help="skip the pull-off sweeps (rupture columns)")
    args = ap.parse_args(argv)
    v, gap, th = args.volume, args.gap, args.angle
    print(f"vertical bridge, theta {th:g} deg, V {v:g}, gap {gap:g} (forces attractive; dp at the middle)")
    head = (
        f"{'Bo':>6} {'R water':>8} {'F lower':>9} {'err':>7} {'F upper':>9} {'err':>7} {'dp':>9} {'err':>7} "
        f"{'neck z':>8} {'pf':>8}"
    )
    if not args.no_sweep:
        head += f" {'rupture':>8} {'pf':>8} {'err':>7}"
    print(head)
    for bond in BONDS:
        ex = bridge_axisymmetric(v, gap, th, th, weight=-bond)
        res = ax.relax_coaxial(scene(bond, v, gap, th))
        f0, f1 = res.axial_forces[0], -res.axial_forces[1]
        row = (
            f"{bond:6.3f} {water_radius_mm(bond):6.2f}mm "
            f"{ex.forces[0]:9.5f} {100 * (f0 / ex.forces[0] - 1):+6.2f}% "
            f"{ex.forces[1]:9.5f} {100 * (f1 / ex.forces[1] - 1):+6.2f}% "
            f"{ex.laplace_pressure:9.5f} {100 * (res.laplace_pressure / ex.laplace_pressure - 1):+6.2f}% "
            f"{ex.neck_height:8.5f} {neck_height(res):8.5f}"
        )
        if not args.no_sweep:
            rupture = exact_rupture(v, th, bond)
            step = 0.04
            sw = run_sweep(
                scene(bond, v, gap, th, {"move": [1], "direction": [0, 0, 1], "step": step, "max_displacement": 1.0})
            )
            pf = gap + (sw.rupture_displacement if sw.rupture_displacement is not None else float("nan"))
            row += f" {rupture:8.4f} {pf:8.4f} {100 * (pf / rupture - 1):+6.2f}%"
        print(row, flush=True)


if __name__ == "__main__":
    main()

#!/usr/bin/env python
"""Measure the liquid-gas surface (phasefield.analysis.surface) against the exact pendular bridge.

For each case (contact angle, volume, gap) and resolution, relaxes the
bridge, extracts :func:`~phasefield.analysis.surface.liquid_surface` and
prints: the mesh area against the exact Young-Laplace liquid-gas area (error
in %, and divided by eps/R: the first-order coefficient), the contact-line
radius (mean over the boundary vertices) against the exact one, the largest
distance of the mesh from the exact meridian away from the walls (vertices
more than 2 eps from both spheres, in units of the spacing h), the topology
(chi, boundary loops, genus) and, per case, the area extrapolated linearly
in eps from the two finest levels.  The bridge rows of docs/rendering.md ("Accuracy") come
from here.

    python validation/validate_surface.py                       # 0, 30, 60 deg at 10, 14, 22 cells
    python validation/validate_surface.py --angles 30 --levels 10 14 22 32

Cost: under a minute on 2 cores for the default 9 runs (V 0.05, gap 0.1: 1-2 s a relaxation, as in
docs/shape.md, and a fraction of a second for each surface); 32 cells adds about 5 s a case.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np
from scipy.spatial import cKDTree

from phasefield import simulate
from phasefield.analysis import surface
from phasefield.exact import young_laplace as yl
from phasefield.io.config import load_scene


def two_sphere_config(theta, gap, volume, cells_per_meniscus):
    z = 1.0 + gap / 2.0
    return {
        "spheres": [
            {"center": [0, 0, -z], "radius": 1.0, "contact_angle": theta},
            {"center": [0, 0, z], "radius": 1.0, "contact_angle": theta},
        ],
        "liquid": {"volume": volume},
        "grid": {"cells_per_meniscus": cells_per_meniscus, "axisymmetric": False},
    }


def meridian_distance(exact, points):
    """Distance of points (rotated into the meridian plane) from the exact meridian, signed + outside."""
    r, z = exact.profile(4001)
    tree = cKDTree(np.column_stack([r, z]))
    rz = np.column_stack([np.hypot(points[:, 0], points[:, 1]), points[:, 2]])
    d, k = tree.query(rz)
    return d * np.sign(rz[:, 0] - r[k])


def measure(theta, gap, volume, level):
    exact = yl.bridge_fixed_volume(volume, gap, theta)
    res = simulate(load_scene(two_sphere_config(theta, gap, volume, level)))
    st = res.state
    mesh = surface.liquid_surface(st.scene, st.grid, st.phi, st.mirrors)
    area = surface.liquid_gas_area(mesh)
    eps, h = st.grid.interface_width, st.grid.spacing
    edges = mesh.extract_feature_edges(
        boundary_edges=True, feature_edges=False, manifold_edges=False, non_manifold_edges=False
    )
    r_contact = float(np.mean(np.hypot(edges.points[:, 0], edges.points[:, 1])))
    pts = np.asarray(mesh.points)
    bulk = pts[np.asarray(mesh.point_data["clearance"]) > 2 * eps]
    dev = meridian_distance(exact, bulk)
    topo = surface.surface_topology(mesh)
    return {
        "theta": theta,
        "V": volume,
        "gap": gap,
        "cells/men": level,
        "h": h,
        "eps": eps,
        "A_exact": exact.liquid_gas_area,
        "A_mesh": area,
        "A_err%": 100 * (area / exact.liquid_gas_area - 1),
        "err/eps": (area / exact.liquid_gas_area - 1) / eps,
        "rc_exact": exact.contact_radius,
        "rc_mesh": r_contact,
        "bulk_dev/h": float(np.max(np.abs(dev)) / h) if len(dev) else float("nan"),
        "pieces": len(topo),
        "chi": topo[0]["euler_characteristic"] if topo else None,
        "loops": topo[0]["boundary_loops"] if topo else None,
        "genus": topo[0]["genus"] if topo else None,
        "converged": res.converged,
    }


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--levels", type=float, nargs="+", default=[10.0, 14.0, 22.0])
    ap.add_argument("--angles", type=float, nargs="+", default=[0.0, 30.0, 60.0])
    ap.add_argument("--volume", type=float, default=0.05)
    ap.add_argument("--gap", type=float, default=0.1)
    args = ap.parse_args(argv)
    measure(30.0, args.gap, args.volume, 6.0)  # JIT warm-up
    cols = [
        "theta",
        "V",
        "gap",
        "cells/men",
        "h",
        "eps",
        "A_exact",
        "A_mesh",
        "A_err%",
        "err/eps",
        "rc_exact",
        "rc_mesh",
        "bulk_dev/h",
        "pieces",
        "chi",
        "loops",
        "genus",
        "converged",
    ]
    print(" ".join(f"{c:>10}" for c in cols))
    for theta in args.angles:
        rows = []
        for level in args.levels:
            row = measure(theta, args.gap, args.volume, level)
            rows.append(row)
            print(" ".join(f"{row[c]:>10.4g}" if isinstance(row[c], float) else f"{str(row[c]):>10}" for c in cols))
            sys.stdout.flush()
        if len(rows) >= 2:
            a, b = rows[-2], rows[-1]
            extrapolated = (b["A_mesh"] * a["eps"] - a["A_mesh"] * b["eps"]) / (a["eps"] - b["eps"])
            print(
                f"   theta {theta:g}: area extrapolated to eps -> 0 from {a['cells/men']:g} and {b['cells/men']:g} "
                f"cells: {extrapolated:.4f} ({100 * (extrapolated / a['A_exact'] - 1):+.2f}% of exact)"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())

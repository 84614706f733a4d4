"""Pull-off sweeps against the exact two-sphere solution: the force-gap curve and the rupture gap.

A fixed-volume pendular bridge between two equal spheres ruptures at the fold
of its Young-Laplace branch, the largest gap at which an equilibrium exists
(:func:`phasefield.exact.young_laplace.rupture_gap`), unless it loses stability before (below).  The sweep starts at 85%
of that gap, steps past it and bisects the rupture down to 0.4% of the gap.

Resolution: the default ``cells_per_meniscus`` = 22.  The diffuse bridge
ruptures early by an amount first order in the interface width (measured with
validation/validate_rupture.py, theta 30 deg, V 0.05: -3.7% at 14 cells,
-1.3% at 22); a wrong wetting condition or a wrong volume moves the fold by
more than the 3% asked for (theta 30 -> 60 deg: +33%; V 0.05 -> 0.04: -9%).

At 60 deg the symmetric bridge loses stability before its fold, to the antisymmetric mode that
moves liquid from one sphere to the other (:func:`phasefield.exact.unequal.antisymmetric_onset`),
so sweeps drop the mid-plane mirror, which forbids that mode.  At 30 deg, V 0.05 the bridge stays
stable up to its fold (asserted below), so these sweeps keep the mirror (``grid.mirror_swaps: true``)
and run on an eighth of the box: without it the post-rupture relaxations alone took over 4 minutes.
The rupture through the antisymmetric mode is tested on the (r, z) grid (tests/test_axisymmetric.py).
"""

from __future__ import annotations

import numpy as np
import pytest

from phasefield import sweep as run_sweep
from phasefield.exact import young_laplace as yl
from phasefield.io.config import load_scene

LEVEL = 22.0
RUPTURE_TOL = 0.03  # relative, on the gap
FORCE_TOL = 0.035  # relative, the core validation tolerance, up to 90% of the rupture gap
# (30 deg, V 0.01) took 4 of the suite's 15 minutes on the 3-D grid (post-rupture relaxations of 45-66 s);
# it and (60 deg, V 0.05), which breaks through the antisymmetric mode, are checked on the (r, z) grid
# instead (tests/test_axisymmetric.py), where a pull-off takes seconds
CASES = [(30.0, 0.05)]

#: a 3-D pull-off at the default resolution takes over a minute: the slow tier (the (r, z) pull-offs of
#: tests/test_axisymmetric.py check the same physics in the default tier)
pytestmark = pytest.mark.slow


def pull_off(theta, volume, start, step, tolerance):
    z = 1.0 + start / 2
    return load_scene(
        {
            "spheres": [
                {"center": [0, 0, -z], "radius": 1.0, "contact_angle": theta},
                {"center": [0, 0, z], "radius": 1.0, "contact_angle": theta},
            ],
            "liquid": {"volume": volume},
            "grid": {"cells_per_meniscus": LEVEL, "mirror_swaps": True, "axisymmetric": False},
            "sweep": {
                "move": [1],
                "direction": [0, 0, 1],
                "step": step,
                "max_displacement": 2 * step,
                "rupture_tolerance": tolerance,
            },
        }
    )


@pytest.fixture(scope="module", params=CASES, ids=lambda c: f"theta{c[0]:g}-V{c[1]:g}")
def sweep(request):
    from phasefield.exact.unequal import antisymmetric_onset

    theta, volume = request.param
    # the mid-plane mirror the sweep keeps hides nothing here: no antisymmetric mode before the fold
    assert antisymmetric_onset(volume, theta) is None
    fold = yl.rupture_gap(volume, theta)
    result = run_sweep(pull_off(theta, volume, 0.85 * fold.gap, 0.1 * fold.gap, 0.004 * fold.gap))
    return theta, volume, fold, result


def test_rupture_gap_is_the_fold(sweep):
    theta, volume, fold, res = sweep
    gap = res.rupture_gaps["0-1"]
    assert res.rupture_displacement is not None
    assert gap == pytest.approx(fold.gap, rel=RUPTURE_TOL)
    assert res.rupture_uncertainty <= 0.002 * fold.gap + 1e-12
    kinds = {e["what"] for e in res.events}
    assert "bridge lost" in kinds


def test_force_gap_curve_up_to_90_percent_of_the_fold(sweep):
    theta, volume, fold, res = sweep
    checked = 0
    for rec in res.steps:
        gap = rec["gaps"]["0-1"]
        if gap > 0.9 * fold.gap:
            continue
        exact = yl.bridge_fixed_volume(volume, gap, theta)
        force = 0.5 * (rec["forces"][0][2] - rec["forces"][1][2])
        assert force == pytest.approx(exact.force, rel=FORCE_TOL), gap
        checked += 1
    assert checked >= 1


def test_volume_is_conserved_across_the_whole_sweep_and_past_the_rupture(sweep):
    """Every relaxed state, bisection steps and the split pieces after the rupture included: the
    total liquid volume to 1e-8 relative, and the pieces' volumes add up to it."""
    theta, volume, fold, res = sweep
    assert any(r["displacement"] > res.rupture_displacement for r in res.steps)
    for rec in res.steps:
        assert rec["volume"] == pytest.approx(volume, rel=1e-8), rec["displacement"]
        assert sum(b["volume"] for b in rec["bodies"]) == pytest.approx(volume, rel=1e-6)


def test_the_bridge_survives_to_the_fold_neck(sweep):
    """The diffuse bridge does not break early because its neck nears the interface width: the last
    bridged state of the bisection has thinned to (nearly) the neck of the exact fold, which is only
    a few interface widths here."""
    theta, volume, fold, res = sweep
    bridged = [r for r in res.steps if r["bridges"] and r["displacement"] < res.rupture_displacement]
    last = max(bridged, key=lambda r: r["displacement"])
    neck = last["bridges"][0]["neck_radius"]
    eps = res.settings["grid"]["interface_width"]
    assert neck < 1.15 * fold.neck_radius
    assert fold.neck_radius < 8 * eps  # the test means something: the fold neck is only a few widths
    after = [r for r in res.steps if r["displacement"] > res.rupture_displacement]
    assert after and all(not r["bridges"] for r in after)
    assert all(np.linalg.norm(r["forces"][1]) < 0.02 * abs(fold.force) for r in after)

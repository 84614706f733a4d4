"""``sweep.return``: the way back of an approach-retract cycle.  Without a rupture the way back retraces
the way out (a quasi-static path of equilibria has no hysteresis of its own); with one, the drops left on
the spheres touch and form a bridge again at a smaller gap than the one the bridge broke at, and past that
coalescence the states are those of the way out again."""

import numpy as np
import pytest

from phasefield import load_scene, sweep
from phasefield.io.config import scene_to_config


def _pull_off(grid, **more):
    return load_scene(
        {
            "spheres": [
                {"center": [0, 0, -1.05], "radius": 1, "contact_angle": 30},
                {"center": [0, 0, 1.05], "radius": 1, "contact_angle": 30},
            ],
            "liquid": {"volume": 0.05},
            "grid": grid,
            "sweep": {"move": [1], "direction": [0, 0, 1], "return": True, **more},
        }
    )


def _by_leg(result):
    out = {r["displacement"]: r for r in result.steps if r["leg"] == "out" and r["kind"] in ("start", "step")}
    back = {r["displacement"]: r for r in result.steps if r["leg"] == "back" and r["kind"] == "return"}
    return out, back


def test_without_a_rupture_the_way_back_retraces_the_way_out():
    scene = _pull_off({"axisymmetric": True, "cells_per_meniscus": 14}, step=0.05, max_displacement=0.2)
    assert load_scene(scene_to_config(scene)).sweep.return_to_start is True
    result = sweep(scene)
    out, back = _by_leg(result)
    assert sorted(back) == pytest.approx([0.0, 0.05, 0.1, 0.15])
    for lam, rec in back.items():
        np.testing.assert_allclose(rec["forces"], out[lam]["forces"], rtol=1e-3, atol=1e-6)
        assert rec["laplace_pressure"] == pytest.approx(out[lam]["laplace_pressure"], rel=1e-3)
    assert result.coalescences == [] and result.settings["return"] is True
    legs = [r["leg"] for r in result.steps]
    assert legs == sorted(legs, key=lambda leg: leg == "back")  # the way out first, then the way back


@pytest.mark.slow
def test_a_broken_bridge_forms_again_closer_on_the_way_back():
    """3-D grid (its pieces keep their own volumes), 8 cells per meniscus: the bridge breaks on the way
    out and forms again on the way back when the drops touch, at a displacement at least 0.05 smaller (a
    force loop); past the coalescence the force is the way out's within 1%.  (At 10 cells per meniscus:
    rupture at 0.3426, coalescence at 0.2211, the force at 0.2 the same on both legs to 6 digits.)"""
    scene = _pull_off(
        {"axisymmetric": False, "cells_per_meniscus": 8}, step=0.1, max_displacement=0.5, rupture_tolerance=0.025
    )
    result = sweep(scene)
    assert result.rupture_displacement is not None and len(result.coalescences) == 1
    coalescence = result.coalescences[0]
    assert coalescence["displacement"] < result.rupture_displacement - 0.05
    assert coalescence["uncertainty"] <= 0.0125
    assert {e["what"] for e in coalescence["events"]} >= {"bridge formed"}
    out, back = _by_leg(result)
    for lam in (0.0, 0.1):
        np.testing.assert_allclose(back[lam]["forces"][1], out[lam]["forces"][1], rtol=0.01)
    # before it no body wets both spheres (at this coarse resolution a drop may drain into the other sphere's)
    assert not any(
        [0, 1] == b["spheres"] for lam in back if lam > coalescence["bracket"][1] for b in back[lam]["bodies"]
    )


@pytest.mark.slow  # coarse 3-D states (seconds each)
def test_with_exact_rings_the_way_back_starts_on_the_grid_from_the_ring_where_it_is():
    scene = _pull_off(
        {"axisymmetric": False, "cells_per_meniscus": 8}, step=0.05, max_displacement=0.1, exact_rings=True
    )
    result = sweep(scene)
    out, back = _by_leg(result)
    assert [out[lam]["model"] for lam in sorted(out)] == ["grid", "exact rings", "exact rings"]
    # the way back is a state of the grid at every displacement, the last one of the way out included
    assert sorted(back) == pytest.approx([0.0, 0.05, 0.1]) and {r["model"] for r in back.values()} == {"grid"}
    # at the far end the grid's ring is the exact one within the grid's error at 8 cells per meniscus, and at
    # the start it is the way out's first state again
    np.testing.assert_allclose(back[0.1]["forces"], out[0.1]["forces"], rtol=0.05, atol=1e-6)
    np.testing.assert_allclose(back[0.0]["forces"], out[0.0]["forces"], rtol=5e-3, atol=1e-6)
    assert not any("relaxed on the grid" in w for w in result.warnings)

"""Contact-angle hysteresis along a sweep (phasefield.studies.hysteresis) against the exact quasi-static path.

Two unit spheres, V = 0.05, gap 0.1, advancing 50 deg and receding 30 deg: pulled apart, the lines first stay
pinned (the angle falls from 50 deg), then recede at 30 deg; brought back, they pin again (the angle rises) and
then advance at 50 deg, a force loop.  The exact path is phasefield.exact.unequal.hysteresis_path (pinned bridges
shot at the previous filling angle, free bridges at the bounds), independent of the phase field.  Tolerances:
the force within 1.5% (measured within 1.0% on the (r, z) grid at the default resolution,
docs/validate_hysteresis.txt), a pinned line's angle within 0.5 deg (measured 0.4 deg); a wrong pinning (a line
that moves at Young's angle, or stays put) changes the force by 5-20% at these states.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from phasefield import load_scene
from phasefield import sweep as run_sweep
from phasefield.errors import ConfigError
from phasefield.exact.unequal import (
    antisymmetric_onset,
    bridge_axisymmetric,
    bridge_pinned,
    hysteresis_path,
    hysteresis_rupture,
)
from phasefield.io.config import scene_to_config
from phasefield.symmetry import detect_mirrors

ADVANCING, RECEDING, VOLUME, GAP = 50.0, 30.0, 0.05, 0.1
ANGLES = {"advancing": ADVANCING, "receding": RECEDING}


def config(angle=None, sweep=None, grid=None, n=2):
    angle = ANGLES if angle is None else angle
    c = 1.0 + GAP / 2
    centers = ([0, 0, -c], [0, 0, c], [2.2, 0, 0])[:n]
    return {
        "spheres": [{"center": list(x), "radius": 1.0, "contact_angle": angle} for x in centers],
        "liquid": {"volume": VOLUME},
        "grid": grid or {"axisymmetric": True},
        **(
            {}
            if sweep is False
            else {"sweep": {"move": [1], "direction": [0, 0, 1], **(sweep or {"step": 0.01, "max_displacement": 0.05})}}
        ),
    }


def loop(step, maximum, grid=None):
    sweep = {"step": step, "max_displacement": maximum, "locate_rupture": False, "return": True}
    return run_sweep(load_scene(config(sweep=sweep, grid=grid)))


@pytest.mark.slow  # a second or more: the default tier keeps to its budget
def test_a_pull_off_and_return_follows_the_exact_path():
    res = loop(0.02, 0.06)
    gaps = [GAP + r["displacement"] for r in res.steps]
    exact = hysteresis_path(VOLUME, gaps, ADVANCING, RECEDING)
    kinds = [r["hysteresis"]["contact_lines"] for r in res.steps]
    assert [k[0] for k in kinds] == [e.contact_lines for e in exact]
    assert all(k[0] == k[1] for k in kinds)  # both lines alike, by symmetry
    # the loop holds every kind: a start at the advancing angle, pinned, receding, pinned, advancing
    assert {"pinned", "receding", "advancing"} <= {e.contact_lines for e in exact}
    for r, e in zip(res.steps, exact):
        assert r["forces"][0][2] == pytest.approx(e.force, rel=0.015), (r["leg"], e)
        if e.contact_lines == "pinned":
            assert r["hysteresis"]["wall_angles"][0] == pytest.approx(e.contact_angle, abs=0.5)
        else:
            assert r["hysteresis"]["wall_angles"][0] == e.contact_angle
    # a loop: at the same gap the force out and back differ by far more than the error
    out = {round(r["displacement"], 9): r["forces"][0][2] for r in res.steps if r["leg"] == "out"}
    back = {round(r["displacement"], 9): r["forces"][0][2] for r in res.steps if r["leg"] == "back"}
    assert out[0.02] > 1.1 * back[0.02]
    assert res.status == 0, res.warnings


@pytest.mark.slow
def test_the_exact_path_pins_recedes_and_advances():
    """The exact path itself: its start is the free bridge at the advancing angle; a pinned state keeps the
    filling angle and is the pinned bridge there; a receding state is the free bridge at the receding angle; with
    no hysteresis range every state is the free bridge."""
    gaps = [0.1, 0.11, 0.14, 0.12]
    path = hysteresis_path(VOLUME, gaps, ADVANCING, RECEDING)
    assert [s.contact_lines for s in path] == ["advancing", "pinned", "receding", "pinned"]
    free = bridge_axisymmetric(VOLUME, 0.1, ADVANCING, ADVANCING)
    assert path[0].force == pytest.approx(free.force, rel=1e-9)
    assert path[1].half_filling_angle == path[0].half_filling_angle
    pin = bridge_pinned(VOLUME, 0.11, (path[0].half_filling_angle,) * 2)
    assert path[1].force == pytest.approx(pin.force, rel=1e-8)
    assert RECEDING < path[1].contact_angle < ADVANCING
    rec = bridge_axisymmetric(VOLUME, 0.14, RECEDING, RECEDING)
    assert path[2].force == pytest.approx(rec.force, rel=1e-9)
    assert path[3].half_filling_angle == path[2].half_filling_angle
    same = hysteresis_path(VOLUME, gaps[:2], 40.0, 40.0)
    for s, g in zip(same, gaps[:2]):
        assert s.force == pytest.approx(bridge_axisymmetric(VOLUME, g, 40.0, 40.0).force, rel=1e-7)
    # a step past the pinned family's fold is the quasi-static path through it: the line recedes on the way,
    # and a receding state is the free bridge at the receding angle whatever the steps
    long = hysteresis_path(VOLUME, [0.1, 0.35], ADVANCING, RECEDING)
    assert [s.contact_lines for s in long] == ["advancing", "receding"]
    assert long[-1].force == pytest.approx(bridge_axisymmetric(VOLUME, 0.35, RECEDING, RECEDING).force, rel=1e-9)


def test_hysteresis_needs_a_sweep_and_two_spheres():
    with pytest.raises(ConfigError, match=r"spheres\[0\]\.contact_angle.*needs a sweep"):
        load_scene(config(sweep=False))
    with pytest.raises(ConfigError, match=r"spheres\[0\]\.contact_angle.*two spheres"):
        load_scene(config(n=3, grid={"axisymmetric": False}))
    with pytest.raises(ConfigError, match=r"spheres\[0\]\.contact_angle\.receding.*larger than the advancing"):
        load_scene(config(angle={"advancing": 30.0, "receding": 50.0}))
    with pytest.raises(ConfigError, match=r"spheres\[0\]\.contact_angle"):
        load_scene(config(angle={"advancing": 50.0}))
    with pytest.raises(ConfigError, match=r"spheres\[0\]\.contact_angle\.advancing"):
        load_scene(config(angle={"advancing": 190.0, "receding": 30.0}))
    # equal angles are no hysteresis: a static scene is fine
    assert not load_scene(config(angle={"advancing": 40.0, "receding": 40.0}, sweep=False)).hysteresis


def test_the_angles_survive_the_config_and_break_mirrors():
    scene = load_scene(config())
    again = load_scene(scene_to_config(scene))
    assert again.spheres == scene.spheres
    assert scene_to_config(scene)["spheres"][0]["contact_angle"] == ANGLES
    # spheres of the same advancing angle but different receding angles are not mirror images
    other = dataclasses.replace(scene.spheres[1], receding_angle=20.0)
    assert 2 in detect_mirrors(scene).axes
    assert 2 not in detect_mirrors(dataclasses.replace(scene, spheres=(scene.spheres[0], other))).axes


@pytest.mark.slow
def test_pinned_states_on_the_3d_grid():
    """The same path on the 3-D grid (14 cells per meniscus): pinned and receding states within 2% in force
    (measured -0.5% pinned, -1.2% receding, the grid's own error at 30 deg)."""
    res = run_sweep(
        load_scene(
            config(
                sweep={"step": 0.01, "max_displacement": 0.03, "locate_rupture": False},
                grid={"axisymmetric": False, "cells_per_meniscus": 14},
            )
        )
    )
    gaps = [GAP + r["displacement"] for r in res.steps]
    exact = hysteresis_path(VOLUME, gaps, ADVANCING, RECEDING)
    assert [r["hysteresis"]["contact_lines"][0] for r in res.steps] == [e.contact_lines for e in exact]
    for r, e in zip(res.steps, exact):
        assert r["forces"][0][2] == pytest.approx(e.force, rel=0.02)


@pytest.mark.slow
def test_a_pinned_bridge_breaks_at_the_end_of_the_exact_path():
    """Pulled to rupture, the lines recede, then pin again (the free bridge at 30 deg would advance them) and
    break pinned, at the fold of the pinned bridge: past the fold of the free bridge at the receding angle
    (0.4776) and past the instability of the free bridge at the angle the lines make, at the end of the exact
    path (0.5294) to the grid's error (measured 0.5246, -0.9%; the free bridges' rupture errors are -1.1% at
    30 deg).  Each state taken as the free bridge at its lines' angle broke at 0.4931."""
    sweep = {"step": 0.05, "max_displacement": 1.0, "rupture_tolerance": 2e-3}
    res = run_sweep(load_scene(config(sweep=sweep)))
    got = GAP + res.rupture_displacement
    end = hysteresis_rupture(VOLUME, GAP, ADVANCING, RECEDING, step=0.01, tol=1e-3)
    assert np.isclose(end, 0.5294, atol=2e-3)
    assert got == pytest.approx(end, rel=0.02)
    held = [r for r in res.steps if r["leg"] == "out" and r["bridges"]]
    last = max(held, key=lambda r: r["displacement"])
    assert last["hysteresis"]["contact_lines"] == ["pinned", "pinned"]
    # the free bridge at the angle the lines then make (41.9 deg) loses stability at 0.516: held lines
    # carry the bridge past it
    assert got > antisymmetric_onset(VOLUME, last["hysteresis"]["wall_angles"][0]) + 0.005


def _free_and_pinned(theta, other, grid):
    """A free bridge at ``theta`` and the same spheres relaxed at wall angle ``other`` with each line held at
    the free bridge's diffuse wetted area."""
    from phasefield.equilibrium import relax_scene
    from phasefield.studies.hysteresis import diffuse_wetted_areas

    free = relax_scene(load_scene(config(angle=theta, sweep=False, grid=grid)))
    areas = diffuse_wetted_areas(free, [0, 1])
    pinned = relax_scene(load_scene(config(angle=other, sweep=False, grid=grid)), pinned={0: areas[0], 1: areas[1]})
    return free, pinned


@pytest.mark.parametrize("other", [30.0, 90.0])
def test_a_line_held_where_the_free_bridge_has_it_gives_back_its_angle(other):
    """The multiplier of a held wetted area shifts the wall's cosine: a bridge relaxed at another wall angle
    with its lines held at the free bridge's areas is that free bridge (the same stationarity condition):
    its apparent angle, force, pressure and energy are the free bridge's to the solver's tolerance, whatever
    the wall angle it is relaxed at (90 deg: no wetting energy at all).  A sign error in the multiplier, or a
    force that missed its term, fails here."""
    free, pinned = _free_and_pinned(40.0, other, {"axisymmetric": True, "cells_per_meniscus": 14})
    lines = pinned.settings["pinned_lines"]
    assert lines["apparent_angles"] == pytest.approx([40.0, 40.0], abs=2e-3)
    assert [sp.contact_angle for sp in pinned.state.scene.spheres] == pytest.approx([40.0, 40.0], abs=2e-3)
    for s in (0, 1):
        assert pinned.spheres[s]["force"][2] == pytest.approx(free.spheres[s]["force"][2], rel=1e-5)
    assert pinned.laplace_pressure == pytest.approx(free.laplace_pressure, rel=1e-5)
    assert pinned.energy == pytest.approx(free.energy, rel=1e-5)
    assert pinned.stability["stable"] and "wetted areas" in pinned.stability["constraint"]
    # holding a line can only stiffen the state: the constrained space is smaller
    assert pinned.stability["lowest_eigenvalue"] >= free.stability["lowest_eigenvalue"] * (1 - 1e-6)


@pytest.mark.slow
def test_a_held_line_on_the_3d_grid_gives_back_its_angle():
    """The same on the 3-D grid (its reduced box holds a quarter of each line)."""
    free, pinned = _free_and_pinned(
        40.0, 30.0, {"axisymmetric": False, "cells_per_meniscus": 10, "mirror_swaps": False}
    )
    assert pinned.settings["pinned_lines"]["apparent_angles"] == pytest.approx([40.0, 40.0], abs=5e-3)
    assert pinned.spheres[0]["force"][2] == pytest.approx(free.spheres[0]["force"][2], rel=1e-4)


def test_hysteresis_needs_the_lbfgs_solver_and_no_swapping_mirror():
    """The lines are held by constraints of the L-BFGS, each on its own sphere: the Cahn-Hilliard solver is
    refused with the field named, and a sweep uses no mirror plane that swaps the spheres even where
    ``grid.mirror_swaps`` asks for them."""
    from phasefield.studies.sweep import sweep_grid

    with pytest.raises(ConfigError, match=r"solver\.method"):
        load_scene({**config(), "solver": {"method": "cahn-hilliard"}})
    scene = load_scene(config(grid={"axisymmetric": False, "mirror_swaps": True}))
    assert not sweep_grid(scene, 0.01, 0.03).mirror_swaps


@pytest.mark.slow
def test_a_step_past_the_free_fold_at_the_receding_angle_holds_the_line():
    """A receding line is tried first free at the receding angle; a step that takes the free bridge at that
    angle past its fold (0.4776) must not end the bridge where the pinned bridge goes on (steps of 0.13: the
    exact path is receding at 0.36 and pinned at 0.49 at 35.3 deg, with a force of 0.571; measured at the
    default resolution 35.5 deg and -2.7%, 0.035 from phasefield's fold at 0.525)."""
    sweep = {"step": 0.13, "max_displacement": 0.39, "locate_rupture": False}
    res = run_sweep(load_scene(config(sweep=sweep)))
    gaps = [GAP + r["displacement"] for r in res.steps]
    exact = hysteresis_path(VOLUME, gaps, ADVANCING, RECEDING)
    assert [r["hysteresis"]["contact_lines"][0] for r in res.steps] == [e.contact_lines for e in exact]
    assert res.steps[-1]["bridges"] and not res.ruptures
    assert res.steps[-1]["forces"][0][2] == pytest.approx(exact[-1].force, rel=0.04)
    assert res.steps[-1]["hysteresis"]["wall_angles"][0] == pytest.approx(exact[-1].contact_angle, abs=1.0)

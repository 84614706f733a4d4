"""Separate pendular rings solved exactly (phasefield.studies.rings): forces, contacts, ruptures, drops.

The exact states are checked against the exact bridge and drop solutions they are built from and
against the geometry that decides contact (the filling angles of two rings on a shared sphere, the
distance of a third sphere from a ring's meniscus), each on both sides of the threshold.
"""

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

from phasefield import builders
from phasefield.errors import ConfigError
from phasefield.exact import bridge_fixed_pressure, bridge_fixed_volume, rupture_gap
from phasefield.exact.drop import drop_on_sphere
from phasefield.exact.unequal import antisymmetric_onset
from phasefield.scene import GridSettings, Scene, Sphere, SweepSettings
from phasefield.studies import rings
from phasefield.studies.rings import Drop, Ring, RingLiquid
from phasefield.studies.sweep import run_sweep, sweep_csv
from phasefield.symmetry import scene_mirrors


def _pair(gap, angle=20.0, volume=0.05):
    return builders.two_spheres(angle, gap, volume=volume)


def test_a_ring_pulls_its_spheres_together_with_the_exact_bridge_force():
    scene = _pair(0.08)
    res = rings.exact_state(scene, RingLiquid((Ring((0, 1), 0.05),)))
    br = bridge_fixed_volume(0.05, 0.08, 20.0)
    f = np.array([s["force"] for s in res.spheres])
    axis = scene.centers[1] - scene.centers[0]
    axis /= np.linalg.norm(axis)
    assert f[0] @ axis == pytest.approx(br.force, rel=1e-12)
    assert np.allclose(f[0] + f[1], 0.0) and np.linalg.norm(f[0] - (f[0] @ axis) * axis) < 1e-12
    assert res.laplace_pressure == pytest.approx(br.laplace_pressure)
    assert res.energy == pytest.approx(br.surface_energy)
    assert res.bridges == [{"spheres": [0, 1], "neck_radius": pytest.approx(br.neck_radius)}]
    assert res.clusters[0]["morphology"] == "pendular ring" and res.converged and not res.warnings


@pytest.mark.parametrize("volume", [0.02, 0.2])
def test_two_rings_on_a_sphere_are_separate_until_their_wetted_caps_meet(volume):
    # on an equilateral trimer two rings meet on their shared sphere where their filling angles add to 60 deg
    scene = builders.three_spheres(20.0, 0.05, volume=3 * volume)
    liquid = RingLiquid(tuple(Ring(p, volume) for p in [(0, 1), (0, 2), (1, 2)]))
    beta = bridge_fixed_volume(volume, 0.05, 20.0).half_filling_angle
    res = rings.exact_state(scene, liquid)
    assert (res is None) == (2 * beta > 60.0)
    assert abs(2 * beta - 60.0) > 5.0  # the two cases sit clearly on either side
    if res is not None:
        # each sphere holds two rings: their forces add along the two lines of centres
        f = np.linalg.norm([s["force"] for s in res.spheres], axis=1)
        assert f == pytest.approx(math.sqrt(3) * bridge_fixed_volume(volume, 0.05, 20.0).force, rel=1e-9)


@pytest.mark.slow  # two folds (a second each)
def test_at_complete_wetting_the_rings_on_a_shared_sphere_meet_just_before_their_fold():
    # two rings of 0.1 on sphere 0 of the trimer whose spheres 1 and 2 are pulled radially away: at 0 degrees
    # their filling angles reach half the angle between their axes just before the fold, at 10 degrees not
    trimer = builders.three_spheres(0.0, 0.05, volume=0.2)
    c = trimer.centers
    unit = (c - c.mean(axis=0)) / np.linalg.norm(c - c.mean(axis=0), axis=1)[:, None]
    liquid = RingLiquid((Ring((0, 1), 0.1), Ring((0, 2), 0.1)))
    for angle, meet in [(0.0, True), (10.0, False)]:
        fold = rupture_gap(0.1, angle).gap

        def scene_at(lam, angle=angle):
            moved = c.copy()
            moved[1:] += lam * unit[1:]
            return Scene(spheres=[Sphere(tuple(x), 1.0, angle) for x in moved], volume=0.2)

        def at(gap):
            # the displacement at which the gap 0-1 is ``gap``
            return brentq(lambda lam: np.linalg.norm(scene_at(lam).centers[1] - c[0]) - 2.0 - gap, 0.0, 2.0)

        scene = scene_at(at(0.999 * fold))
        e1, e2 = (scene.centers[k] - scene.centers[0] for k in (1, 2))
        between = math.degrees(math.acos(e1 @ e2 / np.linalg.norm(e1) / np.linalg.norm(e2)))
        beta = bridge_fixed_volume(0.1, 0.999 * fold, angle).half_filling_angle
        assert (2 * beta > between) == meet
        why = rings.why_not_exact(scene, liquid)
        assert (why == "rings 0-1 and 0-2 touch: their wetted caps meet on sphere 0") == meet
        assert meet or why is None
        # well inside the fold they are separate at either angle
        assert rings.why_not_exact(scene_at(at(0.95 * fold)), liquid) is None
        # a step from there to past the fold crosses the contact at 0 degrees: found, although both ends of
        # the step are states of separate bodies (rings, then drops)
        lo, hi = at(0.95 * fold), at(1.01 * fold)
        assert rings.exact_state(scene_at(hi), liquid) is not None
        assert (rings.met_before_breaking(scene_at, liquid, lo, hi) is not None) == meet


@pytest.mark.slow  # the lenses' reaches by bisection on a sample lattice (seconds)
def test_the_grid_takes_over_from_the_rings_where_they_are_each_lens_sized_to_its_ring():
    # a sweep's grid keeps no mirror plane that swaps spheres (studies.sweep.sweep_grid)
    scene = builders.three_spheres(20.0, 0.05, volume=0.08, grid={"mirror_swaps": False})
    # the larger ring listed first (as a state lists its bodies): the lenses follow the pairs' order
    start = rings.grid_start(scene, RingLiquid((Ring((0, 2), 0.05), Ring((0, 1), 0.03))))
    assert start.morphology == "rings" and start.pairs() == [(0, 1), (0, 2)]
    assert start.ring_volumes == (0.03, 0.05)
    assert start.lenses[0][2] < start.lenses[1][2]  # the larger ring reaches further
    # a mirror plane that swaps spheres 1 and 2 would map one ring onto the other: no fresh start then
    swapping = builders.three_spheres(20.0, 0.05, volume=0.08)
    assert any(p != (0, 1, 2) for p in scene_mirrors(swapping).permutations)
    assert rings.grid_start(swapping, RingLiquid((Ring((0, 1), 0.03), Ring((0, 2), 0.05)))) is None
    assert rings.grid_start(swapping, RingLiquid((Ring((0, 1), 0.04), Ring((0, 2), 0.04)))) is not None
    # drops are not placed by a fresh start: the grid then carries its own last state
    drop = Drop(2, 0.01, (0.0, 0.0, 1.0), 0.01)
    assert rings.grid_start(scene, RingLiquid((Ring((0, 1), 0.07),), (drop,))) is None


@pytest.mark.parametrize("clearance", [-0.01, 0.01])
def test_a_ring_that_reaches_a_third_sphere_is_not_separate(clearance):
    br = bridge_fixed_volume(0.05, 0.2, 20.0)
    # a small third sphere beside the neck, in the midplane, its surface `clearance` from the meniscus's
    # waist (the meniscus is nearest there: the sphere is smaller than the meridian's curvature radius)
    x = br.neck_radius + 0.1 + clearance
    spheres = (
        Sphere(center=(0.0, 0.0, -1.1), radius=1.0, contact_angle=20.0),
        Sphere(center=(0.0, 0.0, 1.1), radius=1.0, contact_angle=20.0),
        Sphere(center=(x, 0.0, 0.0), radius=0.1, contact_angle=20.0),
    )
    res = rings.exact_state(Scene(spheres=spheres, volume=0.05), RingLiquid((Ring((0, 1), 0.05),)))
    assert (res is None) == (clearance < 0)


@pytest.mark.slow  # two folds (seconds each)
def test_past_its_fold_a_ring_leaves_half_its_liquid_on_each_sphere():
    fold = rupture_gap(0.05, 20.0).gap
    res = rings.exact_state(_pair(fold * 1.001), RingLiquid((Ring((0, 1), 0.05),)))
    drop = drop_on_sphere(0.025, 20.0)
    assert res.bridges == [] and np.allclose([s["force"] for s in res.spheres], 0.0)
    assert [(b["spheres"], b["volume"]) for b in res.clusters] == [([0], 0.025), ([1], 0.025)]
    assert res.laplace_pressure == pytest.approx(drop.laplace_pressure)
    assert res.energy == pytest.approx(2 * drop.surface_energy)
    assert res.settings["exact_rings"]["broke"] == [{"spheres": [0, 1], "gap": pytest.approx(fold), "by": "fold"}]
    # just inside the fold it holds
    assert rings.exact_state(_pair(fold * 0.999), RingLiquid((Ring((0, 1), 0.05),))).bridges


@pytest.mark.slow  # two antisymmetric onsets (five seconds each)
def test_at_a_large_angle_a_ring_breaks_at_its_antisymmetric_onset_leaving_drops_of_unknown_volume():
    onset = antisymmetric_onset(0.03, 40.0)
    assert onset < rupture_gap(0.03, 40.0).gap
    liquid = RingLiquid((Ring((0, 1), 0.03),))
    assert rings.exact_state(_pair(0.999 * onset, 40.0, 0.03), liquid).bridges
    res = rings.exact_state(_pair(1.001 * onset, 40.0, 0.03), liquid)
    assert res.settings["exact_rings"]["broke"][0]["by"] == "antisymmetric onset"
    assert [b["volume"] for b in res.clusters] == [None, None] and res.energy is None
    assert np.allclose([s["force"] for s in res.spheres], 0.0) and res.warnings


def test_a_drop_that_reaches_a_ring_on_its_sphere_drains_into_it():
    scene = builders.three_spheres(20.0, 0.05, volume=0.07)
    c = scene.centers
    towards_0 = (c[0] - c[1]) / np.linalg.norm(c[0] - c[1])
    ring = Ring((0, 1), 0.03)
    # a drop on sphere 1 over the ring's wetted cap drains into it; one on the far side stays
    over = RingLiquid((ring,), (Drop(1, 0.02, tuple(towards_0), 0.02),))
    res = rings.exact_state(scene, over)
    assert [(b["spheres"], b["volume"]) for b in res.clusters] == [([0, 1], pytest.approx(0.05))]
    assert res.energy == pytest.approx(bridge_fixed_volume(0.05, 0.05, 20.0).surface_energy)
    away = RingLiquid((ring,), (Drop(1, 0.02, (0.0, 0.0, 1.0), 0.02),))
    res = rings.exact_state(scene, away)
    assert sorted((b["spheres"], b["volume"]) for b in res.clusters) == [([0, 1], 0.03), ([1], 0.02)]
    # a drop on a third sphere that reaches the ring would make a body over three spheres: not separate
    c2 = scene.centers[2]
    towards_ring = 0.5 * (c[0] + c[1]) - c2
    on_third = RingLiquid(
        (Ring((0, 1), 0.1),), (Drop(2, 0.15, tuple(towards_ring / np.linalg.norm(towards_ring)), 0.15),)
    )
    assert rings.exact_state(scene, on_third) is None
    # of unknown volume, a drop that could reach the ring ends the exact description
    assert rings.exact_state(scene, RingLiquid((ring,), (Drop(1, None, tuple(towards_0), 0.04),))) is None


def test_drops_of_unknown_volume_that_meet_on_their_sphere_merge_into_one():
    # what two rings broken at their onset leave on the sphere they shared: the forces stay exact
    scene = builders.two_spheres(40.0, 2.0, volume=0.2, grid={"axisymmetric": False})
    a, b = math.radians(20.0), math.radians(-20.0)
    drops = tuple(Drop(0, None, (math.sin(t), 0.0, math.cos(t)), 0.1) for t in (a, b))
    res = rings.exact_state(scene, RingLiquid((), drops))
    assert [(c["spheres"], c["volume"]) for c in res.clusters] == [([0], None)]
    assert res.settings["exact_rings"]["liquid"]["drops"][0]["max_volume"] == pytest.approx(0.2)
    assert np.allclose([s["force"] for s in res.spheres], 0.0) and res.volume == 0.2
    # far apart on the sphere they stay two
    apart = tuple(Drop(0, None, (math.sin(t), 0.0, math.cos(t)), 0.1) for t in (2 * a, 2 * b))
    assert len(rings.exact_state(scene, RingLiquid((), apart)).clusters) == 2


@pytest.mark.slow  # a fold and an antisymmetric onset (seconds)
def test_the_rupture_of_a_ring_is_located_where_its_gap_reaches_the_fold():
    scene = _pair(0.2)
    unit = np.array([[0.0, 0.0, -0.5], [0.0, 0.0, 0.5]])
    liquid = RingLiquid((Ring((0, 1), 0.05),))
    lam, by = rings.rupture_displacement(lambda x: scene.moved(unit * x), liquid, (0, 1), 0.0, 1.0)
    assert 0.2 + lam == pytest.approx(rupture_gap(0.05, 20.0).gap, abs=1e-10) and by == "fold"
    assert rings.rupture_displacement(lambda x: scene.moved(unit * x), liquid, (0, 1), 0.0, 0.1) is None


def test_only_plain_scenes_at_fixed_volume_are_described_exactly():
    assert rings.applies(builders.three_spheres(20.0, 0.05, volume=0.1)) is None
    assert rings.applies(_pair(0.2)) == "on the (r, z) grid"
    assert rings.applies(builders.three_spheres(20.0, 0.05, pressure=-1.0)) is None
    assert rings.applies(builders.three_spheres(20.0, 0.05, pressure=1.0)) == "at a fixed pressure that is not negative"


@pytest.mark.slow  # the end of the stable branch at that pressure, found once (seconds)
def test_at_fixed_pressure_each_ring_holds_the_volume_of_the_stable_bridge_at_that_pressure():
    scene = builders.three_spheres(20.0, 0.05, pressure=-6.0)
    res = rings.exact_state(scene, RingLiquid(tuple(Ring(p, 0.05) for p in [(0, 1), (0, 2), (1, 2)])))
    br = bridge_fixed_pressure(-6.0, 0.05, 20.0)
    assert [b["volume"] for b in res.clusters] == pytest.approx([br.volume] * 3, rel=1e-12)
    assert res.volume == pytest.approx(3 * br.volume) and res.laplace_pressure == -6.0
    f = np.linalg.norm([s["force"] for s in res.spheres], axis=1)
    assert f == pytest.approx(math.sqrt(3) * br.force, rel=1e-9)


@pytest.mark.slow  # the end of the stable branch, by bisection on its existence (seconds)
def test_at_fixed_pressure_a_ring_breaks_where_its_stable_bridge_ends_and_its_liquid_leaves():
    end, by = rings._pressure_breaks_at(-6.0, 20.0, 1.0)
    assert by == "pressure fold"
    # the stable bridge exists just inside that gap and not just beyond it
    assert bridge_fixed_pressure(-6.0, end * (1 - 1e-6), 20.0).volume > 0
    with pytest.raises(ValueError):
        bridge_fixed_pressure(-6.0, end * (1 + 1e-6), 20.0)
    liquid = RingLiquid((Ring((0, 1), 0.03),))
    res = rings.exact_state(builders.two_spheres(20.0, end * 1.01, pressure=-6.0), liquid)
    assert res.clusters == [] and res.bridges == [] and np.allclose([s["force"] for s in res.spheres], 0.0)
    assert res.settings["exact_rings"]["broke"] == [
        {"spheres": [0, 1], "gap": pytest.approx(end), "by": "pressure fold"}
    ]


REFERENCE = Path(__file__).resolve().parents[2] / "shared" / "reference" / "pendular_exact_fixed_pressure.tsv"


def _reference_branch_end(angle, pressure):
    """From the independent solver's fixed-pressure table: the largest gap listed with a bridge and the
    smallest listed without one, at ``angle`` and ``pressure``."""
    rows = [ln.split("\t") for ln in REFERENCE.read_text().splitlines() if ln.strip() and not ln.startswith("#")]
    rows = [r for r in rows[1:] if float(r[0]) == angle and float(r[1]) == pressure]
    held = [float(r[2]) for r in rows if r[3] != "none"]
    gone = [float(r[2]) for r in rows if r[3] == "none"]
    return max(held), min(gone)


@pytest.mark.slow  # three ends of the stable branch (seconds each)
@pytest.mark.skipif(not REFERENCE.exists(), reason=f"{REFERENCE} not available")
@pytest.mark.parametrize("angle", [0.0, 20.0, 40.0])
def test_at_fixed_pressure_the_ring_breaks_where_the_independent_solver_finds_no_bridge(angle):
    held, gone = _reference_branch_end(angle, -5.0)
    end, by = rings._pressure_breaks_at(-5.0, angle, 1.0)
    assert end < gone
    # the end of the branch lies past the last gap with a bridge; the antisymmetric onset may come earlier
    assert end > held or by == "antisymmetric onset"


def test_exact_rings_refuse_a_scene_they_cannot_describe():
    scene = builders.three_spheres(
        20.0,
        0.05,
        pressure=1.0,
        sweep={"move": [1, 2], "direction": "radial", "step": 0.1, "max_displacement": 0.2, "exact_rings": True},
    )
    with pytest.raises(ConfigError, match="sweep.exact_rings"):
        run_sweep(scene)


@pytest.mark.slow  # a coarse grid state, then exact states with their folds and onsets (about a minute)
def test_a_sweep_of_separate_rings_takes_its_states_and_ruptures_from_the_exact_bridges():
    sweep = {
        "move": [1, 2],
        "direction": "radial",
        "step": 0.1,
        "max_displacement": 1.0,
        "stop_at_rupture": False,
        "stop_when_apart": True,
        "exact_rings": True,
    }
    scene = builders.three_spheres(
        20.0, 0.05, volume=0.06, initial="rings", grid={"cells_per_meniscus": 8}, sweep=sweep
    )
    res = run_sweep(scene)
    models = [s["model"] for s in res.steps]
    assert models[0] == "grid" and set(models[1:]) == {"exact rings"}
    start = {tuple(b["spheres"]): b["volume"] for b in res.steps[0]["bodies"]}
    assert sorted(start) == [(0, 1), (0, 2), (1, 2)]
    (check,) = res.settings["exact_rings"]["handovers"]
    assert check["displacement"] == 0.0 and check["force"] < 0.03
    # the moving pair's ring breaks first, at the exact fold of the volume it held; its drops stay apart
    # from the other rings; then the two rings on sphere 0 at theirs
    first, *rest = res.ruptures
    assert first["by"] == "exact fold" and first["uncertainty"] == 0.0
    assert first["gaps"]["1-2"] == pytest.approx(rupture_gap(start[(1, 2)], 20.0).gap, abs=1e-9)
    assert rest and rest[-1]["gaps"]["0-1"] == pytest.approx(rupture_gap(start[(0, 1)], 20.0).gap, abs=1e-9)
    assert not res.steps[-1]["bridges"] and res.rupture_by == "exact fold"
    assert "None" not in sweep_csv(res)


@pytest.mark.slow  # 35 folds (a second each)
def test_the_fold_lies_beyond_the_cube_root_of_the_volume():
    # what lets a ring well inside its fold hold without finding it (rings.FOLD_LOWER_FRACTION)
    for volume in [1e-3, 1e-2, 0.05, 0.1, 0.2, 0.3, 0.5]:
        for angle in [0.0, 20.0, 40.0, 60.0, 80.0]:
            assert rupture_gap(volume, angle).gap > volume ** (1 / 3)


@pytest.mark.slow  # two coarse 3-D relaxations (seconds)
def test_a_trial_started_afresh_from_a_ring_past_its_fold_stops_where_it_sees_it_break():
    # what makes a bisection's trial on the grid cheap where the exact description ended: the relaxation of a
    # ring started past its fold stops at the first check that sees it break, the full one relaxes the drops
    from phasefield import grid as gridmod
    from phasefield.equilibrium import relax_scene

    gap = 1.3 * rupture_gap(0.02, 20.0).gap
    scene = builders.two_spheres(20.0, gap, volume=0.02, grid={"axisymmetric": False, "cells_per_meniscus": 8})
    start = gridmod.rings_liquid(scene, [(0, 1)], [0.02])
    seen = relax_scene(scene, initial=start, stop_on_rupture=True)
    assert seen.settings.get("stopped_at_rupture") and not seen.converged
    full = relax_scene(scene, initial=start)
    assert full.converged and not full.bridges  # (its drops are thinner than the coarse grid resolves)
    assert seen.iterations < full.iterations / 2


@pytest.mark.slow  # coarse 3-D relaxations (10 s)
def test_a_trial_whose_coarse_start_breaks_the_ring_watches_the_ring_on_the_fine_grid(monkeypatch):
    # where the coarse start's relaxation had already broken the ring, the fine relaxation watched the coarse
    # start's field, which had no bridge left to lose (the theta = 0 trials of the funicular study ran for tens
    # of minutes): the watch is now the lenses' ring, on every level, and a coarse start that sees it break is
    # not used
    from phasefield import equilibrium
    from phasefield import grid as gridmod
    from phasefield.equilibrium import relax_scene

    monkeypatch.setattr(equilibrium, "COARSE_START_CELLS", 30_000)  # one coarse level on this small grid
    gap = 1.2 * rupture_gap(0.02, 20.0).gap
    # no mirror plane between the spheres (as in a sweep): the box holds both, and the ring's pair is seen
    grid = {"axisymmetric": False, "cells_per_meniscus": 12, "mirror_swaps": False}
    scene = builders.two_spheres(20.0, gap, volume=0.02, grid=grid)
    start = gridmod.rings_liquid(scene, [(0, 1)], [0.02])
    full = relax_scene(scene, initial=start)
    assert full.settings["coarse_start"] is not None  # the full relaxation does start coarse
    seen = relax_scene(scene, initial=start, stop_on_rupture=True)
    assert seen.settings.get("stopped_at_rupture") and not seen.converged
    # past its fold the ring breaks at once: its first check sees it (the coarse start's field was watched
    # before, and the trial stopped only when the drops had broken into fragments, 398 iterations)
    assert seen.iterations <= 2 * scene.solver.check_every < full.iterations / 4
    assert seen.settings["coarse_start"] is None


def test_a_trial_watches_the_rings_asked_for_not_the_lenses_that_touch():
    # two rings on sphere 0 whose lenses touch start as one body, which bridges spheres 1 and 2 as well: rings
    # that then stand apart are no rupture; losing one of them is
    import dataclasses

    from phasefield import body_volumes, equilibrium
    from phasefield import grid as gridmod
    from phasefield.io.config import load_scene
    from phasefield.symmetry import scene_mirrors

    scene = load_scene(Path(__file__).resolve().parents[1] / "examples" / "funicular_trimer.yaml")
    grid = dataclasses.replace(scene.grid, cells_per_meniscus=8, mirror_swaps=False)
    scene = dataclasses.replace(scene, sweep=None, grid=grid)
    liquid = gridmod.rings_liquid(scene, [(0, 1), (0, 2)], [0.15, 0.15])
    h, eps = gridmod.resolve_resolution(scene)
    mirrors = scene_mirrors(scene)
    g = equilibrium._initial_grid(scene, h, eps, mirrors, liquid, gridmod.liquid_region_sample(scene, liquid))
    lenses = gridmod.initial_field(scene, g, liquid)
    assert body_volumes.topology_signature(scene, g, lenses)[:2] == (1, frozenset({(0, 1), (0, 2), (1, 2)}))
    watch = equilibrium.ring_watch(scene, g, lenses, liquid)
    assert watch[:2] == (2, frozenset({(0, 1), (0, 2)}))
    apart = (2, frozenset({(0, 1), (0, 2)}), [[0, 1], [0, 2]])
    assert not body_volumes.ruptures(watch, apart)
    assert body_volumes.ruptures(watch, (2, frozenset({(0, 2)}), [[0, 2], [1]]))


def test_a_handover_compares_the_energy_per_liquid_gas_area_too():
    import dataclasses

    scene = _pair(0.08)
    exact = rings.exact_state(scene, RingLiquid((Ring((0, 1), 0.05),)))
    area = bridge_fixed_volume(0.05, 0.08, 20.0).liquid_gas_area
    same = rings.handover_check(exact, exact)
    assert same["force"] == 0.0 and same["energy"] == 0.0 and same["energy_per_area"] == 0.0
    shifted = dataclasses.replace(exact, energy=exact.energy + 0.01 * area)
    check = rings.handover_check(shifted, exact)
    assert check["energy_per_area"] == pytest.approx(0.01)
    assert check["energy"] == pytest.approx(0.01 * area / abs(exact.energy))
    assert rings.handover_check(shifted, exact, surface_tension=2.0)["energy_per_area"] == pytest.approx(0.005)


@pytest.mark.slow  # coarse 3-D states (about half a minute)
def test_where_a_ring_reaches_another_sphere_the_grid_takes_over_afresh_from_the_ring():
    # a small sphere moved towards the waist of a ring between two spheres: the exact ring holds until its
    # surface reaches the small sphere (at x = 0.338, the ring's neck radius 0.238 plus the radius 0.1), then the
    # grid relaxes the state afresh from the ring where it is, and the liquid wets the small sphere too
    scene = Scene(
        spheres=[Sphere((0, 0, -1.1), 1.0, 20.0), Sphere((0, 0, 1.1), 1.0, 20.0), Sphere((1.5, 0, 0), 0.1, 20.0)],
        volume=0.05,
        initial_morphology="rings",
        grid=GridSettings(cells_per_meniscus=8),
        sweep=SweepSettings(move=(2,), direction=(-1.0, 0.0, 0.0), step=0.4, max_displacement=1.2, exact_rings=True),
    )
    res = run_sweep(scene)
    models = [s["model"] for s in sorted(res.steps, key=lambda r: r["displacement"])]
    assert models == ["grid", "exact rings", "exact rings", "grid"]
    (why,) = [w for w in res.warnings if "relaxed on the grid" in w]
    assert "a ring reaches a sphere it does not wet" in why and "afresh from the rings" in why
    last = max(res.steps, key=lambda r: r["displacement"])
    assert [sorted(b["spheres"]) for b in last["bodies"]] == [[0, 1, 2]]
    assert last["volume"] == pytest.approx(0.05, rel=1e-6)
    assert any(e["type"] == "coalescence" for e in last["events"])

"""The initial liquid (phasefield.initial): its level function, box and throat, the three starts of
``liquid.initial`` and their checks, and what the relaxation makes of them.

Physics: three pendular rings on an equilateral trimer, each held at its own volume, are each the exact
two-sphere bridge of that volume (the third sphere is far from every ring); the force on a sphere is
the vector sum of its two rings' forces.  The default tier runs equal rings at 12 cells per meniscus
and a funicular start that cannot hold; the slow tier rings of different volumes (different
pressures: one shared volume would equalise them).
"""

from __future__ import annotations

import numpy as np
import pytest

from phasefield import ConfigError, simulate
from phasefield import grid as gridmod
from phasefield.builders import three_spheres, triangle_centers, two_spheres
from phasefield.exact import young_laplace as yl
from phasefield.initial import InitialLiquid, close_triples, morphology_warnings, throat
from phasefield.io.config import load_scene
from phasefield.symmetry import scene_mirrors

GAP, THETA = 0.05, 20.0


def _distances(scene, points):
    return np.stack([np.linalg.norm(points - s.center, axis=-1) - s.radius for s in scene.spheres])


def test_the_level_is_the_closest_lens_film_or_core():
    """q = min(lens (d_i + d_j - t)/2, film d_s - t, core max_G d_s - t) at hand-made distances."""
    d = np.array([[0.1, 0.3], [0.2, 0.05], [0.4, 0.6]])
    liquid = InitialLiquid(lenses=((0, 1, 0.2),), films=((2, 0.1),), cores=(((0, 1, 2), 0.5),))
    lens = 0.5 * (d[0] + d[1] - 0.2)
    film = d[2] - 0.1
    core = d.max(axis=0) - 0.5
    np.testing.assert_allclose(liquid.level(d), np.minimum(np.minimum(lens, film), core))
    assert np.all(np.isinf(InitialLiquid().level(d)))


def test_the_box_holds_the_liquid():
    """Every sample point inside the lenses, the film and the core lies in the closed-form box."""
    scene = three_spheres(THETA, GAP, volume=0.1)
    liquid = InitialLiquid(lenses=((0, 1, 0.3), (1, 2, 0.2)), films=((0, 0.1),), cores=(((0, 1, 2), 0.25),))
    lo, hi = liquid.box(scene)
    pts = np.random.default_rng(1).uniform(-3.5, 3.5, size=(200_000, 3))
    inside = liquid.level(_distances(scene, pts)) < 0
    assert inside.sum() > 1000
    assert np.all(pts[inside] >= lo - 1e-12) and np.all(pts[inside] <= hi + 1e-12)


def test_the_throat_of_an_equilateral_pore():
    """Three unit spheres at mutual distance D: the point within reach of all three is the centroid, at
    D/sqrt3 - 1 from each surface."""
    scene = three_spheres(THETA, GAP, volume=0.1)
    assert throat(scene, (0, 1, 2)) == pytest.approx((2.0 + GAP) / np.sqrt(3.0) - 1.0, abs=1e-8)
    assert close_triples([(0, 1), (1, 2), (0, 2), (2, 3)]) == [(0, 1, 2)]
    assert close_triples([(0, 1), (1, 2), (2, 3)]) == []


def test_each_start_holds_the_volume():
    """The reaches are chosen so that the sampled initial liquid holds the scene's volume: all of it
    (auto, funicular) or each ring its share (rings); the funicular start has a core reaching past the
    throat, the rings start none."""
    for initial in ("auto", "funicular", "rings"):
        scene = three_spheres(THETA, GAP, volume=0.1, initial=initial)
        liquid = gridmod.initial_liquid(scene)
        assert liquid.morphology == initial
        assert sorted(liquid.pairs()) == [(0, 1), (0, 2), (1, 2)]
        assert gridmod.sampled_volume(scene, liquid) == pytest.approx(0.1, rel=0.02)
        if initial == "funicular":
            ((group, t),) = liquid.cores
            assert group == (0, 1, 2) and t > throat(scene, group)
        else:
            assert liquid.cores == ()
    rings = gridmod.initial_liquid(
        three_spheres(THETA, GAP, volume=0.1, initial="rings", ring_volumes=[0.05, 0.03, 0.02])
    )
    for (i, j, t), v in zip(rings.lenses, (0.05, 0.03, 0.02)):
        one = InitialLiquid(lenses=((i, j, t),))
        assert gridmod.sampled_volume(three_spheres(THETA, GAP, volume=0.1), one) == pytest.approx(v, rel=0.02)


def test_bad_starts_are_refused_naming_the_key():
    spheres = [{"center": list(map(float, c)), "radius": 1.0, "contact_angle": THETA} for c in triangle_centers(GAP)]

    def scene(**liquid):
        return load_scene({"spheres": spheres, "liquid": liquid})

    with pytest.raises(ConfigError, match="liquid.initial"):
        scene(volume=0.1, initial="pendular")
    with pytest.raises(ConfigError, match="liquid.ring_volumes.*rings"):
        scene(volume=0.1, ring_volumes=[0.05, 0.05])
    with pytest.raises(ConfigError, match="liquid.ring_volumes.*add up"):
        scene(volume=0.1, initial="rings", ring_volumes=[0.05, 0.03, 0.03])
    with pytest.raises(ConfigError, match=r"liquid.ring_volumes\[1\]"):
        scene(volume=0.1, initial="rings", ring_volumes=[0.1, -0.0, 0.0])
    with pytest.raises(ConfigError, match="liquid.ring_volumes.*3 close pairs"):
        gridmod.initial_liquid(scene(volume=0.1, initial="rings", ring_volumes=[0.05, 0.05]))
    # a funicular body cannot be started with less liquid than its cores alone hold
    with pytest.raises(ConfigError, match="liquid.initial.*too little liquid for a funicular start"):
        gridmod.initial_liquid(scene(volume=1e-5, initial="funicular"))


def test_an_auto_start_whose_films_alone_hold_more_than_the_volume_takes_the_smallest_reach():
    """Four spheres in a row, gaps 1, 1 and 0.5, V = 1: at the smallest reach (the smallest gap) the films on
    the lone spheres already hold 20; the auto start takes that reach (the solver then holds V), it is not
    refused (a hypothesis case of tests/test_config.py)."""
    spheres = [{"center": [x, 0.0, 0.0], "radius": 1.0, "contact_angle": 0.0} for x in (0.0, 3.0, 6.0, 8.5)]
    scene = load_scene({"spheres": spheres, "liquid": {"volume": 1.0}, "grid": {"spacing": 0.25}})
    assert gridmod.choose_initial_reach(scene) == pytest.approx(0.5, abs=1e-3)


def test_the_grid_follows_the_start():
    """Two coaxial spheres: every start is the one lens, on the (r, z) grid.  Three coaxial spheres: a
    funicular or rings start runs on the 3-D grid (asked for the (r, z) grid: refused)."""
    assert two_spheres(THETA, 0.1, volume=0.05).grid.axisymmetric
    pair = load_scene({**_coaxial(2), "liquid": {"volume": 0.05, "initial": "rings"}})
    assert pair.grid.axisymmetric
    three = load_scene({**_coaxial(3), "liquid": {"volume": 0.05, "initial": "rings"}})
    assert not three.grid.axisymmetric
    with pytest.raises(ConfigError, match="liquid.initial"):
        load_scene({**_coaxial(3), "liquid": {"volume": 0.05, "initial": "rings"}, "grid": {"axisymmetric": True}})


def _coaxial(n):
    return {"spheres": [{"center": [0.0, 0.0, 2.1 * k], "radius": 1.0, "contact_angle": THETA} for k in range(n)]}


def test_rings_of_different_volumes_keep_only_the_mirrors_that_map_them_onto_themselves():
    """The x = 0 plane swaps spheres 1 and 2, so it maps ring 0-1 onto ring 0-2: a symmetry only when they
    hold the same volume.  The z = 0 plane of the centres keeps every ring."""
    equal = three_spheres(THETA, GAP, volume=0.1, initial="rings")
    assert scene_mirrors(equal).factor == 4
    unequal = three_spheres(THETA, GAP, volume=0.1, initial="rings", ring_volumes=[0.05, 0.03, 0.02])
    assert scene_mirrors(unequal).factor == 2
    swapped = three_spheres(THETA, GAP, volume=0.1, initial="rings", ring_volumes=[0.04, 0.04, 0.02])
    assert scene_mirrors(swapped).factor == 4


def test_a_state_that_left_its_morphology_says_so():
    funicular = InitialLiquid(lenses=((0, 1, 0.1),), cores=(((0, 1, 2), 0.2),), morphology="funicular")
    rings = [{"spheres": [0, 1], "morphology": "pendular ring"}, {"spheres": [1, 2], "morphology": "pendular ring"}]
    trimer = [{"spheres": [0, 1, 2], "morphology": "trimer"}]
    assert "did not hold" in morphology_warnings(funicular, rings)[0]
    assert morphology_warnings(funicular, trimer) == []
    ringed = InitialLiquid(lenses=((0, 1, 0.1), (1, 2, 0.1)), morphology="rings", ring_volumes=(0.1, 0.1))
    assert "merged" in morphology_warnings(ringed, trimer)[0]
    assert morphology_warnings(ringed, rings) == []
    assert morphology_warnings(InitialLiquid.of_reach(three_spheres(THETA, GAP, volume=0.1), 0.1), trimer) == []


def _ring_forces(volumes):
    """The exact force on every sphere of three rings of ``volumes`` (pairs 0-1, 0-2, 1-2) and each ring's
    Laplace pressure: each ring the two-sphere bridge of its volume, pulling its spheres together."""
    c = triangle_centers(GAP)
    forces, pressures = np.zeros((3, 3)), []
    for (i, j), v in zip(((0, 1), (0, 2), (1, 2)), volumes):
        bridge = yl.bridge_fixed_volume(v, GAP, THETA)
        u = (c[j] - c[i]) / np.linalg.norm(c[j] - c[i])
        forces[i] += bridge.force * u
        forces[j] -= bridge.force * u
        pressures.append(bridge.laplace_pressure)
    return forces, pressures


def _ring_pressures(res):
    return {tuple(b["spheres"]): b["laplace_pressure"] for b in res.clusters}


@pytest.mark.slow  # 7 s: the default tier's budget (the rings of four and five spheres are in the slow tier too)
def test_three_equal_rings_are_three_exact_bridges():
    """V = 0.06 in three rings of 0.02 (theta 20, gaps 0.05) at 12 cells per meniscus: three pendular
    rings, each of 0.02, and the force on every sphere the vector sum of two exact ring forces within
    2% (measured -1.2%), the pressure within 2% (measured -1.3%)."""
    res = simulate(three_spheres(THETA, GAP, volume=0.06, initial="rings", grid={"cells_per_meniscus": 12}))
    assert res.converged, res.warnings
    assert sorted(b["spheres"] for b in res.clusters) == [[0, 1], [0, 2], [1, 2]]
    assert [b["volume"] for b in res.clusters] == pytest.approx([0.02] * 3, rel=1e-3)
    assert res.settings["initial_liquid"]["morphology"] == "rings"
    exact, pressures = _ring_forces([0.02] * 3)
    forces = np.array([s["force"] for s in res.spheres])
    assert np.linalg.norm(forces - exact, axis=1).max() < 0.02 * np.linalg.norm(exact[0])
    for p in _ring_pressures(res).values():
        assert p == pytest.approx(pressures[0], rel=0.02)


@pytest.mark.slow  # the default tier's budget
def test_a_funicular_start_with_too_little_liquid_splits_and_says_so():
    """V = 0.06 at theta 20: the funicular body the start makes drains into three rings, which the run
    reports (a warning) and its clusters show."""
    res = simulate(three_spheres(THETA, GAP, volume=0.06, initial="funicular", grid={"cells_per_meniscus": 10}))
    assert sorted(b["spheres"] for b in res.clusters) == [[0, 1], [0, 2], [1, 2]]
    assert any("funicular" in w and "did not hold" in w for w in res.warnings)
    assert res.settings["initial_liquid"]["cores"][0]["spheres"] == [0, 1, 2]


@pytest.mark.slow
def test_rings_of_different_volumes_keep_their_volumes_and_pressures():
    """Rings of 0.03 (0-1), 0.015 (0-2, 1-2) at 18 cells per meniscus of the whole volume: each ring keeps
    its volume and its own pressure (within 1.5% of the exact -6.20 and -9.64: one shared volume would
    give them one), and the forces are the exact rings' sums within 1.5% (measured 0.2-0.8%)."""
    volumes = [0.03, 0.015, 0.015]
    res = simulate(
        three_spheres(THETA, GAP, volume=0.06, initial="rings", ring_volumes=volumes, grid={"cells_per_meniscus": 18})
    )
    assert res.converged, res.warnings
    assert res.settings["symmetry"]["factor"] == 2
    assert {tuple(b["spheres"]): b["volume"] for b in res.clusters} == {
        (0, 1): pytest.approx(0.03, rel=1e-3),
        (0, 2): pytest.approx(0.015, rel=1e-3),
        (1, 2): pytest.approx(0.015, rel=1e-3),
    }
    exact, pressures = _ring_forces(volumes)
    measured = _ring_pressures(res)
    for pair, p in zip(((0, 1), (0, 2), (1, 2)), pressures):
        assert measured[pair] == pytest.approx(p, rel=0.015)
    forces = np.array([s["force"] for s in res.spheres])
    assert np.linalg.norm(forces - exact, axis=1).max() < 0.015 * np.linalg.norm(exact[1])


@pytest.mark.slow
def test_rings_at_fixed_pressure_are_exact_bridges_at_that_pressure():
    """dp = -8 (theta 20, gaps 0.05) from a rings start at 16 cells per meniscus: three rings, each the
    exact fixed-pressure bridge, its volume within 3% (measured -1.7%; -3.3% at 12 cells) and the force on
    every sphere the sum of two exact ring forces within 2.5% (measured -1.5%; -2.2% at 12 cells)."""
    res = simulate(three_spheres(THETA, GAP, pressure=-8.0, initial="rings", grid={"cells_per_meniscus": 16}))
    assert res.converged, res.warnings
    assert sorted(b["spheres"] for b in res.clusters) == [[0, 1], [0, 2], [1, 2]]
    bridge = yl.bridge_fixed_pressure(-8.0, GAP, THETA)
    for b in res.clusters:
        assert b["volume"] == pytest.approx(bridge.volume, rel=0.03)
    exact, _ = _ring_forces([bridge.volume] * 3)
    forces = np.array([s["force"] for s in res.spheres])
    assert np.linalg.norm(forces - exact, axis=1).max() < 0.025 * np.linalg.norm(exact[0])


@pytest.mark.slow  # 11-13 s: the default tier's budget
def test_a_restarted_rings_run_keeps_each_ring_s_volume(tmp_path):
    """Rings of 0.03 (0-1) and 0.015 (0-2, 1-2) at 10 cells per meniscus, stopped after 40 iterations with its
    snapshot, then restarted from it: the restart holds each ring to the volume the scene gives it, as the run
    it continues did (one shared volume would let the rings trade liquid until their pressures agree: the
    small rings' pressure is 1.6 times the large one's)."""
    from phasefield.io.snapshot import read_snapshot

    volumes = [0.03, 0.015, 0.015]

    def scene(iterations):
        return three_spheres(
            THETA,
            GAP,
            volume=0.06,
            initial="rings",
            ring_volumes=volumes,
            grid={"cells_per_meniscus": 10},
            solver={"max_iterations": iterations},
        )

    first = simulate(scene(40), snapshot_path=tmp_path / "s.h5")
    assert not first.converged
    res = simulate(scene(5000), restart=read_snapshot(tmp_path / "s.h5"))
    assert res.converged, res.warnings
    assert res.settings["volume_constraints"] == 3  # one per ring (the box is the half z >= 0)
    assert {tuple(b["spheres"]): b["volume"] for b in res.clusters} == {
        (0, 1): pytest.approx(0.03, rel=2e-3),
        (0, 2): pytest.approx(0.015, rel=2e-3),
        (1, 2): pytest.approx(0.015, rel=2e-3),
    }

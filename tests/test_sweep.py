"""Sweeps: the sweep block of a scene, topology events, per-body volume constraints, neck partition.

The physics of a whole pull-off sweep against the exact rupture gap is in
tests/test_rupture.py; these are the cheap parts, each checked on its own.
"""

from __future__ import annotations

import numpy as np
import pytest

from phasefield import grid as gridmod
from phasefield.analysis import topology
from phasefield.calibration import lattice_surface_tension
from phasefield.discrete import DiscreteProblem
from phasefield.errors import ConfigError
from phasefield.exact import young_laplace as yl
from phasefield.io.config import load_scene, scene_to_config
from phasefield.model import EnergyModel
from phasefield.scene import GridSettings, Scene, SolverSettings, Sphere
from phasefield.solvers.constraints import BodyVolumes, match_bodies
from phasefield.solvers.lbfgs import relax_lbfgs
from phasefield.studies.sweep import bridged_pairs, surface_gaps, topology_events


def _config(**sweep):
    base = {"move": [1], "direction": [0, 0, 1], "step": 0.05, "max_displacement": 0.3}
    base.update(sweep)
    return {
        "spheres": [
            {"center": [0, 0, -1.1], "radius": 1.0, "contact_angle": 30},
            {"center": [0, 0, 1.1], "radius": 1.0, "contact_angle": 30},
        ],
        "liquid": {"volume": 0.05},
        "sweep": base,
    }


# --------------------------------------------------------------------------- config


def test_sweep_block_is_read_and_written_back():
    scene = load_scene(_config(direction="radial", rupture_tolerance=0.001, stop_at_rupture=False))
    sw = scene.sweep
    assert sw.move == (1,) and sw.direction == "radial" and sw.step == 0.05 and sw.max_displacement == 0.3
    assert sw.tolerance == 0.001 and sw.stop_at_rupture is False
    # radial: sphere 1 moves away from the centroid (+z), sphere 0 stays
    np.testing.assert_allclose(sw.unit_directions(scene.centers), [[0, 0, 0], [0, 0, 1]])
    again = load_scene(scene_to_config(scene))
    assert again.sweep == sw
    assert load_scene(_config()).sweep.tolerance == pytest.approx(0.05 / 64)


def test_sweep_tilt_defaults_and_round_trips():
    from phasefield.scene import SWEEP_TILT

    assert load_scene(_config()).sweep.tilt == SWEEP_TILT
    scene = load_scene(_config(tilt=0))
    assert scene.sweep.tilt == 0.0 and load_scene(scene_to_config(scene)).sweep == scene.sweep


def test_sweep_stability_test_defaults_and_round_trips():
    assert load_scene(_config()).sweep.stability_test is True
    scene = load_scene(_config(stability_test=False))
    assert scene.sweep.stability_test is False and load_scene(scene_to_config(scene)).sweep == scene.sweep


def test_displacement_field_tilt_moves_the_mid_gap_liquid():
    """u(x) of the 3-D carry: the mean of the two spheres' displacements midway between them, plus
    tilt times their relative displacement (4 w_a w_b / (w_a + w_b)^2 = 1 there); at a sphere's
    surface the sphere's own displacement, the tilt term nearly gone."""
    from phasefield.builders import two_spheres
    from phasefield.remap import displacement_field

    sc = two_spheres(30.0, 0.2, volume=0.05)
    disp = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.1]])
    mid = np.array([[0.0, 0.0, 0.0], [0.3, 0.0, 0.0]])  # on the axis and off it, in the mid-plane
    for tilt in (0.0, 0.5):
        u = displacement_field(sc, mid, disp, 0.02, tilt=tilt)
        np.testing.assert_allclose(u[:, 2], 0.05 + tilt * 0.1, rtol=1e-12)
        np.testing.assert_allclose(u[:, :2], 0.0, atol=1e-15)
        surface = displacement_field(sc, np.array([[0.0, 0.0, 0.1]]), disp, 0.02, tilt=tilt)  # on sphere 1
        assert surface[0, 2] == pytest.approx(0.1, abs=0.01)


def test_inward_and_vector_directions():
    scene = load_scene(_config(move=[0, 1], direction="inward"))
    np.testing.assert_allclose(scene.sweep.unit_directions(scene.centers), [[0, 0, 1], [0, 0, -1]])
    scene = load_scene(_config(direction=[3, 0, 4]))
    np.testing.assert_allclose(scene.sweep.unit_directions(scene.centers)[1], [0.6, 0, 0.8])


@pytest.mark.parametrize(
    "change,field,words",
    [
        ({"move": [2]}, "sweep.move[0]", "out of range"),
        ({"move": [1, 1]}, "sweep.move", "twice"),
        ({"move": []}, "sweep.move", "non-empty"),
        ({"move": [True]}, "sweep.move[0]", "integer"),
        ({"direction": "radiall"}, "sweep.direction", "did you mean 'radial'"),
        ({"direction": [0, 0, 0]}, "sweep.direction", "zero"),
        ({"step": -0.1}, "sweep.step", ""),
        ({"step": 0.5}, "sweep.step", "larger than sweep.max_displacement"),
        ({"max_displacement": float("nan")}, "sweep.max_displacement", ""),
        ({"rupture_tolerance": 0.05}, "sweep.rupture_tolerance", "smaller than sweep.step"),
        ({"stop_at_rupture": "yes"}, "sweep.stop_at_rupture", ""),
        ({"tilt": -0.5}, "sweep.tilt", ">= 0"),
        ({"stability_test": "no"}, "sweep.stability_test", ""),
        ({"steps": 3}, "sweep", "steps"),
    ],
)
def test_bad_sweep_blocks_name_the_field(change, field, words):
    with pytest.raises(ConfigError) as info:
        load_scene(_config(**change))
    message = str(info.value)
    assert field in message and words in message
    assert "\n" not in message


def test_missing_sweep_key():
    cfg = _config()
    del cfg["sweep"]["step"]
    with pytest.raises(ConfigError, match="step"):
        load_scene(cfg)


def test_moved_scene_and_gaps():
    scene = load_scene(_config())
    moved = scene.moved(np.array([[0, 0, 0], [0, 0, 0.25]]))
    assert moved.sweep is None and "sweep" not in moved.config
    assert surface_gaps(scene) == {"0-1": pytest.approx(0.2)}
    assert surface_gaps(moved) == {"0-1": pytest.approx(0.45)}
    assert load_scene(moved.config).spheres[1].center == pytest.approx((0, 0, 1.35))


# --------------------------------------------------------------------------- events


def _body(spheres, volume=0.1):
    return {"spheres": list(spheres), "volume": volume}


def test_events_rupture_of_a_pendular_bridge():
    ev = topology_events([_body([0, 1])], [_body([0]), _body([1])])
    kinds = {(e["type"], e["what"]) for e in ev}
    assert kinds == {("rupture", "bridge lost"), ("rupture", "body split")}
    assert bridged_pairs([_body([0, 1, 2])]) == {(0, 1), (0, 2), (1, 2)}


def test_events_trimer_splits_and_rings_coalesce():
    trimer = [_body([0, 1, 2])]
    rings = [_body([0, 1]), _body([1, 2]), _body([0, 2])]
    split = topology_events(trimer, [_body([0, 1]), _body([2])])
    assert sorted(tuple(e["spheres"]) for e in split if e["what"] == "bridge lost") == [(0, 2), (1, 2)]
    assert any(e["what"] == "body split" and e["into"] == [[0, 1], [2]] for e in split)
    merge = topology_events(rings, trimer)
    assert [e["what"] for e in merge] == ["bodies merged"]
    assert merge[0]["type"] == "coalescence" and len(merge[0]["from"]) == 3
    assert topology_events(rings, rings) == []
    # three rings -> trimer is no rupture although no ring survives as such
    assert not any(e["type"] == "rupture" for e in merge)


def test_events_of_bodies_that_wet_the_same_spheres():
    """Two drops on one sphere (the pieces two rings left there) are not a split when nothing changed; a
    ring of a chain that breaks splits, and the ring beside it, which shares a sphere with its pieces,
    does not."""
    drops = [_body([0]), _body([1]), _body([1])]
    assert topology_events(drops, drops) == []
    chain = [_body([0, 1]), _body([1, 2])]
    ev = topology_events(chain, [_body([0, 1]), _body([1]), _body([2])])
    assert [(e["what"], e["spheres"]) for e in ev] == [("bridge lost", [1, 2]), ("body split", [1, 2])]
    assert ev[1]["into"] == [[1], [2]]
    # a drop that touches the ring beside it again is a merger of the two, not a new body
    ev = topology_events([_body([0, 1]), _body([1])], [_body([0, 1])])
    assert [(e["type"], e["what"]) for e in ev] == [("coalescence", "bodies merged")]


def test_match_bodies_by_wetted_spheres():
    prev = [_body([0, 1], 0.3), _body([2], 0.1), _body([], 0.02), _body([], 0.05)]
    carried = [_body([2], 0.0999), _body([], 0.049), _body([0, 1], 0.29), _body([], 0.021), _body([3], 0.01)]
    assert match_bodies(prev, carried) == [0.1, 0.05, 0.3, 0.02, None]


def test_morphology_names():
    assert [topology.morphology(n) for n in range(6)] == [
        "free droplet",
        "isolated drop",
        "pendular ring",
        "trimer",
        "cluster",
        "cluster",
    ]


# --------------------------------------------------------------------------- per-body volumes


def _two_droplets(h=0.04, radii=(0.3, 0.45)):
    """Two free droplets 10 interface widths apart in a box (the scene's only sphere is far away,
    outside the box), each 10 widths from the box's faces.  Free drops may translate at no cost;
    closer together the attraction of their tails would let the solver slide them into each other,
    and closer to a face (a no-flux face is a mirror plane) into a half drop at the face, a state of
    lower energy (at 5 widths the bulk-Hessian preconditioner found it)."""
    scene = Scene(
        spheres=(Sphere((0.0, 0.0, -6.0), 1.0, 90.0),),
        volume=1.0,
        grid=GridSettings(spacing=h),
        solver=SolverSettings(max_iterations=3000, check_every=25),
    )
    h, eps = gridmod.resolve_resolution(scene)
    g = gridmod.build_grid(scene, h, eps, np.array([-1.8, -1.05, -1.05]), np.array([1.95, 1.05, 1.05]))
    pts = g.points()
    centers = [np.array([-0.9, 0.0, 0.0]), np.array([0.9, 0.0, 0.0])]
    phi = np.full(g.shape, -1.0)
    for c, r in zip(centers, radii):
        phi = np.maximum(phi, np.tanh((r - np.linalg.norm(pts - c, axis=-1)) / (np.sqrt(2) * eps)))
    model = EnergyModel.for_scene(scene, eps, kappa_scale=1.0 / lattice_surface_tension(eps / h))
    return scene, g, phi, model


@pytest.mark.slow  # a second or more: the default tier keeps to its budget
def test_each_body_keeps_its_volume_and_gets_its_own_pressure():
    """Two free droplets with one volume constraint each: the volumes stay put to round-off and each
    pressure is its own Laplace pressure 2 sigma / r, the smaller drop's higher (with a single shared
    constraint the small drop would drain into the large one)."""
    scene, g, phi, model = _two_droplets()
    regions, volumes, wets, _ = topology.body_regions(scene, g, phi)
    assert len(volumes) == 2 and wets == [[], []]
    constraint = BodyVolumes(regions, volumes)
    problem = DiscreteProblem(scene, g, model, regions=regions)
    res = relax_lbfgs(problem, phi, scene.solver, volume_target=constraint)
    assert res.energy_monotone
    _, after, _, _ = topology.body_regions(scene, g, res.phi)
    np.testing.assert_allclose(after, volumes, rtol=1e-10)
    pressures = np.array(res.laplace_pressure)
    radii = (3 * volumes / (4 * np.pi)) ** (1 / 3)
    order = np.argsort(radii)
    assert pressures[order[0]] > pressures[order[1]]
    np.testing.assert_allclose(pressures, 2.0 / radii, rtol=0.02)


def test_per_body_forces_equal_single_pressure_forces_when_pressures_agree():
    """The force with one pressure per region equals the single-pressure force when all are equal."""
    from phasefield.io.config import load_scene as load

    scene = load(
        {
            "spheres": [
                {"center": [0, 0, -1.05], "radius": 1.0, "contact_angle": 30},
                {"center": [0, 0, 1.05], "radius": 1.0, "contact_angle": 30},
            ],
            "liquid": {"volume": 0.05},
            "grid": {"cells_per_meniscus": 8, "symmetry": False},
        }
    )
    h, eps = gridmod.resolve_resolution(scene)
    reach = gridmod.choose_initial_reach(scene)
    g = gridmod.build_grid(scene, h, eps, *gridmod.initial_box(scene, h, eps, reach))
    phi = gridmod.initial_field(scene, g, reach)
    model = EnergyModel.for_scene(scene, eps)
    regions = (g.points()[..., 0] > 0.0).astype(np.intp)  # two arbitrary regions
    single = DiscreteProblem(scene, g, model).forces(phi, -2.5)
    split = DiscreteProblem(scene, g, model, regions=regions).forces(phi, np.array([-2.5, -2.5]))
    np.testing.assert_allclose(split, single, rtol=1e-12, atol=1e-14)
    other = DiscreteProblem(scene, g, model, regions=regions).forces(phi, np.array([-2.5, 0.0]))
    assert not np.allclose(other, single, rtol=1e-3)


def test_neck_partition_cuts_at_the_narrowest_section():
    """A liquid column between two spheres with its neck off centre: the pieces meet at the neck."""
    scene = Scene(
        spheres=(Sphere((0, 0, -1.2), 1.0, 30.0), Sphere((0, 0, 1.2), 1.0, 30.0)),
        volume=0.1,
        grid=GridSettings(spacing=0.02),
    )
    h, eps = gridmod.resolve_resolution(scene)
    g = gridmod.build_grid(scene, h, eps, np.array([-0.5, -0.5, -0.4]), np.array([0.5, 0.5, 0.4]))
    pts = g.points()
    z_neck = 0.08
    radius = np.minimum(0.08 + 3.0 * (pts[..., 2] - z_neck) ** 2, 0.3)  # clear of the box sides
    phi = np.tanh((radius - np.hypot(pts[..., 0], pts[..., 1])) / (np.sqrt(2) * eps))
    regions = topology.neck_partition(scene, g, phi, [[0], [1]])
    axis = regions[g.shape[0] // 2, g.shape[1] // 2, :]
    z = g.origin[2] + (np.arange(g.shape[2]) + 0.5) * h
    boundary = z[np.nonzero(np.diff(axis))[0]]
    assert len(boundary) == 1 and axis[0] == 0 and axis[-1] == 1
    assert boundary[0] == pytest.approx(z_neck, abs=2.5 * h)
    cut = topology.cut_at_region_boundaries(g, phi, regions, eps)
    _, volumes, wets, _ = topology.body_regions(scene, g, cut)
    assert len(volumes) == 2 and sorted(map(tuple, wets)) == [(0,), (1,)]


def test_resolution_resolves_each_ring_of_a_cluster():
    """Three spheres on a triangle share the liquid among three rings: the meniscus length is that of
    one ring, sqrt(V / (3 R)); two spheres keep sqrt(V / R)."""
    from phasefield.grid import close_pairs, meniscus_length

    tri = load_scene(
        {
            "spheres": [
                {"center": [0, 1.2702, 0], "radius": 1.0, "contact_angle": 10},
                {"center": [1.1, -0.6351, 0], "radius": 1.0, "contact_angle": 10},
                {"center": [-1.1, -0.6351, 0], "radius": 1.0, "contact_angle": 10},
            ],
            "liquid": {"volume": 0.15},
        }
    )
    assert close_pairs(tri) == 3
    assert meniscus_length(tri) == pytest.approx(np.sqrt(0.05))
    pair = load_scene(_config())
    assert close_pairs(pair) == 1 and meniscus_length(pair) == pytest.approx(np.sqrt(0.05))


def test_components():
    from phasefield.solvers.constraints import components

    assert components(5, [(0, 3), (3, 4)]).tolist() == [0, 1, 2, 0, 0]
    assert components(3, []).tolist() == [0, 1, 2]


def test_sweeps_drop_mirrors_that_swap_spheres():
    """Two equal spheres pulled apart: the mid-plane mirror swaps them and forbids the antisymmetric
    rupture, so a sweep runs without it (keeping the mirrors that map each sphere onto itself), unless
    grid.mirror_swaps: true is asked for, and then it warns."""
    import dataclasses

    from phasefield.builders import two_spheres
    from phasefield.grid import resolve_resolution
    from phasefield.studies.sweep import mirror_warnings, sweep_grid
    from phasefield.symmetry import scene_mirrors

    pull = {"move": [1], "direction": [0, 0, 1], "step": 0.02, "max_displacement": 0.2}

    def base(**grid):
        sc = two_spheres(60.0, 0.05, volume=0.01, sweep=pull, grid={"axisymmetric": False, **grid})
        return dataclasses.replace(sc, grid=sweep_grid(sc, *resolve_resolution(sc)))

    b = base()
    assert scene_mirrors(b).axes == (0, 1) and mirror_warnings(b) == []
    static = two_spheres(60.0, 0.05, volume=0.01, grid={"axisymmetric": False})
    assert scene_mirrors(static).axes == (0, 1, 2)  # a static run keeps it
    forced = base(mirror_swaps=True)
    assert scene_mirrors(forced).axes == (0, 1, 2)
    w = mirror_warnings(forced)
    assert len(w) == 1 and "z = 0" in w[0] and "mirror_swaps" in w[0]


def test_a_short_3d_pull_off_follows_the_exact_force():
    """The default tier's 3-D sweep: a pendular bridge (theta 30, V 0.05) pulled from gap 0.2 to 0.3 on
    the 3-D grid at 10 cells per meniscus (the octant: the mid-plane mirror is kept with
    grid.mirror_swaps, no antisymmetric mode exists at 30 degrees before the fold).  Each state is
    warm-started from the last; its force is within 5% of the exact bridge at its gap (the diffuse error
    at this resolution is -2.6% and -4.1%; theta 60 instead of 30 changes the exact force by 20-31%,
    V 0.04 instead of 0.05 by 11-13%), and the volume is kept to round-off."""
    from phasefield import sweep
    from phasefield.builders import two_spheres

    pull = {"move": [1], "direction": [0, 0, 1], "step": 0.1, "max_displacement": 0.1, "locate_rupture": False}
    grid = {"cells_per_meniscus": 10, "axisymmetric": False, "mirror_swaps": True}
    res = sweep(two_spheres(30.0, 0.2, volume=0.05, grid=grid, sweep=pull))
    assert [s["gaps"]["0-1"] for s in res.steps] == pytest.approx([0.2, 0.3])
    for s in res.steps:
        exact = yl.bridge_fixed_volume(0.05, s["gaps"]["0-1"], 30.0).force
        assert 0.5 * (s["forces"][0][2] - s["forces"][1][2]) == pytest.approx(exact, rel=0.05)
        assert s["volume"] == pytest.approx(0.05, rel=1e-9)
        assert [b["spheres"] for b in s["bodies"]] == [[0, 1]]
    assert res.events == [] and res.rupture_displacement is None


@pytest.mark.slow
def test_every_rupture_of_a_chain_is_located_in_order():
    """Three unit spheres on a line (gaps 0.05, contact angle 40 deg) hold two rings, 0.05 between spheres 0
    and 1 and 0.01 between 1 and 2 (``liquid.initial: rings``), on the 3-D grid at 10 cells per meniscus;
    the outer spheres are pulled away from the middle one (each gap grows by the displacement) to 0.5.  The
    rings are far apart on the middle sphere, so each breaks where a lone ring of its volume does: the small
    one first.  Both ruptures are located by bisection to the tolerance, in order, each with its bracket
    (bridged below, broken above), and each gap within 15% of the exact fold of a ring of its volume
    (:func:`phasefield.exact.young_laplace.rupture_gap`; at this resolution the small ring breaks 12% early,
    the large one 2%).  Without the bisection of the second rupture its uncertainty would be the step's."""
    cfg = {
        "spheres": [{"center": [0.0, 0.0, z], "radius": 1.0, "contact_angle": 40.0} for z in (-2.05, 0.0, 2.05)],
        "liquid": {"volume": 0.06, "initial": "rings", "ring_volumes": [0.05, 0.01]},
        "grid": {"cells_per_meniscus": 10},
        "sweep": {
            "move": [0, 2],
            "direction": "radial",
            "step": 0.1,
            "max_displacement": 0.5,
            "stop_at_rupture": False,
            "rupture_tolerance": 0.025,
        },
    }
    from phasefield.studies.sweep import run_sweep

    res = run_sweep(load_scene(cfg))
    assert [r["events"][0]["spheres"] for r in res.ruptures] == [[1, 2], [0, 1]]
    assert res.rupture_displacement == res.ruptures[0]["displacement"]
    states = {s["displacement"]: s for s in res.steps}
    for rup, ring, volume in zip(res.ruptures, ("1-2", "0-1"), (0.01, 0.05)):
        lo, hi = rup["bracket"]
        assert hi - lo <= 0.025 + 1e-12 and rup["uncertainty"] <= 0.0125 + 1e-12
        pair = tuple(int(s) for s in ring.split("-"))
        bridged = lambda state: pair in {tuple(b["spheres"]) for b in state["bridges"] if b["neck_radius"]}  # noqa: E731
        assert bridged(states[lo]) and not bridged(states[hi])
        exact = yl.rupture_gap(volume, 40.0).gap
        assert rup["gaps"][ring] == pytest.approx(exact, rel=0.15)
    for s in res.steps:
        assert s["volume"] == pytest.approx(0.06, rel=1e-9)
        # the first look past each rupture (stopped there) is relaxed again, never recorded
        assert s["converged"], s["displacement"]

"""The axisymmetric (r, z) solver: its kernels against their numpy twins and against finite
differences of the discrete energy, and its bridges against the exact Young-Laplace solution."""

import dataclasses

import numpy as np
import pytest
from _tiers import sample

from phasefield import axisymmetric as ax
from phasefield import kernels, simulate
from phasefield.builders import two_spheres
from phasefield.errors import ConfigError
from phasefield.exact import young_laplace as yl
from phasefield.exact.unequal import bridge_axisymmetric
from phasefield.kernels import reference as kernels_reference
from phasefield.model import EnergyModel
from phasefield.scene import Gravity, GridSettings, Scene, Sphere


@pytest.fixture(scope="module")
def small():
    canonical = Scene(
        spheres=(Sphere((0.0, 0.0, -1.04), 1.0, 30.0), Sphere((0.0, 0.0, 1.06), 0.9, 70.0)),
        volume=0.05,
        grid=GridSettings(spacing=0.05),
    )
    eps = 0.075
    g = ax.build_grid(canonical, 0.05, eps, 0.6, -0.9, 0.95)
    rng = np.random.default_rng(2)
    r, _ = g.axes()
    phi = np.clip(np.tanh((0.3 - r[:, None]) / 0.1) + 0.1 * rng.standard_normal(g.shape), -1.2, 1.2)
    phi[g.active == 0] = -1.0
    return canonical, g, phi, EnergyModel.for_scene(canonical, eps)


def test_grid_has_inactive_cells(small):
    _, g, _, _ = small
    assert 0 < g.n_active < g.n_cells


@pytest.mark.parametrize("dp", [0.0, -3.0])
def test_energy_gradient_matches_reference(small, dp):
    _, g, phi, m = small
    a, b = np.zeros(g.shape), np.zeros(g.shape)
    args = (phi, g.psi, g.wall, g.active, g.spacing, m.kappa, m.interface_width, dp)
    np.testing.assert_allclose(
        kernels.axisym_energy_gradient(*args, a), kernels_reference.axisym_energy_gradient(*args, b), rtol=1e-11
    )
    np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-15)


def test_volume_psi_weight_and_force_match_reference(small):
    canonical, g, phi, m = small
    a, b = np.zeros(g.shape), np.zeros(g.shape)
    assert kernels.axisym_volume_gradient(phi, g.psi, g.active, g.spacing, a) == pytest.approx(
        kernels_reference.axisym_volume_gradient(phi, g.psi, g.active, g.spacing, b), rel=1e-12
    )
    np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-18)
    args = (phi, g.psi, g.active, g.spacing, m.kappa, m.interface_width, -2.0)
    kernels.axisym_psi_derivative_weight(*args, a)
    kernels_reference.axisym_psi_derivative_weight(*args, b)
    np.testing.assert_allclose(a, b, rtol=1e-11, atol=1e-18)
    for s in canonical.spheres:
        fargs = (phi, g.psi, g.active, a, g.z0, g.spacing, s.center[2], s.radius, s.cos_theta, 1.0, g.wall_width)
        assert kernels.axisym_sphere_force(*fargs) == pytest.approx(
            kernels_reference.axisym_sphere_force(*fargs), rel=1e-10
        )


def test_ring_volumes_are_exact():
    """V_h of phi = 1 in an all-fluid box is the cylinder's volume pi R^2 L, to round-off."""
    shape = (17, 9)
    h = 0.1
    out = np.zeros(shape)
    v = kernels.axisym_volume_gradient(np.ones(shape), np.ones(shape), np.ones(shape, np.uint8), h, out)
    assert v == pytest.approx(np.pi * (17 * h) ** 2 * 9 * h, rel=1e-13)


#: gravity along the axis, its reference point off the middle
AXIAL_GRAVITY = Gravity(acceleration=(0.0, 0.0, -1.0), density=1.5, reference_point=(0.0, 0.0, 0.3))


@pytest.mark.parametrize("gravity", [None, AXIAL_GRAVITY], ids=["no_gravity", "gravity"])
def test_gradient_is_derivative_of_energy(small, gravity):
    _, g, phi, m = small
    m = dataclasses.replace(m, gravity=gravity)
    problem = ax.AxisymmetricProblem(small[0], g, m)
    grad = np.zeros(g.shape)
    problem.energy_gradient(phi, -1.5, grad)
    scratch = np.zeros(g.shape)
    for idx in [(0, 20), (5, 18), (9, 25)]:
        assert g.active[idx]
        d = 1e-6
        p1, p2 = phi.copy(), phi.copy()
        p1[idx] += d
        p2[idx] -= d
        fd = (problem.energy_gradient(p1, -1.5, scratch)[0] - problem.energy_gradient(p2, -1.5, scratch)[0]) / (2 * d)
        assert grad[idx] == pytest.approx(fd, rel=1e-6, abs=1e-12)


@pytest.mark.parametrize("gravity", [None, AXIAL_GRAVITY], ids=["no_gravity", "gravity"])
def test_force_is_minus_derivative_of_energy_in_sphere_position(small, gravity):
    """F_z,s = -d Omega_h / d z_s at fixed phi: rebuild the walls with sphere s moved by +-dz (with
    gravity, the hydrostatic energy at its fixed reference point is part of Omega_h)."""
    canonical, g, phi, m = small
    m = dataclasses.replace(m, gravity=gravity)
    dp = -1.5
    forces = ax.AxisymmetricProblem(canonical, g, m).axial_forces(phi, dp)
    for s in range(2):
        omegas = []
        for dz in (1e-5, -1e-5):
            spheres = list(canonical.spheres)
            c = spheres[s].center
            spheres[s] = dataclasses.replace(spheres[s], center=(0.0, 0.0, c[2] + dz))
            moved = dataclasses.replace(canonical, spheres=tuple(spheres))
            gm = ax.build_grid(moved, g.spacing, g.interface_width, 0.6, -0.9, 0.95)
            gm.active = g.active  # the same unknowns (the margin cut does not move with dz)
            omegas.append(ax.AxisymmetricProblem(moved, gm, m).energy_gradient(phi, dp, np.zeros(g.shape))[0])
        assert forces[s] == pytest.approx(-(omegas[0] - omegas[1]) / 2e-5, rel=2e-4)


def test_lattice_table_is_measured():
    for cpw, value in ax.TABLE.items():
        # to the calibration's own convergence (the sums' order depends on the thread count)
        assert ax.drop_surface_tension(cpw) == pytest.approx(value, rel=1e-7)


class _PythonLoopProblem(ax.AxisymmetricProblem):
    """The (r, z) problem without its compiled iteration: relax_lbfgs runs its Python loop."""

    lbfgs_iterations = None


@pytest.mark.parametrize("fixed", ["volume", "pressure"])
def test_compiled_iteration_is_the_python_loop(fixed):
    """kernels.axisym_lbfgs_iterations runs the iteration of lbfgs.relax_lbfgs: from the same start, the
    same steps (objectives to round-off over 60 iterations) and the same end state, at fixed volume and
    at fixed pressure; and a relaxation to convergence gives the same force and pressure."""
    from phasefield.solvers import lbfgs

    kw = {"volume": 0.05} if fixed == "volume" else {"pressure": -2.0}
    scene = two_spheres(40.0, 0.08, grid={"cells_per_meniscus": 10, "axisymmetric": True}, **kw)
    canonical = ax.coaxial_frame(scene).canonical(scene)
    h, eps = ax.gridmod.resolve_resolution(scene)
    model = EnergyModel.for_scene(canonical, eps, kappa_scale=1.0 / ax.lattice_surface_tension(eps / h))
    reach = ax.initial_reach(canonical)
    g = ax.build_grid(canonical, h, eps, *ax.initial_box(canonical, h, eps, reach))
    phi0 = ax.initial_field(canonical, g, reach)
    target = dict(volume_target=scene.volume, pressure=scene.pressure)
    # a fixed number of iterations, checked every 20 (each block of the compiled loop ends at a check)
    steps = dataclasses.replace(
        scene.solver, energy_tol=0.0, pressure_tol=0.0, force_tol=0.0, max_iterations=60, check_every=20
    )
    runs = [
        lbfgs.relax_lbfgs(P(canonical, g, model), phi0, steps, **target)
        for P in (ax.AxisymmetricProblem, _PythonLoopProblem)
    ]
    fused, plain = runs
    assert fused.iterations == plain.iterations == 60
    np.testing.assert_allclose(fused.objectives, plain.objectives, rtol=1e-9)
    np.testing.assert_allclose(fused.phi, plain.phi, atol=1e-6)
    assert fused.evaluations == plain.evaluations
    assert fused.energy_monotone and plain.energy_monotone
    if fixed == "volume":
        assert fused.volume == pytest.approx(0.05, rel=1e-12)
    ends = [
        lbfgs.relax_lbfgs(P(canonical, g, model), phi0, scene.solver, **target)
        for P in (ax.AxisymmetricProblem, _PythonLoopProblem)
    ]
    assert all(e.converged for e in ends)
    np.testing.assert_allclose(ends[0].forces, ends[1].forces, rtol=1e-4, atol=1e-8)
    assert ends[0].laplace_pressure == pytest.approx(ends[1].laplace_pressure, rel=1e-4)


# -- physics against the exact bridge ----------------------------------------


def _axial(res):
    return 0.5 * (res.axial_forces[0] - res.axial_forces[1])


EQUAL_CASES = [(0.0, 0.01, 0.0), (30.0, 0.1, 0.1), (60.0, 0.1, 0.0)]


@pytest.mark.parametrize("theta, volume, gap", EQUAL_CASES)
def test_fixed_volume_bridge_matches_exact(theta, volume, gap):
    """At 14 cells per meniscus length (interface width 1.5 cells): force within 1.5%, pressure
    within 2% (of max(|dp|, sigma/R)), neck radius within 1%, volume held to 1e-10."""
    ex = yl.bridge_fixed_volume(volume, gap, theta)
    res = ax.relax_coaxial(two_spheres(theta, gap, volume=volume, grid={"cells_per_meniscus": 14}))
    assert res.converged and not res.warnings
    assert _axial(res) == pytest.approx(ex.force, rel=0.015)
    assert abs(res.laplace_pressure - ex.laplace_pressure) < 0.02 * max(abs(ex.laplace_pressure), 1.0)
    assert res.neck_radii[(0, 1)] == pytest.approx(ex.neck_radius, rel=0.01)
    assert res.volume == pytest.approx(volume, rel=1e-10)
    # Newton's third law holds to the solver tolerance
    assert abs(res.axial_forces.sum()) < 1e-4 * abs(ex.force)


def test_force_error_is_first_order_in_resolution():
    """Halving the spacing (and the interface width with it) divides the force error by 2 to 4:
    an observed order between 1 and 2 (about 1.5 here; docs in docs/performance.md, "What accuracy costs")."""
    ex = yl.bridge_fixed_volume(0.01, 0.1, 30.0)
    errs = [
        abs(
            _axial(ax.relax_coaxial(two_spheres(30.0, 0.1, volume=0.01, grid={"cells_per_meniscus": n}))) / ex.force - 1
        )
        for n in (12, 24)
    ]
    assert 0.25 < errs[1] / errs[0] < 0.5


def test_unequal_spheres_and_angles_match_exact():
    ex = bridge_axisymmetric(0.05, 0.05, 20.0, 50.0, radius0=1.0, radius1=2.0)
    sc = Scene(
        spheres=(Sphere((0.0, 0.0, -1.0), 1.0, 20.0), Sphere((0.0, 0.0, 2.05), 2.0, 50.0)),
        volume=0.05,
        grid=GridSettings(cells_per_meniscus=16),
    )
    res = ax.relax_coaxial(sc)
    assert res.converged
    assert _axial(res) == pytest.approx(ex.force, rel=0.015)
    assert abs(res.laplace_pressure - ex.laplace_pressure) < 0.02 * max(abs(ex.laplace_pressure), 1.0)


def test_fixed_pressure_bridge_matches_exact():
    ex = yl.bridge_fixed_pressure(-2.0, 0.05, 20.0)
    res = ax.relax_coaxial(two_spheres(20.0, 0.05, pressure=-2.0, grid={"cells_per_meniscus": 16}))
    assert res.converged
    assert _axial(res) == pytest.approx(ex.force, rel=0.015)
    assert res.volume == pytest.approx(ex.volume, rel=0.03)


def test_placement_does_not_matter():
    """The scene along a tilted axis, shifted off the origin: the same axial force, along that axis."""
    base = ax.relax_coaxial(two_spheres(30.0, 0.1, volume=0.05, grid={"cells_per_meniscus": 14}))
    u = np.array([1.0, 2.0, -0.5]) / np.linalg.norm([1.0, 2.0, -0.5])
    tilted = ax.relax_coaxial(
        two_spheres(30.0, 0.1, volume=0.05, axis=u, center=(0.3, -1.1, 2.0), grid={"cells_per_meniscus": 14})
    )
    assert _axial(tilted) == pytest.approx(_axial(base), rel=1e-9)
    np.testing.assert_allclose(tilted.forces[1], tilted.axial_forces[1] * u, atol=1e-12)


def test_simulate_axisymmetric_agrees_with_3d():
    """The same bridge on the 3-D grid and on the (r, z) grid, both through simulate(): two
    discretisations of one energy agree within 1% in force and 2% in pressure; the (r, z) result
    keeps the volume exactly and reports its shape measures from the revolved field."""
    kw = dict(volume=0.05, grid={"cells_per_meniscus": 14})
    r3 = simulate(two_spheres(40.0, 0.05, **kw))
    r2 = simulate(two_spheres(40.0, 0.05, volume=0.05, grid={"cells_per_meniscus": 14, "axisymmetric": True}))
    assert r2.converged and r2.status == 0
    assert r2.settings["geometry"] == "axisymmetric"
    f3 = r3.spheres[0]["force"][2]
    assert r2.spheres[0]["force"][2] == pytest.approx(f3, rel=0.01)
    assert r2.laplace_pressure == pytest.approx(r3.laplace_pressure, rel=0.02)
    assert r2.volume == pytest.approx(0.05, rel=1e-10)
    assert r2.clusters[0]["volume"] == pytest.approx(0.05, rel=1e-6)
    assert r2.clusters[0]["morphology"] == "pendular ring"
    assert r2.spheres[0]["contact_angle_mean"] == pytest.approx(40.0, abs=2.0)
    assert r2.bridges[0]["neck_radius"] == pytest.approx(r3.bridges[0]["neck_radius"], rel=0.01)


@pytest.mark.parametrize(
    "cfg, field, reason",
    [
        (
            {
                "spheres": [
                    {"center": [0, 0, 0], "radius": 1, "contact_angle": 20},
                    {"center": [2.1, 0, 0], "radius": 1, "contact_angle": 20},
                    {"center": [1, 1.9, 0], "radius": 1, "contact_angle": 20},
                ]
            },
            "grid.axisymmetric",
            "one line",
        ),
        ({"solver": {"method": "cahn-hilliard"}}, "grid.axisymmetric", "lbfgs"),
        (
            {"sweep": {"move": [1], "direction": [1, 0, 1], "step": 0.05, "max_displacement": 0.2}},
            "sweep.direction",
            "along their common axis",
        ),
        (
            {
                "sweep": {
                    "move": [1],
                    "direction": [0, 0, 1],
                    "step": 0.05,
                    "max_displacement": 0.2,
                    "stop_at_rupture": False,
                }
            },
            "sweep.stop_at_rupture",
            "one volume per piece",
        ),
        (
            {
                "grid": {"axisymmetric": False},
                "sweep": {
                    "move": [1],
                    "direction": [0, 0, 1],
                    "step": 0.05,
                    "max_displacement": 0.2,
                    "extrapolate_rupture": True,
                },
            },
            "sweep.extrapolate_rupture",
            "two spheres on the",
        ),
        (
            {
                "sweep": {
                    "move": [1],
                    "direction": [0, 0, 1],
                    "step": 0.05,
                    "max_displacement": 0.2,
                    "extrapolate_rupture": True,
                    "locate_rupture": False,
                }
            },
            "sweep.extrapolate_rupture",
            "locate_rupture: true",
        ),
        (
            {
                "sweep": {
                    "move": [1],
                    "direction": [0, 0, 1],
                    "step": 0.05,
                    "max_displacement": 0.2,
                    "extrapolate_rupture": "yes",
                }
            },
            "sweep.extrapolate_rupture",
            "true or false",
        ),
    ],
)
def test_axisymmetric_config_errors(cfg, field, reason):
    from phasefield.io.config import load_scene

    raw = {
        "spheres": [
            {"center": [0, 0, -1.05], "radius": 1, "contact_angle": 20},
            {"center": [0, 0, 1.05], "radius": 1, "contact_angle": 20},
        ],
        "liquid": {"volume": 0.05},
        "grid": {"axisymmetric": True},
    }
    raw.update(cfg)
    with pytest.raises(ConfigError, match=reason) as info:
        load_scene(raw)
    assert info.value.field == field


_PAIR = [
    {"center": [0, 0, -1.05], "radius": 1, "contact_angle": 20},
    {"center": [0, 0, 1.05], "radius": 1, "contact_angle": 20},
]
_TRIANGLE = [
    {"center": [0, 0, 0], "radius": 1, "contact_angle": 20},
    {"center": [2.1, 0, 0], "radius": 1, "contact_angle": 20},
    {"center": [1, 1.9, 0], "radius": 1, "contact_angle": 20},
]
_OFF_AXIS = {"move": [1], "direction": [1, 0, 1], "step": 0.05, "max_displacement": 0.2}


@pytest.mark.parametrize(
    "extra, used",
    [
        ({"accuracy": "fast"}, True),  # the knob's default: auto
        ({"accuracy": "fast", "grid": {"axisymmetric": False}}, False),  # an explicit false is kept
        ({"grid": {"axisymmetric": "auto"}}, True),
        ({}, True),  # auto is every scene's default
        ({"accuracy": "fast", "spheres": _TRIANGLE}, False),  # not coaxial
        ({"accuracy": "fast", "solver": {"method": "cahn-hilliard"}}, False),  # (r, z) runs L-BFGS only
        ({"grid": {"axisymmetric": "auto"}, "sweep": _OFF_AXIS}, False),  # a sweep off the axis
        ({"grid": {"axisymmetric": "auto"}, "spheres": _PAIR[:1]}, False),  # one sphere has no axis
    ],
)
def test_axisymmetric_auto_takes_the_rz_grid_where_the_scene_allows_it(extra, used):
    """grid.axisymmetric: auto (the default) resolves at load time to
    the (r, z) grid exactly where an explicit true would load, else to the 3-D grid."""
    from phasefield.io.config import load_scene

    raw = {"spheres": _PAIR, "liquid": {"volume": 0.05}, **extra}
    assert load_scene(raw).grid.axisymmetric is used


def test_axisymmetric_takes_only_a_boolean_or_auto():
    from phasefield.io.config import load_scene

    with pytest.raises(ConfigError, match="expected true, false or 'auto', got") as info:
        load_scene({"spheres": _PAIR, "liquid": {"volume": 0.05}, "grid": {"axisymmetric": "yes"}})
    assert info.value.field == "grid.axisymmetric"


def test_axisymmetric_sweeps_that_keep_the_axis_load():
    from phasefield.io.config import load_scene

    base = {
        "spheres": [
            {"center": [0, 0, -1.05], "radius": 1, "contact_angle": 20},
            {"center": [0, 0, 1.05], "radius": 1, "contact_angle": 20},
        ],
        "grid": {"axisymmetric": True},
    }
    for liquid, sweep in (
        ({"volume": 0.05}, {"move": [0, 1], "direction": "radial", "step": 0.05, "max_displacement": 0.2}),
        (
            {"pressure": -1.0},
            {"move": [1], "direction": [0, 0, -2], "step": 0.05, "max_displacement": 0.2, "stop_at_rupture": False},
        ),
    ):
        sc = load_scene({**base, "liquid": liquid, "sweep": sweep})
        assert sc.grid.axisymmetric and sc.sweep.move == tuple(sweep["move"])


@pytest.mark.slow
def test_a_step_of_many_interface_widths_keeps_the_volume():
    """A bridge carried by a step of 13 interface widths (60 deg, V 0.01, gap 0.05 -> 0.10, 80 cells per
    meniscus at 3 cells per width) holds 45% too much liquid, more than the Newton retraction can take out
    (its first line search failed, leaving that state); the interfaces moved along their normals give the
    volume back, and the warm start relaxes to the equilibrium a cold start finds at the new gap."""
    from phasefield.solvers.constraints import offset_to_volume

    grid = {"cells_per_meniscus": 80, "cells_per_width": 3.0, "axisymmetric": True}
    before = simulate(two_spheres(60.0, 0.05, volume=0.01, grid=grid))
    moved = two_spheres(60.0, 0.10, volume=0.01, grid=grid)
    shift = np.array([[0.0, 0.0, -0.025], [0.0, 0.0, 0.025]])
    warm = simulate(moved, warm_start=(before.state, shift))
    cold = simulate(moved)
    assert warm.converged and warm.volume == pytest.approx(0.01, rel=1e-10)
    assert warm.spheres[1]["force"][2] == pytest.approx(cold.spheres[1]["force"][2], rel=1e-3)
    assert warm.laplace_pressure == pytest.approx(cold.laplace_pressure, rel=1e-3)
    exact = yl.bridge_fixed_volume(0.01, 0.10, 60.0)
    assert -warm.spheres[1]["force"][2] == pytest.approx(exact.force, rel=0.005)
    # the offset itself: phi <- tanh(artanh(phi) + c) meets the volume to round-off, and c = 0 keeps it
    g = warm.state.coaxial.grid
    problem = ax.AxisymmetricProblem(warm.state.coaxial.canonical, g, warm.state.coaxial.model)
    work = np.empty(g.shape)
    phi = np.array(warm.state.coaxial.phi)
    c = offset_to_volume(lambda f: problem.volume_gradient(f, work), phi, 0.008, g.active)
    assert c < 0 and problem.volume_gradient(phi, work) == pytest.approx(0.008, rel=1e-12)
    assert np.all(phi[g.active == 0] == -1.0)


def test_carry_moves_the_liquid_with_the_spheres():
    """carry: phi'(r, z) = phi(r, z - d(z)): on each sphere's span the field moves with that sphere; the
    gap is stretched linearly; the tilt moves the mid-gap by tilt * (d_b - d_a) and nothing else."""
    sc = two_spheres(30.0, 0.1, volume=0.05, grid={"cells_per_meniscus": 10})
    res = ax.relax_coaxial(sc)
    lower, upper = res.canonical.spheres
    moved = dataclasses.replace(
        res.canonical, spheres=(lower, dataclasses.replace(upper, center=(0.0, 0.0, upper.center[2] + 0.1)))
    )
    h = res.grid.spacing
    for tilt in (0.0, 0.5):
        c = ax.carry(res, moved, tilt=tilt)
        assert c.grid.z0 == pytest.approx(res.grid.z0)
        assert c.grid.shape[1] == int(np.ceil(res.grid.shape[1] + 0.1 / h - 1e-9))
        r, z = c.grid.axes()
        below = z < lower.center[2] + 1.0
        above = z > upper.center[2] + 0.1 - 1.0
        np.testing.assert_allclose(c.phi[:, below], ax.sample(res.grid, res.phi, r[:, None], z[None, below]))
        np.testing.assert_allclose(c.phi[:, above], ax.sample(res.grid, res.phi, r[:, None], z[None, above] - 0.1))
    # mid-gap (new z = 1 + 0.1) comes from old z = 1.05 - 0.05 (stretch) - 0.05 (tilt 0.5 * 0.1)
    mid = ax.carry(res, moved, tilt=0.5)
    k = np.argmin(np.abs(mid.grid.axes()[1] - (lower.center[2] + 1.0 + 0.1)))
    zk = mid.grid.axes()[1][k]
    t = (zk - (lower.center[2] + 1.0)) / 0.2
    expect = ax.sample(
        res.grid, res.phi, mid.grid.axes()[0], np.full(res.grid.shape[0], zk - 0.1 * t - 0.05 * np.sin(np.pi * t))
    )
    np.testing.assert_allclose(mid.phi[:, k], expect)


# -- pull-off on the (r, z) grid ------------------------------------------------


@pytest.mark.parametrize("theta, volume", sample([(30.0, 0.01), (0.0, 0.05)], 2))
def test_pull_off_ruptures_at_the_fold(theta, volume):
    """Where the symmetric bridge stays stable up to its fold, the pull-off breaks there: rupture
    gap within 3% of the exact fold at 14 cells per meniscus, located to step / 64."""
    from phasefield.studies.pull_off import pull_off

    fold = yl.rupture_gap(volume, theta).gap
    res = pull_off(
        two_spheres(theta, 0.05, volume=volume, grid={"cells_per_meniscus": 14}), step=0.02, max_displacement=1.0
    )
    assert res.rupture_gap == pytest.approx(fold, rel=0.03)
    lo, hi = res.rupture_bracket
    assert lo < res.rupture_gap < hi and hi - lo <= 0.02 / 64 + 1e-12
    bridged = [s for s in res.steps if s["bridged"]]
    assert all(s["converged"] for s in bridged)
    # the force-gap curve of the bridged states follows the exact one up to 90% of the fold (3.5%, the
    # tolerance of the 3-D tests at this resolution)
    for s in bridged:
        if s["gap"] < 0.9 * fold and s["kind"] == "step":
            assert s["force"] == pytest.approx(yl.bridge_fixed_volume(volume, s["gap"], theta).force, rel=0.035)


@pytest.mark.slow
def test_pull_off_at_60_degrees_breaks_at_the_antisymmetric_onset():
    """theta 60, V 0.01: the pulled bridge breaks where the symmetric bridge loses stability to the
    antisymmetric mode (exact onset 0.3134), not at the fold (0.3593): within 3% of the onset, by the
    change of topology alone (the stability test is off)."""
    from phasefield.exact.unequal import antisymmetric_onset
    from phasefield.studies.pull_off import pull_off

    onset = antisymmetric_onset(0.01, 60.0)
    res = pull_off(
        two_spheres(60.0, 0.05, volume=0.01, grid={"cells_per_meniscus": 14}),
        step=0.02,
        max_displacement=1.0,
        stability=False,
    )
    assert res.rupture_gap == pytest.approx(onset, rel=0.03)
    assert res.rupture_gap < 0.95 * yl.rupture_gap(0.01, 60.0).gap


@pytest.mark.slow
@pytest.mark.parametrize("tilt, near_onset", sample([(0.25, True), (0.0, False), (1.0, True)], 3))
def test_the_tilt_of_the_carry_lets_the_pull_off_leave_the_saddle(tilt, near_onset):
    """Without the stability test, only a change of topology ends the bridge.  Carried symmetrically
    (tilt 0) the bridge then stays on its symmetric branch well past the onset (a saddle there) until
    round-off and the grid's asymmetry seed the mode; with a tilt between a quarter and a whole step it
    breaks within 2% of the onset: the rupture found does not hinge on the tilt's size."""
    from phasefield.exact.unequal import antisymmetric_onset
    from phasefield.studies import pull_off as coaxial_sweep

    res = coaxial_sweep.pull_off(
        two_spheres(60.0, 0.05, volume=0.01, grid={"cells_per_meniscus": 14}),
        step=0.02,
        max_displacement=1.0,
        tilt=tilt,
        stability=False,
    )
    onset, fold = antisymmetric_onset(0.01, 60.0), yl.rupture_gap(0.01, 60.0).gap
    if near_onset:
        assert res.rupture_gap == pytest.approx(onset, rel=0.02)
    else:
        assert 1.03 * onset < res.rupture_gap < 1.01 * fold


@pytest.mark.slow
@pytest.mark.parametrize("tilt", sample([0.5, 0.0], 2))
def test_the_stability_test_finds_the_onset_whatever_the_tilt(tilt):
    """With the stability test (the default) the pull-off ends where the lowest eigenvalue of the
    constrained Hessian turns negative: within 1% of the exact onset at 14 cells per meniscus, with or
    without the tilt that lets a relaxation leave the saddle.  The eigenvalue falls along the pull and
    is negative at the first state past the bracket."""
    from phasefield.exact.unequal import antisymmetric_onset
    from phasefield.studies import pull_off as coaxial_sweep

    res = coaxial_sweep.pull_off(
        two_spheres(60.0, 0.05, volume=0.01, grid={"cells_per_meniscus": 14}),
        step=0.02,
        max_displacement=1.0,
        tilt=tilt,
    )
    onset = antisymmetric_onset(0.01, 60.0)
    assert res.rupture_gap == pytest.approx(onset, rel=0.01)
    tested = sorted((s["gap"], s["lowest_eigenvalue"]) for s in res.steps if s["lowest_eigenvalue"] is not None)
    assert any(lam < 0 for _, lam in tested) and any(lam > 0 for _, lam in tested)
    lo, hi = res.rupture_bracket
    assert all(lam > 0 for g, lam in tested if g <= lo) and all(lam < 0 for g, lam in tested if g >= hi)
    assert lo < res.rupture_gap < hi and hi - lo <= 0.02 / 64 + 1e-12
    # the secant of the eigenvalue closes the bracket in two or three states, not the six of a bisection
    refined = [s["kind"] for s in res.steps if s["kind"] != "step"]
    assert 2 <= len(refined) <= 3 and refined[0] == "refinement"


def testeigenvalue_root_is_the_secant_zero_inside_the_bracket():
    """The predicted onset: the zero of the secant through the two last stable states at or below the
    bracket; unstable states (negative eigenvalues) do not enter; None when the zero falls outside the
    bracket or there are not two stable states."""
    from phasefield.studies.rupture import eigenvalue_root

    line = {x: 2.0 * (0.3 - x) for x in (0.20, 0.26, 0.28)}
    assert eigenvalue_root(line, 0.28, 0.32) == pytest.approx(0.3, abs=1e-12)
    assert eigenvalue_root({**line, 0.32: -5.0}, 0.28, 0.32) == pytest.approx(0.3, abs=1e-12)
    assert eigenvalue_root({0.28: 0.04, 0.26: 0.05}, 0.28, 0.30) is None  # zero at 0.36: past hi
    assert eigenvalue_root({0.28: 0.04, 0.31: -0.02}, 0.28, 0.31) is None  # one stable state only
    assert eigenvalue_root({}, 0.28, 0.30) is None


@pytest.mark.slow  # a second or more: the default tier keeps to its budget
def test_lowest_eigenvalue_is_that_of_the_dense_constrained_hessian():
    """Both stability tests against LAPACK on the dense constrained Hessian of the same (r, z) bridge
    (built column by column from central differences of the exact gradient, in the solver's metric,
    the normal of the volume constraint shifted out of the way), for a stable bridge (positive) and for
    the symmetric saddle past the onset (negative): the Lanczos estimate on the differences equal within
    its residual bound (or 0.1%); the analytic sparse Hessian equal to the differences to 1e-6 away from
    the kink of the wall term at |phi| = 1, and its shift-invert eigenvalue (what a run reports) within
    0.1%."""
    from phasefield.solvers import stability

    for cells_per_meniscus, gap, sign in ((5, 0.2, 1.0), (8, 0.34, -1.0)):
        scene = two_spheres(
            60.0, gap, volume=0.01, grid={"cells_per_meniscus": cells_per_meniscus, "axisymmetric": True}
        )
        res = ax.relax_coaxial(scene)
        p = ax.AxisymmetricProblem(res.canonical, res.grid, res.model, res.frame)
        act = res.grid.active.astype(bool)
        dm = (1.0 / np.sqrt(p.diagonal_scale()))[act]
        nv = np.zeros(res.phi.shape)
        p.volume_gradient(res.phi, nv)
        n_hat = dm * nv[act]
        n_hat /= np.linalg.norm(n_hat)
        cells = int(act.sum())
        dense = np.empty((cells, cells))
        gp, gm, trial = np.zeros(res.phi.shape), np.zeros(res.phi.shape), res.phi.copy()
        step = 1e-6  # in phi: column i of D^-1/2 H D^-1/2 is dm * (H e_i) * dm[i]
        for i in range(cells):
            col = np.zeros(cells)
            col[i] = step
            trial[act] = res.phi[act] + col
            p.energy_gradient(trial, res.laplace_pressure, gp)
            trial[act] = res.phi[act] - col
            p.energy_gradient(trial, res.laplace_pressure, gm)
            dense[:, i] = dm * (gp[act] - gm[act]) / (2 * step) * dm[i]
        proj = np.eye(cells) - np.outer(n_hat, n_hat)
        tangent = proj @ (0.5 * (dense + dense.T)) @ proj + 10.0 * np.outer(n_hat, n_hat)
        exact = np.linalg.eigvalsh(tangent)[0]
        st = stability.lowest_eigenvalue(p, res.phi, res.laplace_pressure, tol=1e-7, max_steps=cells)
        assert np.sign(exact) == sign and st.stable == (sign > 0)
        # a Ritz value bounds the lowest eigenvalue from above, up to the clipped wall term's kink, whose
        # one-sided curvatures the two central differences average differently (stability.FD_STEP)
        assert st.lowest >= exact - 1e-3 * abs(exact)
        assert st.lowest == pytest.approx(exact, abs=max(st.residual, 1e-3 * abs(exact)))
        smooth = np.abs(res.phi[act]) < 0.99
        analytic = dm[:, None] * p.hessian(res.phi, res.laplace_pressure).toarray() * dm[None, :]
        diff = (analytic - dense)[np.ix_(smooth, smooth)]
        assert np.max(np.abs(diff)) <= 1e-6 * np.max(np.abs(dense))
        sparse = ax.stability(res, constrained=True)
        assert sparse.stable == (sign > 0) and sparse.residual < 1e-8
        assert sparse.lowest == pytest.approx(exact, rel=1e-3)


@pytest.mark.slow
@pytest.mark.parametrize("theta, volume, governed", sample([(60.0, 0.01, "instability"), (30.0, 0.01, "fold")], 2))
def test_extrapolated_rupture(theta, volume, governed):
    """Pull-offs at 8 and 14 cells per meniscus.  Where the fold governs, the diffuse rupture gap
    converges as h^2 and Richardson's extrapolation takes it from -2.1% to within 0.5% of the exact fold,
    inside its estimate; where the instability governs, the onset of the stability test is reported
    unextrapolated, within 1% of the exact onset and inside the two-grid difference."""
    from phasefield.exact.unequal import antisymmetric_onset
    from phasefield.studies.pull_off import extrapolated_rupture

    res = extrapolated_rupture(
        two_spheres(theta, 0.05, volume=volume, grid={"cells_per_meniscus": 14}), step=0.02, max_displacement=1.0
    )
    assert res.governed_by == governed and res.extrapolated == (governed == "fold")
    if governed == "fold":
        exact = yl.rupture_gap(volume, theta).gap
        assert res.rupture_gap == pytest.approx(exact, rel=0.005)
        assert abs(res.rupture_gap - exact) < abs(res.fine.rupture_gap - exact)
    else:
        exact = antisymmetric_onset(volume, theta)
        assert res.rupture_gap == res.fine.rupture_gap == pytest.approx(exact, rel=0.01)
    assert abs(res.rupture_gap - exact) <= res.error_estimate


@pytest.mark.slow
def test_sweep_on_the_axisymmetric_grid():
    """A scene's sweep: block with grid.axisymmetric: the same pull-off through run_sweep (warm starts
    carried on the (r, z) grid): the rupture within 1% of the exact onset, where the bridge turns
    unstable (the first event; the bridge is lost a step later), located by the secant refinement, the
    volume held, the force on the bridged steps within 3.5% of the exact fixed-volume bridge."""
    from phasefield import sweep as run_sweep
    from phasefield.exact.unequal import antisymmetric_onset
    from phasefield.io.config import load_scene

    sc = load_scene(
        {
            "spheres": [
                {"center": [0, 0, -1.025], "radius": 1, "contact_angle": 60},
                {"center": [0, 0, 1.025], "radius": 1, "contact_angle": 60},
            ],
            "liquid": {"volume": 0.01},
            "grid": {"axisymmetric": True, "cells_per_meniscus": 14},
            "sweep": {"move": [1], "direction": [0, 0, 1], "step": 0.02, "max_displacement": 0.4},
        }
    )
    out = run_sweep(sc)
    onset = antisymmetric_onset(0.01, 60.0)
    assert out.rupture_gaps["0-1"] == pytest.approx(onset, rel=0.01)
    assert [(e["type"], e["what"]) for e in out.events] == [("rupture", "bridge unstable"), ("rupture", "bridge lost")]
    assert out.events[0]["lowest_eigenvalue"] < 0
    assert all(s["lowest_eigenvalue"] > 0 for s in out.steps if s["gaps"]["0-1"] < 0.95 * onset)
    # the bracket is refined at the secant zero of the lowest eigenvalue: two or three trials, not six
    trials = [s["kind"] for s in out.steps if s["kind"] in ("refinement", "bisection")]
    assert trials and trials[0] == "refinement" and len(trials) <= 3
    assert out.rupture_uncertainty <= 0.02 / 64 + 1e-12
    for s in out.steps:
        assert s["volume"] == pytest.approx(0.01, rel=1e-8)
        gap = s["gaps"]["0-1"]
        if s["kind"] != "bisection" and gap < 0.9 * onset:
            exact = yl.bridge_fixed_volume(0.01, gap, 60.0).force
            assert -s["forces"][1][2] == pytest.approx(exact, rel=0.035)
            assert s["forces"][0][2] == pytest.approx(exact, rel=0.035)
    assert out.settings["grid"]["geometry"] == "axisymmetric"


@pytest.mark.slow
def test_a_scene_sweep_extrapolates_its_rupture():
    """sweep.extrapolate_rupture: the scene's sweep runs again at 14/8 of its spacing; at theta 30,
    V 0.01 a change of topology ends both (the fold governs), and the rupture gap extrapolated with
    order 2 is within 0.5% of the exact fold and inside its estimate, where the 14-cell sweep alone is
    2% short.  The summary reports it."""
    from phasefield import sweep as run_sweep
    from phasefield.cli import format_sweep_summary
    from phasefield.io.config import load_scene

    sc = load_scene(
        {
            "spheres": [
                {"center": [0, 0, -1.025], "radius": 1, "contact_angle": 30},
                {"center": [0, 0, 1.025], "radius": 1, "contact_angle": 30},
            ],
            "liquid": {"volume": 0.01},
            "grid": {"axisymmetric": True, "cells_per_meniscus": 14},
            "sweep": {
                "move": [1],
                "direction": [0, 0, 1],
                "step": 0.02,
                "max_displacement": 0.4,
                "extrapolate_rupture": True,
            },
        }
    )
    out = run_sweep(sc)
    fold = yl.rupture_gap(0.01, 30.0).gap
    ex = out.rupture_extrapolation
    assert ex["extrapolated"] and ex["governed_by"] == "fold"
    assert ex["fine_ended_by"] == ex["coarse_ended_by"] == "topology"
    assert ex["fine_gap"] == pytest.approx(out.rupture_gaps["0-1"]) and ex["fine_gap"] < 0.985 * fold
    assert ex["coarse_gap"] < ex["fine_gap"]
    assert ex["rupture_gap"] == pytest.approx(fold, rel=0.005)
    assert abs(ex["rupture_gap"] - fold) <= ex["error_estimate"]
    assert "extrapolated to zero interface width" in format_sweep_summary(out.to_dict())


def test_symmetric_bridge_breaks_asymmetrically_before_its_fold():
    """theta 60, V 0.01: the mirror-symmetric bridge exists up to the fold (gap 0.359), but from
    gap ~0.32 on it is a saddle: a small antisymmetric shift of its liquid breaks it, while at 0.30
    the same shift relaxes back.  (The 3-D grid with its mid-plane mirror cannot see this mode.)"""
    from phasefield.studies.pull_off import is_bridged

    out = {}
    for gap in (0.30, 0.33):
        sc = two_spheres(60.0, gap, volume=0.01, grid={"cells_per_meniscus": 14})
        sym = ax.relax_coaxial(sc, max_step=0.05)
        r, z = sym.grid.axes()
        shift = 0.05 * np.tanh((z - (1.0 + gap / 2)) / 0.05)[None, :] * np.exp(-((r[:, None] / 0.15) ** 2))
        pert = ax.relax_coaxial(sc, initial=ax.CarriedField(grid=sym.grid, phi=sym.phi + shift), max_step=0.05)
        out[gap] = (is_bridged(sym), is_bridged(pert))
    assert out[0.30] == (True, True)
    assert out[0.33] == (True, False)


def test_a_single_run_reports_its_stability(monkeypatch):
    """result.stability of an (r, z) run: a stable bridge far from its rupture is a minimum (and the
    summary says so); on a grid above the size limit the test is skipped and says why."""
    from phasefield import equilibrium as simulate_module
    from phasefield.cli import format_summary

    scene = two_spheres(30.0, 0.1, volume=0.1, grid={"cells_per_meniscus": 10, "axisymmetric": True})
    r = simulate_module.relax_scene(scene)
    assert r.stability["stable"] is True and r.stability["lowest_eigenvalue"] > 0
    assert r.stability["constraint"] == "volume"
    assert "stability:         a minimum" in format_summary(r.to_dict(), scene)
    monkeypatch.setattr(ax, "STABILITY_MAX_CELLS", 100)
    r = simulate_module.relax_scene(scene)
    assert r.stability["stable"] is None and "more than the 100" in r.stability["skipped"]
    assert not r.warnings

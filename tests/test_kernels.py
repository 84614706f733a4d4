"""The compiled stencils agree with their plain-numpy twins, and the gradient
and force are the derivatives of the discrete energy (finite differences)."""

import dataclasses

import numpy as np
import pytest

from phasefield import kernels
from phasefield.discrete import DiscreteProblem
from phasefield.grid import build_grid
from phasefield.kernels import reference as kernels_reference
from phasefield.model import EnergyModel
from phasefield.scene import Gravity, GridSettings, Scene, Sphere

#: a tilted gravity (every axis has a component), its reference point off the origin
GRAVITY = Gravity(acceleration=(0.3, -0.2, -1.0), density=2.0, reference_point=(0.1, 0.0, -0.2))


@pytest.fixture(scope="module")
def small():
    scene = Scene(
        spheres=(Sphere((0.013, -0.021, -1.04), 1.0, 30.0), Sphere((0.0, 0.017, 1.06), 0.9, 70.0)),
        volume=0.05,
        grid=GridSettings(spacing=0.05),
    )
    eps = 0.075
    g = build_grid(scene, 0.05, eps, np.array([-0.5, -0.45, -0.9]), np.array([0.45, 0.5, 0.95]))
    rng = np.random.default_rng(1)
    phi = np.clip(
        np.tanh((0.3 - np.linalg.norm(g.points()[..., :2], axis=-1)) / 0.1) + 0.1 * rng.standard_normal(g.shape),
        -1.2,
        1.2,
    )
    phi[g.active == 0] = -1.0
    model = EnergyModel.for_scene(scene, eps)
    return scene, g, phi, model


def test_grid_has_inactive_cells(small):
    _, g, _, _ = small
    assert 0 < g.n_active < g.n_cells


@pytest.mark.parametrize("dp", [0.0, -3.0])
def test_energy_gradient_matches_reference(small, dp):
    _, g, phi, m = small
    a, b = np.zeros(g.shape), np.zeros(g.shape)
    ea = kernels.energy_gradient(phi, g.psi, g.wall, g.active, g.spacing, m.kappa, m.interface_width, dp, a)
    eb = kernels_reference.energy_gradient(phi, g.psi, g.wall, g.active, g.spacing, m.kappa, m.interface_width, dp, b)
    np.testing.assert_allclose(ea, eb, rtol=1e-11)
    np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-15)


@pytest.mark.parametrize("dp", [0.0, -3.0])
def test_runs_energy_gradient_matches_reference_and_two_tilings_add_up_to_the_whole(small, dp):
    """The energy of a set of row runs against its numpy twin, its gradient equal to the whole box's on
    their cells, and the parts of the runs and of their complement adding up to the whole box's energy
    (every face counted once, from its lower cell)."""
    _, g, phi, m = small
    rng = np.random.default_rng(5)
    mask = rng.random(g.shape) < 0.3
    whole = np.zeros(g.shape)
    ew = kernels.energy_gradient(phi, g.psi, g.wall, g.active, g.spacing, m.kappa, m.interface_width, dp, whole)
    total = np.zeros(4)
    for part in (mask, ~mask):
        runs = kernels.row_runs(part)
        assert int((runs[:, 3] - runs[:, 2]).sum()) == int(part.sum())
        a, b = np.full(g.shape, np.nan), np.full(g.shape, np.nan)
        args = (phi, g.psi, g.wall, g.active, runs, g.spacing, m.kappa, m.interface_width, dp)
        ea, eb = kernels.runs_energy_gradient(*args, a), kernels_reference.runs_energy_gradient(*args, b)
        np.testing.assert_allclose(ea, eb, rtol=1e-11)
        np.testing.assert_allclose(a[part], whole[part], rtol=1e-12, atol=1e-15)
        assert np.isnan(a[~part]).all()  # the other cells are untouched
        total += ea
    np.testing.assert_allclose(total, ew, rtol=1e-11)


def test_volume_and_psi_weight_match_reference(small):
    _, g, phi, m = small
    a, b = np.zeros(g.shape), np.zeros(g.shape)
    va = kernels.volume_gradient(phi, g.psi, g.active, g.spacing, a)
    vb = kernels_reference.volume_gradient(phi, g.psi, g.active, g.spacing, b)
    assert va == pytest.approx(vb, rel=1e-12)
    np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-18)
    kernels.psi_derivative_weight(phi, g.psi, g.active, g.spacing, m.kappa, m.interface_width, -2.0, a)
    kernels_reference.psi_derivative_weight(phi, g.psi, g.active, g.spacing, m.kappa, m.interface_width, -2.0, b)
    np.testing.assert_allclose(a, b, rtol=1e-11, atol=1e-18)


@pytest.mark.parametrize("n", [1, 1000, (1 << 14) + 3, 100_003])
def test_vector_kernels_match_reference(n):
    """The solvers' vector kernels against numpy, on sizes from 1 to 10^5."""
    rng = np.random.default_rng(n)
    a, b, c, w = (rng.standard_normal(n) for _ in range(4))
    for name, args, out in (
        ("dot", (a, b), None),
        ("weighted_dots", (a, b, np.abs(w)), None),
        ("max_abs", (a,), None),
        ("axpy", (None, 0.3, b), 0),
        ("axpy_dot", (None, -0.7, b, c), 0),
        ("axpy_weighted", (None, 0.3, b, w), 0),
        ("lincomb", (None, a, 0.4, b), 0),
        ("scaled_combination", (None, a, 0.4, b, c), 0),
    ):
        results = []
        for mod in (kernels, kernels_reference):
            y = None if out is None else (c.copy() if name.startswith("axpy") else np.zeros(n))
            ret = getattr(mod, name)(*[y if x is None else x for x in args])
            results.append((ret, y))
        if results[1][0] is not None:
            np.testing.assert_allclose(results[0][0], results[1][0], rtol=1e-12, err_msg=name)
        if out is not None:
            np.testing.assert_allclose(results[0][1], results[1][1], rtol=1e-14, err_msg=name)
    assert kernels.max_abs(a) == np.abs(a).max()


@pytest.mark.parametrize("n", [1, 1000, 100_003])
def test_gather_and_scatter_are_numpy_indexing(n):
    """The narrow band's threaded gather and scatter are numpy's fancy indexing, both ways."""
    rng = np.random.default_rng(n)
    source = rng.standard_normal(3 * n)
    index = np.sort(rng.choice(3 * n, size=n, replace=False))
    out = np.empty(n)
    kernels.gather(source, index, out)
    np.testing.assert_array_equal(out, source[index])
    target, values = source.copy(), rng.standard_normal(n)
    kernels.scatter(target, index, values)
    expected = source.copy()
    expected[index] = values
    np.testing.assert_array_equal(target, expected)


@pytest.mark.parametrize("shape", [(1, 1, 1), (5, 1, 7), (3, 3, 2), (30, 20, 25)])
def test_dilation_matches_reference(shape):
    """The narrow band's dilation is scipy's with the 6-connected structure, with and without a mask, on
    boxes down to one cell thick (where every row is a boundary row)."""
    rng = np.random.default_rng(sum(shape))
    for density in (0.01, 0.3):
        mask, allowed = rng.random(shape) < density, rng.random(shape) < 0.8
        for iterations in (1, 4):
            for ok in (None, allowed):
                got = kernels.dilate(mask, iterations, ok)
                np.testing.assert_array_equal(got, kernels_reference.dilate(mask, iterations, ok))


@pytest.mark.parametrize("shape", [(1, 1, 1), (4, 1, 9), (30, 20, 25)])
def test_row_runs_match_reference(shape):
    """The runs of a mask, row by row in the grid's order, from empty and full rows to scattered cells."""
    rng = np.random.default_rng(len(shape) + shape[0])
    for density in (0.0, 0.2, 0.7, 1.0):
        mask = rng.random(shape) < density
        got = kernels.row_runs(mask)
        assert got.dtype == np.int64 and got.shape[1] == 4
        np.testing.assert_array_equal(got, kernels_reference.row_runs(mask))


@pytest.mark.parametrize("size", [1, 1000, 100_003])
def test_region_sums_are_bincount(size):
    """One volume per body: the sums over each region, over several blocks and a region with no cell."""
    rng = np.random.default_rng(size)
    regions = rng.integers(0, 3, size).astype(np.intp)
    values = rng.standard_normal(size)
    got = kernels.region_sums(regions, values, 4)
    np.testing.assert_allclose(got, kernels_reference.region_sums(regions, values, 4), rtol=1e-12, atol=1e-12)
    assert got[3] == 0.0


@pytest.mark.parametrize("shape", [(1, 1, 1), (1, 5, 7), (17, 12, 9), (20, 30), (1, 9)])
def test_labels_match_reference(shape):
    """The components and their numbering (first cell in C order) are scipy's, through faces and through
    every neighbour, on 2-D and 3-D masks from sparse (many components) to dense (one that winds)."""
    rng = np.random.default_rng(sum(shape))
    for density in (0.0, 0.05, 0.3, 0.5, 0.8):
        mask = rng.random(shape) < density
        for box in (False, True):
            got, n = kernels.label(mask, box)
            expected, m = kernels_reference.label(mask, box)
            assert n == m
            np.testing.assert_array_equal(got, expected)


@pytest.mark.parametrize("shape", [(1, 6, 7), (2, 2, 2), (9, 6, 5)])
def test_trilinear_samples_match_scipy(shape):
    """The measures' samples are scipy's map_coordinates at order 1: inside, on the last cell centre (where
    the upper neighbour does not exist), outside (the constant, or the nearest face with clamp) and at NaN
    indices, on boxes down to one cell thick."""
    rng = np.random.default_rng(sum(shape))
    field = rng.random(shape)
    coords = np.column_stack([rng.uniform(-1.5, n + 0.5, 4000) for n in shape])
    coords[:40] = np.round(coords[:40])  # on cell centres, the faces included
    coords[40:50] = np.array(shape) - 1.0  # the last cell centre
    coords[50:60, 1] = np.nan
    for clamp in (False, True):
        got, expected = np.empty(len(coords)), np.empty(len(coords))
        kernels.trilinear(field, coords, -1.0, clamp, got)
        kernels_reference.trilinear(field, coords, -1.0, clamp, expected)
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-15, equal_nan=True)
        assert np.isnan(got).sum() == (10 if clamp else 0)


@pytest.mark.parametrize("tilt", [0.0, 0.3])
def test_displacement_field_matches_reference(tilt):
    rng = np.random.default_rng(5)
    distances = rng.uniform(-0.5, 2.0, (4, 1000))
    displacements = rng.standard_normal((4, 3))
    displacements[3] = 0.0  # a wall
    a, b = np.empty((1000, 3)), np.empty((1000, 3))
    kernels.displacement_field(distances, displacements, 0.02, tilt, a)
    kernels_reference.displacement_field(distances, displacements, 0.02, tilt, b)
    np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-15)


def test_force_matches_reference(small):
    """The force kernel against its numpy twin: on the whole box and on a part of it (row runs), with one
    pressure and with the pressures of two regions."""
    scene, g, phi, m = small
    rng = np.random.default_rng(4)
    for mask in (np.ones(g.shape, bool), rng.random(g.shape) < 0.4):
        runs = kernels.row_runs(mask)
        for n_regions in (0, 1, 2):
            regions = rng.integers(0, max(n_regions, 1), g.shape).astype(np.int32)
            for s in scene.spheres:
                args = (phi, g.psi, g.active, runs, g.origin, g.spacing, np.asarray(s.center), s.radius)
                args += (s.cos_theta, 1.0, m.kappa, m.interface_width, m.interface_width, regions, n_regions)
                for potential in (None, rng.standard_normal(g.shape)):
                    more = (np.zeros((1, 1, 1)), False) if potential is None else (potential, True)
                    a, b = kernels.sphere_force(*args, *more), kernels_reference.sphere_force(*args, *more)
                    np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-13 * np.abs(b).max())


def test_potential_energy_matches_reference_and_two_tilings_add_up(small):
    """The hydrostatic term on row runs against its numpy twin; it adds to the gradient (not writes), and
    the runs of a set and of its complement add up to the whole box's."""
    _, g, phi, _ = small
    rng = np.random.default_rng(6)
    weight = rng.standard_normal(g.shape) * g.active
    mask = rng.random(g.shape) < 0.3
    total = 0.0
    for part in (mask, ~mask):
        runs = kernels.row_runs(part)
        a, b = np.ones(g.shape), np.ones(g.shape)
        ea = kernels.runs_potential_energy_gradient(phi, weight, runs, a)
        eb = kernels_reference.runs_potential_energy_gradient(phi, weight, runs, b)
        assert ea == pytest.approx(eb, rel=1e-12)
        np.testing.assert_allclose(a, b, rtol=1e-12)
        assert np.all(a[~part] == 1.0)
        total += ea
    whole = kernels.runs_potential_energy_gradient(phi, weight, kernels.row_runs(np.ones(g.shape, bool)), a)
    assert total == pytest.approx(whole, rel=1e-12)


@pytest.mark.parametrize("gravity", [None, GRAVITY], ids=["no_gravity", "gravity"])
def test_gradient_is_derivative_of_energy(small, gravity):
    scene, g, phi, m = small
    m = dataclasses.replace(m, gravity=gravity)
    prob = DiscreteProblem(scene, g, m)
    grad = np.zeros(g.shape)
    dp = -2.5
    prob.energy_gradient(phi, dp, grad)
    rng = np.random.default_rng(2)
    v = rng.standard_normal(g.shape) * g.active
    d = 1e-6
    fp, _ = prob.energy_gradient(phi + d * v, dp, np.zeros(g.shape))
    fm, _ = prob.energy_gradient(phi - d * v, dp, np.zeros(g.shape))
    assert (fp - fm) / (2 * d) == pytest.approx(np.sum(grad * v), rel=1e-7)


@pytest.mark.parametrize("gravity", [None, GRAVITY], ids=["no_gravity", "gravity"])
def test_force_is_minus_derivative_of_energy_wrt_sphere_position(small, gravity):
    """F_s = -dOmega_h/dc_s at fixed phi: rebuild the grid with the sphere shifted (with gravity, the
    hydrostatic energy at its fixed reference point is part of Omega_h)."""
    scene, g, phi, m = small
    m = dataclasses.replace(m, gravity=gravity)
    dp = -2.5
    prob = DiscreteProblem(scene, g, m)
    forces = prob.forces(phi, dp)
    d = 1e-5
    lo = g.origin
    hi = g.origin + np.array(g.shape) * g.spacing - 1e-9
    for s in range(2):
        for ax in range(3):
            vals = []
            for sign in (1, -1):
                spheres = list(scene.spheres)
                c = list(spheres[s].center)
                c[ax] += sign * d
                spheres[s] = Sphere(tuple(c), spheres[s].radius, spheres[s].contact_angle)
                sc2 = Scene(spheres=tuple(spheres), volume=scene.volume, grid=scene.grid)
                g2 = build_grid(sc2, g.spacing, g.interface_width, lo, hi)
                g2.active = g.active  # the same unknowns: differentiate at a fixed active set
                f, _ = DiscreteProblem(sc2, g2, m).energy_gradient(phi, dp, np.zeros(g.shape))
                vals.append(f)
            fd = -(vals[0] - vals[1]) / (2 * d)
            assert forces[s, ax] == pytest.approx(fd, rel=1e-5, abs=1e-7 * np.abs(forces).max())


def test_meridian_crossings_match_reference():
    """The compiled RK4 meridians of the shape measures cross the shells where the numpy ones do,
    including rays that never reach the last shells (NaN) and rays that run into the axis."""
    rng = np.random.default_rng(3)
    beta = rng.uniform(0.1, 1.4, 40)
    theta = rng.uniform(-0.3, 3.0, 40)
    radii = 1.0 + np.linspace(0.01, 0.2, 9)
    slopes = rng.uniform(-2.0, 2.0, (40, 2))  # a hydrostatic curvature, linear in (r, z), per ray
    for k0, steps, linear in ((-3.0, 400, 0), (0.0, 400, 0), (2.5, 400, 0), (0.0, 60, 0), (1.0, 400, 1)):
        curvature = np.column_stack([np.full(40, k0), linear * slopes])
        a = kernels.meridian_crossings(beta, theta, curvature, 1.0, radii, 0.002, steps, np.empty((40, 9)))
        b = kernels_reference.meridian_crossings(beta, theta, curvature, 1.0, radii, 0.002, steps, np.empty((40, 9)))
        np.testing.assert_array_equal(np.isnan(a), np.isnan(b))
        np.testing.assert_allclose(a[~np.isnan(a)], b[~np.isnan(b)], rtol=1e-12)
        assert not np.isnan(a).all()
        if steps == 60:
            assert np.isnan(a).any()  # 60 steps of 0.002 do not reach the outer shells


@pytest.mark.parametrize("threads", ["SERIAL", pytest.param("PARALLEL", marks=pytest.mark.slow)])
def test_the_wetted_area_kernel_is_its_numpy_twin(threads):
    """The held wetted areas and their gradients (clip of phi to [-1, 1] as in the wall term), serial (the
    (r, z) grid's) and threaded, against the numpy form of ``wetted_area_values``; past the clip the gradient
    is zero."""
    from phasefield import kernels
    from phasefield.solvers.constraints import wetted_area_values

    rng = np.random.default_rng(7)
    phi = rng.uniform(-1.3, 1.3, (9, 8, 7))
    weights = rng.uniform(0.0, 2.0, (2, 9, 8, 7))
    want_grad = np.empty_like(weights)
    want = wetted_area_values(weights, phi, out=want_grad)
    for vk in (getattr(kernels, threads),):
        grad = np.empty_like(weights)
        got = wetted_area_values(weights, phi, out=grad, vk=vk)
        np.testing.assert_allclose(got, want, rtol=1e-12)
        np.testing.assert_allclose(grad, want_grad, rtol=1e-12, atol=1e-15)
    assert np.all(want_grad[:, np.abs(phi) >= 1.0] == 0.0)

"""The bulk-Hessian preconditioner of the 3-D L-BFGS iteration: its operator is the Hessian of the discrete
energy at the bulk, its Chebyshev inverse is the closed-form polynomial of the Chebyshev iteration and is
symmetric positive definite, and the solver reaches the same state with it as without."""

import dataclasses

import numpy as np
import pytest
from _states import assert_same_state

from phasefield.discrete import DiscreteProblem, NarrowBand
from phasefield.equilibrium import relax_scene
from phasefield.grid import build_grid
from phasefield.io.config import load_scene
from phasefield.model import EnergyModel
from phasefield.scene import GridSettings, Scene, Sphere
from phasefield.solvers import preconditioner as pc


@pytest.fixture(scope="module")
def problem():
    """Two spheres and a box of about 2 000 cells about their neck (a dense operator is cheap), with a solid
    margin thin enough that the cells deep in the spheres are inactive."""
    scene = Scene(
        spheres=(Sphere((0.013, -0.021, -1.04), 1.0, 30.0), Sphere((0.0, 0.017, 1.06), 0.9, 70.0)),
        volume=0.05,
        grid=GridSettings(spacing=0.1, solid_margin=2.0),
    )
    eps = 0.15
    g = build_grid(scene, 0.1, eps, np.array([-0.5, -0.45, -0.9]), np.array([0.45, 0.5, 0.95]))
    return DiscreteProblem(scene, g, EnergyModel.for_scene(scene, eps))


def _dense(problem):
    """I - B as a dense matrix, from the neighbour table."""
    neighbours, couplings = pc.neighbour_table(problem)
    n = neighbours.shape[1]
    b = np.zeros((n, n))
    np.add.at(b, (np.tile(np.arange(n), 6), neighbours.ravel()), couplings.ravel())
    return np.eye(n) - b


def _band(problem):
    """The cells with |z| < 0.5: a band with held cells above and below."""
    g = problem.grid
    return g.active.astype(bool) & (np.abs(g.points()[..., 2]) < 0.5)


@pytest.mark.parametrize("unknowns", ["whole", "band"])
def test_the_operator_is_the_hessian_of_the_energy_in_the_liquid_bulk(problem, unknowns):
    """D^(1/2) (I - B) D^(1/2) v against central differences of the gradient at phi = 1 with the wall term
    and the pressure off (the bulk and gradient energies only), on every unknown whose diagonal is not
    floored: on the whole box (with inactive cells) and on a band (with held neighbours, whose faces stay
    in the diagonal).  The couplings are single precision: 1e-6."""
    g = problem.grid
    act = g.active.astype(bool)
    assert 0 < act.sum() < act.size
    bare = DiscreteProblem(problem.scene, dataclasses.replace(g, wall=np.zeros_like(g.wall)), problem.model)
    one = np.where(act, 1.0, -1.0)
    if unknowns == "band":
        problem, bare = NarrowBand(problem, one, _band(problem)), NarrowBand(bare, one, _band(problem))
        x0, live = bare.values(one), np.ones(len(bare.index), bool)
    else:
        x0, live = one, act
    rng = np.random.default_rng(3)
    v = rng.standard_normal(x0.shape) * live
    delta = 1e-5
    gp, gm = np.zeros(x0.shape), np.zeros(x0.shape)
    bare.energy_gradient(x0 + delta * v, 0.0, gp)
    bare.energy_gradient(x0 - delta * v, 0.0, gm)
    hv = ((gp - gm) / (2 * delta)).ravel()
    d = np.asarray(problem.diagonal_scale()).ravel()
    pv = np.sqrt(d) * (_dense(problem) @ (np.sqrt(d) * v.ravel()))
    # the metric's floor lifts the diagonal of cells deep in the solids' diffuse walls
    h, m = g.spacing, problem.model
    floor = 1e-3 * h**3 * m.kappa * 2.0 / m.interface_width
    exact = live.ravel() & (d > 1.01 * floor)
    assert exact.sum() > 0.5 * live.sum()
    scale = np.max(np.abs(hv[exact]))
    assert np.max(np.abs(pv[exact] - hv[exact])) < 1e-6 * scale


def _chebyshev_polynomial(lam, rho, degree):
    """p(lambda) of the Chebyshev iteration in closed form: 1 - lambda p = T_k((1 - lambda)/rho) / T_k(1/rho)."""
    t_k = np.polynomial.chebyshev.Chebyshev.basis(degree)
    return (1.0 - t_k((1.0 - lam) / rho) / t_k(1.0 / rho)) / lam


def test_the_chebyshev_inverse_is_its_closed_form_and_positive_definite(problem):
    """On a band of the test box, the compiled Chebyshev steps apply V p(Lambda) V^T (the eigenvectors V and
    values Lambda of I - B), p the closed-form polynomial of the Chebyshev iteration, and that operator is
    symmetric positive definite and a better inverse of I - B than the identity."""
    band = NarrowBand(problem, _field(problem), _band(problem))
    p_tilde = _dense(band)
    n = len(p_tilde)
    assert 0 < n < problem.grid.active.sum()
    lam, vec = np.linalg.eigh(p_tilde)
    assert 0.0 < lam.min() and lam.max() < 2.0
    rho = pc.bulk_coupling_bound(band)
    q = np.random.default_rng(5).standard_normal((n, 8))
    for degree in (1, 2, 3, 4):
        op = pc.BulkHessian(band, degree)
        applied = np.column_stack([op.apply(v.copy()) for v in q.T])
        expected = vec @ (_chebyshev_polynomial(lam, rho, degree)[:, None] * (vec.T @ q))
        assert np.max(np.abs(applied - expected)) < 1e-10 * np.max(np.abs(expected))
        assert _chebyshev_polynomial(lam, rho, degree).min() > 0.0
    op = pc.BulkHessian(band, 3)
    full = np.column_stack([op.apply(e.copy()) for e in np.eye(n)])
    assert np.max(np.abs(full - full.T)) < 1e-12
    assert np.linalg.eigvalsh(0.5 * (full + full.T)).min() > 0.0
    assert np.linalg.norm(np.eye(n) - full @ p_tilde) < np.linalg.norm(np.eye(n) - p_tilde)


def _field(problem):
    g = problem.grid
    phi = np.tanh((0.3 - np.linalg.norm(g.points()[..., :2], axis=-1)) / 0.1)
    phi[g.active == 0] = -1.0
    return phi


def _pendular(preconditioner):
    return load_scene(
        {
            "spheres": [
                {"center": [0, 0, -1.05], "radius": 1.0, "contact_angle": 30.0},
                {"center": [0, 0, 1.05], "radius": 1.0, "contact_angle": 30.0},
            ],
            "liquid": {"volume": 0.05},
            "grid": {"cells_per_meniscus": 8, "axisymmetric": False},
            "solver": {"preconditioner": preconditioner, "check_every": 10},
        }
    )


def test_the_preconditioned_solver_reaches_the_diagonal_ones_state_in_fewer_iterations():
    """A pendular bridge on the 3-D grid relaxed both ways: the same force, Laplace pressure (to 1e-4, the
    solver's convergence tolerance is 1e-3 per check) and energy, the volume held to 1e-9, and the
    preconditioned run needs fewer iterations (checked every 10)."""
    diagonal, bulk = relax_scene(_pendular("diagonal")), relax_scene(_pendular("bulk_hessian"))
    assert_same_state(diagonal, bulk, force=1e-4, pressure=1e-4, energy=1e-6, volume=0.05)
    assert bulk.iterations < diagonal.iterations

"""Relaxation schemes: the energy never increases, the volume is conserved to
round-off along the way, and the virtual-work force is the derivative of the
equilibrium energy with respect to the sphere positions."""

from __future__ import annotations

import numpy as np
import pytest
from _tiers import sample

from phasefield import grid as gridmod
from phasefield.calibration import drop_surface_tension, lattice_surface_tension
from phasefield.discrete import DiscreteProblem
from phasefield.model import EnergyModel
from phasefield.scene import GridSettings, Scene, SolverSettings, Sphere
from phasefield.solvers.cahn_hilliard import relax_cahn_hilliard
from phasefield.solvers.lbfgs import relax_lbfgs
from phasefield.symmetry import detect_mirrors


def _setup(gap=0.06, volume=0.04, theta=25.0, h=0.025, **solver):
    z = 1.0 + gap / 2
    scene = Scene(
        spheres=(Sphere((0, 0, -z), 1.0, theta), Sphere((0, 0, z), 1.0, theta)),
        volume=volume,
        grid=GridSettings(spacing=h, axisymmetric=False),
        solver=SolverSettings(**solver),
    )
    h, eps = gridmod.resolve_resolution(scene)
    mirrors = detect_mirrors(scene)
    reach = gridmod.choose_initial_reach(scene)
    lo, hi = mirrors.clip_box(*gridmod.initial_box(scene, h, eps, reach))
    g = gridmod.build_grid(scene, h, eps, lo, hi)
    phi = gridmod.initial_field(scene, g, reach)
    model = EnergyModel.for_scene(scene, eps)
    return scene, g, phi, model, mirrors, (lo, hi)


@pytest.mark.parametrize("relax", [relax_lbfgs, relax_cahn_hilliard])
def test_energy_monotone_and_volume_conserved(relax):
    scene, g, phi, model, mirrors, _ = _setup(max_iterations=400, check_every=10)
    prob = DiscreteProblem(scene, g, model, mirrors)
    v0 = scene.volume / mirrors.factor
    res = relax(prob, phi, scene.solver, volume_target=v0)
    obj = np.array(res.objectives)
    assert len(obj) > 50
    assert np.all(np.diff(obj) <= 0.0), "the energy increased"
    vols = np.array([c["volume"] for c in res.history])
    assert np.max(np.abs(vols / v0 - 1)) < 1e-10


def test_fixed_pressure_relaxes_grand_potential_monotonically():
    scene, g, phi, model, mirrors, _ = _setup(max_iterations=300, check_every=10)
    scene = Scene(spheres=scene.spheres, pressure=-4.0, grid=scene.grid, solver=scene.solver)
    model = EnergyModel.for_scene(scene, g.interface_width)
    res = relax_lbfgs(DiscreteProblem(scene, g, model, mirrors), phi, scene.solver, pressure=-4.0)
    assert np.all(np.diff(res.objectives) <= 0.0)
    assert res.laplace_pressure == -4.0


def test_force_is_derivative_of_equilibrium_energy():
    """F = -dE*/dc at fixed volume (envelope theorem), by central differences of
    the relaxed energy with both spheres moved apart by +-delta on the same grid."""
    tight = dict(max_iterations=4000, pressure_tol=1e-6, force_tol=1e-7, energy_tol=1e-14)
    scene, g, phi, model, mirrors, (lo, hi) = _setup(**tight)
    base = relax_lbfgs(
        DiscreteProblem(scene, g, model, mirrors), phi, scene.solver, volume_target=scene.volume / mirrors.factor
    )
    delta = 2e-3
    energies = []
    for sign in (1, -1):
        z = 1.0 + 0.03 + sign * delta
        sc = Scene(
            spheres=(Sphere((0, 0, -z), 1.0, 25.0), Sphere((0, 0, z), 1.0, 25.0)),
            volume=scene.volume,
            grid=scene.grid,
            solver=scene.solver,
        )
        g2 = gridmod.build_grid(sc, g.spacing, g.interface_width, lo, hi)
        g2.active = g.active
        r = relax_lbfgs(
            DiscreteProblem(sc, g2, model, mirrors), base.phi, sc.solver, volume_target=scene.volume / mirrors.factor
        )
        energies.append(r.energy * mirrors.factor)
    # top sphere +delta, bottom -delta: dE = 2 F delta for the attractive force F
    fd = (energies[0] - energies[1]) / (4 * delta)
    vw = -base.forces[1][2]
    assert vw > 0
    assert vw == pytest.approx(fd, rel=2e-3)


def test_lattice_surface_tension_table_is_reproduced():
    assert drop_surface_tension(1.5) == pytest.approx(lattice_surface_tension(1.5), rel=1e-6)
    # and the lattice carries less than sigma, less so for a wider interface
    assert 0.99 < lattice_surface_tension(1.5) < lattice_surface_tension(2.0) < 1.0


def test_grid_aligned_interface_is_the_worst_orientation():
    """The flat grid-aligned lattice tension lies below the orientation average of the drop."""
    flat = gridmod.discrete_surface_tension(1.5)
    assert 0.99 < flat < lattice_surface_tension(1.5)


@pytest.mark.slow
def test_suction_does_not_shift_the_bulk_phases():
    """With a constraint on int(phi) the multiplier dp would shift the bulk gas to
    phi = -1 + dp eps / (2 kappa) (about 0.05 here) and move liquid through the
    bulk; with V = int(psi h(phi)) the bulk stays at exactly -1."""
    scene, g, phi, model, mirrors, _ = _setup(
        gap=0.0, volume=0.01, theta=0.0, h=0.012, pressure_tol=1e-4, max_iterations=3000
    )
    res = relax_lbfgs(
        DiscreteProblem(scene, g, model, mirrors), phi, scene.solver, volume_target=scene.volume / mirrors.factor
    )
    assert res.laplace_pressure < -12
    shift = abs(res.laplace_pressure) * g.interface_width / (2 * model.kappa)
    assert shift > 0.05
    gas = (g.active > 0) & (g.psi > 0.99) & (res.phi < 0)
    assert np.min(np.abs(res.phi[gas] + 1)) < 1e-9
    assert np.median(np.abs(res.phi[gas] + 1)) < 1e-3 * shift


@pytest.mark.slow
@pytest.mark.parametrize("time_step", sample([1e6, 1e3], 2))
def test_cahn_hilliard_rejects_steps_that_raise_the_energy(time_step):
    """From a noisy field (amplitude 0.3), steps far beyond the explicit parts' stability limit are
    rejected and retried smaller; the energy never increases, and the relaxation reaches the same
    pressure as L-BFGS."""
    scene, g, phi, model, mirrors, _ = _setup(max_iterations=3000, check_every=10)
    phi = np.clip(phi + 0.3 * np.random.default_rng(0).standard_normal(phi.shape) * g.active, -1.0, 1.0)
    prob = DiscreteProblem(scene, g, model, mirrors)
    v0 = scene.volume / mirrors.factor
    res = relax_cahn_hilliard(
        prob, phi, SolverSettings(max_iterations=3000, check_every=10, time_step=time_step), volume_target=v0
    )
    assert res.history[0]["rejections"] > 0, "the huge first step was not rejected"
    assert np.all(np.diff(res.objectives) <= 0.0)
    assert res.volume == pytest.approx(v0, rel=1e-10)
    ref = relax_lbfgs(DiscreteProblem(scene, g, model, mirrors), phi, scene.solver, volume_target=v0)
    assert res.laplace_pressure == pytest.approx(ref.laplace_pressure, rel=0.01)


class _PoisonedProblem(DiscreteProblem):
    """Returns a NaN energy and gradient from the ``after``-th evaluation on (an overflow, a bug)."""

    after = 40

    def energy_gradient(self, phi, dp, grad):
        omega, parts = super().energy_gradient(phi, dp, grad)
        if self.evaluations > self.after:
            grad[...] = np.nan
            return float("nan"), {k: float("nan") for k in parts}
        return omega, parts

    def runs_energy_gradient(self, phi, runs, dp, grad):
        # the narrow band's evaluations (its cells' part of the energy) are poisoned alike
        parts = super().runs_energy_gradient(phi, runs, dp, grad)
        if self.evaluations > self.after:
            grad[...] = np.nan
            return tuple(float("nan") for _ in parts)
        return parts


@pytest.mark.parametrize("relax", [relax_lbfgs, relax_cahn_hilliard])
def test_a_non_finite_energy_stops_at_the_last_finite_state(relax):
    scene, g, phi, model, mirrors, _ = _setup(max_iterations=400, check_every=10)
    prob = _PoisonedProblem(scene, g, model, mirrors)
    v0 = scene.volume / mirrors.factor
    res = relax(prob, phi, scene.solver, volume_target=v0)
    assert res.reason in ("non_finite", "step_rejected")
    assert not res.converged
    assert np.all(np.isfinite(res.phi)) and np.all(np.isfinite(res.forces))
    assert np.isfinite(res.energy) and np.isfinite(res.laplace_pressure)
    assert res.volume == pytest.approx(v0, rel=1e-10)
    assert np.all(np.diff(res.objectives) <= 0.0)


@pytest.mark.slow
def test_simulate_reports_a_non_finite_energy_and_saves_the_last_good_state(tmp_path, monkeypatch):
    import importlib

    import phasefield
    from phasefield.io.snapshot import read_snapshot

    monkeypatch.setattr(importlib.import_module("phasefield.equilibrium"), "DiscreteProblem", _PoisonedProblem)
    scene, *_ = _setup()
    res = phasefield.simulate(scene, snapshot_path=tmp_path / "s.h5")
    assert res.status != 0 and not res.converged
    assert any("non-finite" in w for w in res.warnings), res.warnings
    assert res.convergence["reason"] == "non_finite"
    snap = read_snapshot(tmp_path / "s.h5")
    assert np.all(np.isfinite(snap.phi))
    assert np.all(np.isfinite(res.spheres[0]["force"]))


@pytest.mark.parametrize("constrained", [False, True])
def test_shift_invert_finds_the_lowest_eigenvalue_far_below_zero(constrained):
    """The shift-invert iteration finds the eigenvalues nearest zero; a lowest one further down is
    found through the parity of the negative eigenvalues (the sign of det M, times that of
    n^T M^-1 n on the tangent space of a constraint), on a rotated sparse matrix of known spectrum.
    With the constraint normal along the eigenvector of -5, that mode is outside the tangent space."""
    import scipy.sparse as sparse
    from scipy.stats import ortho_group

    from phasefield.solvers.stability import lowest_eigenvalue_sparse, permutation_sign

    spectrum = np.array([-5.0, -0.3, 1e-3, 2e-3, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0])
    q = ortho_group.rvs(len(spectrum), random_state=1)
    m = sparse.csc_matrix(q @ np.diag(spectrum) @ q.T)
    normal = q[:, 1] if constrained else None  # the mode of -0.3 is constrained away
    st = lowest_eigenvalue_sparse(m, np.ones(len(spectrum)), normal)
    assert st.lowest == pytest.approx(-5.0, rel=1e-8) and not st.stable and st.converged
    flipped = spectrum * np.where(np.arange(len(spectrum)) == 1, -1.0, 1.0)  # -5, 0.3, 1e-3, ...
    normal = q[:, 0] if constrained else None  # the mode of -5 is constrained away
    st = lowest_eigenvalue_sparse(sparse.csc_matrix(q @ np.diag(flipped) @ q.T), np.ones(len(spectrum)), normal)
    assert st.lowest == pytest.approx(1e-3 if constrained else -5.0, rel=1e-8)
    assert permutation_sign([1, 2, 0]) == 1 and permutation_sign([1, 0, 2]) == -1
    assert permutation_sign(np.arange(7)) == 1 and permutation_sign([3, 0, 1, 2]) == -1


def test_shift_invert_on_the_tangent_space_of_several_constraints():
    """With k constraint normals (a volume and pinned wetted areas) the lowest eigenvalue is that of the
    Hessian restricted to their orthogonal complement, here computed densely: two normals that are not
    orthogonal and not eigenvectors, and a spectrum with two negative eigenvalues, one far below zero."""
    import scipy.sparse as sparse
    from scipy.linalg import eigh, null_space
    from scipy.stats import ortho_group

    from phasefield.solvers.stability import lowest_eigenvalue_sparse

    spectrum = np.array([-5.0, -0.2, 1e-3, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0])
    n = len(spectrum)
    q = ortho_group.rvs(n, random_state=3)
    m = q @ np.diag(spectrum) @ q.T
    rng = np.random.default_rng(4)
    for normals in (q[:, :2] + 0.3 * rng.standard_normal((n, 2)), q[:, [0, 5]] + 0.05 * rng.standard_normal((n, 2))):
        basis = null_space(normals.T)
        expected = eigh(basis.T @ m @ basis, eigvals_only=True)[0]
        st = lowest_eigenvalue_sparse(sparse.csc_matrix(m), np.ones(n), normals)
        assert st.lowest == pytest.approx(expected, rel=1e-7)
        assert st.converged and st.stable == (expected > 0)


def _steady_problem():
    """A stand-in for a discrete problem whose forces never change (so only the energy decides)."""
    import types

    from phasefield import kernels

    scene = types.SimpleNamespace(radii=np.ones(1), spheres=[None], surface_tension=1.0)
    return types.SimpleNamespace(scene=scene, vector_kernels=kernels.SERIAL, forces=lambda phi, dp: np.ones((1, 3)))


@pytest.mark.parametrize("creep", [0.0, 1e-8])
def test_the_energy_change_is_the_current_rate_of_descent(creep):
    """A relaxation that drops fast and then settles is converged once its last iterations no longer
    descend, although the average since the last check still holds the drop; one that creeps at 1e-8
    per iteration (relative) is not, however long it has crept."""
    from phasefield.solvers import convergence

    settings = SolverSettings(check_every=50, energy_tol=1e-9)
    problem, phi, g = _steady_problem(), np.zeros(4), np.zeros(4)
    objectives = [-1.0, -1.5] + [-1.5 - creep * k for k in range(1, 50)]
    kwargs = dict(
        iteration=50, objective=objectives[-1], parts={"bulk": 0.0, "gradient": 0.0, "wall": 0.0, "volume": 1.0}
    )
    kwargs.update(laplace_pressure=0.0, grad_u=g, normal_u=np.ones(4))
    monitor = convergence.Monitor(problem, settings, phi, -1.0, 0.0, 0, None, 0.0, objectives)
    stop, why = monitor.check(phi, **kwargs)
    rate = monitor.history[-1]["energy_change"]
    np.testing.assert_allclose(rate, creep / abs(objectives[-1]), rtol=1e-6, atol=1e-15)
    assert (why == "converged") == (creep == 0.0)
    # without the solver's list of objectives the change is averaged since the last check: the drop counts
    blind = convergence.Monitor(problem, settings, phi, -1.0, 0.0, 0, None, 0.0)
    assert blind.check(phi, **kwargs) == (False, None)
    np.testing.assert_allclose(blind.history[-1]["energy_change"], (0.5 + 49 * creep) / abs(objectives[-1]) / 50)

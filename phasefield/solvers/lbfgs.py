r"""Direct minimisation of the discrete energy by preconditioned L-BFGS.

Fixed volume: minimise :math:`E_h` on the constraint manifold
:math:`V_h(\phi) = V_0` (a Riemannian L-BFGS):

* the metric is the diagonal :math:`D` of the bulk Hessian
  (:meth:`~phasefield.discrete.DiscreteProblem.diagonal_scale`), i.e. the
  iteration runs on :math:`u = D^{1/2}\phi`, which equalises cells deep in the
  diffuse wall (tiny :math:`\psi`) and cells in the fluid;
* on the 3-D grid the initial inverse Hessian of the L-BFGS recursion is, by default, the inverse of the
  whole bulk Hessian in these variables, the screened Laplacian :math:`D^{-1/2} P D^{-1/2}`
  (:mod:`~phasefield.solvers.preconditioner`, ``solver.preconditioner``), applied by Chebyshev steps;
* the gradient is projected on the tangent space,
  :math:`g_\perp = g - \lambda n` with :math:`n = \nabla V_h` and
  :math:`\lambda = \langle g, n\rangle / \langle n, n\rangle` (in the metric);
  at the minimum :math:`\lambda = dE/dV = \Delta p`, the Laplace pressure;
* each trial point is pulled back onto :math:`V_h = V_0` by Newton steps along
  :math:`D^{-1} n` (to 1e-13 relative), and accepted only if it lowers the
  energy (Armijo), so the energy never increases and the volume is conserved
  to round-off along the whole relaxation.

Fixed pressure: plain L-BFGS on :math:`\Omega_h = E_h - \Delta p V_h` in the same metric.

Convergence is measured, not assumed: every ``check_every`` iterations the
solver evaluates the spread of the local chemical potential (the rms of
:math:`\mu_c / (\partial V/\partial\phi_c) - \Delta p` weighted by
:math:`n_c^2/D_c`, which is :math:`|g_\perp|/|n|` in the metric), the
relative energy change per iteration, and the change of the force on every
sphere, and stops when all three are below tolerance.

All vector work is done in place in preallocated buffers (numba kernels):
allocating grid-sized temporaries costs more than the stencil itself.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from .. import kernels
from ..discrete import free_energy
from . import convergence
from .constraints import BodyVolumes, PinnedProblem, wetted_area_values
from .preconditioner import bulk_hessian_for

# relative round-off of the energy sums: a decrease smaller than this cannot be verified
ROUNDOFF = 1e-13


@dataclass
class RelaxResult:
    phi: np.ndarray
    converged: bool
    iterations: int
    reason: str
    laplace_pressure: float
    energy: float  # E_h (interfacial energy, and the hydrostatic with gravity; without the -dp V term)
    volume: float
    forces: np.ndarray
    energy_monotone: bool
    history: list = field(default_factory=list)  # one dict per check
    objectives: list = field(default_factory=list)  # the objective after every accepted step
    wall_time_s: float = 0.0
    evaluations: int = 0
    area_multipliers: list | None = None  # pinned lines: mu_s of every pinned wetted area (in its order)


def _dot(a, b, vk=kernels.PARALLEL):
    return float(vk.dot(a.ravel(), b.ravel()))


class _Objective:
    """Evaluations in u-space (u = D^{1/2} phi) with an optional volume constraint."""

    def __init__(self, problem, volume_target, pressure):
        self.p = problem
        self.vk = problem.vector_kernels  # threaded on 3-D grids, serial on (r, z) grids
        # one volume per body (a BodyVolumes with several regions) or one total volume
        self.bodies = None
        if isinstance(volume_target, BodyVolumes):
            if volume_target.count > 1:
                self.bodies = volume_target
            volume_target = volume_target.total
        self.v0 = volume_target
        self.dp = 0.0 if volume_target is not None else float(pressure)
        d = problem.diagonal_scale()
        self.dm = 1.0 / np.sqrt(d)  # D^{-1/2}
        self.dm2 = 1.0 / d  # D^{-1}
        self.sqrt_d = np.sqrt(d)
        shape = problem.grid.shape
        self.g = np.zeros(shape)
        self.n = np.zeros(shape)

    def retract(self, phi, max_newton=8):
        """Newton steps along D^{-1} n until V_h(phi) = V_0 (relative 1e-13)."""
        if self.v0 is None:
            return
        if self.bodies is not None:
            return self._retract_bodies(phi, max_newton)
        pf, nf, wf = phi.ravel(), self.n.ravel(), self.dm2.ravel()
        for _ in range(max_newton):
            vol = self.p.volume_gradient(phi, self.n)
            r = self.v0 - vol
            if abs(r) <= 1e-13 * abs(self.v0):
                break
            _, nn = self.vk.weighted_dots(nf, nf, wf)
            if not (nn > 0 and np.isfinite(nn)):
                break
            self.vk.axpy_weighted(pf, r / nn, nf, wf)

    def _retract_bodies(self, phi, max_newton):
        """Newton steps along D^{-1} n_b, independently in every region (disjoint supports)."""
        b = self.bodies
        for _ in range(max_newton):
            self.p.volume_gradient(phi, self.n)
            r = b.targets - b.sums(self.p.cell_volumes(phi))
            if np.all(np.abs(r) <= 1e-13 * abs(self.v0)):
                break
            nn = b.sums(self.n * self.n * self.dm2)
            step = np.divide(r, nn, out=np.zeros_like(r), where=nn > 0)
            phi += b.spread(step) * self.dm2 * self.n

    def project(self, d, nu):
        """d <- d minus its component along the constraint normal(s) nu (u-space)."""
        if self.bodies is None:
            vk = self.vk
            vk.axpy(d.ravel(), -_dot(d, nu, vk) / max(_dot(nu, nu, vk), 1e-300), nu.ravel())
            return
        b = self.bodies
        c = b.sums(d * nu) / np.maximum(b.sums(nu * nu), 1e-300)
        d -= b.spread(c) * nu

    def evaluate(self, phi, gp_out, nu_out):
        """Objective, multiplier(s) and parts; projected u-gradient into ``gp_out``
        and the u-normal into ``nu_out`` (fixed volume only).  With one volume
        per body the multiplier is the array of the bodies' Laplace pressures."""
        omega, parts = self.p.energy_gradient(phi, self.dp, self.g)
        gf, nf = self.g.ravel(), self.n.ravel()
        if self.v0 is None:
            np.multiply(self.g, self.dm, out=gp_out)
            return omega, self.dp, parts
        if self.bodies is not None:
            b = self.bodies
            self.p.volume_gradient(phi, self.n)
            lam = b.sums(self.g * self.n * self.dm2) / np.maximum(b.sums(self.n * self.n * self.dm2), 1e-300)
            np.multiply(self.g - b.spread(lam) * self.n, self.dm, out=gp_out)
            np.multiply(self.n, self.dm, out=nu_out)
            return omega, lam, parts
        self.p.volume_gradient(phi, self.n)
        gn, nn = self.vk.weighted_dots(gf, nf, self.dm2.ravel())
        lam = gn / max(nn, 1e-300)
        self.vk.scaled_combination(gp_out.ravel(), gf, -lam, nf, self.dm.ravel())
        np.multiply(self.n, self.dm, out=nu_out)
        return omega, lam, parts

    def normal_u(self, phi, out):
        self.p.volume_gradient(phi, self.n)
        np.multiply(self.n, self.dm, out=out)
        return out

    #: whether the search direction is projected on the constraints' tangent space
    @property
    def constrained(self) -> bool:
        return self.v0 is not None

    def normal_buffer(self) -> np.ndarray:
        """A buffer for the u-normal(s) of :meth:`evaluate`."""
        return np.zeros(self.p.grid.shape)

    def monitor_normal(self, phi, nu):
        """The u-normal of the volume constraint that the convergence check divides by."""
        return nu if self.v0 is not None else self.normal_u(phi, nu)


def _solve_small(gram, rhs):
    """x with gram x = rhs for a small Gram matrix; least squares where it is singular to rounding (a
    constraint's normal vanishes: a pinned sphere without a line near it)."""
    d = np.sqrt(np.abs(np.diag(gram)))
    if np.all(d > 0):
        scaled = gram / np.outer(d, d)  # unit diagonal: its determinant (at most 1) measures the normals' angles
        if np.linalg.det(scaled) > 1e-12:
            return np.linalg.solve(scaled, rhs / d) / d
    return np.linalg.lstsq(gram, rhs, rcond=1e-12)[0]


class _PinnedObjective(_Objective):
    r""":class:`_Objective` with pinned wetted areas (:class:`~phasefield.solvers.constraints.WettedAreas`)
    besides the volume(s): K constraints :math:`c_i(\phi) = 0` whose normals :math:`n_i` overlap (an area's
    lies inside the volume's), so every operation solves the K x K Gram system
    :math:`G_{ij} = \langle n_i, D^{-1} n_j\rangle`:

    * multipliers :math:`G\lambda = (\langle g, D^{-1} n_i\rangle)_i`, projected gradient
      :math:`g - \sum_i \lambda_i n_i`;
    * retraction: Newton steps :math:`\phi \leftarrow \phi + D^{-1}\sum_i c_i n_i`, :math:`G c = r`
      (the residuals), to 1e-13 of each target;
    * the search direction projected on :math:`\{d : \langle d, \nu_i\rangle = 0\}` in u-space.

    At fixed pressure the areas are the only constraints; the multiplier vector is then
    :math:`(\Delta p, \mu_1, \dots)`, else :math:`(\Delta p_1, \dots, \mu_1, \dots)`."""

    def __init__(self, problem, volume_target, pressure, areas):
        super().__init__(problem, volume_target, pressure)
        self.areas = areas
        self.weights = areas.weights(problem.grid, problem.scene)
        self.kv = 0 if self.v0 is None else (self.bodies.count if self.bodies is not None else 1)
        self.k = self.kv + areas.count
        self.normals = np.zeros((self.k, *problem.grid.shape))
        self._scaled = np.zeros_like(self.normals)
        self.masks = None
        if self.bodies is not None:
            self.masks = [self.bodies.regions == b for b in range(self.bodies.count)]
        volumes = [] if self.v0 is None else (list(self.bodies.targets) if self.bodies is not None else [self.v0])
        self.scales = np.maximum(np.abs(np.concatenate([volumes, areas.targets])), 1e-300)

    @property
    def constrained(self) -> bool:
        return True

    def normal_buffer(self) -> np.ndarray:
        return np.zeros((self.k, *self.p.grid.shape))

    def monitor_normal(self, phi, nu):
        if self.kv:
            return nu[: self.kv].sum(axis=0)
        out = np.zeros(self.p.grid.shape)
        return self.normal_u(phi, out)

    def _fill(self, phi):
        """The normals at ``phi`` (into self.normals, and D^{-1} times them) and the residuals."""
        r = np.empty(self.k)
        if self.kv:
            vol = self.p.volume_gradient(phi, self.n)
            if self.bodies is None:
                self.normals[0] = self.n
                r[0] = self.v0 - vol
            else:
                for b, mask in enumerate(self.masks):
                    np.multiply(self.n, mask, out=self.normals[b])
                r[: self.kv] = self.bodies.targets - self.bodies.sums(self.p.cell_volumes(phi))
        r[self.kv :] = self.areas.targets - wetted_area_values(
            self.weights, phi, out=self.normals[self.kv :], vk=self.vk
        )
        np.multiply(self.normals, self.dm2, out=self._scaled)
        flat_s, flat_n = self._scaled.reshape(self.k, -1), self.normals.reshape(self.k, -1)
        return r, flat_s @ flat_n.T

    def retract(self, phi, max_newton=8):
        for _ in range(max_newton):
            r, gram = self._fill(phi)
            if np.all(np.abs(r) <= 1e-13 * self.scales):
                break
            c = _solve_small(gram, r)
            if not np.all(np.isfinite(c)):
                break
            phi += np.tensordot(c, self._scaled, axes=1)

    def project(self, d, nu):
        flat = nu.reshape(self.k, -1)
        c = _solve_small(flat @ flat.T, flat @ d.ravel())
        d -= np.tensordot(c, nu, axes=1)

    def evaluate(self, phi, gp_out, nu_out):
        omega, parts = self.p.energy_gradient(phi, self.dp, self.g)
        _, gram = self._fill(phi)
        lam = _solve_small(gram, self._scaled.reshape(self.k, -1) @ self.g.ravel())
        np.multiply(self.g - np.tensordot(lam, self.normals, axes=1), self.dm, out=gp_out)
        np.multiply(self.normals, self.dm, out=nu_out)
        if self.v0 is None:
            lam = np.concatenate([[self.dp], lam])
        return omega, lam, parts


def _pressure(lam):
    """The multiplier as reported: a float, or a list of the bodies' Laplace pressures."""
    return float(lam) if np.ndim(lam) == 0 else [float(x) for x in lam]


def _check(monitor, obj, phi, it, f, parts, lam, gp, nu):
    """A convergence check of the state (phi, its objective f, parts, multiplier lam, u-gradient gp and,
    at fixed volume, u-normal nu); returns the monitor's (stop?, reason)."""
    normal = obj.monitor_normal(phi, nu)
    return monitor.check(phi, iteration=it, objective=f, parts=parts, laplace_pressure=lam, grad_u=gp, normal_u=normal)


def _flat_converged(monitor, settings) -> bool:
    """Whether a state where the energy is flat to round-off (no measurable descent) is converged: the
    pressure spread, force change and pressure change of the last check are within tolerance."""
    info = monitor.history[-1]
    return bool(
        info["pressure_spread"] < settings.pressure_tol
        and info["force_change"] < settings.force_tol
        and info["pressure_change"] < settings.force_tol
    )


def _two_loop(q, S, Y, rho, vk=kernels.PARALLEL, precond=None):
    r"""q <- H q by the L-BFGS two-loop recursion, with fused in-place passes.  The initial inverse Hessian
    is :math:`\gamma I`, :math:`\gamma = s^T y / y^T y` of the newest pair, or the preconditioner
    ``precond`` (:class:`~phasefield.solvers.preconditioner.BulkHessian`), unscaled: it is already the
    inverse of the bulk's Hessian, and a scalar fitted to the newest pair (which mostly moves the
    interface, where the Hessian is softer) would lengthen the bulk's steps past their minimum."""
    qf = q.ravel()
    m = len(S)
    if not m:
        if precond is not None:
            precond.apply(q)
        return q
    alpha = [0.0] * m
    a = rho[-1] * _dot(S[-1], q, vk)
    for i in range(m - 1, -1, -1):
        alpha[i] = a
        if i > 0:
            a = rho[i - 1] * vk.axpy_dot(qf, -alpha[i], Y[i].ravel(), S[i - 1].ravel())
        else:
            vk.axpy(qf, -alpha[i], Y[i].ravel())
    if precond is None:
        qf *= _dot(S[-1], Y[-1], vk) / _dot(Y[-1], Y[-1], vk)
    else:
        precond.apply(q)
    b = rho[0] * _dot(Y[0], q, vk)
    for i in range(m):
        if i + 1 < m:
            b = rho[i + 1] * vk.axpy_dot(qf, alpha[i] - b, S[i].ravel(), Y[i + 1].ravel())
        else:
            vk.axpy(qf, alpha[i] - b, S[i].ravel())
    return q


def relax_lbfgs(
    problem,
    phi,
    settings,
    *,
    volume_target=None,
    pressure=None,
    start_iteration=0,
    callback=None,
    max_step=0.2,
    pinned=None,
) -> RelaxResult:
    """Relax ``phi`` to a minimum; see the module docstring.

    ``settings`` is a :class:`~phasefield.scene.SolverSettings`.  ``callback``
    (if given) is called at every check with (iteration, phi, info dict); it
    may return True to stop the relaxation (reason "stopped").  ``pinned`` (a
    :class:`~phasefield.solvers.constraints.WettedAreas`) holds the wetted areas of some spheres as well
    (:class:`_PinnedObjective`): the result's ``area_multipliers`` are their mu_s, and its
    forces those of the pinned lines (:class:`~phasefield.solvers.constraints.PinnedProblem`).
    """
    t0 = time.perf_counter()
    evals0 = problem.evaluations
    precond = bulk_hessian_for(problem, settings)  # of the problem the constraints act on
    if pinned is not None and pinned.count:
        obj = _PinnedObjective(problem, volume_target, pressure, pinned)
        problem = PinnedProblem(problem, pinned, max(obj.kv, 1), obj.bodies is not None)
        obj.p = problem
    else:
        obj = _Objective(problem, volume_target, pressure)
    if getattr(problem, "lbfgs_iterations", None) is not None and obj.bodies is None:
        return _relax_fused(problem, obj, phi, settings, start_iteration, callback, max_step, t0, evals0)
    vk = obj.vk
    shape = phi.shape
    phi = np.array(phi, dtype=float, copy=True)
    trial = np.empty(shape)
    gp, gp_t = np.empty(shape), np.empty(shape)
    nu, nu_t = obj.normal_buffer(), obj.normal_buffer()
    d = np.empty(shape)
    step = np.empty(shape)
    spare = []  # recycled history buffers
    fixed_volume = obj.constrained

    obj.retract(phi)
    f, lam, parts = obj.evaluate(phi, gp, nu)
    if not np.isfinite(f):
        raise FloatingPointError("the initial field gives a non-finite energy")
    S, Y, rho = [], [], []
    objectives = [f]
    monotone = True
    monitor = convergence.Monitor(problem, settings, phi, f, lam, start_iteration, callback, t0, objectives)
    converged, reason = False, "max_iterations"
    it = start_iteration
    end = start_iteration + settings.max_iterations
    fresh = True
    while it < end:
        np.copyto(d, gp)
        _two_loop(d, S, Y, rho, vk, precond)
        np.negative(d, out=d)
        if fixed_volume:
            obj.project(d, nu)
        slope = _dot(gp, d, vk)
        if slope >= 0:
            spare.extend(S + Y)
            S, Y, rho = [], [], []
            np.negative(gp, out=d)
            if precond is not None:
                precond.apply(d)
                if fixed_volume:
                    obj.project(d, nu)
            slope = _dot(gp, d, vk)
        np.multiply(d, obj.dm, out=step)
        biggest = vk.max_abs(step.ravel())
        t = 1.0
        if not S or biggest > max_step:
            t = min(1.0, max_step / max(biggest, 1e-300))
        accepted = flat = False
        for _ in range(30):
            vk.lincomb(trial.ravel(), phi.ravel(), t, step.ravel())
            obj.retract(trial)
            f_t, lam_t, parts_t = obj.evaluate(trial, gp_t, nu_t)
            if np.isfinite(f_t) and f_t <= f + 1e-4 * t * slope:
                accepted = True
                break
            if np.isfinite(f_t) and abs(t * slope) < ROUNDOFF * abs(f):
                flat = True  # the decrease asked for is below the round-off of the energy
                break
            t *= 0.5
        if not accepted:
            if not np.isfinite(f_t) and fresh:
                reason = "non_finite"
                break
            if flat or fresh:
                # no measurable descent: the energy is flat to round-off here.
                # Converged if the other measures say so.
                _check(monitor, obj, phi, it, f, parts, lam, gp, nu)
                if _flat_converged(monitor, settings):
                    converged, reason = True, "converged_at_roundoff"
                    break
                if fresh:
                    reason = "line_search_failed"
                    break
            spare.extend(S + Y)
            S, Y, rho = [], [], []
            fresh = True
            continue
        fresh = False
        s_new = spare.pop() if spare else np.empty(shape)
        y_new = spare.pop() if spare else np.empty(shape)
        vk.scaled_combination(s_new.ravel(), trial.ravel(), -1.0, phi.ravel(), obj.sqrt_d.ravel())
        vk.lincomb(y_new.ravel(), gp_t.ravel(), -1.0, gp.ravel())
        sy = _dot(s_new, y_new, vk)
        if sy > 1e-12 * np.sqrt(_dot(s_new, s_new, vk) * _dot(y_new, y_new, vk)):
            S.append(s_new)
            Y.append(y_new)
            rho.append(1.0 / sy)
            if len(S) > settings.history:
                spare.extend((S.pop(0), Y.pop(0)))
                rho.pop(0)
        else:
            spare.extend((s_new, y_new))
        if f_t > f:
            monotone = False
        phi, trial = trial, phi
        gp, gp_t = gp_t, gp
        nu, nu_t = nu_t, nu
        f, lam, parts = f_t, lam_t, parts_t
        objectives.append(f)
        it += 1
        if monitor.due(it):
            stop, why = _check(monitor, obj, phi, it, f, parts, lam, gp, nu)
            if stop:
                converged, reason = why == "converged", why
                break
    return relax_result(problem, phi, lam, parts, converged, it, reason, monotone, monitor, objectives, t0, evals0)


def relax_result(problem, phi, lam, parts, converged, it, reason, monotone, monitor, objectives, t0, evals0):
    """The :class:`RelaxResult` of a finished relaxation (either solver): the forces at ``phi``, the energy
    E = bulk + gradient + wall of ``parts``, and the wall time and evaluations since ``t0``, ``evals0``.  A state
    the monitor has just checked (iteration ``it``: each accepted step has its own) keeps the check's forces."""
    checked = monitor.history[-1]["iteration"] == it if monitor.history else False
    forces = monitor.forces if checked else problem.forces(phi, lam)
    mu = None
    if isinstance(problem, PinnedProblem):
        lam, mu = problem.split(lam)
        mu = [float(x) for x in mu]
    return RelaxResult(
        phi=phi,
        converged=converged,
        iterations=it,
        reason=reason,
        laplace_pressure=_pressure(lam),
        energy=free_energy(parts),
        volume=parts["volume"],
        forces=forces,
        energy_monotone=monotone,
        history=monitor.history,
        objectives=objectives,
        wall_time_s=time.perf_counter() - t0,
        evaluations=problem.evaluations - evals0,
        area_multipliers=mu,
    )


def _relax_fused(problem, obj, phi, settings, start_iteration, callback, max_step, t0, evals0):
    """:func:`relax_lbfgs` with the iterations between two checks run by the problem's compiled loop
    (``problem.lbfgs_iterations``, the same iteration: :func:`phasefield.kernels.axisym_lbfgs_iterations`);
    the checks, and what follows a failed line search, are those of the Python loop."""
    shape = phi.shape
    phis, gps, nus = np.empty((2, *shape)), np.empty((2, *shape)), np.zeros((2, *shape))
    phis[0] = phi
    ring = settings.history + 1
    S, Y, rho = np.zeros((ring, phi.size)), np.zeros((ring, phi.size)), np.zeros(ring)
    ring_state = np.array([0, 0, 1, 1, 0], dtype=np.int64)  # count, head, fresh, monotone, evaluations
    state = np.zeros(6)  # f, lam, E_bulk, E_gradient, E_wall, V
    cur = 0
    obj.retract(phis[0])
    f, lam, parts = obj.evaluate(phis[0], gps[0], nus[0])
    if not np.isfinite(f):
        raise FloatingPointError("the initial field gives a non-finite energy")
    state[:] = f, lam, parts["bulk"], parts["gradient"], parts["wall"], parts["volume"]
    objectives = [f]
    monitor = convergence.Monitor(problem, settings, phis[0], f, lam, start_iteration, callback, t0, objectives)
    converged, reason = False, "max_iterations"
    it = start_iteration
    end = start_iteration + settings.max_iterations
    block = np.empty(settings.check_every)
    work = (np.empty(shape), np.empty(shape))  # direction and step of the compiled loop

    def now():
        f, lam = float(state[0]), float(state[1])
        parts = {
            "bulk": float(state[2]),
            "gradient": float(state[3]),
            "wall": float(state[4]),
            "volume": float(state[5]),
        }
        return phis[cur], gps[cur], nus[cur], f, lam, parts

    while it < end:
        n_iter = min(settings.check_every - (it - start_iteration) % settings.check_every, end - it)
        status, done, cur = problem.lbfgs_iterations(
            phis, gps, nus, cur, S, Y, rho, ring_state, state, block, n_iter, obj, work, settings.history, max_step
        )
        objectives.extend(block[:done].tolist())
        it += done
        phi, gp, nu, f, lam, parts = now()
        if status == 1:
            reason = "non_finite"
            break
        if status == 2:
            _check(monitor, obj, phi, it, f, parts, lam, gp, nu)
            if _flat_converged(monitor, settings):
                converged, reason = True, "converged_at_roundoff"
                break
            if ring_state[2]:
                reason = "line_search_failed"
                break
            ring_state[0], ring_state[2] = 0, 1
            continue
        if monitor.due(it):
            stop, why = _check(monitor, obj, phi, it, f, parts, lam, gp, nu)
            if stop:
                converged, reason = why == "converged", why
                break
    phi, gp, nu, f, lam, parts = now()
    problem.evaluations += int(ring_state[4])
    return relax_result(
        problem, phi.copy(), lam, parts, converged, it, reason, bool(ring_state[3]), monitor, objectives, t0, evals0
    )

r"""Cahn-Hilliard relaxation: an H^-1 gradient flow that conserves the liquid volume.

In the variable :math:`u = W^{-1}\phi` (:math:`W = D^{-1/2}`, the diagonal
scaling of :mod:`phasefield.solvers.lbfgs`, proportional to
:math:`\psi^{-1/2}`: the smoothed-boundary weighting that lets cells inside
the diffuse wall move at the same rate as fluid cells) the flow is

.. math:: \partial_t u = -\mathcal{L}\,W(\nabla E - \lambda\,\nabla V),\qquad
          \mathcal{L} = -\Delta + P_0 ,

with :math:`\lambda` chosen at every step so that the step is tangent to
:math:`V = V_0` (:math:`\lambda = \langle Wn, \mathcal{L}Wg\rangle/\langle Wn, \mathcal{L}Wn\rangle`).
It is a gradient flow, :math:`dE/dt = -\|W(g-\lambda n)\|^2_{\mathcal{L}} \le 0`.
:math:`P_0` (projection on constants) makes the metric definite: the flow
conserves the *liquid volume* :math:`V = \int\psi h(\phi)` and not
:math:`\int\phi`.  Conserving :math:`\int\phi` as well would add a second
multiplier that shifts the bulk values of :math:`\phi` and moves liquid in or
out of the bridge (the known pitfall of the plain Cahn-Hilliard equation);
here the equilibrium is :math:`\nabla E = \lambda\nabla V`, the same as the
volume-constrained minimiser's.

Time stepping is linearly stabilised and semi-implicit (large steps):

.. math:: (I + \Delta t\,\mathcal{L}A)\,\delta u = -\Delta t\,\mathcal{L}\,W(g^n - \lambda n^n),
          \qquad A = \frac{1 - \beta\Delta}{1 + 6\beta},\ \beta = \frac{\epsilon^2}{2h^2},

where A is the constant-coefficient part of the scaled Hessian :math:`WHW`
(bulk curvature plus gradient term), solved exactly by a cosine transform
(no-flux box).  The variable parts (psi, the double-well curvature, the wall)
stay explicit, so each step is checked: the field is put back on the volume
constraint, and a step that would raise the energy is rejected and retried
with half the time step (which grows by 1.5 after each success).  The energy
therefore never increases and the volume is conserved to round-off.  At fixed
pressure the same scheme relaxes :math:`\Omega = E - \Delta p V` with
:math:`\lambda = \Delta p`.
"""

from __future__ import annotations

import time

import numpy as np
from scipy import fft

from . import convergence
from .constraints import BodyVolumes
from .lbfgs import RelaxResult, _dot, _Objective, relax_result

MAX_TIME_STEP = 1e6


def _laplacian_symbol(shape, h):
    """Eigenvalues (>= 0) of -Delta_h with no-flux walls on a cell-centred grid (DCT-II modes)."""
    lam = np.zeros(shape)
    for ax, n in enumerate(shape):
        k = np.arange(n)
        ev = (2.0 - 2.0 * np.cos(np.pi * k / n)) / h**2
        sh = [1, 1, 1]
        sh[ax] = n
        lam = lam + ev.reshape(sh)
    return lam


def relax_cahn_hilliard(
    problem, phi, settings, *, volume_target=None, pressure=None, start_iteration=0, callback=None
) -> RelaxResult:
    """Relax ``phi`` by the stabilised semi-implicit scheme above (see module docstring)."""
    t0 = time.perf_counter()
    evals0 = problem.evaluations
    g = problem.grid
    m = problem.model
    if isinstance(volume_target, BodyVolumes):
        if volume_target.count > 1:
            raise ValueError("the Cahn-Hilliard scheme keeps one total volume; use lbfgs for one volume per body")
        volume_target = volume_target.total
    obj = _Objective(problem, volume_target, pressure)
    fixed_volume = volume_target is not None
    # dimensionless operators on the unit lattice (u-space, see module docstring)
    lap = _laplacian_symbol(g.shape, 1.0)
    lsym = lap.copy()
    lsym.flat[0] = 1.0  # the P0 mode: the metric is definite
    beta = m.interface_width**2 / (2.0 * g.spacing**2)
    asym = (1.0 + beta * lap) / (1.0 + 6.0 * beta)
    act = g.active.astype(bool)

    def apply_l(v):
        return fft.idctn(lsym * fft.dctn(v, type=2, norm="ortho"), type=2, norm="ortho")

    phi = np.array(phi, dtype=float, copy=True)
    obj.retract(phi)
    gp, nu = np.empty(g.shape), np.zeros(g.shape)
    gp_t, nu_t = np.empty(g.shape), np.zeros(g.shape)
    f, lam, parts = obj.evaluate(phi, gp, nu)
    dt = settings.time_step if settings.time_step else 1.0
    objectives = [f]
    monitor = convergence.Monitor(problem, settings, phi, f, lam, start_iteration, callback, t0, objectives)
    converged, reason = False, "max_iterations"
    it = start_iteration
    end = start_iteration + settings.max_iterations
    rejections = 0
    while it < end:
        g_u = obj.g * obj.dm
        l_g = apply_l(g_u)
        if fixed_volume:
            l_n = apply_l(nu)
            lam_step = _dot(nu, l_g) / max(_dot(nu, l_n), 1e-300)
            rhs = l_g - lam_step * l_n
        else:
            rhs = l_g
        rhs_hat = fft.dctn(rhs, type=2, norm="ortho")
        accepted = False
        for _ in range(40):
            delta_u = -dt * fft.idctn(rhs_hat / (1.0 + dt * lsym * asym), type=2, norm="ortho")
            trial = phi + np.where(act, delta_u * obj.dm, 0.0)
            obj.retract(trial)
            f_t, lam_t, parts_t = obj.evaluate(trial, gp_t, nu_t)
            if np.isfinite(f_t) and f_t <= f:
                accepted = True
                break
            dt *= 0.5
            rejections += 1
        if not accepted:
            reason = "step_rejected"
            obj.evaluate(phi, gp, nu)
            break
        phi, f, lam, parts = trial, f_t, lam_t, parts_t
        gp, gp_t = gp_t, gp
        nu, nu_t = nu_t, nu
        objectives.append(f)
        # beyond ~1e6 the step is the dt -> infinity (A^-1) step; growing further only overflows
        dt = min(1.5 * dt, MAX_TIME_STEP)
        it += 1
        if monitor.due(it):
            stop, why = monitor.check(
                phi,
                iteration=it,
                objective=f,
                parts=parts,
                laplace_pressure=lam,
                grad_u=gp,
                normal_u=(nu if fixed_volume else obj.normal_u(phi, nu)),
                time_step=dt,
                rejections=rejections,
            )
            if stop:
                converged, reason = why == "converged", why
                break
    monotone = bool(np.all(np.diff(objectives) <= 0))
    return relax_result(problem, phi, lam, parts, converged, it, reason, monotone, monitor, objectives, t0, evals0)

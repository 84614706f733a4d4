"""The stopping rule shared by all relaxation schemes.

Convergence is measured, not assumed.  At every check the solver reports

* ``pressure_spread``: the rms spread of the local chemical potential about
  the Laplace pressure, |g_perp| / |n| in the preconditioning metric (g_perp
  the constrained gradient, n the volume gradient), relative to
  max(|dp|, sigma/R_min);
* ``energy_change``: the relative change of the objective per iteration over
  the last :data:`ENERGY_WINDOW` iterations (fewer if the last check is
  nearer): the current rate of descent, where the average since the last
  check would still carry the fast start of a converging relaxation;
* ``force_change``: the largest change of a sphere's force since the last
  check, relative to the largest force (or sigma R_min when all vanish), and
  ``pressure_change``, the change of the Laplace pressure (relative to
  max(|dp|, sigma/R_min)), both held to ``force_tol``;

and the relaxation stops when all three are below their tolerances.
"""

from __future__ import annotations

import time

import numpy as np

from .. import interrupts
from ..discrete import free_energy

#: the iterations over which ``energy_change`` is measured (at most those since the last check)
ENERGY_WINDOW = 10


def _dot(a, b, problem):
    return float(problem.vector_kernels.dot(a.ravel(), b.ravel()))


def check(
    problem,
    settings,
    phi,
    *,
    iteration,
    objective,
    parts,
    laplace_pressure,
    grad_u,
    normal_u,
    previous_objective,
    previous_forces,
    previous_pressure,
    t0,
    recent_objective=None,
    recent_span=0,
    **extra,
):
    """(info dict, converged?) at a convergence check; see the module docstring.  The energy change is
    measured from ``recent_objective``, the objective ``recent_span`` iterations before, when given, else
    from ``previous_objective`` over ``settings.check_every`` iterations."""
    scene = problem.scene
    rmin = float(scene.radii.min()) if len(scene.spheres) else 1.0
    sigma = scene.surface_tension
    forces = problem.forces(phi, laplace_pressure)
    spread = np.sqrt(_dot(grad_u, grad_u, problem) / max(_dot(normal_u, normal_u, problem), 1e-300))
    mu_change = 0.0
    if hasattr(problem, "split"):
        # pinned lines (phasefield.solvers.constraints.PinnedProblem): the pressures, then the areas'
        # multipliers, whose change (relative to sigma: a change of the apparent angle's cosine) is held
        # to force_tol like the pressure's
        (laplace_pressure, mu), (previous_pressure, mu_before) = (
            problem.split(laplace_pressure),
            problem.split(previous_pressure),
        )
        mu_change = float(np.max(np.abs(mu - mu_before), initial=0.0)) / sigma
        extra = {**extra, "area_multipliers": [float(x) for x in mu]}
    # one pressure, or one per liquid body (one volume constraint per body)
    dp_all = np.atleast_1d(np.asarray(laplace_pressure, float))
    p_scale = max(float(np.max(np.abs(dp_all))), sigma / rmin)
    spread_rel = spread / p_scale
    dp_rel = float(np.max(np.abs(dp_all - np.asarray(previous_pressure, float)))) / p_scale
    dp_rel = max(dp_rel, mu_change)
    e_scale = max(abs(objective), sigma * rmin**2 * 1e-3)
    if recent_objective is None:
        recent_objective, recent_span = previous_objective, settings.check_every
    de_rel = abs(recent_objective - objective) / e_scale / max(recent_span, 1)
    f_scale = max(float(np.max(np.linalg.norm(forces, axis=1), initial=0.0)), sigma * rmin * 1e-3)
    df_rel = float(np.max(np.linalg.norm(forces - previous_forces, axis=1), initial=0.0)) / f_scale
    info = {
        "iteration": iteration,
        "objective": objective,
        "energy": free_energy(parts),
        "volume": parts["volume"],
        "laplace_pressure": float(dp_all[0]) if np.ndim(laplace_pressure) == 0 else dp_all.tolist(),
        "pressure_spread": spread_rel,
        "energy_change": de_rel,
        "force_change": df_rel,
        "pressure_change": dp_rel,
        **extra,
        "forces": forces.tolist(),
        "time_s": time.perf_counter() - t0,
    }
    ok = (
        spread_rel < settings.pressure_tol
        and de_rel < settings.energy_tol
        and df_rel < settings.force_tol
        and dp_rel < settings.force_tol
    )
    return info, forces, ok


class Monitor:
    """Runs :func:`check` every ``settings.check_every`` iterations and keeps
    the history; shared by the relaxation schemes.  ``objectives`` is the
    solver's list of the objective after every accepted step (its first entry
    that of ``phi``), which it extends as it goes: the energy change is read
    from its last :data:`ENERGY_WINDOW` entries."""

    def __init__(
        self, problem, settings, phi, objective, laplace_pressure, start_iteration, callback, t0, objectives=None
    ):
        self.problem, self.settings = problem, settings
        self.start, self.callback, self.t0 = start_iteration, callback, t0
        self.objective, self.pressure = objective, laplace_pressure
        self.forces = problem.forces(phi, laplace_pressure)
        self.history = []
        self.objectives = objectives
        self.last_step = 0  # the number of accepted steps at the last check

    def due(self, iteration) -> bool:
        return (iteration - self.start) % self.settings.check_every == 0

    def check(self, phi, *, iteration, objective, parts, laplace_pressure, grad_u, normal_u, **extra):
        """Measure; returns (stop?, reason).  Reason is "converged", "stopped" or None.  A signal recorded
        by the command line raises ``KeyboardInterrupt`` here (:func:`phasefield.interrupts.raise_if_received`)."""
        interrupts.raise_if_received()
        window = {}
        if self.objectives is not None and len(self.objectives) > self.last_step + 1:
            span = min(ENERGY_WINDOW, len(self.objectives) - 1 - self.last_step)
            window = {"recent_objective": self.objectives[-1 - span], "recent_span": span}
            self.last_step = len(self.objectives) - 1
        info, forces, ok = check(
            self.problem,
            self.settings,
            phi,
            iteration=iteration,
            objective=objective,
            parts=parts,
            laplace_pressure=laplace_pressure,
            grad_u=grad_u,
            normal_u=normal_u,
            previous_objective=self.objective,
            previous_forces=self.forces,
            previous_pressure=self.pressure,
            t0=self.t0,
            **window,
            **extra,
        )
        self.history.append(info)
        self.objective, self.forces, self.pressure = objective, forces, laplace_pressure
        if self.callback is not None and self.callback(iteration, phi, info):
            return True, "stopped"
        if ok:
            return True, "converged"
        return False, None

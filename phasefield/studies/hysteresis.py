r"""Contact-angle hysteresis along a sweep: each state's contact lines pinned, advancing or receding.

A sphere with an advancing angle :math:`\theta_a` and a receding angle :math:`\theta_r < \theta_a`
(:class:`~phasefield.scene.Sphere`) holds its contact line where the previous state of the sweep left it
while the angle the liquid makes there lies in :math:`[\theta_r, \theta_a]`; a line pushed beyond moves,
advancing at :math:`\theta_a` or receding at :math:`\theta_r`.  A pinned line's angle is whatever the
equilibrium needs, and a sharp equilibrium whose line sits at the filling angle :math:`\beta_0` with the
angle :math:`\theta^*` there is the free equilibrium at Young's angle :math:`\theta^*`.  So each state of a
sweep is the equilibrium at one wall angle per sphere, :math:`\theta_s`, chosen from the filling angle
:math:`\beta_s(\theta)` of its line (the polar angle of its sharp contact line about the sphere's centre,
from the sharp wetted area :math:`A = 2\pi R^2(1 - \cos\beta)`; a wall that wets more spreads the liquid,
so :math:`\beta_s` falls as :math:`\theta_s` rises):

* **pinned**: :math:`\beta_s(\theta^*) = \beta_{s,prev}` with :math:`\theta^*_s \in [\theta_r, \theta_a]`;
* **receding**: even at :math:`\theta_r` the line retreats, :math:`\beta_s(\theta_r) < \beta_{s,prev}`:
  :math:`\theta_s = \theta_r`;
* **advancing**: even at :math:`\theta_a` the line spreads, :math:`\beta_s(\theta_a) > \beta_{s,prev}`:
  :math:`\theta_s = \theta_a`.

:func:`pinned_state` solves this by Newton's method on the filling angles, each sphere's slope
:math:`d\beta_s/d\theta_s` by a finite difference (a line's own wall angle moves it most; the other's
effect enters the next step), every relaxation warm-started from the last.  The start of a sweep has no
previous state: it is the equilibrium at the advancing angle, as liquid spreading onto a dry sphere comes
to rest.  The lines must be axisymmetric (two spheres; :func:`phasefield.io.config.parse_scene` says so):
the pinned angle of a line that is not circular varies along it, which one wall angle per sphere cannot
hold.  Without hysteresis no part of this runs.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

#: the filling angles are matched to this (radians; 1e-4 is 0.006 degrees, well below the sharp line's
#: error against the exact bridge and above the noise of its fit)
BETA_TOLERANCE = 1e-4
#: relaxations per state at most (the first at the previous state's angles)
MAX_RELAXATIONS = 8
#: the finite-difference step of d beta / d theta (degrees)
ANGLE_STEP = 0.5


class HysteresisError(ValueError):
    """A state whose contact lines cannot be followed (no single sharp line on a sphere with hysteresis)."""


def wall_scene(scene, angles):
    """``scene`` with each sphere's wall at ``angles`` (degrees) and no hysteresis: the scene one relaxation
    solves."""
    spheres = tuple(
        dataclasses.replace(sp, contact_angle=float(a), receding_angle=None) for sp, a in zip(scene.spheres, angles)
    )
    return dataclasses.replace(scene, spheres=spheres)


def wall_angles(result) -> np.ndarray:
    """The wall angle of every sphere in the relaxation of ``result`` (degrees)."""
    return np.array([sp.contact_angle for sp in result.state.scene.spheres], float)


def filling_angles(result, spheres) -> np.ndarray:
    r"""The filling angle :math:`\beta = \arccos(1 - A/2\pi R^2)` of the one sharp contact line on each of
    ``spheres`` (radians), from ``wetted_area_sharp``; raises :class:`HysteresisError` where a sphere has no
    single measured line."""
    out = []
    for s in spheres:
        e = result.spheres[s]
        if e.get("contact_lines") != "ok" or e.get("n_contact_lines") != 1 or e.get("wetted_area_sharp") is None:
            raise HysteresisError(
                f"sphere {s}: contact-angle hysteresis follows one sharp contact line per sphere, and this state "
                f"has {e.get('contact_lines')!r} with {e.get('n_contact_lines')} line(s)"
            )
        radius = float(result.state.scene.spheres[s].radius)
        out.append(math.acos(max(-1.0, min(1.0, 1.0 - e["wetted_area_sharp"] / (2 * math.pi * radius * radius)))))
    return np.array(out)


def pinned_state(relax, scene, previous, stop=None):
    """The state of ``scene`` (its spheres moved from those of ``previous``, the state before) with every
    contact line pinned, advancing or receding (module docstring).

    ``relax(wall_scene, start)`` relaxes a scene of plain wall angles, warm-started from ``start`` (None: from
    ``previous``, carried onto the new geometry; else a result of the same geometry) and returns its
    :class:`~phasefield.equilibrium.Result`.  Returns (result, record) with record = {"contact_lines": one of
    "pinned", "advancing", "receding" per sphere (None without hysteresis, or where the lines could not be
    followed: a state past a rupture), "wall_angles": degrees, "relaxations": n, "converged": whether the
    filling angles were matched or every unmatched line sits at a bound}.  ``stop(result)`` true (a
    relaxation that stopped at a rupture) returns that result at once.  A trial whose line is lost (a Newton
    step too long, near the fold) is retried halfway back, twice at most."""
    hyst = np.array([s for s, sp in enumerate(scene.spheres) if sp.hysteresis])
    lo = np.array([sp.receding_angle if sp.hysteresis else sp.contact_angle for sp in scene.spheres], float)
    hi = np.array([sp.contact_angle for sp in scene.spheres], float)
    target = filling_angles(previous, hyst)
    angles = np.clip(wall_angles(previous), lo, hi)
    res = relax(wall_scene(scene, angles), None)
    n = 1
    record = {"contact_lines": None, "wall_angles": [float(a) for a in angles], "relaxations": n}
    if stop is not None and stop(res):
        return res, record
    try:
        beta = filling_angles(res, hyst)
    except HysteresisError as exc:
        return res, {**record, "converged": False, "not_followed": str(exc)}

    iterations = [res.iterations]

    def attempt(new):
        """Relax at the wall angles ``new`` from the current state, halving the change where the line is lost:
        (angles, result, beta) or None."""
        nonlocal n
        for _ in range(3):
            trial = relax(wall_scene(scene, new), res)
            n += 1
            iterations.append(trial.iterations)
            try:
                return new, trial, filling_angles(trial, hyst)
            except HysteresisError:
                new = 0.5 * (new + angles)
        return None

    slope = None
    while np.max(np.abs(beta - target)) > BETA_TOLERANCE and n < MAX_RELAXATIONS:
        at_bound = ((angles[hyst] <= lo[hyst]) & (beta < target)) | ((angles[hyst] >= hi[hyst]) & (beta > target))
        if np.all(at_bound | (np.abs(beta - target) <= BETA_TOLERANCE)):
            break  # each unmatched line already sits at its bound and moves on: it recedes or advances
        new = angles.copy()
        if slope is None:
            # d beta_s / d theta_s by a step of each angle (all at once: each line answers its own wall most),
            # away from the bound the angle sits at
            new[hyst] += np.where(angles[hyst] + ANGLE_STEP <= hi[hyst], ANGLE_STEP, -ANGLE_STEP)
        else:
            new[hyst] = np.clip(angles[hyst] - (beta - target) / slope, lo[hyst], hi[hyst])
            if np.allclose(new, angles, atol=1e-9, rtol=0.0):
                break  # every unmatched line sits at its bound: it advances or recedes
        got = attempt(new)
        if got is None:
            break
        new, res_n, beta_n = got
        moved = np.abs(new[hyst] - angles[hyst]) > 1e-9
        secant = (beta_n - beta) / np.where(moved, new[hyst] - angles[hyst], 1.0)
        # beta falls as the wall wets less: a secant of the other sign is noise, keep the slope there
        slope = np.where(moved & (secant < 0), secant, -1e-6 if slope is None else slope)
        angles, res, beta = new, res_n, beta_n
    states = [None] * len(scene.spheres)
    converged = True
    for k, s in enumerate(hyst):
        if abs(beta[k] - target[k]) <= BETA_TOLERANCE:
            states[s] = "pinned"
        elif angles[s] <= lo[s] and beta[k] < target[k]:
            states[s] = "receding"
        elif angles[s] >= hi[s] and beta[k] > target[k]:
            states[s] = "advancing"
        else:
            states[s], converged = "pinned", False
    if not converged:
        res.warnings.append(
            f"contact-angle hysteresis: the pinned lines were matched to {np.max(np.abs(beta - target)):.2g} rad "
            f"after {n} relaxations (tolerance {BETA_TOLERANCE:g})"
        )
        res.status = 1
    record = {"contact_lines": states, "wall_angles": [float(a) for a in angles], "relaxations": n}
    return res, {**record, "iterations": int(sum(iterations)), "converged": converged}

r"""Contact-angle hysteresis along a sweep: each state's contact lines pinned, advancing or receding.

A sphere with an advancing angle :math:`\theta_a` and a receding angle :math:`\theta_r < \theta_a`
(:class:`~phasefield.scene.Sphere`) holds its contact line where the previous state of the sweep left it
while the angle the liquid makes there lies in :math:`[\theta_r, \theta_a]`; a line pushed beyond moves,
advancing at :math:`\theta_a` or receding at :math:`\theta_r`.

A pinned line is a constraint: the diffuse wetted area of its sphere,
:math:`A_s(\phi) = \sum_c V_c\,g_s\,h(\bar\phi_c)` (:func:`phasefield.solvers.constraints.wetted_area_weight`),
stays that of the previous state while the liquid relaxes at its volume.  On an axisymmetric line that one
number is where the line sits.  Its multiplier :math:`\mu_s` gives the angle the liquid makes there,
:math:`\cos\theta_s^* = \cos\theta_s + \mu_s/\sigma`
(:class:`~phasefield.solvers.constraints.WettedAreas`), and the state is tested for stability with the
line held, so a pinned bridge holds to the fold of the pinned family, beyond the fold or the instability
of the free bridge at :math:`\theta^*`.  Each state of a sweep, :func:`pinned_state`:

* relax with every line pinned (a line that was receding or advancing is tried first free at its bound);
  a line whose :math:`\cos\theta^*` lies beyond [-1, 1] moves at once;
* the diffuse area a line holds shifts with the angle it makes (by about a third of the interface width
  times :math:`\cot\theta` along the line), so the held area is moved by secant steps (MAX_CORRECTIONS at
  most) until the line's sharp area (``wetted_area_sharp``) is the previous state's;
* then a line whose :math:`\theta^*` lies below :math:`\theta_r` recedes: it is released and relaxed free
  at :math:`\theta_r`; above :math:`\theta_a` it advances, free at :math:`\theta_a`; the others stay
  pinned;
* a released line that then has not moved the way it was released (by more than the line's accuracy) is
  pinned again, and stays pinned: its angle lies at the bound to that accuracy.  Every relaxation starts
  from the last: 1-5 per state.

The start of a sweep has no previous state: it is the equilibrium at the advancing angle, as liquid
spreading onto a dry sphere comes to rest.  A relaxation in which the bridge breaks with a line tried free
at its bound is repeated with the line held (the pinned bridge can hold past the free bridge's fold); a
break with the lines as decided ends the step, and past a rupture the lines are not followed (the drops
relax free at the last angles, clipped to the bounds: on the (r, z) grid, whose separate drops share one
volume constraint, a pinned drop could be drained by the other).  A receding or advancing line is tested
for stability free, though it can move only one way: a conservative test.  The lines must be axisymmetric (two spheres;
:func:`phasefield.io.config.parse_scene` says so): one area does not hold a line that is not circular,
which could slide round the sphere at a constant area.  Without hysteresis no part of this runs.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..solvers.constraints import WettedAreas, wetted_area_values

#: relaxations per state at most (each moves a held area, or releases or re-pins a line)
MAX_RELAXATIONS = 10
#: moves of a line's held area per state at most (on the 3-D grid the sharp line's noise can keep a secant
#: going); then its angle is judged where the line is
MAX_CORRECTIONS = 4
#: a pinned line is in place when its filling angle is that of the state before to this (radians): 1e-4
#: (0.006 degrees) on the (r, z) grid, whose sharp line is smooth; 3e-4 on the 3-D grid, above the noise of
#: its fit there (about 2e-4 at 14 cells per meniscus).  The angle a pinned line makes moves about 16 times
#: as much as its filling angle (V 0.05, gaps 0.12-0.15: exact.unequal.bridge_pinned), 0.1 and 0.3 degrees
BETA_TOLERANCE = 1e-4
BETA_TOLERANCE_3D = 3e-4
#: a sphere whose previous wetted area is below this fraction of its surface has no line to pin: liquid
#: reaching it spreads at the advancing angle
DRY_FRACTION = 1e-4


def _area_tolerance(result, sphere, area) -> float:
    r"""The filling angle's tolerance (BETA_TOLERANCE, or BETA_TOLERANCE_3D for a 3-D ``result``) as an area:
    :math:`dA/d\beta = 2\pi R^2 \sin\beta` at the line enclosing ``area``."""
    radius = result.state.scene.spheres[sphere].radius
    cos_beta = max(-1.0, min(1.0, 1.0 - area / (2.0 * math.pi * radius * radius)))
    tol = BETA_TOLERANCE if result.state.coaxial is not None else BETA_TOLERANCE_3D
    return tol * 2.0 * math.pi * radius * radius * max(math.sqrt(1.0 - cos_beta * cos_beta), 1e-3)


def wall_scene(scene, angles):
    """``scene`` with each sphere's wall at ``angles`` (degrees) and no hysteresis: the scene one relaxation
    solves."""
    spheres = tuple(
        dataclasses.replace(sp, contact_angle=float(a), receding_angle=None) for sp, a in zip(scene.spheres, angles)
    )
    return dataclasses.replace(scene, spheres=spheres)


def wall_angles(result) -> np.ndarray:
    """The wall angle of every sphere in the relaxation of ``result`` (degrees): a pinned line's apparent
    angle."""
    return np.array([sp.contact_angle for sp in result.state.scene.spheres], float)


def diffuse_wetted_areas(result, spheres) -> np.ndarray:
    r"""The diffuse wetted area :math:`A_s(\phi)` of each of ``spheres`` in the state of ``result``, of the full
    scene (the functional a pinned line holds, :func:`phasefield.solvers.constraints.wetted_area_weight`)."""
    state = result.state
    if state.coaxial is not None:
        grid, phi, scene, factor = state.coaxial.grid, state.coaxial.phi, state.coaxial.canonical, 1
    else:
        grid, phi, scene, factor = state.grid, state.phi, state.scene, state.mirrors.factor
    if not len(spheres):
        return np.zeros(0)
    weights = WettedAreas(tuple(spheres), np.zeros(len(spheres))).weights(grid, scene)
    return factor * wetted_area_values(weights, phi)


def sharp_wetted_area(result, sphere) -> float | None:
    """The area inside the one sharp contact line of ``sphere`` in ``result`` (``wetted_area_sharp``), or None
    where it has no single measured line."""
    e = result.spheres[sphere]
    if e.get("contact_lines") != "ok" or e.get("n_contact_lines") != 1:
        return None
    return e.get("wetted_area_sharp")


def _dry(scene, sphere, area) -> bool:
    """Whether ``area`` (diffuse) on ``sphere`` is too small to hold a line (DRY_FRACTION of its surface)."""
    return area < DRY_FRACTION * 4.0 * math.pi * scene.spheres[sphere].radius ** 2


def _apparent_cosines(result) -> dict:
    """{sphere: cos theta* (unclipped)} of the pinned lines of ``result``."""
    lines = result.settings.get("pinned_lines") or {"spheres": [], "apparent_cos_thetas": []}
    return dict(zip(lines["spheres"], lines["apparent_cos_thetas"]))


def _apparent_angles(result, spheres) -> dict:
    """{sphere: apparent angle (degrees; 0 or 180 where cos theta* lies beyond 1 or -1)} of the pinned lines
    of ``result``."""
    cos = _apparent_cosines(result)
    return {s: math.degrees(math.acos(max(-1.0, min(1.0, cos[s])))) for s in spheres if s in cos}


def pinned_state(relax, scene, previous, stop=None):
    """The state of ``scene`` (its spheres moved from those of ``previous``, the state before) with every
    contact line pinned, advancing or receding (module docstring).

    ``relax(wall_scene, start, pinned)`` relaxes a scene of plain wall angles with the wetted areas
    ``pinned`` = {sphere: area} held, warm-started from ``start`` (None: from ``previous``, carried onto the
    new geometry; else a result of the same geometry), and returns its
    :class:`~phasefield.equilibrium.Result`.  Returns (result, record) with record = {"contact_lines": one
    of "pinned", "advancing", "receding" per sphere (None without hysteresis), "wall_angles": degrees (a
    pinned line's apparent angle), "relaxations": n, "iterations", "converged": whether every line ended
    consistent and in place}.  ``stop(result)`` true (a relaxation that stopped at a rupture) returns that
    result at once."""
    n_spheres = len(scene.spheres)
    hyst = [s for s, sp in enumerate(scene.spheres) if sp.hysteresis]
    lo = np.array([sp.receding_angle if sp.hysteresis else sp.contact_angle for sp in scene.spheres], float)
    hi = np.array([sp.contact_angle for sp in scene.spheres], float)
    held = dict(zip(hyst, diffuse_wetted_areas(previous, hyst)))  # the constraints' values
    line = {s: sharp_wetted_area(previous, s) for s in hyst}  # where each line was
    angles = np.clip(wall_angles(previous), lo, hi)
    states: list = [None] * n_spheres
    # a line that was moving most likely goes on moving: tried first free at its bound (one relaxation where
    # it does; the check of the released lines below pins it where it does not)
    before = (previous.settings.get("hysteresis") or {}).get("contact_lines") or [None] * n_spheres
    for s in hyst:
        dry = _dry(scene, s, held[s])
        states[s] = "advancing" if dry else before[s] if before[s] in ("receding", "advancing") else "pinned"
        if states[s] != "pinned":
            angles[s] = lo[s] if states[s] == "receding" else hi[s]
    guessed = {s for s in hyst if states[s] != "pinned" and not _dry(scene, s, held[s])}
    res, start = None, None
    tried: dict = {}  # the last (held area, sharp area) of each pinned line
    corrections: dict = {}  # how often each line's held area was moved in this state
    repinned: dict = {}  # lines released and pinned again: which way they had been released
    unmeasured: set = set()  # pinned lines without a sharp measure: held by their diffuse area alone
    # d(sharp area)/d(held area) of each line, from the state before when it measured one
    before = (previous.settings.get("hysteresis") or {}).get("line_slopes") or {}
    slopes = {int(k): float(v) for k, v in before.items()}
    iterations, n, converged, relaxed_as = 0, 0, False, list(states)
    while n < MAX_RELAXATIONS:
        pinned = {s: float(held[s]) for s in hyst if states[s] == "pinned"}
        relaxed_as = list(states)
        res = relax(wall_scene(scene, angles), start, pinned)
        n += 1
        iterations += int(res.iterations)
        stopped = stop is not None and stop(res)
        if stopped or (previous.bridges and not res.bridges):
            if any(states[s] != "pinned" for s in guessed):
                # a line guessed to move on broke the bridge: held where it was, the bridge may hold (a
                # receding line past the fold of the free bridge at the receding angle, whose pinned bridge
                # goes on): that decides
                for s in guessed:
                    states[s], angles[s] = "pinned", float(np.clip(wall_angles(previous)[s], lo[s], hi[s]))
                guessed.clear()
                continue
            # the bridge broke with the lines as decided: the state that ends this step; past it there is no
            # bridge to follow (the sweep relaxes the drops free)
            return res, {
                "contact_lines": None,
                "wall_angles": [float(a) for a in (angles if stopped else wall_angles(res))],
                "relaxations": n,
                "iterations": iterations,
                "converged": False,
                "not_followed": "the bridge broke in this step",
            }
        start = res
        guessed.clear()  # a relaxation that held: the moving lines are checked below
        cos = _apparent_cosines(res)
        changed = False
        for s in pinned:
            move = "receding" if cos[s] > 1.0 else "advancing" if cos[s] < -1.0 else None
            if move is not None and repinned.get(s) != move:
                # no angle holds the line where it is held: it moves, wherever exactly it sits
                states[s], angles[s], changed = move, lo[s] if move == "receding" else hi[s], True
        if changed:
            continue
        # the lines in place: the diffuse area a line holds shifts with the angle it makes (by about a third
        # of the interface width times cot theta along the line), so each held area is moved by the sharp
        # area it misses, until the sharp line sits where it was; the sharp area answers a held one by a
        # slope above 1 (the shift grows as the angle falls): a secant from the second step on
        for s in pinned:
            now = sharp_wetted_area(res, s)
            if line[s] is None or now is None:
                unmeasured.add(s)
                continue
            unmeasured.discard(s)
            last = tried.get(s)
            tried[s] = (held[s], now)
            if last is not None and abs(held[s] - last[0]) > 0:
                secant = (now - last[1]) / (held[s] - last[0])
                if 0.5 < secant < 4.0:  # else noise or a lost line: keep the slope
                    slopes[s] = secant
            if abs(line[s] - now) > _area_tolerance(res, s, now) and corrections.get(s, 0) < MAX_CORRECTIONS:
                held[s] += (line[s] - now) / slopes.get(s, 1.0)
                corrections[s] = corrections.get(s, 0) + 1
                changed = True
        if changed:
            continue
        for s, angle in _apparent_angles(res, pinned).items():
            move = "receding" if angle < lo[s] else "advancing" if angle > hi[s] else None
            if move is None or repinned.get(s) == move:
                # in its range, or released that way and found not to move: then the line sits at that bound
                # to the accuracy of the line (released again it would flip back and forth); it stays pinned
                angles[s] = angle
            else:
                states[s], angles[s], changed = move, lo[s] if move == "receding" else hi[s], True
        moving = [s for s in hyst if states[s] in ("receding", "advancing") and s not in pinned]
        if moving and not changed:
            # a released line must have moved the way it was released, by more than the line's accuracy: a
            # receding one wets less than it did, an advancing one more; else it stays where it was
            for s in moving:
                if _dry(scene, s, held[s]):
                    continue
                now, was = sharp_wetted_area(res, s), line[s]
                if now is None or was is None:
                    now, was = diffuse_wetted_areas(res, [s])[0], diffuse_wetted_areas(previous, [s])[0]
                tol = _area_tolerance(res, s, now)
                moved = was - now > tol if states[s] == "receding" else now - was > tol
                if not moved:
                    repinned[s] = states[s]
                    states[s], changed = "pinned", True
        if not changed:
            converged = True
            break
    misplaced = [
        s
        for s in hyst
        if relaxed_as[s] == "pinned"
        and s not in unmeasured
        and tried.get(s) is not None
        and line[s] is not None
        and abs(line[s] - tried[s][1]) > _area_tolerance(res, s, tried[s][1])
    ]
    if not converged:
        res.warnings.append(
            f"contact-angle hysteresis: the lines did not settle as pinned, advancing or receding after {n} "
            "relaxations (the last is reported)"
        )
    if misplaced:
        res.warnings.append(
            f"contact-angle hysteresis: the pinned line of sphere(s) {misplaced} was not brought back in place "
            f"after {MAX_CORRECTIONS} corrections of its held area"
        )
    if unmeasured & {s for s in hyst if relaxed_as[s] == "pinned"}:
        res.warnings.append(
            f"contact-angle hysteresis: sphere(s) {sorted(unmeasured)} have no measured sharp line: held by the "
            "diffuse wetted area alone, which shifts with the angle (a few degrees on a coarse grid)"
        )
    if not converged or misplaced:
        res.status = 1
    record = {
        "contact_lines": relaxed_as,
        "wall_angles": [float(a) for a in wall_angles(res)],
        "relaxations": n,
        "iterations": iterations,
        "converged": bool(converged and not misplaced),
        "line_slopes": {str(k): float(v) for k, v in slopes.items()},
    }
    return res, record

r"""Pulling two coaxial spheres apart on the (r, z) grid until their bridge breaks: a convenience layer
over the one sweep driver, :func:`phasefield.studies.sweep.run_sweep`.

:func:`pull_off` builds the scene's ``sweep:`` block (the upper sphere, the last along the axis, moves
away from the lower one in steps of ``step``, on the (r, z) grid, stopping at the rupture) and reports the
sweep's states in the terms of a pull-off: gap, attractive axial force, neck radius, whether the state is
bridged and intact, and the located rupture gap with its bracket and what ended the bridge.  Each state
relaxes from the previous equilibrium carried over by :func:`phasefield.axisymmetric.carry` (the liquid
between the spheres stretched, the liquid on the moving sphere moved with it, and the neck tilted by
``tilt`` of the step towards the moving sphere), and every state is tested for stability (the lowest
eigenvalue of the constrained Hessian, :func:`phasefield.solvers.stability.lowest_eigenvalue_sparse`): a
bridge that turns into a saddle ends, as Surface Evolver's ``eigenprobe`` says.  The rupture is located
between the last intact and the first broken or unstable displacement to ``tolerance``: where the secant
of the lowest eigenvalue predicts its zero inside the bracket, the trials land either side of it and the
rupture is that zero (:func:`phasefield.studies.rupture.next_trial`); otherwise (the fold, where a change
of topology ends the bridge) the trials bisect and the midpoint is reported.

At fixed volume a bridge breaks at the first of two limits: the fold of the sharp Young-Laplace
family (the largest gap with a bridge; a thinner neck has no equilibrium to stop at), or, before it,
the onset of the antisymmetric mode that moves liquid from one sphere to the other
(:func:`phasefield.exact.unequal.antisymmetric_onset`): past it the symmetric bridge is a saddle,
and the tilt of the carry is the perturbation that lets the relaxation leave it.

Where the fold governs, the diffuse bridge breaks before it: near the fold (a saddle-node of the
bridge family) the neck radius goes as :math:`r_n \propto \sqrt{g_{fold} - g}`, and a diffuse neck
thinner than a few interface widths, :math:`r_n \approx k\epsilon`, cannot hold, so the bridge breaks at
:math:`g_{fold} - g \propto \epsilon^2`, i.e. :math:`h^2` at a fixed number of cells per width.
:func:`extrapolated_rupture` runs the pull-off at two resolutions and removes that term by Richardson's
extrapolation with order 2 (:func:`phasefield.studies.sweep.rupture_extrapolation`, what
``sweep.extrapolate_rupture`` runs; docs/validation.md gives its errors); where an instability ends the
bridge first, the onset found by the stability test is reported as it is.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import axisymmetric as ax
from ..analysis import topology
from ..errors import ConfigError
from ..io.config import load_scene, scene_to_config
from ..scene import SWEEP_TILT
from .rupture import EXTRAPOLATION_RATIO
from .sweep import pair_key, run_sweep, rupture_extrapolation


@dataclass
class PullOffResult:
    """The states of a pull-off, in the order they were relaxed: per state displacement, gap,
    attractive axial force, Laplace pressure, neck radius, bridged, intact, lowest eigenvalue (of a
    bridged state), converged, iterations, kind ("step", "refinement" or "bisection") and wall time;
    the located rupture; and the :class:`~phasefield.studies.sweep.SweepResult` it was read from."""

    steps: list = field(default_factory=list)
    rupture_displacement: float | None = None
    rupture_gap: float | None = None
    rupture_bracket: tuple | None = None  # (last intact gap, first broken or unstable gap)
    rupture_by: str | None = None  # what ended the bridge at the bracket: "topology" or "instability"
    wall_time_s: float = 0.0
    sweep: Any = field(default=None, repr=False, compare=False)

    def to_dict(self) -> dict:
        return {
            "steps": self.steps,
            "rupture_displacement": self.rupture_displacement,
            "rupture_gap": self.rupture_gap,
            "rupture_bracket": list(self.rupture_bracket) if self.rupture_bracket else None,
            "rupture_by": self.rupture_by,
            "wall_time_s": self.wall_time_s,
        }


def is_bridged(res) -> bool:
    """Whether a relaxed (r, z) state (:class:`~phasefield.axisymmetric.AxisymmetricResult`) still holds a
    bridge: liquid on the axis in the mid-gap plane, and a liquid body that wets both spheres."""
    if ax.neck_radius(res.canonical, res.grid, res.phi, 0, 1) is None:
        return False
    return any({0, 1} <= set(w) for w in topology.body_labels(res.canonical, res.grid, res.phi)[1])


def pull_off_scene(
    scene,
    *,
    step: float,
    max_displacement: float,
    tolerance: float | None = None,
    tilt: float = SWEEP_TILT,
    stability: bool = True,
):
    """The two-sphere coaxial ``scene`` on the (r, z) grid with the ``sweep:`` block of a pull-off: the
    upper sphere moves along the axis away from the lower one in steps of ``step`` up to
    ``max_displacement``, the rupture located to ``tolerance`` (default step / 64) and the sweep stopped
    there; ``tilt`` is ``sweep.tilt`` and ``stability`` ``sweep.stability_test``.  Returns (scene, index of
    the upper sphere)."""
    if len(scene.spheres) != 2:
        raise ConfigError("spheres", "a pull-off moves one of two spheres")
    frame = ax.coaxial_frame(scene)
    if frame is None:
        raise ConfigError("spheres", "the two sphere centres coincide: there is no axis to pull along")
    if not step > 0 or not max_displacement > 0:
        raise ConfigError("sweep.step", "step and max_displacement must be > 0")
    z = [(np.asarray(s.center) - frame.origin) @ frame.axis for s in scene.spheres]
    upper = int(np.argmax(z))
    raw = scene_to_config(scene)
    raw["grid"]["axisymmetric"] = True
    raw["sweep"] = {
        "move": [upper],
        "direction": [float(c) for c in frame.axis],
        "step": float(step),
        "max_displacement": float(max_displacement),
        "rupture_tolerance": step / 64.0 if tolerance is None else float(tolerance),
        "stop_at_rupture": True,
        "tilt": float(tilt),
        "stability_test": bool(stability),
    }
    return load_scene(raw), upper


def _record(rec: dict, upper: int, axis, stability: bool) -> dict:
    """A state of a pull-off from a state of its sweep (:func:`phasefield.studies.sweep.run_sweep`'s
    step record)."""
    key = pair_key(0, 1)
    neck = next((b["neck_radius"] for b in rec["bridges"] if sorted(b["spheres"]) == [0, 1]), None)
    bridged = neck is not None
    forces = np.asarray(rec["forces"], float) @ axis
    stable = rec["stable"] is not False or not stability
    return {
        "displacement": rec["displacement"],
        "gap": rec["gaps"][key],
        # half the difference of the axial forces on the lower and the upper sphere: positive = attraction
        "force": float(0.5 * (forces[1 - upper] - forces[upper])),
        "laplace_pressure": rec["laplace_pressure"],
        "neck_radius": neck,
        "bridged": bridged,
        # only a bridged state's eigenvalue says whether the bridge holds (two drops are a minimum too)
        "lowest_eigenvalue": rec["lowest_eigenvalue"] if bridged else None,
        "intact": bridged and stable,
        "converged": rec["converged"],
        "iterations": rec["iterations"],
        "kind": "step" if rec["kind"] == "start" else rec["kind"],
        "wall_time_s": rec["wall_time_s"],
    }


def _pull_off_result(result, upper: int, axis, stability: bool) -> PullOffResult:
    """The :class:`PullOffResult` of a pull-off's :class:`~phasefield.studies.sweep.SweepResult`."""
    key = pair_key(0, 1)
    gap0 = result.steps[0]["gaps"][key] - result.steps[0]["displacement"]
    out = PullOffResult(
        steps=[_record(r, upper, axis, stability) for r in sorted(result.steps, key=lambda r: r["step"])],
        wall_time_s=result.wall_time_s,
        sweep=result,
    )
    if result.rupture_gaps is not None and result.rupture_bracket is not None:
        out.rupture_displacement = result.rupture_displacement
        out.rupture_gap = result.rupture_gaps[key]
        out.rupture_bracket = tuple(gap0 + x for x in result.rupture_bracket)
        out.rupture_by = result.rupture_by
    return out


def pull_off(
    scene,
    *,
    step: float,
    max_displacement: float,
    tolerance: float | None = None,
    progress=None,
    tilt: float = SWEEP_TILT,
    stability: bool = True,
) -> PullOffResult:
    """Pull the upper sphere of a two-sphere coaxial ``scene`` away in steps of ``step`` up to
    ``max_displacement`` and locate the rupture to ``tolerance`` (default step / 64): the sweep of
    :func:`pull_off_scene` run by :func:`phasefield.studies.sweep.run_sweep`, read as a
    :class:`PullOffResult` (module docstring).  ``progress`` (if given) is called with each state's record
    as it is relaxed; ``tilt`` is that of the carry from state to state
    (:func:`phasefield.axisymmetric.carry`).  With ``stability`` (the default) a bridge that turns into a
    saddle ends, and the secant of its lowest eigenvalue guides the refinement; without it only a change
    of topology ends the bridge."""
    sc, upper = pull_off_scene(
        scene, step=step, max_displacement=max_displacement, tolerance=tolerance, tilt=tilt, stability=stability
    )
    axis = np.asarray(sc.sweep.unit_directions(sc.centers)[upper])
    on_step = None if progress is None else (lambda rec: progress(_record(rec, upper, axis, stability)))
    return _pull_off_result(run_sweep(sc, on_step=on_step), upper, axis, stability)


@dataclass
class RuptureEstimate:
    """The rupture gap of two pull-offs (:func:`extrapolated_rupture`) and its error estimate."""

    rupture_gap: float | None
    error_estimate: float | None
    extrapolated: bool
    governed_by: str | None  # "fold" (a change of topology ended both) or "instability"
    fine: PullOffResult
    coarse: PullOffResult
    ratio: float  # coarse spacing / fine spacing

    def to_dict(self) -> dict:
        return {
            "rupture_gap": self.rupture_gap,
            "error_estimate": self.error_estimate,
            "extrapolated": self.extrapolated,
            "governed_by": self.governed_by,
            "ratio": self.ratio,
            "fine": self.fine.to_dict(),
            "coarse": self.coarse.to_dict(),
        }


def extrapolated_rupture(
    scene, *, step: float, max_displacement: float, ratio: float = EXTRAPOLATION_RATIO, **kwargs
) -> RuptureEstimate:
    r"""The rupture gap of the pull-off of ``scene`` (:func:`pull_off`) at the scene's resolution and at a
    spacing ``ratio`` times larger, extrapolated to zero width where the fold governs (module docstring;
    :func:`phasefield.studies.sweep.rupture_extrapolation`, which ``sweep.extrapolate_rupture`` runs):

    .. math:: g = g_h + \frac{g_h - g_{rh}}{r^2 - 1}, \qquad \text{estimate } |g - g_h| ;

    where an instability ends the finer pull-off (the onset governs: the stability test finds it, and it
    does not converge as :math:`h^2`), or without the stability test (``stability=False``: a change of
    topology does not tell the fold from an instability then), its gap as it is, with
    :math:`|g_h - g_{rh}|` as the estimate.  ``kwargs`` (``tolerance``, ``tilt``, ``stability``) go to both
    pull-offs."""
    stability = kwargs.get("stability", True)
    sc, upper = pull_off_scene(scene, step=step, max_displacement=max_displacement, **kwargs)
    axis = np.asarray(sc.sweep.unit_directions(sc.centers)[upper])
    fine = run_sweep(sc)
    ex, coarse = rupture_extrapolation(sc, fine.rupture_gaps, fine.events, ratio=ratio)
    return RuptureEstimate(
        ex["rupture_gap"],
        ex["error_estimate"],
        ex["extrapolated"],
        ex["governed_by"],
        _pull_off_result(fine, upper, axis, stability),
        _pull_off_result(coarse, upper, axis, stability),
        ratio,
    )

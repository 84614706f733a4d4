r"""The accuracy knob: a named force-error target, the settings the measured map gives for it,
and an error estimate from a second, coarser solve.

``accuracy: fast | default | accurate`` (or a number, the relative force error wanted) in a scene
sets the resolution (cells per meniscus length at an interface width of 1.5 cells), the solver
tolerances and whether to extrapolate, from the accuracy/cost map (docs/performance.md, "What accuracy costs"):

=========  ==================  ===============  ===========  ========================
preset     cells per meniscus  force target     extrapolate  tolerances (energy/force)
=========  ==================  ===============  ===========  ========================
fast       8                   ~5%              no           1e-7 / 1e-2
default    22                  1%               no           1e-9 / 1e-3
accurate   40 (160 on (r, z))  0.3%             yes (no on (r, z))  1e-10 / 1e-4
=========  ==================  ===============  ===========  ========================

On the (r, z) grid ``accurate`` puts 3 cells across the interface and 160 cells per meniscus length
(an interface half as wide as the 3-D preset's), and does not extrapolate: the pressure bias of a
1.5-cell interface is a lattice effect that the extrapolation in the resolution does not remove, at 80
cells per meniscus 3 of the 12 validation cases were still 0.50-0.66% off in pressure even
extrapolated, and at 160 the extrapolation no longer improves the force (docs/validation.md, "The accuracy presets").
Its shape and surface measures (contact angles, sharp areas, the liquid-gas surface) are those of the
fine field, sampled on the (r, z) grid itself (:class:`phasefield.axisymmetric.RevolvedView`,
:mod:`phasefield.analysis.meridian`; ``result.accuracy["shape_measures_from"]``).

A number picks the cheapest preset whose target it does not undercut (0.02 -> default).

Error estimate.  Every run with ``accuracy`` set is solved twice: at its resolution
:math:`L` and at :math:`L/2` (the coarse solve costs a fraction of the fine one).  The map shows the
error of the force and pressure falling as :math:`L^{-p}` with an observed order
:math:`p \approx 1.5` (first order in the interface width plus a lattice part), so Richardson's
estimate of the error of the fine value :math:`Q_L` is

.. math::  \delta = \frac{Q_L - Q_{L/2}}{2^p - 1} .

Between :math:`L/2` and :math:`L` the error is not yet fully asymptotic (the observed order there is
nearer 1), so the error of an unextrapolated value is reported as Roache's two-grid convergence
index, ``error_estimate`` = :math:`F_s|\delta|` with the safety factor :math:`F_s = 3` he gives for
two grids.  With extrapolation (``accurate``) the reported value is :math:`Q^* = Q_L + \delta`
(extrapolated to zero spacing and zero interface width together, at a fixed ratio of the two) and
``error_estimate`` is :math:`|\delta|`, the size of the correction.  docs/performance.md, "What accuracy costs"
shows where these estimates bracket the exact answer on the validation cases and where they do not.

On the 3-D grid ``accurate`` adds to each estimate the lattice bias :math:`b |Q|` of its 1.5-cell
interface (``Preset.lattice_bias_3d``; ``result.accuracy["lattice_bias"]``): the worst error measured on the
12 exact cases, 0.2% in force and 1% in pressure, which :math:`|\delta|` alone bracketed in 8 and 5 of them.  It is a
systematic uncertainty taken from the validation, not a property of the run; on the (r, z) grid, whose
``accurate`` lattice (3 cells per width) removes that bias, it is zero.
"""

from __future__ import annotations

import logging

import numpy as np

from ..axisymmetric import relax_coaxial
from ..equilibrium import relax_scene
from ..presets import ORDER, SAFETY, Preset, apply_preset, preset_for, richardson
from .sweep import bridged_pairs, run_sweep, surface_gaps, topology_means_fold, two_sweep_rupture

log = logging.getLogger("phasefield")


def _coarse_measures(scene):
    """(forces (n, 3), Laplace pressure, volume) of ``scene`` without the shape analysis: the forces on the
    spheres, then on the walls."""
    if scene.grid.axisymmetric:
        r = relax_coaxial(scene)
        return np.vstack([np.asarray(r.forces), np.asarray(r.wall_forces).reshape(-1, 3)]), r.laplace_pressure, r.volume
    r = relax_scene(scene)
    return _solid_forces(r), r.laplace_pressure, r.volume


def _solid_forces(result) -> np.ndarray:
    """The forces (n_spheres + n_walls, 3) of a result: the spheres', then the walls'."""
    return np.array([s["force"] for s in result.spheres] + [w["force"] for w in result.walls]).reshape(-1, 3)


def lattice_bias(preset: Preset, axisymmetric: bool) -> tuple[float, float]:
    """The relative (force, pressure) bias added to the estimates: ``preset.lattice_bias_3d`` on the
    3-D grid, none on the (r, z) grid."""
    if axisymmetric or preset.lattice_bias_3d is None:
        return 0.0, 0.0
    return preset.lattice_bias_3d


def error_estimates(
    forces,
    c_forces,
    dp,
    c_dp,
    scene,
    *,
    safety: float,
    bias: tuple[float, float],
    extrapolate: bool,
    force_scale: float | None = None,
    n_spheres: int | None = None,
) -> tuple[np.ndarray, float, dict]:
    r"""The Richardson corrections of the forces (n, 3) and the Laplace pressure from their values at L
    and L/2, and the ``error_estimate`` dict of the values reported (extrapolated or not):
    ``safety`` :math:`|\delta|` + ``bias`` :math:`|Q|`, absolute and relative (the force relative to the
    largest force of the scene or ``force_scale`` (a sweep's largest), the pressure to itself or to
    sigma / R_min, whichever is larger).

    With ``n_spheres`` the rows of ``forces`` beyond it are the walls': their estimates are ``wall_force`` and
    ``wall_force_relative``, and the scale of every relative force is the largest force on a sphere.

    Returns (delta forces, delta pressure, estimates)."""
    forces = np.asarray(forces, float)
    d_force = richardson(forces, c_forces)
    d_dp = float(richardson(dp, c_dp))
    reported = forces + d_force if extrapolate else forces
    dp_reported = dp + d_dp if extrapolate else dp
    est_force = [
        safety * float(np.linalg.norm(d)) + bias[0] * float(np.linalg.norm(f)) for d, f in zip(d_force, reported)
    ]
    est_dp = safety * abs(d_dp) + bias[1] * abs(dp_reported)
    n = len(forces) if n_spheres is None else n_spheres
    # a sphere without liquid has no force: scale by the largest force of the scene
    f_scale = max(
        float(np.max(np.linalg.norm(forces[:n], axis=1), initial=0.0)),
        force_scale or 0.0,
        1e-3 * scene.surface_tension * float(scene.radii.min()),
    )
    estimates = {
        "force": est_force[:n],
        "force_relative": [e / f_scale for e in est_force[:n]],
        "laplace_pressure": est_dp,
        "laplace_pressure_relative": est_dp / max(abs(dp), scene.surface_tension / float(scene.radii.min())),
    }
    if len(est_force) > n:
        estimates["wall_force"] = est_force[n:]
        estimates["wall_force_relative"] = [e / f_scale for e in est_force[n:]]
    return d_force, d_dp, estimates


def volume_estimate(convergence: float, volume: float, bias: tuple[float, float]) -> float:
    r"""The error estimate of the volume held at a fixed pressure: the two solves' ``convergence`` term plus the
    pressure's lattice bias (``bias[1]``, relative) seen through the volume at unit elasticity,
    :math:`|d\ln V/d\ln\Delta p| = 1`: the 3-D lattice that biases the pressure at fixed volume biases the volume
    at fixed pressure (on the funicular trimers at ``accurate``, docs/validation.md: pressure +0.29% to +0.49%
    at fixed volume, volume +0.33% to +0.38% at fixed pressure, which the convergence term alone, 0.02-0.19%,
    did not bracket)."""
    return float(convergence + bias[1] * abs(volume))


def simulate_to_accuracy(scene, **kwargs):
    """Run ``scene`` at the settings of its ``accuracy`` and at half its resolution; returns the
    fine :class:`~phasefield.equilibrium.Result` with ``result.accuracy`` filled in (and, for a preset
    that extrapolates, force and pressure replaced by their extrapolated values; the field's own are
    kept in ``result.accuracy["unextrapolated"]``).  ``kwargs`` go to the fine run."""
    preset = preset_for(scene.accuracy)
    fine_scene = apply_preset(scene, preset)
    coarse_scene = apply_preset(scene, preset, 0.5)
    c_forces, c_dp, c_vol = _coarse_measures(coarse_scene)
    result = relax_scene(fine_scene, **kwargs)
    forces = _solid_forces(result)  # the walls' too: their estimates and corrections are those of any force
    # the error bound of what is reported: the correction itself, or the convergence index of the fine value
    extrapolate = preset.extrapolates(scene.grid.axisymmetric)
    fs = 1.0 if extrapolate else SAFETY
    bias = lattice_bias(preset, scene.grid.axisymmetric)
    # the walls' estimates apart: "force" is per sphere (the target is the spheres'), "wall_force" per wall
    d_force, d_dp, estimates = error_estimates(
        forces,
        c_forces,
        result.laplace_pressure,
        c_dp,
        scene,
        safety=fs,
        bias=bias,
        extrapolate=extrapolate,
        n_spheres=len(result.spheres),
    )
    fixed_pressure = scene.volume is None
    d_vol = float(richardson(result.volume, c_vol)) if fixed_pressure else 0.0
    reported_volume = result.volume + (d_vol if extrapolate else 0.0)
    info = {
        **_settings_info(scene, preset, fine_scene, coarse_scene, fs, bias),
        "extrapolated": extrapolate,
        "error_estimate": {
            **estimates,
            **({"volume": volume_estimate(fs * abs(d_vol), reported_volume, bias)} if fixed_pressure else {}),
        },
        "companion": {"forces": c_forces.tolist(), "laplace_pressure": float(c_dp), "volume": float(c_vol)},
    }
    if extrapolate:
        info["unextrapolated"] = {
            "forces": forces.tolist(),
            "laplace_pressure": float(result.laplace_pressure),
            "volume": float(result.volume),
        }
        for s, d in zip(result.spheres + result.walls, d_force):
            s["force"] = [float(v) for v in np.asarray(s["force"]) + d]
        result.laplace_pressure = float(result.laplace_pressure + d_dp)
        for b in result.clusters:
            if b.get("laplace_pressure") is not None:
                b["laplace_pressure"] = result.laplace_pressure
        if fixed_pressure:
            result.volume = float(result.volume + d_vol)
    worst = max(info["error_estimate"]["force_relative"], default=0.0)
    info["target_confirmed"] = bool(worst <= preset.force_target)
    if not info["target_confirmed"]:
        result.warnings.append(_unconfirmed(worst, preset))
        result.status = 1
    result.accuracy = info
    return result


def _settings_info(scene, preset, fine_scene, coarse_scene, safety, bias) -> dict:
    """The part of ``result.accuracy`` that says what was run."""
    return {
        "preset": preset.name,
        "requested": scene.accuracy,
        "force_target": preset.force_target,
        "cells_per_meniscus": fine_scene.grid.cells_per_meniscus,
        "cells_per_width": fine_scene.grid.cells_per_width,
        "companion_cells_per_meniscus": coarse_scene.grid.cells_per_meniscus,
        "shape_measures_from": "fine",
        "order": ORDER,
        "safety_factor": safety,
        "lattice_bias": {"force": bias[0], "laplace_pressure": bias[1]},
    }


def _unconfirmed(worst: float, preset: Preset, where: str = "") -> str:
    return (
        f"accuracy: the force error estimate {100 * worst:.2g}%{where} is above the {preset.name!r} target of "
        f"{100 * preset.force_target:g}%: the target is not confirmed (a finer preset or grid would confirm it)"
    )


#: the coarsest companion a sweep is checked against, in cells per meniscus length: at 4 (``fast``'s
#: half) a 3-D pull-off lost its liquid body at gap 0.25 while its force was still 77% of the start's
#: (theta 30, V 0.05; docs/validation.md, "Sweeps to an accuracy target"), so its events and states cannot be compared
SWEEP_MIN_COMPANION_CELLS = 8.0


def sweep_to_accuracy(scene, *, progress: bool = False, **kwargs):
    r"""Run the sweep of ``scene`` at the settings of its ``accuracy`` and the same sweep at half the
    resolution (the companion, first); returns the fine :class:`~phasefield.studies.sweep.SweepResult` with
    ``accuracy`` filled in.  ``kwargs`` go to the fine sweep.

    * Each state of the fine sweep at a displacement the companion also relaxed (the start and the
      regular steps) with the same bridged pairs gets ``error_estimate`` (force per sphere, and per wall
      as ``wall_force``, Laplace pressure and, at fixed pressure, volume): the convergence index :math:`F_s|\delta|` of its values,
      plus the lattice bias on the 3-D grid.  The states are not extrapolated, not even with ``accurate``: the trials that locate the
      rupture have no companion state, and one curve would mix extrapolated and raw points.  The other
      states get ``error_estimate`` None.
    * The rupture displacement found by both (:func:`phasefield.studies.rupture.richardson_rupture` at the
      ratio 2): where a change of topology ended both (the fold governs) it is extrapolated to zero
      interface width, as ``sweep.extrapolate_rupture`` does, with the size of the correction as its
      estimate; otherwise it is the fine one, with the difference of the two as its estimate.

    A preset whose half resolution is below ``SWEEP_MIN_COMPANION_CELLS`` (``fast``) runs no companion:
    its states and rupture get no estimate (``accuracy["estimates"]`` says why).
    """
    preset = preset_for(scene.accuracy)
    fine_scene = apply_preset(scene, preset)
    coarse_scene = apply_preset(scene, preset, 0.5)
    if coarse_scene.grid.cells_per_meniscus < SWEEP_MIN_COMPANION_CELLS:
        result = run_sweep(fine_scene, progress=progress, **kwargs)
        for rec in result.steps:
            rec["error_estimate"] = None
        result.accuracy = {
            **_settings_info(
                scene, preset, fine_scene, coarse_scene, SAFETY, lattice_bias(preset, scene.grid.axisymmetric)
            ),
            "companion_cells_per_meniscus": None,
            "extrapolated": False,
            "states_estimated": 0,
            "worst_force_estimate": None,
            "rupture": None,
            "companion": None,
            "estimates": f"none: a companion at {coarse_scene.grid.cells_per_meniscus:g} cells per meniscus does "
            f"not resolve a bridge's topology (a sweep's companion has at least "
            f"{SWEEP_MIN_COMPANION_CELLS:g}); a finer preset has estimates",
        }
        return result
    if progress:
        log.info(
            f"accuracy {preset.name}: the companion sweep at {coarse_scene.grid.cells_per_meniscus:g} cells "
            "per meniscus"
        )
    coarse = run_sweep(coarse_scene, progress=progress)
    if progress:
        log.info(f"accuracy {preset.name}: the sweep at {fine_scene.grid.cells_per_meniscus:g} cells per meniscus")
    result = run_sweep(fine_scene, progress=progress, **kwargs)
    bias = lattice_bias(preset, scene.grid.axisymmetric)
    companions = {r["displacement"]: r for r in coarse.steps if r["kind"] in ("start", "step")}
    # a bridged state's estimate is relative to its own largest force; the drops left after a rupture
    # hold almost none, so theirs is relative to the largest force of the sweep
    f_sweep = max(float(np.max(np.linalg.norm(np.asarray(r["forces"]), axis=1), initial=0.0)) for r in result.steps)
    worst_at = None
    estimated, worst = 0, 0.0
    for rec in result.steps:
        c = companions.get(rec["displacement"]) if rec["kind"] in ("start", "step") else None
        rec["error_estimate"] = None
        if c is None or bridged_pairs(c["bodies"], c["bridges"]) != bridged_pairs(rec["bodies"], rec["bridges"]):
            continue
        # the walls' forces as the spheres' (wall_force, relative to the largest force on a sphere)
        _, _, rec["error_estimate"] = error_estimates(
            list(rec["forces"]) + list(rec.get("wall_forces", ())),
            list(c["forces"]) + list(c.get("wall_forces", ())),
            rec["laplace_pressure"],
            c["laplace_pressure"],
            scene,
            safety=SAFETY,
            bias=bias,
            extrapolate=False,
            force_scale=None if rec["bridges"] else f_sweep,
            n_spheres=len(rec["forces"]),
        )
        if scene.volume is None:  # at fixed pressure the volume is an output too
            d = SAFETY * abs(float(richardson(rec["volume"], c["volume"])))
            rec["error_estimate"]["volume"] = volume_estimate(d, rec["volume"], bias)
        estimated += 1
        here = max(rec["error_estimate"]["force_relative"], default=0.0)
        if rec["bridges"] and here > worst:  # the target is a bridge's force
            worst, worst_at = here, {"step": rec["step"], "displacement": rec["displacement"], "force_relative": here}
    rupture = None
    lf, lc = result.rupture_displacement, coarse.rupture_displacement
    if lf is not None and lc is not None:
        both = two_sweep_rupture(lf, lc, result.events, coarse.events, 2.0, topology_means_fold(fine_scene))
        lam = both["value"]
        rupture = {
            "displacement": lam,
            "error_estimate": both["error_estimate"],
            "extrapolated": both["extrapolated"],
            "governed_by": both["governed_by"],
            "gaps": surface_gaps(scene.moved(scene.sweep.unit_directions(scene.centers) * lam)),
            "fine_displacement": lf,
            "companion_displacement": lc,
            "fine_ended_by": both["fine_ended_by"],
            "companion_ended_by": both["coarse_ended_by"],
        }
    elif (lf is None) != (lc is None):
        result.warnings.append(
            f"accuracy: the {'companion' if lf is not None else 'fine'} sweep found no rupture: "
            "the rupture displacement has no error estimate"
        )
    result.accuracy = {
        **_settings_info(scene, preset, fine_scene, coarse_scene, SAFETY, bias),
        "estimates": "the convergence index of each state and the rupture against the companion sweep",
        "extrapolated": False,
        "states_estimated": estimated,
        "worst_force_estimate": worst_at,
        "rupture": rupture,
        "companion": {
            "rupture_displacement": lc,
            "rupture_gaps": coarse.rupture_gaps,
            "states": len(coarse.steps),
            "wall_time_s": coarse.wall_time_s,
        },
    }
    result.warnings.extend(f"companion sweep: {w}" for w in coarse.warnings)
    result.accuracy["target_confirmed"] = bool(worst <= preset.force_target)
    if worst > preset.force_target:
        result.warnings.append(
            _unconfirmed(worst, preset, f" of the state at displacement {worst_at['displacement']:.6g}")
        )
    result.status = 0 if result.status == 0 and not result.warnings else 1
    result.wall_time_s += coarse.wall_time_s
    return result

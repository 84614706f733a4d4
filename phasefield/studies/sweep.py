r"""Quasi-static sweeps: move spheres step by step, relax each step from the previous one.

A sweep (the scene's ``sweep:`` block, :class:`~phasefield.scene.SweepSettings`)
displaces the spheres ``move`` by :math:`\lambda\,\hat e_s` for
:math:`\lambda = 0, \delta, 2\delta, \dots \le \lambda_{max}`.  Each step starts
from the previous equilibrium carried onto the moved spheres
(:mod:`phasefield.remap`) and relaxes under the scene's condition (fixed volume
or fixed pressure), so the sweep follows one branch of equilibria the way an
experiment pulling grains apart slowly does, and a metastable bridge survives
until its branch ends.

Topology events between consecutive states are read off the liquid bodies
(:func:`phasefield.analysis.topology.liquid_bodies`):

* **rupture**: a pair of spheres bridged before is no longer joined by liquid,
  or a body splits into several;
* **coalescence**: a new pair is joined, or bodies merge.

On the (r, z) grid every state is also tested for stability (``Result.stability``,
:mod:`phasefield.solvers.stability`): a bridge that is whole but a saddle, where
the state before was a minimum, is a rupture too ("bridge unstable"): past the
onset of the mode that breaks it, the relaxation may sit on the saddle within its
tolerances before it drifts off, and the change of topology comes late.  With
``sweep.stability_test: false`` the test is still reported but only a change of
topology ends the bridge.

When a rupture appears between :math:`\lambda_k` and :math:`\lambda_{k+1}`,
the sweep bisects: each midpoint is relaxed from the last *bridged* state (the
branch that exists up to the fold), until the bracket is narrower than
``rupture_tolerance``; the rupture's displacement is the bracket's midpoint, its
half-width the uncertainty, and the step past the rupture is relaxed from the
first ruptured state of the bracket.  Every rupture is located so, in turn: where
a step holds several (a funicular body that splits, then a ring that breaks), the
one found first is bisected, the step is relaxed again from past it, and a rupture
still left between is bisected from there.  ``ruptures`` lists them in order;
``rupture_displacement`` is the first.  On the (r, z) grid the trials land either side
of the zero of the lowest eigenvalue predicted from the last stable states where
there is one inside the bracket (:func:`phasefield.studies.rupture.next_trial`), and a
bridge that ended by turning unstable ruptures at that zero.

At fixed volume each liquid body keeps its own volume from step to step (one
volume constraint per body, :mod:`phasefield.solvers.constraints`); when a
bridge breaks, each piece keeps the liquid on its side of the neck (the
watershed of :func:`phasefield.analysis.topology.neck_partition`) of the last
bridged field, and bodies that coalesce pool their volumes.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import itertools
import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .. import geometry
from ..equilibrium import relax_scene, write_result_snapshot
from ..errors import ConfigError, PhasefieldError
from ..grid import resolve_resolution
from ..io.results import atomic_target
from ..scene import solid_ids, solids_entry, solids_label
from ..solvers.constraints import components
from ..symmetry import scene_mirrors
from . import hysteresis
from .rupture import (
    EXTRAPOLATION_RATIO,
    coarser_scene,
    eigenvalue_root,
    next_trial,
    richardson_rupture,
)

#: a sweep writes its snapshot (the state just relaxed) at most this often, and at its end
log = logging.getLogger("phasefield")

SNAPSHOT_INTERVAL_S = 10.0


@dataclass
class SweepResult:
    """Everything a sweep measured; ``to_dict`` is the content of sweep.json."""

    steps: list[dict]
    events: list[dict]
    rupture_displacement: float | None
    rupture_uncertainty: float | None
    rupture_gaps: dict[str, float] | None
    settings: dict
    wall_time_s: float
    warnings: list[str] = field(default_factory=list)
    status: int = 0
    last_state: Any = field(default=None, repr=False, compare=False)
    rupture_extrapolation: dict | None = None
    #: the displacements (last before, first past) that bracket the located rupture
    rupture_bracket: list[float] | None = None
    #: what ended the bridge at the first rupture: "instability" or "topology" (:func:`rupture_cause`)
    rupture_by: str | None = None
    #: with ``extrapolate_rupture``: the coarse sweep of the extrapolation
    companion: Any = field(default=None, repr=False, compare=False)
    #: with an ``accuracy`` target: the preset, the companion sweep, the rupture with its estimate
    #: (:func:`phasefield.studies.accuracy.sweep_to_accuracy`)
    accuracy: dict | None = None
    #: every rupture in order: its displacement (located by bisection to ``rupture_tolerance`` with
    #: ``locate_rupture``, else the step's midpoint), uncertainty, bracket, surface gaps, events and cause
    ruptures: list[dict] = field(default_factory=list)
    #: with ``sweep.return``: every bridge formed on the way back, located by bisection (displacement,
    #: uncertainty, bracket, surface gaps, events)
    coalescences: list[dict] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        return {
            "rupture_displacement": self.rupture_displacement,
            "rupture_uncertainty": self.rupture_uncertainty,
            "rupture_bracket": self.rupture_bracket,
            "rupture_by": self.rupture_by,
            "rupture_gaps": self.rupture_gaps,
            "rupture_extrapolation": self.rupture_extrapolation,
            "ruptures": self.ruptures,
            "coalescences": self.coalescences,
            "accuracy": self.accuracy,
            "events": self.events,
            "steps": self.steps,
            "settings": self.settings,
            "wall_time_s": self.wall_time_s,
            "warnings": self.warnings,
            "status": self.status,
        }


def pair_key(i: int, j: int) -> str:
    return f"{min(i, j)}-{max(i, j)}"


def surface_gaps(scene) -> dict[str, float]:
    """Surface-to-surface distance |c_i - c_j| - R_i - R_j of every pair of spheres (key "i-j"), and the gap
    n.(c_i - p) - R_i of every sphere and wall (key "i-wk")."""
    return geometry.labelled_gaps(scene)


def bridged_pairs(bodies: list[dict], bridges: list[dict] | None = None) -> set[tuple[int, int]]:
    """Pairs of solids joined by liquid (as the ids of :func:`phasefield.scene.solid_ids`: a wall is
    negative).

    With ``bridges`` (``Result.bridges``): the pairs with liquid across the
    middle of their gap (a measured neck), i.e. a bridge of their own; two
    rings that meet on a third sphere join the outer spheres into one body
    but not by a bridge.  Without: every pair wetted by one body.
    """
    out = set()
    if bridges is not None:
        for br in bridges:
            if br.get("neck_radius") is not None:
                out.add(tuple(solid_ids(br)))
        return out
    for b in bodies:
        out.update(itertools.combinations(solid_ids(b), 2))
    return out


def topology_events(
    before: list[dict],
    after: list[dict],
    before_bridges: list[dict] | None = None,
    after_bridges: list[dict] | None = None,
) -> list[dict]:
    """Rupture and coalescence events between two lists of liquid bodies (module docstring);
    with the bridge lists, bridges are those of :func:`bridged_pairs`."""
    events = []
    pb, pa = bridged_pairs(before, before_bridges), bridged_pairs(after, after_bridges)
    for pair in sorted(pb - pa):
        events.append({"type": "rupture", "what": "bridge lost", **solids_entry(pair)})
    for pair in sorted(pa - pb):
        events.append({"type": "coalescence", "what": "bridge formed", **solids_entry(pair)})
    wet_b = [frozenset(solid_ids(b)) for b in before if solid_ids(b)]
    wet_a = [frozenset(solid_ids(b)) for b in after if solid_ids(b)]
    # Bodies are known by the spheres they wet, and several may wet the same ones (the two pieces of
    # a broken ring on one sphere, the drops left on a sphere by two rings): a body is related to the
    # bodies of the other state whose spheres contain its own or are contained in them, and only a
    # group of related bodies whose count changed holds a split or a merger.
    n_b = len(wet_b)
    related = [(i, n_b + j) for i, old in enumerate(wet_b) for j, new in enumerate(wet_a) if new <= old or old <= new]
    group = components(n_b + len(wet_a), related)
    lost = [frozenset(p) for p in pb - pa]
    formed = [frozenset(p) for p in pa - pb]
    for g in np.unique(group):
        olds = [wet_b[i] for i in range(n_b) if group[i] == g]
        news = [wet_a[j] for j in range(len(wet_a)) if group[n_b + j] == g]
        if len(news) > len(olds):
            # the bodies that split: those that lost a bridge, else every one that now holds several
            broke = [old for old in olds if any(p <= old for p in lost)] or olds
            for old in broke:
                parts = [new for new in news if new <= old]
                if len(parts) > 1:
                    events.append(
                        {"type": "rupture", "what": "body split", **solids_entry(old), **_pieces("into", parts)}
                    )
        elif len(news) < len(olds):
            joined = [new for new in news if any(p <= new for p in formed)] or news
            for new in joined:
                parts = [old for old in olds if old <= new]
                if len(parts) > 1:
                    events.append(
                        {"type": "coalescence", "what": "bodies merged", **solids_entry(new), **_pieces("from", parts)}
                    )
    return events


def _pieces(key, parts) -> dict:
    """The pieces of a split or a merger: ``key`` lists the spheres of each; with walls among them,
    ``key + "_walls"`` the walls of each."""
    entries = [solids_entry(p) for p in parts]
    out = {key: [e["spheres"] for e in entries]}
    if any("walls" in e for e in entries):
        out[key + "_walls"] = [e.get("walls", []) for e in entries]
    return out


def _unstable(result) -> bool:
    """A state the stability test (an (r, z) run, ``Result.stability``) found to be a saddle."""
    return result.stability is not None and result.stability["stable"] is False


def _events(a, b, stability_test=True) -> list[dict]:
    """Events between two relaxed results: the changes of topology, and (with ``stability_test``) a
    bridge that is still whole in ``b`` but no longer stable (a saddle where ``a`` was a minimum: the
    onset of the mode that breaks it, which a relaxation may not leave within its tolerances), a rupture
    too."""
    events = topology_events(a.clusters, b.clusters, a.bridges, b.bridges)
    if stability_test and _unstable(b) and not _unstable(a) and not _is_rupture(events):
        events.append(
            {
                "type": "rupture",
                "what": "bridge unstable",
                **solids_entry({s for br in b.bridges for s in solid_ids(br)}),
                "lowest_eigenvalue": b.stability["lowest_eigenvalue"],
            }
        )
    return events


def _new_ruptures(events: list[dict], ruptures: list[dict]) -> list[dict]:
    """``events`` less the ruptures that continue one already located: a bridge that is lost after the sweep
    found it unstable (the saddle drifting off, at a displacement set by round-off past the onset)."""
    unstable = {frozenset(solid_ids(e)) for r in ruptures for e in r["events"] if e.get("what") == "bridge unstable"}
    return [e for e in events if not (e["type"] == "rupture" and any(set(solid_ids(e)) <= u for u in unstable))]


def _stopped(result) -> bool:
    """A relaxation that stopped where it saw a rupture (``relax_scene(stop_on_rupture=True)``)."""
    return bool(result.settings.get("stopped_at_rupture"))


def _is_rupture(events: list[dict]) -> bool:
    return any(e["type"] == "rupture" for e in events)


def _step_record(index, kind, lam, scene, result) -> dict:
    return {
        "step": index,
        "kind": kind,
        "leg": "out",
        "displacement": float(lam),
        "gaps": surface_gaps(scene),
        "forces": [s["force"] for s in result.spheres],
        **({"wall_forces": [w["force"] for w in result.walls]} if result.walls else {}),
        "laplace_pressure": result.laplace_pressure,
        "volume": result.volume,
        "energy": result.energy,
        "bodies": [
            {
                **solids_entry(solid_ids(b)),
                "volume": b["volume"],
                "morphology": b.get("morphology"),
                "laplace_pressure": b.get("laplace_pressure"),
            }
            for b in result.clusters
        ],
        "bridges": result.bridges,
        "converged": result.converged,
        # "grid", or "exact rings" (studies.rings)
        "model": result.settings.get("model", "grid"),
        "iterations": result.iterations,
        # the relaxation alone, and the whole state (relaxation, measures and snapshot)
        "solve_time_s": result.convergence.get("solve_time_s"),
        "wall_time_s": result.wall_time_s,
        "lowest_eigenvalue": None if result.stability is None else result.stability["lowest_eigenvalue"],
        "stable": None if result.stability is None else result.stability["stable"],
        "warnings": list(result.warnings),
        "events": [],
        # with contact-angle hysteresis: each line pinned, advancing or receding, at which wall angle
        **({"hysteresis": result.settings["hysteresis"]} if "hysteresis" in result.settings else {}),
    }


def _hysteresis_solve(scene, sw, warm_start, previous, stop_on_rupture):
    """The state of a sweep step of a scene with contact-angle hysteresis (:mod:`.hysteresis`): the start at
    the advancing angles, every later state with its lines pinned to those of ``previous`` (the result the
    warm start comes from), or advancing, or receding.  ``Result.settings["hysteresis"]`` records how."""

    def relax(plain, start, pinned=None):
        ws = warm_start if start is None else (start.state, np.zeros((len(plain.spheres), 3)))
        return relax_scene(
            dataclasses.replace(plain, sweep=sw), warm_start=ws, stop_on_rupture=stop_on_rupture, pinned=pinned
        )

    angles = [sp.contact_angle for sp in scene.spheres]
    if warm_start is None or previous is None:
        res = relax(hysteresis.wall_scene(scene, angles), None)
        lines = ["advancing" if sp.hysteresis else None for sp in scene.spheres]
        res.settings["hysteresis"] = {"contact_lines": lines, "wall_angles": angles, "relaxations": 1}
        return res
    if not previous.bridges:
        # past a rupture: no bridge whose lines to follow (hysteresis module docstring)
        lo = [sp.receding_angle if sp.hysteresis else sp.contact_angle for sp in scene.spheres]
        angles = np.clip(hysteresis.wall_angles(previous), lo, angles)
        res = relax(hysteresis.wall_scene(scene, angles), None)
        res.settings["hysteresis"] = {
            "contact_lines": None,
            "wall_angles": [float(a) for a in angles],
            "relaxations": 1,
            "not_followed": "no bridge: past a rupture",
        }
        return res
    res, record = hysteresis.pinned_state(relax, scene, previous, stop=_stopped)
    res.settings["hysteresis"] = record
    return res


def mirror_warnings(scene) -> list[str]:
    """A mirror plane that swaps two spheres forbids the mode that moves liquid from one to the other.
    Pulled apart, a symmetric bridge can lose stability to that mode before its fold (docs/validation.md,
    "Where a pulled bridge breaks": 11-14% earlier at 60 degrees), which the reduced box cannot see.  Sweeps
    drop such planes unless ``grid.mirror_swaps: true`` is asked for; then say what it costs."""

    if scene.grid.axisymmetric:
        return []  # the (r, z) grid has no mirror plane across the gap
    mirrors = scene_mirrors(scene)
    for axis, perm in zip(mirrors.axes, mirrors.permutations):
        if any(t != s for s, t in enumerate(perm)):
            return [
                f"the mirror plane {'xyz'[axis]} = {mirrors.planes[axis]:g} swaps spheres (grid.mirror_swaps: "
                "true): it forbids liquid moving from one to the other, so a rupture through that "
                "(antisymmetric) mode is not seen and the rupture found may be too late (by 11-14% at 60 deg)"
            ]
    return []


def sweep_grid(scene, h, eps):
    """The grid settings of every state of a sweep: the starting scene's spacing and width, and no
    mirror plane that swaps spheres unless the config asks for them (``grid.mirror_swaps``; never with
    contact-angle hysteresis, whose lines are held sphere by sphere)."""
    asked = (scene.config.get("grid") or {}).get("mirror_swaps") if isinstance(scene.config, dict) else None
    # with hysteresis each sphere's own line is held (studies.hysteresis): never a plane that swaps them
    swaps = bool(asked) and not scene.hysteresis
    return dataclasses.replace(scene.grid, spacing=h, interface_width=eps, mirror_swaps=swaps)


def run_sweep(
    scene, *, progress: bool = False, on_step: Callable[[dict], None] | None = None, snapshot_path=None
) -> SweepResult:
    """Run the scene's sweep (see the module docstring).

    ``on_step`` is called with every step record; ``snapshot_path`` receives
    the snapshot of the state just relaxed at most every SNAPSHOT_INTERVAL_S of
    wall time, and at the end that of the last state relaxed (a snapshot of a
    few-millisecond (r, z) state takes longer to write than the state to relax).
    """
    # imported here: the exact rings import scipy.optimize and scipy.integrate (0.2-0.4 s), which a run
    # without a sweep does not need
    from . import rings

    sw = scene.sweep
    if sw is None:
        raise PhasefieldError("the scene has no sweep section")
    if scene.accuracy is not None:
        raise ConfigError(
            "accuracy",
            "run_sweep() sweeps at the scene's own resolution: sweep a scene with an "
            "accuracy target with phasefield.sweep()",
        )
    t0 = time.perf_counter()
    # one spacing and interface width for the whole sweep, resolved from the starting scene
    h, eps = resolve_resolution(scene)
    base = dataclasses.replace(scene.moved(np.zeros((len(scene.spheres), 3))), grid=sweep_grid(scene, h, eps))
    unit = sw.unit_directions(scene.centers)
    n_steps = int(math.floor(sw.max_displacement / sw.step + 1e-9))
    steps: list[dict] = []
    events: list[dict] = []
    warnings: list[str] = mirror_warnings(base)

    def events_between(a, b):
        return _events(a, b, sw.stability_test)

    written = [-math.inf, None]  # when the snapshot was last written, and the latest result
    stable_lowest: dict[float, float] = {}  # displacement -> lowest eigenvalue of each stable state (r, z)
    if sw.exact_rings and rings.applies(base) is not None:
        raise ConfigError(
            "sweep.exact_rings",
            "the rings are solved exactly on the 3-D grid at fixed volume or at a negative fixed pressure, without "
            f"gravity, walls or contact-angle hysteresis: not {rings.applies(base)}",
        )
    # sweep.exact_rings (studies.rings): whether the way out may take exact states, the last state relaxed on
    # the grid with its displacement (carried where the grid takes over again from an exact state and cannot
    # start afresh from its rings), and the comparisons of the grid and the exact states where the exact
    # description took over
    exact_on = [sw.exact_rings]
    anchor: list = [None, 0.0]
    contact: list = [None]  # the contact of bodies found on the way to the last exact state asked for
    handovers: list[dict] = []
    checked: set[int] = set()  # the grid states already compared with their exact twins

    def exact_solve(sc, lam, previous, lam_from, stop_on_rupture):
        """The exact state at ``lam`` of the rings of ``previous`` (or, with ``stop_on_rupture``, a look at a
        ring that broke), or None where the liquid is not in separate rings and drops."""
        contact[0] = None
        liquid = rings.liquid_of(previous, sc)
        if liquid is None:
            return None
        met = rings.met_before_breaking(lambda x: base.moved(unit * x), liquid, lam_from, lam)
        if met is not None:
            contact[0] = f"before a ring broke on the way from displacement {lam_from:.6g}, {met}"
            return None  # the bodies touched before a ring broke on the way here: the grid's to follow
        res = rings.exact_state(sc, liquid)
        if res is None and stop_on_rupture:
            return rings.seen_broken(sc, liquid)
        if res is not None and previous.state is not None:
            # the exact description takes over from this grid state: where the grid takes over again and no
            # fresh start from the rings can be made, it carries this state; and it is compared with the exact
            # state at the same place (once per grid state, and only where that exact state still holds every
            # ring)
            anchor[:] = [previous, lam_from]
            if id(previous) not in checked:
                checked.add(id(previous))
                same = rings.exact_state(base.moved(unit * lam_from), liquid)
                if same is not None and not same.settings["exact_rings"]["broke"]:
                    check = {
                        "displacement": float(lam_from),
                        **rings.handover_check(previous, same, base.surface_tension),
                    }
                    handovers.append(check)
                    if check["force"] is not None and check["force"] > rings.HANDOVER_FORCE_TOLERANCE:
                        warnings.append(
                            f"at displacement {lam_from:.6g} the grid's rings differ from the exact ones by "
                            f"{100 * check['force']:.1f}% in force: refine the grid"
                        )
        return res

    def grid_again(sc, lam, previous, what, stop_on_rupture=False):
        """The grid's state at ``lam`` of the exact state ``previous``, relaxed afresh from its rings where they
        are, each holding its own volume (:func:`rings.grid_start`): the grid state the exact description took
        over from lies a long way back, and carrying it here would relax all of the way between on the grid (at
        0 degrees, into films over every sphere).  None where no such start can be made (drops, which a fresh
        start does not place, and the other cases of :func:`rings.grid_start`): the grid then carries the
        ``anchor``.  ``what``, where the grid takes over because the exact description ends, says so in a
        warning (None: the way back, which always runs on the grid).  With ``stop_on_rupture`` (a bisection's
        trial) the relaxation stops where it sees a ring break."""
        liquid = rings.liquid_of(previous, sc)
        fresh = rings.grid_start(sc, liquid)
        if what is not None:
            why = rings.why_not_exact(sc, liquid) or contact[0]
            where = "afresh from the rings" if fresh is not None else f"from its state at displacement {anchor[1]:.6g}"
            warnings.append(
                f"the liquid at displacement {lam:.6g} {what}{f' ({why})' if why else ''}: relaxed on the grid {where}"
            )
        if fresh is None:
            return None
        res = relax_scene(dataclasses.replace(sc, sweep=sw), initial=fresh, stop_on_rupture=stop_on_rupture)
        if not _stopped(res):
            written[1] = res
        return res

    def solve(lam, previous=None, lam_from=0.0, stop_on_rupture=False):
        """The state at ``lam``, relaxed from the result ``previous`` at ``lam_from`` (None: afresh)."""
        sc = base.moved(unit * lam)
        if exact_on[0] and previous is not None:
            res = exact_solve(sc, lam, previous, lam_from, stop_on_rupture)
            if res is not None:
                return sc, res
            if previous.state is None:
                fresh = grid_again(sc, lam, previous, "is not described exactly any more", stop_on_rupture)
                if fresh is not None:
                    return sc, fresh
                previous, lam_from = anchor
        ws = None if previous is None else (previous.state, unit * (lam - lam_from))
        if sc.hysteresis:
            res = _hysteresis_solve(sc, sw, ws, previous, stop_on_rupture)
        else:
            # the state's scene keeps the sweep settings: the warm start's carry takes its tilt from them
            res = relax_scene(dataclasses.replace(sc, sweep=sw), warm_start=ws, stop_on_rupture=stop_on_rupture)
        if _stopped(res):
            return sc, res  # a first look past a rupture, relaxed again later: not a state to keep
        written[1] = res
        if sw.stability_test and res.stability is not None and res.stability["stable"] and res.bridges:
            stable_lowest[float(lam)] = float(res.stability["lowest_eigenvalue"])
        if snapshot_path is not None and time.perf_counter() - written[0] >= SNAPSHOT_INTERVAL_S:
            write_result_snapshot(res, snapshot_path)
            written[:] = [time.perf_counter(), None]
        return sc, res

    def record(kind, lam, sc, res, evs, leg="out"):
        rec = _step_record(len(steps), kind, lam, sc, res)
        rec["events"] = evs
        rec["leg"] = leg
        for e in evs:
            events.append({**e, "step": rec["step"], "displacement": float(lam)})
        steps.append(rec)
        for w in res.warnings:
            warnings.append(f"step {rec['step']} (displacement {lam:.6g}): {w}")
        if progress:
            f = np.linalg.norm(np.asarray(rec["forces"]), axis=1)
            ev = "; ".join(f"{e['type']} {e['spheres']}" for e in evs)
            lines = (rec.get("hysteresis") or {}).get("contact_lines")
            if lines:
                ev = " ".join(x for x in [f"lines={','.join(str(x) for x in lines)}", ev] if x)
            dp = "n/a" if res.laplace_pressure is None else f"{res.laplace_pressure:.6g}"
            log.info(
                f"{kind:10s} {rec['step']:4d}  displacement={lam:.6g}  dp={dp}  "
                f"|F|={' '.join(f'{x:.5g}' for x in f)}  bodies={len(res.clusters)}  "
                f"its={res.iterations}  {res.wall_time_s:.1f}s  {ev}"
            )
        if on_step:
            on_step(rec)
        return rec

    def bisect(lo, hi, res_lo):
        """Narrow [lo, hi] (a rupture past the state ``res_lo`` at lo) to the tolerance: (lo, hi, res_lo,
        res_hi, rec_hi), with res_hi / rec_hi the first ruptured trial of the final bracket (None when
        every trial was still bridged)."""
        res_hi = rec_hi = None
        # the ruptured trials only seen to rupture (their relaxations stopped there), innermost last: (kind,
        # displacement, its start, the start's displacement, and the bracket's upper end before it)
        seen: list[tuple] = []
        guided = 0
        while True:
            while hi - lo > sw.tolerance:
                # on the (r, z) grid: trials either side of the zero of the lowest eigenvalue predicted
                # from the last stable states (the refinement of rupture.next_trial), else the midpoint
                mid, kind = next_trial(stable_lowest, lo, hi, sw.tolerance, guided)
                guided += kind == "refinement"
                # a trial past the rupture need only be seen to rupture (on the 3-D grid its relaxation stops
                # there): the liquid of a broken bridge takes a thousand iterations and more to settle into its
                # pieces, and only the last such trial, the bracket's end, is a state of the sweep
                sc_m, res_m = solve(mid, res_lo, lo, stop_on_rupture=True)
                if _stopped(res_m) and not _is_rupture(events_between(res_lo, res_m)):
                    sc_m, res_m = solve(mid, res_lo, lo)  # the measured bodies do not show what the check saw
                if not _is_rupture(events_between(res_lo, res_m)):
                    lo, res_lo = mid, res_m
                    record(kind, mid, sc_m, res_m, [])
                elif _stopped(res_m):
                    seen.append((kind, mid, res_lo, lo, (hi, res_hi, rec_hi)))
                    hi, res_hi, rec_hi = mid, None, None
                else:
                    hi, res_hi, rec_hi = mid, res_m, record(kind, mid, sc_m, res_m, [])
            if res_hi is not None or not seen:
                break
            # the bracket's end was only seen to rupture: relaxed in full from where its trial started (the state
            # it would have been), it is the sweep's state past the rupture ...
            kind, mid, start, lam_start, before = seen.pop()
            sc_m, res_m = solve(mid, start, lam_start)
            rec_m = record(kind, mid, sc_m, res_m, [])
            if _is_rupture(events_between(start, res_m)):
                res_hi, rec_hi = res_m, rec_m
                break
            # ... unless, relaxed in full, it holds the bridge (the check saw a neck that the state keeps): then it
            # is the bracket's lower end, and the end before it the upper one
            lo, res_lo = mid, res_m
            hi, res_hi, rec_hi = before
        return lo, hi, res_lo, res_hi, rec_hi

    def located(lo, hi, evs, res_lo=None, res_hi=None, exact_from=None):
        """The record of a rupture in [lo, hi] with its events ``evs`` (``ruptures`` of the result); ``exact_from``
        (without a bisection) the state at ``lo``, whose exact rings locate their own rupture."""
        lam, unc = 0.5 * (lo + hi), 0.5 * (hi - lo)
        root = eigenvalue_root(stable_lowest, lo, hi) if res_hi is not None else None
        if root is not None and any(e["what"] == "bridge unstable" for e in evs):
            # the onset is the zero of the lowest eigenvalue (linear in the displacement there), known
            # within the bracket
            lam, unc = root, max(root - lo, hi - root)
        by = "instability" if any(e["what"] == "bridge unstable" for e in evs) else "topology"
        start = res_lo if res_lo is not None else exact_from
        exact_end = any(r is not None and "exact_rings" in r.settings for r in (start, res_hi))
        liquid = rings.liquid_of(start, base) if exact_end and start is not None else None
        lost = [tuple(e["spheres"]) for e in evs if e["what"] == "bridge lost"]
        if liquid is not None and len(lost) >= 1:
            # a ring described exactly breaks at a known gap: where the bracket reaches it (to round-off)
            found = [rings.rupture_displacement(lambda x: base.moved(unit * x), liquid, p, lo, hi) for p in lost]
            if all(f is not None for f in found):
                lam, unc, by = min(f[0] for f in found), 0.0, "exact " + min(found)[1]
        out = {
            "displacement": float(lam),
            "uncertainty": float(unc),
            "bracket": [float(lo), float(hi)],
            "gaps": surface_gaps(base.moved(unit * lam)),
            "events": [{k: v for k, v in e.items() if k not in ("step", "displacement")} for e in evs],
            "by": by,
        }
        ruptures.append(out)
        return out

    ruptures: list[dict] = []
    sc, res = solve(0.0)
    record("start", 0.0, sc, res, [])
    lam_prev, res_prev = 0.0, res
    for k in range(1, n_steps + 1):
        lam = k * sw.step
        # where a rupture will be located, the state at lam is relaxed again from past it: this first
        # relaxation need only see it (on the 3-D grid it stops there; minutes saved on a trimer)
        sc, res = solve(lam, res_prev, lam_prev, stop_on_rupture=sw.locate_rupture)
        evs = events_between(res_prev, res)
        if _stopped(res) and not (_is_rupture(evs) and lam - lam_prev > sw.tolerance):
            # the measured bodies do not show what the check saw, or there is nothing to bisect: relax it
            sc, res = solve(lam, res_prev, lam_prev)
            evs = events_between(res_prev, res)
        lo, res_lo = lam_prev, res_prev
        # every rupture of the step, in turn: the first located by bisection, the step relaxed again from
        # the first state past it, and any rupture left between that state and the step located in turn
        # (not a bridge that breaks after it turned unstable: that is the located rupture going on)
        while _is_rupture(_new_ruptures(evs, ruptures)) and sw.locate_rupture and lam - lo > sw.tolerance:
            lo, hi, res_lo, res_hi, rec_hi = bisect(lo, lam, res_lo)
            if res_hi is None:
                # every trial bridged: the rupture is the step's own, within the tolerance of it.  With
                # hysteresis a state depends on the path: the step relaxed from the last trial (not from the
                # state a whole step before) may hold (a line that receded on the way)
                if _stopped(res) or base.hysteresis:
                    sc, res = solve(lam, res_lo, lo)
                    evs = events_between(res_lo, res)
                break
            # the rupture is recorded once, with the first ruptured state of the final bracket
            rec_hi["events"] = events_between(res_lo, res_hi)
            events.extend(
                {**e, "step": rec_hi["step"], "displacement": rec_hi["displacement"]} for e in rec_hi["events"]
            )
            located(lo, hi, rec_hi["events"], res_lo, res_hi)
            # the pieces keep the liquid they took when the bridge broke just past the last bridged
            # state (within the tolerance of the fold), not that of a break a whole step later
            sc, res = solve(lam, res_hi, hi)
            evs = events_between(res_hi, res)
            lo, res_lo = hi, res_hi
        if _is_rupture(_new_ruptures(evs, ruptures)):
            exact_from = res_lo if "exact_rings" in res.settings or "exact_rings" in res_lo.settings else None
            located(lo, lam, [e for e in _new_ruptures(evs, ruptures) if e["type"] == "rupture"], exact_from=exact_from)
        record("step", lam, sc, res, evs)
        lam_prev, res_prev = lam, res
        if ruptures and sw.stop_at_rupture:
            break
        if ruptures and sw.stop_when_apart and not res.bridges:
            break  # the last bridge broke: nothing is left to rupture
    coalescences: list[dict] = []
    if sw.return_to_start:
        # on the way back rings may meet and bridges form: every state on the grid, from the grid's state at the
        # last displacement
        exact_on[0] = False
        if res_prev.state is None:
            # the way back starts from the grid's state at the last displacement: a state of the way back
            sc = base.moved(unit * lam_prev)
            res_grid = grid_again(sc, lam_prev, res_prev, None)
            if res_grid is None:
                res_grid = solve(lam_prev, anchor[0], anchor[1])[1]
            record("return", lam_prev, sc, res_grid, [], leg="back")
            res_prev = res_grid
        res_prev = _return_leg(
            sw, base, unit, lam_prev, res_prev, ruptures, solve, record, events_between, coalescences, warnings
        )
    first = ruptures[0] if ruptures else None
    rupture_lam = None if first is None else first["displacement"]
    rupture_unc = None if first is None else first["uncertainty"]
    bracket = None if first is None else first["bracket"]
    rupture_gaps = None if first is None else first["gaps"]
    if snapshot_path is not None and written[1] is not None:
        write_result_snapshot(written[1], snapshot_path)
    # each leg in the order of its path: out by increasing displacement, back by decreasing
    steps.sort(key=lambda r: (r["leg"] == "back", (-1 if r["leg"] == "back" else 1) * r["displacement"], r["step"]))
    extrapolation = companion = None
    if sw.extrapolate_rupture:
        extrapolation, companion = rupture_extrapolation(scene, rupture_gaps, events, progress=progress)
        warnings.extend(f"coarse sweep of the extrapolation: {w}" for w in extrapolation.pop("warnings"))
    status = 0 if all(s["converged"] for s in steps) and not warnings else 1
    settings = {
        "move": list(sw.move),
        "direction": sw.direction if isinstance(sw.direction, str) else list(sw.direction),
        "unit_directions": unit.tolist(),
        "step": sw.step,
        "max_displacement": sw.max_displacement,
        "rupture_tolerance": sw.tolerance,
        "stop_at_rupture": sw.stop_at_rupture,
        "stability_test": sw.stability_test,
        "return": sw.return_to_start,
        "stop_when_apart": sw.stop_when_apart,
        "mode": scene.mode,
        "grid": (anchor[0] or res).settings,
        **({"exact_rings": {"handovers": handovers}} if sw.exact_rings else {}),
    }
    return SweepResult(
        steps=steps,
        events=events,
        rupture_displacement=rupture_lam,
        rupture_uncertainty=rupture_unc,
        rupture_gaps=rupture_gaps,
        settings=settings,
        wall_time_s=time.perf_counter() - t0,
        warnings=warnings,
        status=status,
        # the last state on the grid, where the sweep's last state is one (not an exact one)
        last_state=res_prev.state,
        rupture_extrapolation=extrapolation,
        rupture_bracket=bracket,
        # a ring described exactly breaks at its fold or onset: "exact fold", "exact antisymmetric onset", ...
        rupture_by=first["by"] if first is not None and first["by"].startswith("exact") else rupture_cause(events),
        companion=companion,
        ruptures=ruptures,
        coalescences=coalescences,
    )


def _is_coalescence(events: list[dict]) -> bool:
    return any(e["type"] == "coalescence" for e in events)


def _return_leg(sw, base, unit, lam_end, res_end, ruptures, solve, record, events_between, found, warnings):
    """The way back of ``sweep.return``: from ``lam_end`` (state ``res_end``) to 0 in steps of ``sw.step``,
    each state carried from the previous; a coalescence between two steps is located by bisection to the
    rupture tolerance (``found``: displacement, uncertainty, bracket, gaps, events).  Returns the last
    state.  On the (r, z) grid at fixed volume a broken bridge's pieces share one volume, so no way back is
    run from a ruptured state (a warning says so)."""
    if ruptures and res_end.settings.get("axisymmetric", {}).get("used") and base.volume is not None:
        warnings.append(
            "sweep.return: no way back from a ruptured state on the (r, z) grid at fixed volume (its pieces "
            "would share one volume); run the sweep on the 3-D grid (grid.axisymmetric: false)"
        )
        return res_end
    n_back = int(math.ceil(lam_end / sw.step - 1e-9))
    # the way out's own displacements (k step), so that the two legs meet at the same points
    whole = abs(lam_end / sw.step - round(lam_end / sw.step)) < 1e-9
    lam_prev, res_prev = lam_end, res_end
    for k in range(1, n_back + 1):
        lam = (round(lam_end / sw.step) - k) * sw.step if whole else max(lam_end - k * sw.step, 0.0)
        sc, res = solve(lam, res_prev, lam_prev)
        evs = events_between(res_prev, res)
        hi, res_hi = lam_prev, res_prev  # the last state before the coalescence (larger displacement)
        lo = lam
        if _is_coalescence(evs) and sw.locate_rupture:
            while hi - lo > sw.tolerance:
                mid = 0.5 * (lo + hi)
                sc_m, res_m = solve(mid, res_hi, hi)
                record("bisection", mid, sc_m, res_m, [], leg="back")
                if _is_coalescence(events_between(res_hi, res_m)):
                    lo = mid
                else:
                    hi, res_hi = mid, res_m
        if _is_coalescence(evs):
            mid = 0.5 * (lo + hi)
            found.append(
                {
                    "displacement": float(mid),
                    "uncertainty": float(0.5 * (hi - lo)),
                    "bracket": [float(lo), float(hi)],
                    "gaps": surface_gaps(base.moved(unit * mid)),
                    "events": [e for e in evs if e["type"] == "coalescence"],
                }
            )
        record("return", lam, sc, res, evs, leg="back")
        lam_prev, res_prev = lam, res
    return res_prev


def rupture_cause(events) -> str | None:
    """What ended the bridge at a sweep's first rupture: "instability" (a whole bridge turned into a
    saddle) or "topology" (the liquid no longer joins the spheres); None without a rupture."""
    first = [e for e in events if e["type"] == "rupture"]
    if not first:
        return None
    at = [e for e in first if e["step"] == first[0]["step"]]
    return "instability" if any(e["what"] == "bridge unstable" for e in at) else "topology"


def topology_means_fold(scene) -> bool:
    """Whether a change of topology that ends a sweep of ``scene`` marks the fold: not on the (r, z) grid
    with ``sweep.stability_test: false``, where a bridge past the onset of an instability may drift off its
    saddle and break by topology too."""
    return not (scene.grid.axisymmetric and scene.sweep is not None and not scene.sweep.stability_test)


def two_sweep_rupture(
    fine: float, coarse: float, fine_events, coarse_events, ratio: float, topology_is_fold: bool = True
) -> dict:
    """A rupture found by two sweeps, at the spacings h and ``ratio`` h, with its estimate
    (:func:`phasefield.studies.rupture.richardson_rupture`): where a change of topology ended both (the
    fold governs, unless ``topology_is_fold`` is False: :func:`topology_means_fold`) extrapolated to zero
    interface width, otherwise the fine value.  ``fine`` and ``coarse`` are the gaps or the displacements
    of the two ruptures (the gap is linear in the displacement)."""

    ended = (rupture_cause(fine_events), rupture_cause(coarse_events))
    fold = topology_is_fold and ended == ("topology", "topology")
    value, estimate, extrapolated = richardson_rupture(fine, coarse, ratio, fold)
    governed = "fold" if fold else ("instability" if ended[0] == "instability" else None)
    return {
        "value": value,
        "error_estimate": estimate,
        "extrapolated": extrapolated,
        "governed_by": governed,
        "fine_ended_by": ended[0],
        "coarse_ended_by": ended[1],
    }


def rupture_extrapolation(
    scene, rupture_gaps, events, *, ratio: float = EXTRAPOLATION_RATIO, progress: bool = False
) -> tuple[dict, SweepResult]:
    """``sweep.extrapolate_rupture``: the sweep of ``scene`` (whose own sweep found ``rupture_gaps`` and
    ``events``) run again at a spacing ``ratio`` times larger, and the rupture gap of the pair 0-1
    extrapolated to zero interface width where a change of topology ended both (the fold governs;
    :func:`two_sweep_rupture`), else the fine gap as found with the two-grid difference as its estimate.
    Returns the ``rupture_extrapolation`` dict of the sweep and the coarse :class:`SweepResult`."""

    h, eps = resolve_resolution(scene)
    fine = dataclasses.replace(
        scene,
        grid=dataclasses.replace(scene.grid, spacing=h, interface_width=eps),
        sweep=dataclasses.replace(scene.sweep, extrapolate_rupture=False),
    )
    if progress:
        log.info(f"the same sweep at {ratio:.4g} times the spacing, for the extrapolated rupture")
    coarse = run_sweep(coarser_scene(fine, ratio))
    key = pair_key(0, 1)
    gf = None if rupture_gaps is None else rupture_gaps.get(key)
    gc = None if coarse.rupture_gaps is None else coarse.rupture_gaps.get(key)
    out = {
        "pair": key,
        "ratio": ratio,
        "fine_gap": gf,
        "coarse_gap": gc,
        "fine_ended_by": rupture_cause(events),
        "coarse_ended_by": rupture_cause(coarse.events),
        "coarse_wall_time_s": coarse.wall_time_s,
        "warnings": coarse.warnings,
    }
    if gf is None or gc is None:
        return {**out, "rupture_gap": gf, "error_estimate": None, "extrapolated": False, "governed_by": None}, coarse
    both = two_sweep_rupture(gf, gc, events, coarse.events, ratio, topology_means_fold(scene))
    return {
        **out,
        "rupture_gap": both["value"],
        "error_estimate": both["error_estimate"],
        "extrapolated": both["extrapolated"],
        "governed_by": both["governed_by"],
    }, coarse


def sweep_csv(result: SweepResult) -> str:
    """One row per relaxed state, in the order of the path (out by increasing displacement, then back with
    ``sweep.return``): leg, displacement, gaps, forces, pressure, volume, bodies, events; with contact-angle
    hysteresis how each line sat (``line<i>``: pinned, advancing or receding) and the angle it made
    (``wall_angle<i>``, degrees)."""
    steps = result.steps
    if not steps:
        return ""
    gap_keys = list(steps[0]["gaps"])
    n = len(steps[0]["forces"])
    n_walls = len(steps[0].get("wall_forces", ()))
    estimated = result.accuracy is not None
    pinning = any("hysteresis" in r for r in steps)
    header = (
        ["step", "kind", "leg", "displacement"]
        + [f"gap_{k}" for k in gap_keys]
        + [f"F{s}_{c}" for s in range(n) for c in "xyz"]
        + [f"W{k}_{c}" for k in range(n_walls) for c in "xyz"]
        + ["laplace_pressure", "volume", "energy", "n_bodies", "bodies", "events", "converged", "iterations"]
        + ([f"F{s}_error_estimate" for s in range(n)] + ["laplace_pressure_error_estimate"] if estimated else [])
        + ([f"W{k}_error_estimate" for k in range(n_walls)] if estimated else [])
        + ([f"line{s}" for s in range(n)] + [f"wall_angle{s}" for s in range(n)] if pinning else [])
    )
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    for r in steps:
        bodies = " ".join("[" + solids_label(solid_ids(b)) + "]" for b in r["bodies"])
        evs = " ".join(f"{e['type']}[{solids_label(solid_ids(e))}]" for e in r["events"])
        w.writerow(
            [r["step"], r["kind"], r["leg"], repr(r["displacement"])]
            + [repr(r["gaps"][k]) for k in gap_keys]
            + [repr(v) for f in r["forces"] for v in f]
            + [repr(v) for f in r.get("wall_forces", ()) for v in f]
            + [
                _number_cell(r["laplace_pressure"]),
                _number_cell(r["volume"]),
                _number_cell(r["energy"]),
                len(r["bodies"]),
                bodies,
                evs,
                int(r["converged"]),
                r["iterations"],
            ]
            + (_estimate_cells(r.get("error_estimate"), n) if estimated else [])
            + (_wall_estimate_cells(r.get("error_estimate"), n_walls) if estimated else [])
            + (_pinning_cells(r.get("hysteresis"), n) if pinning else [])
        )
    return buf.getvalue()


def _number_cell(value) -> str:
    """A number as sweep.csv writes it (round-trip), empty where it is not known (None)."""
    return "" if value is None else repr(value)


def _pinning_cells(record: dict | None, n: int) -> list[str]:
    """How each sphere's line sat (pinned, advancing, receding; empty without hysteresis) and its wall angle."""
    if not record:
        return [""] * (2 * n)
    lines = record.get("contact_lines") or [None] * n
    return ["" if x is None else x for x in lines] + [repr(a) for a in record["wall_angles"]]


def _wall_estimate_cells(est: dict | None, n_walls: int) -> list[str]:
    """The CSV cells of a state's estimate of the force on each wall; empty without one."""
    if est is None or "wall_force" not in est:
        return [""] * n_walls
    return [repr(v) for v in est["wall_force"]]


def _estimate_cells(est: dict | None, n: int) -> list[str]:
    """The CSV cells of a state's error estimate (force per sphere, pressure); empty without one."""
    if est is None:
        return [""] * (n + 1)
    return [repr(v) for v in est["force"]] + [repr(est["laplace_pressure"])]


def plot_force_distance(result: SweepResult, path: str | Path) -> Path:
    """Force-distance PNG: the force on each moved sphere along its direction of motion
    (negative = pulled back, i.e. attraction) and the Laplace pressure, against the displacement."""
    # imported on use: matplotlib adds about 0.5 s to start-up; only the sweep plot needs it
    import matplotlib

    matplotlib.use("Agg")  # no display: the plot goes to a file
    import matplotlib.pyplot as plt  # after the backend is chosen

    unit = np.array(result.settings["unit_directions"])
    fig, (ax, axp) = plt.subplots(2, 1, figsize=(6.4, 6.4), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    # one line per leg (the way back of sweep.return dashed): a loop where the bridge breaks and forms again
    out = [r for r in result.steps if r.get("leg", "out") == "out"]
    for leg, style in (("out", "o-"), ("back", "s--")):
        steps = [r for r in result.steps if r.get("leg", "out") == leg]
        if not steps:
            continue
        if leg == "back" and out:
            # the way back starts where the way out turned: the loop closes there
            steps = [max(out, key=lambda r: r["displacement"]), *steps]
        lam = np.array([r["displacement"] for r in steps])
        forces = np.array([r["forces"] for r in steps])
        for s in result.settings["move"]:
            label = f"sphere {s}: $-F\\cdot\\hat e$" + (" (back)" if leg == "back" else "")
            ax.plot(lam, -forces[:, s, :] @ unit[s], style, ms=3, label=label)
        axp.plot(lam, [r["laplace_pressure"] for r in steps], style, ms=3, color="C3" if leg == "out" else "C4")
    for c in result.coalescences:
        for a in (ax, axp):
            a.axvline(c["displacement"], color="C2", ls=":", lw=1)
        ax.text(c["displacement"], ax.get_ylim()[1], " coalescence", va="top", ha="right", fontsize=9)
    if result.rupture_displacement is not None:
        for a in (ax, axp):
            a.axvline(result.rupture_displacement, color="k", ls="--", lw=1)
        ax.text(result.rupture_displacement, ax.get_ylim()[1], " rupture", va="top", ha="left", fontsize=9)
    ax.set_ylabel("attractive force  $-F\\cdot\\hat e$  [$\\sigma R$]")
    axp.set_ylabel("Laplace pressure  [$\\sigma/R$]")
    axp.set_xlabel("displacement of the moved spheres  [$R$]")
    ax.legend(fontsize=9)
    ax.grid(alpha=0.3)
    axp.grid(alpha=0.3)
    fig.tight_layout()
    path = Path(path)
    with atomic_target(path) as tmp:
        fig.savefig(tmp, dpi=120, format="png")
    plt.close(fig)
    return path

"""From a scene to an equilibrium liquid bridge and its measures.

:func:`relax_scene` solves one state at the scene's own resolution: it sizes the grid, embeds the
spheres, puts an initial liquid lens between neighbouring spheres, relaxes the
field (fixed volume or fixed pressure), grows the box if the liquid reaches its
boundary, and measures forces, pressure, volume, energy, wetted areas and the
connected liquid bodies.  A scene with an accuracy target is solved by the accuracy layer on top of
it (:func:`phasefield.studies.accuracy.simulate_to_accuracy`), which :func:`phasefield.equilibrium` calls.
"""

from __future__ import annotations

import copy
import dataclasses
import logging
import time
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

from . import axisymmetric, body_volumes
from . import grid as gridmod
from .analysis import measures, meridian, topology
from .calibration import lattice_surface_tension
from .discrete import DiscreteProblem
from .errors import ConfigError, Interrupted, PhasefieldError, SnapshotError
from .initial import morphology_warnings
from .io.config import axisymmetric_choice, scene_to_config
from .model import EnergyModel, gradient_coefficient
from .relaxation import relax_until_settled
from .remap import carry
from .scene import SWEEP_TILT
from .solvers import lbfgs
from .solvers.constraints import WettedAreas
from .symmetry import scene_mirrors

log = logging.getLogger("phasefield")


@dataclass
class Result:
    """What a run measured.  ``to_dict`` gives the result.json content."""

    converged: bool
    iterations: int
    wall_time_s: float
    mode: str
    volume: float
    laplace_pressure: float
    energy: float
    spheres: list[dict]
    clusters: list[dict]
    bridges: list[dict]
    settings: dict
    convergence: dict
    warnings: list[str] = field(default_factory=list)
    status: int = 0
    surface: dict | None = None
    accuracy: dict | None = None  # the accuracy target, its settings and error estimate (phasefield.studies.accuracy)
    stability: dict | None = None  # (r, z) runs: the lowest eigenvalue of the constrained Hessian (a saddle?)
    #: one entry per wall of the scene: the force on it and its wetted area, as ``spheres`` has them
    walls: list[dict] = field(default_factory=list)
    state: EquilibriumState | None = field(default=None, repr=False, compare=False)

    def to_dict(self) -> dict[str, Any]:
        """The JSON-able measures (everything but ``state``)."""
        return {f.name: copy.deepcopy(getattr(self, f.name)) for f in fields(self) if f.name != "state"}


class EquilibriumState:
    """The relaxed field and what it lives on, for analysis, rendering and warm starts.

    ``grid`` is the (possibly mirror-reduced) box, ``phi`` the order parameter
    on it, ``mirrors`` the symmetry in use; ``model`` the energy model;
    ``bodies`` the liquid bodies of the full scene (``Result.clusters``).  For an (r, z) run
    ``coaxial`` is its :class:`~phasefield.axisymmetric.AxisymmetricResult`, and ``grid`` and
    ``phi`` are its field revolved onto a 3-D grid: ``revolve()`` makes them on first use (the
    measures of an (r, z) run do without them; a snapshot, a picture or a 3-D warm start needs them).
    """

    def __init__(self, scene, grid, phi, mirrors, model, bodies=None, coaxial=None, revolve=None, stability_mode=None):
        self.scene, self.mirrors, self.model, self.bodies, self.coaxial = scene, mirrors, model, bodies, coaxial
        self._field = None if revolve is not None else (grid, phi)
        self._revolve = revolve
        # the lowest mode of the stability test (an (r, z) run): it starts the next state's test in a sweep
        self.stability_mode = stability_mode

    def _get(self):
        if self._field is None:
            self._field = self._revolve()
        return self._field

    @property
    def grid(self):
        return self._get()[0]

    @property
    def phi(self) -> np.ndarray:
        return self._get()[1]

    def __repr__(self) -> str:
        made = "revolved on first use" if self._field is None else f"grid {getattr(self._field[0], 'shape', None)}"
        return f"EquilibriumState({len(self.scene.spheres)} spheres, {made})"


def _progress_printer(factor=1):
    """One log line (logger ``phasefield``, level INFO) per convergence check (energies of the full scene:
    the solver sees the reduced box)."""

    def show(it, phi, info):
        f = np.asarray(info["forces"])
        dp = " ".join(f"{x:.6g}" for x in np.atleast_1d(info["laplace_pressure"]))
        log.info(
            f"iter {it:6d}  E={info['energy'] * factor:.8g}  dp={dp}  "
            f"|F|max={np.max(np.linalg.norm(f, axis=1)):.6g}  spread={info['pressure_spread']:.1e}  "
            f"dF={info['force_change']:.1e}"
        )

    return show


def _restart_grid(scene, snapshot, h, eps):
    if snapshot.phi.ndim != 3:
        raise SnapshotError(f"{snapshot.path}: phi is not a 3-D field")
    if not np.isclose(snapshot.grid_spacing, h, rtol=1e-12):
        raise SnapshotError(f"{snapshot.path}: grid spacing {snapshot.grid_spacing} differs from the scene's {h}")
    return gridmod.grid_of_field(scene, h, eps, snapshot.grid_origin, snapshot.phi)


def relax_scene(
    scene,
    *,
    restart=None,
    warm_start=None,
    snapshot_path: str | Path | None = None,
    progress: bool = False,
    stop_on_rupture: bool = False,
    pinned: dict | None = None,
    checkpoint_every: float | None = None,
    initial=None,
) -> Result:
    """Relax ``scene`` to equilibrium and measure it.

    ``restart`` is a :class:`~phasefield.io.snapshot.Snapshot` to continue
    from; ``warm_start`` a pair (:class:`EquilibriumState`, displacements of
    shape (n_spheres, 3)): the equilibrium of the same spheres before they were
    moved, carried onto ``scene`` (:mod:`phasefield.remap`).
    ``snapshot_path`` gets an HDF5 snapshot at the end and, on the 3-D grid, a checkpoint at the first
    convergence check ``checkpoint_every`` seconds (default :data:`CHECKPOINT_INTERVAL_S`; 0: every check)
    after the last one or the start (written atomically).  With ``stop_on_rupture`` a warm-started 3-D relaxation
    (or one started afresh from a given ``initial`` at fixed volume) stops at the first check that sees a bridge of
    the carried (initial) state break (``settings["stopped_at_rupture"]``; not
    converged): a sweep that relaxes the state past a rupture again from the bisection's bracket needs
    no more of it.  The (r, z) grid ignores it.  ``pinned`` = {sphere: wetted area} holds the diffuse
    wetted area (:func:`phasefield.solvers.constraints.wetted_area_weight`, of the full scene) of those
    spheres as well: their contact lines pinned.  The result is then the free equilibrium at the lines'
    apparent angles (:meth:`~phasefield.solvers.constraints.WettedAreas.apparent_scene`: ``state.scene``
    holds them, and ``settings["pinned_lines"]`` the multipliers), and the (r, z) stability test keeps the
    areas fixed too.  ``initial`` (an :class:`~phasefield.initial.InitialLiquid`) is the liquid a fresh 3-D
    start begins from instead of the scene's ``liquid.initial`` (a sweep's rings, each lens sized to its
    ring's volume: :func:`phasefield.grid.rings_liquid`); the result then has no warning about the scene's
    ``liquid.initial``.
    """
    t_start = time.perf_counter()
    if scene.accuracy is not None:
        raise ConfigError(
            "accuracy",
            "relax_scene() solves at the scene's own resolution: solve a scene with an "
            "accuracy target with phasefield.simulate()",
        )
    if scene.grid.axisymmetric:
        if restart is not None:
            raise ConfigError(
                "grid.axisymmetric",
                "an axisymmetric run starts afresh (it takes about a second): "
                "rerun it without --restart, or set grid.axisymmetric: false to continue it on the "
                "3-D grid",
            )
        areas = None if not pinned else WettedAreas(tuple(pinned), [pinned[s] for s in pinned])
        return _simulate_axisymmetric(scene, snapshot_path, progress, t_start, warm_start, areas)
    h, eps = gridmod.resolve_resolution(scene)
    cells_per_width = eps / h
    kappa_scale = 1.0 / lattice_surface_tension(cells_per_width)
    model = EnergyModel.for_scene(scene, eps, kappa_scale=kappa_scale)
    mirrors = scene_mirrors(scene)
    areas = None
    if pinned:
        if any(perm[s] != s for perm in mirrors.permutations for s in pinned):
            raise PhasefieldError("a pinned sphere must be its own mirror image (no mirror plane may swap it)")
        # every mirror plane in use passes through each sphere it keeps: the reduced box holds 1/factor
        areas = WettedAreas(tuple(pinned), [pinned[s] / mirrors.factor for s in pinned])
    start_iteration = 0
    constraint = None  # BodyVolumes: one fixed volume per liquid body (warm-started sweeps)
    watch = None  # bridged pairs and body count to watch for a rupture during the relaxation
    watch_field = (None, None)
    if restart is not None:
        g, phi = _restart_grid(scene, restart, h, eps)
        start_iteration = int(restart.iteration)
        # a rings start holds each ring to its own volume, at every iteration: so does its restart
        if scene.initial_morphology == "rings":
            constraint = _ring_volumes(scene, g, phi, mirrors, gridmod.initial_liquid(scene), scene.solver.method)
    elif warm_start is not None:
        state, displacements = warm_start
        # a mirror plane that swaps spheres forbids the mode the tilt seeds, and the tilt would break
        # the symmetry the reduced box holds
        swaps = any(t != k for perm in mirrors.permutations for k, t in enumerate(perm))
        g, phi = carry(state, scene, displacements, h, eps, mirrors, tilt=0.0 if swaps else _sweep_tilt(scene))
        if scene.volume is not None and scene.solver.method == "lbfgs":
            previous = (
                state.bodies
                if state.bodies is not None
                else topology.liquid_bodies(state.scene, state.grid, state.phi, state.mirrors)
            )
            constraint = body_volumes.carried_body_volumes(scene, g, phi, mirrors, previous)
            watch, watch_field = body_volumes.topology_signature(scene, g, phi), (g, phi.copy())
    method = scene.solver.method
    coarse = None
    liquid = None  # the initial liquid of a fresh start (phasefield.initial)
    if restart is None and warm_start is None:
        liquid = gridmod.initial_liquid(scene) if initial is None else initial
        region = gridmod.liquid_region_sample(scene, liquid, n=96)
        g = _initial_grid(scene, h, eps, mirrors, liquid, region)
        lenses = None  # the initial field (gridmod.initial_field), where it is needed
        if stop_on_rupture and initial is not None and scene.volume is not None and method == "lbfgs":
            # a sweep's rings started afresh where the exact description ended: a trial need only see them
            # break, on every level of its coarse start too
            lenses = gridmod.initial_field(scene, g, liquid)
            watch, watch_field = ring_watch(scene, g, lenses, liquid), (g, lenses.copy())
        if method == "lbfgs" and scene.solver.coarse_start:
            coarse = _coarse_start(scene, g, h, eps, mirrors, kappa_scale, liquid, region, watch=watch)
            if coarse is not None and watch is not None and _lost_a_ring(scene, g, coarse["phi"], watch, mirrors):
                coarse = None  # a ring the coarse grid kept is lost on this one: whether it holds is this grid's say
        if coarse is not None:
            phi = coarse.pop("phi")
        else:
            phi = lenses if lenses is not None else gridmod.initial_field(scene, g, liquid)
        constraint = _ring_volumes(scene, g, phi, mirrors, liquid, method)

    show = _progress_printer(mirrors.factor) if progress else None
    if method == "lbfgs":
        relax = lbfgs.relax_lbfgs
    else:
        # imported on use: it imports scipy.fft (40 ms of a start-up that L-BFGS runs do not need)
        from .solvers.cahn_hilliard import relax_cahn_hilliard as relax
    warnings: list[str] = []
    writers: list = []  # one snapshot writer per grid; the last holds the last checked state

    def callback_for(grid):
        writer = None
        if snapshot_path:
            interval = CHECKPOINT_INTERVAL_S if checkpoint_every is None else float(checkpoint_every)
            writer = _SnapshotWriter(scene, grid, snapshot_path, model, h, eps, mirrors, interval)
            if writers:
                writer.written = writers[-1].written  # the same interval across box growths too
            writers.append(writer)
        if show is None and writer is None:
            return None

        def check(it, phi_now, info):
            if show:
                show(it, phi_now, info)
            if writer:
                writer(it, phi_now, info)
            return False

        return check

    try:
        settled = _settle(
            scene,
            g,
            phi,
            model,
            mirrors,
            relax,
            constraint=constraint,
            watch=watch,
            watch_field=watch_field,
            start_iteration=start_iteration,
            callback_for=callback_for,
            warnings=warnings,
            # the band's problem has no wetted areas to hold
            narrow_band=scene.solver.narrow_band and method == "lbfgs" and areas is None,
            stop_on_rupture=stop_on_rupture,
            relax_options=None if areas is None else {"pinned": areas},
        )
    except KeyboardInterrupt:
        # SIGINT/SIGTERM: save the last field the solver checked (a complete, resumable state), atomically
        last = writers[-1].flush_last() if writers else None
        raise Interrupted(snapshot_path if last is not None else None, last) from None
    res, g, phi, constraint = settled.result, settled.grid, settled.phi, settled.constraint
    pinned_lines = None
    if areas is not None:
        # the pinned state is the free equilibrium at the lines' apparent angles: measured as that
        cos = areas.apparent_cos_thetas(scene, res.area_multipliers)
        pinned_lines = _pinned_lines(areas, cos, res.area_multipliers, mirrors.factor)
        warnings.extend(_beyond_any_angle(areas, cos))
        res.energy -= float(np.dot(res.area_multipliers, areas.targets))  # E_wall at the apparent angles
        scene = areas.apparent_scene(scene, res.area_multipliers)
        gridmod.wet(g, scene)
        model = EnergyModel.for_scene(scene, eps, kappa_scale=kappa_scale)
    if res.reason == "non_finite":
        warnings.append(
            f"the energy became non-finite at iteration {res.iterations}: stopped at the last finite "
            "state (reported and saved); try a smaller solver.time_step or a finer grid"
        )

    settings = {
        "method": method,
        "axisymmetric": grid_choice(scene),
        **g.describe(),
        "symmetry": mirrors.describe(),
        "cells_per_width": cells_per_width,
        "kappa_lattice_correction": kappa_scale,
        "box_enlargements": settled.box_enlargements,
        "band_rebuilds": settled.band_rebuilds,
        "coarse_start": coarse,
        "volume_constraints": 1 if constraint is None else constraint.count,
        **gravity_settings(scene),
    }
    if settled.stopped_at_rupture:
        settings["stopped_at_rupture"] = True
    if pinned_lines is not None:
        settings["pinned_lines"] = pinned_lines
    if liquid is not None:
        settings["initial_liquid"] = liquid.describe(len(scene.spheres))
    walls = None
    if scene.walls:
        problem = DiscreteProblem(scene, g, model, mirrors, regions=None if constraint is None else constraint.regions)
        walls = _wall_entries(
            problem.wall_forces(phi, res.laplace_pressure), measures.wall_wetted_areas(scene, g, phi, mirrors)
        )
    return _measured_result(
        scene,
        g,
        phi,
        mirrors,
        model,
        res,
        forces=res.forces,
        areas=measures.wetted_areas(scene, g, phi, mirrors),
        walls=walls,
        constraint=constraint,
        settings=settings,
        warnings=warnings,
        t_start=t_start,
        snapshot_path=snapshot_path,
        solve_time_s=settled.solve_time_s + (coarse["solve_time_s"] if coarse else 0.0),
        evaluations=settled.evaluations,
        # whether the bodies kept the morphology that the scene's liquid.initial asked for (not a start the
        # caller gave: a sweep's rings that meet on the grid are what it hands the grid to find out)
        initial=liquid if initial is None else None,
    )


def _beyond_any_angle(areas, cos) -> list[str]:
    """A warning for each held line whose apparent cosine lies outside [-1, 1]: no contact angle holds it
    there, and the state's scene (its angle clipped to 0 or 180 degrees) is not the one its forces and energy
    are of (the line moves: a sweep releases it)."""
    return [
        f"sphere {s}: the held contact line's apparent cos(theta) is {c:.4g}, beyond [-1, 1]: no contact angle "
        "holds it there (its angle is reported clipped)"
        for s, c in zip(areas.solids, cos)
        if abs(c) > 1.0
    ]


def _pinned_lines(areas, cos, multipliers, factor=1) -> dict:
    """``settings["pinned_lines"]``: the spheres whose wetted areas were held, the areas (full scene), their
    multipliers and the apparent angles (``apparent_cos_thetas`` unclipped: outside [-1, 1] no angle holds
    the line)."""
    return {
        "spheres": list(areas.solids),
        "wetted_areas": [float(a * factor) for a in areas.targets],
        "area_multipliers": [float(m) for m in multipliers],
        "apparent_cos_thetas": [float(c) for c in cos],
        "apparent_angles": [float(np.degrees(np.arccos(np.clip(c, -1.0, 1.0)))) for c in cos],
    }


def _wall_entries(forces, areas) -> list[dict]:
    """``Result.walls``: the force on every wall and its wetted area."""
    return [{"force": [float(v) for v in f], "wetted_area": float(a)} for f, a in zip(forces, areas)]


def _ring_volumes(scene, g, phi, mirrors, liquid, method):
    """The volume constraint of a fixed-volume ``rings`` start: each ring of ``phi`` keeps the volume the
    scene gives it (:func:`phasefield.body_volumes.carried_body_volumes`); None for any other start, or
    where the rings already form one body."""
    rings = liquid.ring_bodies(len(scene.spheres))
    if rings is None or scene.volume is None or method != "lbfgs":
        return None
    return body_volumes.carried_body_volumes(scene, g, phi, mirrors, rings)


#: a fresh 3-D start first relaxes the scene on a grid this many times coarser ...
COARSE_START_RATIO = 2.0
#: ... when its box holds more active cells than this (below it, the coarse solve saves too little)
COARSE_START_CELLS = 300_000


def _settle(scene, g, phi, model, mirrors, relax, **options):
    """:func:`phasefield.relaxation.relax_until_settled` of a 3-D ``scene`` on ``g`` (its discrete problem,
    its solver settings, its volume on the reduced box of ``mirrors``, or its pressure); ``options`` are the
    loop's others."""
    return relax_until_settled(
        scene,
        g,
        phi,
        lambda grid, regions: DiscreteProblem(scene, grid, model, mirrors, regions=regions),
        relax,
        scene.solver,
        volume=None if scene.volume is None else scene.volume / mirrors.factor,
        pressure=scene.pressure,
        mirrors=mirrors,
        **options,
    )


def _initial_grid(scene, h, eps, mirrors, liquid, region):
    """The grid of spacing ``h`` over the box around the initial ``liquid``
    (:func:`phasefield.grid.initial_box`, ``region`` its sample), clipped to the reduced box of
    ``mirrors``."""
    lo, hi = mirrors.clip_box(*gridmod.initial_box(scene, h, eps, liquid, region))
    return gridmod.build_grid(scene, h, eps, lo, hi)


def ring_watch(scene, g, lenses, liquid):
    """The rupture watch (:func:`phasefield.body_volumes.topology_signature`'s form) of a relaxation started
    afresh from the rings of ``liquid`` (an :class:`~phasefield.initial.InitialLiquid` of lenses): their
    pairs that the field ``lenses`` on the box ``g`` shows bridged, and as many bodies as rings.  Not the
    lenses' own signature: lenses about to touch start as one body that bridges the pair of the two outer
    spheres too, and rings that then stand apart would read as a rupture.  A ring across a mirror plane that
    swaps its spheres shows in the box as a body on one sphere: its pair is not watched here (the liquid at
    the middle of its gap, on the mirror plane, is: :func:`phasefield.relaxation.relax_until_settled`'s
    necks), and it counts among the bodies."""
    seen = body_volumes.topology_signature(scene, g, lenses)[1]
    pairs = frozenset((min(i, j), max(i, j)) for i, j, _ in liquid.lenses) & seen
    return len(liquid.lenses), pairs, [list(p) for p in sorted(pairs)]


def _lost_a_ring(scene, g, phi, watch, mirrors) -> bool:
    """Whether ``phi`` on ``g`` has lost a bridge of ``watch`` (:func:`ring_watch`), by the bodies or by the
    liquid at the middle of a watched gap."""
    if body_volumes.ruptures(watch, body_volumes.topology_signature(scene, g, phi)):
        return True
    return bool(watch[1] - body_volumes.axis_bridged(scene, g, phi, mirrors))


def _coarse_start(scene, g, h, eps, mirrors, kappa_scale, liquid, region, watch=None) -> dict | None:
    """The start of a fresh 3-D relaxation on ``g``: the scene relaxed on a grid :data:`COARSE_START_RATIO`
    times coarser (spacing and interface width both, so the same cells per width and the same lattice
    correction ``kappa_scale``), itself started the same way when large, sampled onto ``g``.  Most of what a
    relaxation from the initial lens does is move liquid over many cells (lenses that coalesce into one
    body), which costs the same number of iterations on the coarse grid at an eighth of the cells.  Returns
    None where ``g`` holds at most :data:`COARSE_START_CELLS` active cells or the coarse relaxation does not
    end at a finite state, else {"phi", "spacing", "iterations", "solve_time_s"}.  With ``watch`` (a bisection's
    trial from the rings of ``liquid``: :func:`ring_watch`) the coarse relaxation stops where it sees a watched
    ring break, and there is no coarse start (None); nor is there where the start it was given has lost one on
    its own grid: whether the rings hold is the fine grid's to say, and a coarser grid's rings break
    elsewhere."""
    if g.n_active <= COARSE_START_CELLS:
        return None
    hc, epsc = h * COARSE_START_RATIO, eps * COARSE_START_RATIO
    coarse = dataclasses.replace(scene, grid=dataclasses.replace(scene.grid, spacing=hc, interface_width=epsc))
    model = EnergyModel.for_scene(coarse, epsc, kappa_scale=kappa_scale)
    gc = _initial_grid(coarse, hc, epsc, mirrors, liquid, region)
    deeper = _coarse_start(coarse, gc, hc, epsc, mirrors, kappa_scale, liquid, region, watch)
    if deeper is not None and watch is not None and _lost_a_ring(coarse, gc, deeper["phi"], watch, mirrors):
        deeper = None
    lenses = gridmod.initial_field(coarse, gc, liquid) if deeper is None or watch is not None else None
    phic = deeper["phi"] if deeper is not None else lenses
    watching = {}
    if watch is not None:
        watching = {"watch": watch, "watch_field": (gc, lenses.copy()), "stop_on_rupture": True}
    settled = _settle(
        coarse,
        gc,
        phic,
        model,
        mirrors,
        lbfgs.relax_lbfgs,
        constraint=_ring_volumes(coarse, gc, phic, mirrors, liquid, "lbfgs"),
        warnings=[],  # the coarse state is only a start: what the fine relaxation ends at is reported
        narrow_band=scene.solver.narrow_band,
        **watching,
    )
    if settled.result.reason == "non_finite" or settled.stopped_at_rupture:
        return None
    # with the mirrors: next to a mirror plane the coarse field is even, not gas, beyond its first cell centre
    phi = settled.grid.sample_onto(settled.phi, g, mirrors)
    phi[g.active == 0] = -1.0
    return {
        "phi": phi,
        "spacing": hc,
        "iterations": int(settled.result.iterations) + (deeper["iterations"] if deeper else 0),
        "solve_time_s": settled.solve_time_s + (deeper["solve_time_s"] if deeper else 0.0),
    }


def gravity_settings(scene) -> dict:
    """``{"gravity": ...}`` for ``result.settings`` of a scene with gravity (else empty): the acceleration,
    the density, the Bond number rho |g| R^2 / sigma of the largest sphere, and the reference point at
    which the Laplace pressure is given and reported (the energy holds the hydrostatic energy relative
    to it)."""
    g = scene.gravity
    if g is None:
        return {}
    bond = float(np.linalg.norm(g.vector)) * float(scene.radii.max()) ** 2 / scene.surface_tension
    return {
        "gravity": {
            "acceleration": [float(c) for c in g.acceleration],
            "density": float(g.density),
            "bond_number": bond,
            "reference_point": [float(c) for c in g.reference_point],
        }
    }


def grid_choice(scene) -> dict:
    """How the grid was chosen, for ``result.settings["axisymmetric"]``: ``requested`` is
    ``grid.axisymmetric`` as the scene gave it (true, false, or "auto": also the default of a scene with
    an accuracy target; :func:`phasefield.io.config.axisymmetric_choice`), ``used`` whether the run is on
    the (r, z) grid."""
    raw = scene.config or {}
    requested = axisymmetric_choice(raw.get("grid"), raw.get("accuracy"))
    return {
        "requested": requested if isinstance(requested, str) else bool(requested),
        "used": bool(scene.grid.axisymmetric),
    }


def _sweep_tilt(scene) -> float:
    """The tilt of a warm start's carry: the scene's ``sweep.tilt``, else the default."""
    return scene.sweep.tilt if scene.sweep is not None else SWEEP_TILT


def _simulate_axisymmetric(scene, snapshot_path, progress, t_start, warm_start=None, pinned=None):
    """The (r, z) relaxation (:mod:`phasefield.axisymmetric`), measured like a 3-D one: force,
    pressure, volume, energy, wetted areas, neck radii and liquid bodies come from the (r, z) field, and so
    do the shape measures (the field seen in 3-D, :class:`~phasefield.axisymmetric.RevolvedView`) and the
    liquid-gas surface (its meridian, :mod:`phasefield.analysis.meridian`).  The field revolved onto the
    scene's 3-D grid (and mirrors) is made only for the snapshot and on demand (``result.state.grid``,
    ``.phi``).  ``warm_start`` = (state, displacements) of an earlier
    (r, z) run of the same spheres moved along their axis: its field carried onto them
    (:func:`phasefield.axisymmetric.carry`).  ``pinned``: the wetted areas held
    (:func:`relax_scene`)."""
    initial, max_step, mode = None, 0.2, None
    if warm_start is not None:
        state = warm_start[0]
        mode = getattr(state, "stability_mode", None)
        if getattr(state, "coaxial", None) is None:
            raise ConfigError("grid.axisymmetric", "a warm start on the (r, z) grid needs an earlier (r, z) run")
        frame = axisymmetric.coaxial_frame(scene)
        initial = axisymmetric.carry(state.coaxial, frame.canonical(scene), tilt=_sweep_tilt(scene))
        # small steps from a carried field: a stretched bridge near its end must not be jumped past it
        max_step = 0.05
    res = axisymmetric.relax_coaxial(
        scene, callback=_progress_printer() if progress else None, initial=initial, max_step=max_step, pinned=pinned
    )
    if pinned is not None:
        scene = pinned.apparent_scene(scene, res.area_multipliers)
        res.warnings.extend(_beyond_any_angle(pinned, res.apparent_cos_thetas))
    bodies = topology.liquid_bodies(res.canonical, res.grid, res.phi)
    if scene.volume is not None and len(bodies) > 1:
        res.warnings.append(
            f"{len(bodies)} liquid bodies share one volume constraint on the (r, z) grid: they "
            "exchange liquid to one Laplace pressure instead of each keeping its own volume"
        )
    mirrors = scene_mirrors(scene)
    # the shape and surface measures sample the (r, z) field itself (seen in 3-D, or its meridian); the
    # revolved 3-D field is made only for the snapshot, a picture or a 3-D warm start, at the (r, z)
    # spacing or, on a grid finer than 1.5 cells per width (accuracy: accurate), at 1.5 cells per width
    # (1/8 of the 3-D cells at 3 cells per width)
    coarser = res.grid.interface_width / res.grid.spacing > REVOLVED_CELLS_PER_WIDTH * (1 + 1e-9)
    revolved_spacing = res.grid.interface_width / REVOLVED_CELLS_PER_WIDTH if coarser else res.grid.spacing

    def revolve():
        return axisymmetric.revolve(scene, res, mirrors, spacing=revolved_spacing)

    settings = {
        "method": scene.solver.method,
        "axisymmetric": grid_choice(scene),
        **res.grid.describe(),
        "shape_field": "the (r, z) field",
        "snapshot_spacing": revolved_spacing,
        "symmetry": mirrors.describe(),
        "cells_per_width": res.grid.interface_width / res.grid.spacing,
        "kappa_lattice_correction": res.model.kappa / gradient_coefficient(scene.surface_tension),
        "box_enlargements": res.box_enlargements,
        "volume_constraints": 1,
        **gravity_settings(scene),
    }
    if pinned is not None:
        settings["pinned_lines"] = _pinned_lines(pinned, res.apparent_cos_thetas, res.area_multipliers)
    stability, mode = coaxial_stability(res, scene, start=mode)
    if stability["stable"] is False:
        res.warnings.append(
            f"the equilibrium found is a saddle, not a minimum: the lowest eigenvalue of the "
            f"constrained Hessian is {stability['lowest_eigenvalue']:.3g} < 0, so a small "
            "perturbation takes the liquid elsewhere (a pulled bridge: past its rupture)"
        )
    state = EquilibriumState(
        scene=scene,
        grid=None,
        phi=None,
        mirrors=mirrors,
        model=res.model,
        bodies=bodies,
        coaxial=res,
        revolve=revolve,
        stability_mode=mode,
    )
    return _measured_result(
        scene,
        axisymmetric.RevolvedView(res),
        res.phi,
        mirrors,
        res.model,
        res,
        forces=res.forces,
        areas=res.wetted_areas,
        walls=_wall_entries(res.wall_forces, res.wall_wetted_areas),
        constraint=None,
        settings=settings,
        warnings=list(res.warnings),
        t_start=t_start,
        snapshot_path=snapshot_path,
        factor=1,
        bodies=bodies,
        necks=res.neck_radii,
        state=state,
        surface=lambda: meridian.surface_measures(res.canonical, res.grid, res.phi),
        stability=stability,
    )


def coaxial_stability(res, scene, start=None):
    """The second-order test of an (r, z) equilibrium ``res`` (:func:`phasefield.axisymmetric.stability`):
    the dict that ``Result.stability`` holds, and the lowest mode (``start`` starts the iteration).  On a
    grid too large for the test it is skipped (``stable`` None, and why)."""
    constrained = scene.volume is not None
    st = axisymmetric.stability(res, constrained=constrained, start=start)
    if st is None:
        return (
            {
                "lowest_eigenvalue": None,
                "stable": None,
                "skipped": f"the grid has {res.grid.n_active} active cells, more than the "
                f"{axisymmetric.STABILITY_MAX_CELLS} the test is run on",
            },
            None,
        )
    return (
        {
            "lowest_eigenvalue": st.lowest,
            "stable": st.stable,
            "residual": st.residual,
            "converged": st.converged,
            "lanczos_steps": st.steps,
            "method": "shift-invert Lanczos on the sparse Hessian",
            "constraint": ("volume" if constrained else "none (fixed pressure)")
            + ("" if res.pinned is None else f" and the wetted areas of spheres {list(res.pinned.solids)}"),
        },
        st.mode,
    )


def _measured_result(
    scene,
    g,
    phi,
    mirrors,
    model,
    res,
    *,
    forces,
    areas,
    constraint,
    settings,
    warnings,
    t_start,
    snapshot_path,
    factor=None,
    bodies=None,
    necks=None,
    state=None,
    surface=None,
    stability=None,
    solve_time_s=None,
    evaluations=None,
    initial=None,
    walls=None,
):
    """Measure an equilibrium ``phi`` on the 3-D grid ``g`` (bodies, bridges, shape, surface, warnings)
    and assemble the :class:`Result`; ``res`` is the relaxation result (for its convergence record and
    its pressure, volume and energy, those of the reduced box), ``forces`` and ``areas`` those of the
    full scene (``factor`` scales the relaxation's volume and energy to the full scene: by default
    the mirrors' factor; ``bodies``, the liquid bodies, and ``necks``, {(i, j): neck radius} of
    neighbouring spheres, when measured elsewhere).  An (r, z) run passes its field seen in 3-D as
    ``g`` (:class:`~phasefield.axisymmetric.RevolvedView`, for the shape measures), its ``state``
    and its ``surface`` measures (a callable).  Writes the final snapshot (of ``state``) when
    ``snapshot_path`` is given.  ``solve_time_s`` and ``evaluations`` are those of every relaxation of
    the state (by default those of ``res``); ``initial`` is the initial liquid of a fresh start (whether
    the bodies kept the morphology it asked for is checked); ``walls`` the entries of ``Result.walls``."""
    h, eps = g.spacing, g.interface_width
    factor = mirrors.factor if factor is None else factor
    cells_per_width = eps / h
    if bodies is None:
        bodies = topology.liquid_bodies(scene, g, phi, mirrors)
    if initial is not None:
        warnings.extend(morphology_warnings(initial, bodies, len(scene.spheres)))
    pressures = res.laplace_pressure
    if np.ndim(pressures) == 0:
        for b in bodies:
            b["laplace_pressure"] = float(pressures)
    else:
        # one pressure per constraint region; a body lies in the region that holds most of its liquid
        _, _, _, labels = topology.body_regions(scene, g, phi)
        for b in bodies:
            held = constraint.regions[labels == b["region"] + 1]
            b["laplace_pressure"] = float(pressures[int(np.bincount(held).argmax())]) if held.size else None
        pressures = bodies[0]["laplace_pressure"] if bodies else float(pressures[0])
    bridges = []
    for b in bodies:
        ss = b["spheres"]
        for a_i in range(len(ss)):
            for b_i in range(a_i + 1, len(ss)):
                i, j = ss[a_i], ss[b_i]
                if necks is not None:
                    r = necks.get((i, j))
                else:
                    r = measures.neck_radius(scene, g, phi, i, j, mirrors=mirrors)
                bridges.append({"spheres": [i, j], "neck_radius": r})
        for i in ss:
            for k in b.get("walls", ()):
                # a sphere and a wall: the neck in the plane midway between them, parallel to the wall
                if necks is not None:
                    r = necks.get((i, -(k + 1)))
                else:
                    r = measures.wall_neck_radius(scene, g, phi, i, k, mirrors=mirrors)
                bridges.append({"spheres": [i], "walls": [k], "neck_radius": r})
    if not bodies and (scene.volume or 0.0) > 0:
        suggest = gridmod.meniscus_length(scene) / RESOLVING_CELLS_PER_MENISCUS
        warnings.append(
            "under-resolved: no liquid body is resolved, the liquid lies in films thinner than about "
            f"two cells (spacing {h:.3g}); refine to spacing <= {suggest:.3g} "
            f"({RESOLVING_CELLS_PER_MENISCUS:g} cells per meniscus length)"
        )
    _resolution_warnings(scene, bridges, bodies, float(pressures), eps, cells_per_width, mirrors, warnings)
    if state is None:
        state = EquilibriumState(scene=scene, grid=g, phi=phi, mirrors=mirrors, model=model, bodies=bodies)
    # the snapshot's arrays are compressed on a thread of their own while the state is measured
    pending = start_result_snapshot(state, res.iterations, float(pressures), snapshot_path) if snapshot_path else None
    try:
        # sharp-interface shape measures and their consistency checks (phasefield.analysis.contact, docs/shape.md)
        # imported on use: it imports scikit-image (0.3 s of a start-up that the measures may not need)
        from .analysis import contact

        t_shape = time.perf_counter()
        try:
            # rays about the cap's pole all see the same meridian of a field of revolution: 8 give what 32 do
            # (to 1e-10 in angle and force; 3.5x faster)
            n_azimuth = AXISYMMETRIC_AZIMUTHS if hasattr(g, "sample_points") else contact.DEFAULT_AZIMUTHS
            shape = contact.shape_measures(
                scene,
                g,
                phi,
                mirrors,
                float(pressures),
                bodies=bodies,
                n_azimuth=n_azimuth,
                volume=float(res.volume) * factor,
            )
            if np.all(np.isfinite(forces)):
                warnings.extend(contact.consistency_warnings(scene, shape, forces))
        except Exception as exc:  # a failed measurement must not lose the relaxation
            shape = {
                "spheres": [dict.fromkeys(contact.SHAPE_KEYS) for _ in scene.spheres],
                "bodies": [],
                "settings": {},
            }
            warnings.append(f"the sharp shape measures failed: {type(exc).__name__}: {exc}")
        shape["settings"]["time_s"] = time.perf_counter() - t_shape
        for b, sharp in zip(bodies, shape.get("bodies") or [{} for _ in bodies]):
            b.update(sharp)
        surface_info = _surface_measures(scene, g, phi, mirrors, warnings, measure=surface)
        if surface_info is not None:
            sharp = [b.get("liquid_gas_area_sharp") for b in bodies]
            surface_info["liquid_gas_area_sharp"] = (
                float(sum(sharp)) if sharp and all(a is not None for a in sharp) else None
            )
        if not res.converged:
            warnings.append(f"not converged after {res.iterations} iterations ({res.reason})")
        if not res.energy_monotone:
            warnings.append("the energy increased during the relaxation")
        if not np.all(np.isfinite(forces)):
            warnings.append("non-finite force")
        last = res.history[-1] if res.history else {}
        result = Result(
            converged=bool(res.converged),
            iterations=int(res.iterations),
            wall_time_s=time.perf_counter() - t_start,
            mode=scene.mode,
            volume=float(res.volume) * factor,
            laplace_pressure=float(pressures),
            energy=float(res.energy) * factor,
            spheres=[
                {"force": [float(v) for v in forces[s]], "wetted_area": float(areas[s]), **shape["spheres"][s]}
                for s in range(len(scene.spheres))
            ],
            clusters=bodies,
            bridges=bridges,
            surface=surface_info,
            settings={**settings, "shape_measures": shape["settings"]},
            convergence={
                "reason": res.reason,
                "pressure_spread": last.get("pressure_spread"),
                "energy_change": last.get("energy_change"),
                "force_change": last.get("force_change"),
                "energy_monotone": bool(res.energy_monotone),
                "evaluations": int(res.evaluations if evaluations is None else evaluations),
                "solve_time_s": res.wall_time_s if solve_time_s is None else solve_time_s,
            },
            warnings=warnings,
            status=0 if (res.converged and not warnings) else 1,
            state=state,
            stability=stability,
            walls=walls or [],
        )
        if pending is not None:
            pending.finish(result.to_dict())
    except BaseException:
        if pending is not None:
            pending.abandon()
        raise
    return result


def write_result_snapshot(result, path) -> None:
    """Write ``result``'s final state and measures to the snapshot ``path`` (atomically)."""
    start_result_snapshot(result.state, result.iterations, result.laplace_pressure, path).finish(result.to_dict())


def start_result_snapshot(state, iterations, laplace_pressure, path):
    """Start writing the snapshot of ``state`` (an :class:`EquilibriumState`, ``iterations`` and
    ``laplace_pressure`` those of its result) to ``path`` in the background: a
    :class:`~phasefield.io.snapshot.PendingSnapshot`, to finish with the result's measures."""
    g = state.grid
    writer = _SnapshotWriter(state.scene, g, path, state.model, g.spacing, g.interface_width, state.mirrors)
    return writer.start(iterations, state.phi, laplace_pressure)


#: a neck narrower than this many interface widths, or a meniscus whose curvature radius is below
#: MIN_MENISCUS_WIDTHS widths, is not resolved: the diffuse profile (about +-2 widths) fills it
MIN_NECK_WIDTHS = 4.0
MIN_MENISCUS_WIDTHS = 3.0
#: the lattice of the 3-D field an (r, z) run is revolved onto (its snapshot, pictures, 3-D warm starts)
#: when its own is finer
REVOLVED_CELLS_PER_WIDTH = 1.5
#: rays per contact line in the shape measures of an (r, z) field (its rays are all alike)
AXISYMMETRIC_AZIMUTHS = 8
#: the coarsest resolution validated to about 3.5% in force (tests/test_pendular_bridge.py)
RESOLVING_CELLS_PER_MENISCUS = 14.0


def meniscus_radius(neck_radius, laplace_pressure, surface_tension):
    r"""Meridional curvature radius of a bridge at its neck, from Young-Laplace there:
    :math:`\Delta p/\sigma = 1/r_{neck} - 1/\rho`, so :math:`\rho = 1/(1/r_{neck} - \Delta p/\sigma)`
    (positive for a concave, necked meniscus); its magnitude, or None when flat or unknown."""
    if neck_radius is None or not neck_radius > 0:
        return None
    k = 1.0 / neck_radius - laplace_pressure / surface_tension
    return None if k == 0 else abs(1.0 / k)


def _resolution_warnings(scene, bridges, bodies, laplace_pressure, eps, cells_per_width, mirrors, warnings):
    """Say where the field cannot be trusted, and what spacing would resolve it (never a silent number).

    Each bridge gets its meniscus radius (:func:`meniscus_radius`); a neck below MIN_NECK_WIDTHS or a
    meniscus below MIN_MENISCUS_WIDTHS interface widths is flagged with the spacing that would
    resolve it at the same cells per width.  Non-wetting bridges and free droplets under mirror
    symmetry are flagged too: the symmetry may hold a state the full scene would leave.
    """
    for br in bridges:
        r = br["neck_radius"]
        rho = meniscus_radius(r, laplace_pressure, scene.surface_tension)
        br["meniscus_radius"] = rho
        short = [
            (name, x, k)
            for name, x, k in (
                ("neck radius", r, MIN_NECK_WIDTHS),
                ("meniscus curvature radius", rho, MIN_MENISCUS_WIDTHS),
            )
            if x is not None and x < k * eps
        ]
        if short:
            # the spacing that satisfies every criterion at the same cells per width
            suggest = min(x / (k * cells_per_width) for _, x, k in short)
            what = " and ".join(
                f"{name} {x:.4g} is below {k:g} interface widths ({k * eps:.4g})" for name, x, k in short
            )
            warnings.append(f"under-resolved: bridge {br['spheres']} {what}; refine to spacing <= {suggest:.3g}")
    if mirrors.factor > 1:
        wet_by = {s for br in bridges for s in br["spheres"]}
        if any(scene.spheres[s].contact_angle > 90.0 for s in wet_by):
            warnings.append(
                "a bridge wets a non-wetting sphere (contact angle > 90 deg): its mirror-symmetric "
                "equilibrium may be unstable to the liquid escaping sideways, which the symmetry "
                "forbids; check with grid.symmetry: false"
            )
        if any(not b["spheres"] and not b.get("walls") for b in bodies):
            warnings.append(
                "free droplets under mirror symmetry come in mirror-image copies the full scene "
                "need not have; check with grid.symmetry: false"
            )


def _surface_measures(scene, g, phi, mirrors, warnings, measure=None):
    """Area and topology of the liquid-gas isosurface (:mod:`phasefield.analysis.surface`), or what
    ``measure()`` returns (an (r, z) run: :mod:`phasefield.analysis.meridian`)."""
    t0 = time.perf_counter()
    try:
        if measure is not None:
            return {**measure(), "time_s": time.perf_counter() - t0}
        # imported on use: marching cubes (scikit-image) only when a surface measure is asked for
        from .analysis import surface

        points, faces, _ = surface.surface_arrays(scene, g, phi, mirrors)
        return {
            "liquid_gas_area": surface.triangle_area(points, faces),
            "pieces": surface.mesh_topology(points, faces),
            "time_s": time.perf_counter() - t0,
        }
    except Exception as exc:  # a failed measurement must not lose the relaxation
        warnings.append(f"the liquid surface could not be extracted: {type(exc).__name__}: {exc}")
        return None


#: seconds of wall time between two checkpoint snapshots of a 3-D relaxation (``phasefield run
#: --checkpoint-every``); the first comes that long after the start, so a shorter run writes its final state only
CHECKPOINT_INTERVAL_S = 10.0


class _SnapshotWriter:
    """Checkpoints of a relaxation: at the first check ``interval`` seconds of wall time after the start or
    the last checkpoint, always the final state, and on request (an interrupt) the last field the solver
    checked.  Every file is written atomically."""

    def __init__(self, scene, g, path, model, h, eps, mirrors, interval=CHECKPOINT_INTERVAL_S):
        self.scene, self.g, self.path, self.model, self.h, self.eps, self.mirrors = (
            scene,
            g,
            path,
            model,
            h,
            eps,
            mirrors,
        )
        self.config = scene_to_config(scene)
        self.written = time.perf_counter()
        self.interval = float(interval)
        self.last = None  # (iteration, phi copy, info) of the last check

    def __call__(self, it, phi, info, result=None):
        if result is None:
            # the solver reuses its buffers: keep a copy for flush_last (in the buffer of the last one: a
            # fresh copy of the field at every check costs its pages again)
            kept = self.last[1] if self.last is not None and self.last[1].shape == np.shape(phi) else None
            if kept is None:
                kept = np.array(phi, copy=True)
            else:
                np.copyto(kept, phi)
            self.last = (int(it), kept, dict(info))
        now = time.perf_counter()
        if result is None and now - self.written < self.interval:
            return
        self.written = now
        self._write(it, phi, result.to_dict() if result is not None else dict(info))

    def flush_last(self):
        """Write the last checked state (if any) and return its iteration, else None."""
        if self.last is None:
            return None
        it, phi, info = self.last
        self._write(it, phi, {**info, "interrupted": True})
        return it

    def _write(self, it, phi, measures_):
        self.start(it, phi, measures_.get("laplace_pressure")).finish(measures_)

    def start(self, it, phi, laplace_pressure):
        """The snapshot of ``phi`` at iteration ``it``, written in the background until its measures are
        given (:func:`phasefield.io.snapshot.start_snapshot`)."""
        # imported on use: h5py only when a snapshot is written
        from .io.snapshot import start_snapshot

        return start_snapshot(
            self.path,
            config=self.config,
            phi=phi,
            grid_origin=self.g.origin,
            grid_spacing=self.h,
            iteration=int(it),
            solver_state={
                "method": self.scene.solver.method,
                "interface_width": self.eps,
                "mirror_factor": self.mirrors.factor,
                "kappa": self.model.kappa,
                "laplace_pressure": laplace_pressure,
            },
            # psi is for viewing (a restart rebuilds it from the scene): single precision halves its cost
            extra_arrays={"psi": self.g.psi.astype(np.float32), "active": self.g.active},
        )

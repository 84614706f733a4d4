r"""The relaxation of one state, on either grid: relax, and relax again after each event that changes
the problem, until nothing does.

One loop serves the 3-D grid (:class:`phasefield.grid.Grid`) and the (r, z) grid
(:class:`phasefield.axisymmetric.AxisymmetricGrid`); what differs between them is the grid's, through
the interface both implement: ``liquid_at_boundary(phi, mirrors)`` (the box faces the liquid reaches)
and ``enlarged(scene, phi, faces, mirrors)`` (a larger box with phi carried onto it), and the discrete
problem on it, which the caller builds (``problem_for``).  The events:

* **the liquid reaches the box boundary**: the box grows (each face reached pushed out by a third of
  the box), at most :data:`phasefield.grid.MAX_BOX_GROWTHS` times, then a warning says the result is
  not that of a free liquid.  With ``grow_early`` the box grows at the first convergence check that
  sees liquid at the boundary rather than after a relaxation that cannot converge to the free state;
* **a rupture during the relaxation** (with ``watch``, the bridged pairs and body count of a carried
  field at fixed volume): each piece then keeps the liquid on its side of the neck of the last field
  still bridged (:func:`phasefield.body_volumes.split_body_volumes`) and the relaxation starts again;
* **bodies that coalesced** (with a per-body ``constraint``): they now share one volume;
* **the interface reaches the edge of the narrow band** (with ``narrow_band``): the band is rebuilt
  around the field as it is and the relaxation goes on from there (:class:`phasefield.discrete.NarrowBand`:
  the solver's unknowns are the cells near an interface, the others are held at their bulk values).

The volume condition is the caller's: ``volume`` (one total, that of the solved box), or a
:class:`~phasefield.solvers.constraints.BodyVolumes` ``constraint`` (one volume per body), or a fixed
``pressure``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import body_volumes, discrete
from . import grid as gridmod
from .analysis import topology
from .symmetry import NO_MIRRORS

#: how many times a narrow band is rebuilt in one relaxation before the rest of it runs on the whole box (a
#: safety net: a rebuild follows an interface that has crossed the band's margin, so each one means progress,
#: and it comes at a convergence check, so each band runs until its first one at least).  The liquid of a broken trimer
#: bridge retracting into its rings crosses it 20-25 times, liquid spreading into films at complete wetting
#: 80 times and more, and the whole box costs 10-15 times the band per iteration
#: (docs/notes/measurement-history.md)
MAX_BAND_REBUILDS = 400


@dataclass
class Relaxation:
    """The outcome of :func:`relax_until_settled`: the last relaxation's result (its ``iterations``
    count those of every relaxation before it too), the final grid and field, the volume constraint in
    force at the end (None: the scene's one volume or its pressure), how many times the box grew, the
    solve time and energy evaluations summed over every relaxation, and how many times the narrow band
    was rebuilt."""

    result: Any  # phasefield.solvers.lbfgs.RelaxResult
    grid: Any
    phi: np.ndarray
    constraint: Any
    box_enlargements: int
    solve_time_s: float
    evaluations: int
    band_rebuilds: int = 0
    #: with ``stop_on_rupture``: the relaxation stopped where it first saw the watched rupture
    stopped_at_rupture: bool = False


#: the narrow band also holds one volume per body (False relaxes those on the whole box: the baseline of
#: benchmarks/bench_sweeps_3d.py)
BODIES_ON_BAND = True


def relax_until_settled(
    scene,
    grid,
    phi,
    problem_for: Callable,
    relax: Callable,
    solver,
    *,
    volume: float | None,
    pressure: float | None,
    mirrors=NO_MIRRORS,
    constraint=None,
    watch=None,
    watch_field=(None, None),
    start_iteration: int = 0,
    callback_for: Callable | None = None,
    grow_early: bool = False,
    warnings: list[str],
    relax_options: dict | None = None,
    narrow_band: bool = False,
    stop_on_rupture: bool = False,
) -> Relaxation:
    """Relax ``phi`` on ``grid`` until no event changes the problem (module docstring).

    Parameters
    ----------
    scene
        The scene as the grid sees it (the canonical frame on the (r, z) grid).
    problem_for
        ``problem_for(grid, regions)``: the discrete problem on ``grid`` (``regions``: the constraint's
        cell regions, or None).
    relax
        The solver: ``relax(problem, phi, solver, volume_target=, pressure=, start_iteration=,
        callback=, **relax_options)`` (:func:`phasefield.solvers.lbfgs.relax_lbfgs`,
        :func:`phasefield.solvers.cahn_hilliard.relax_cahn_hilliard`).
    callback_for
        ``callback_for(grid)`` (asked once per grid) gives the callable (or None) to call at every
        convergence check on that grid with (iteration, phi, info); when it returns True the relaxation stops there and is not
        resumed (reason "stopped": a sweep that only needs to know that a bridge broke).
    warnings
        Appended to (the box that stopped growing).
    stop_on_rupture
        Stop at the first check that sees the watched rupture, with the field of that check (a sweep's
        trial whose state past the rupture is relaxed again from elsewhere), instead of cutting the
        broken bridge and relaxing on.
    narrow_band
        Relax the cells of a narrow band only (:class:`phasefield.discrete.NarrowBand`; with one volume per
        body, each body's band cells hold its volume less what its held cells keep).

    Returns
    -------
    Relaxation
    """
    growths = merges = rebuilds = 0
    stopped = False
    iterations = start_iteration
    solve_time, evaluations = 0.0, 0
    options = relax_options or {}
    made = (None, None, None)  # (grid, constraint, problem): a band rebuild keeps the problem
    watched = (None, None)  # (grid, callback): one callback per grid, kept across band rebuilds
    previous_band = None  # the band a rebuild replaces: its held cells' forces carry over
    # the last field seen still bridged (watch), on its grid: kept across band rebuilds, so that a rupture seen
    # after one is cut from just before it, not from the start of the relaxation
    last_bridged = [watch_field[1] if watch_field[0] is grid else None]
    bridged_on = grid
    while True:
        if grid is not bridged_on:
            last_bridged, bridged_on = [None], grid  # the box grew: no earlier field lies on this grid
        if made[0] is not grid or made[1] is not constraint:
            made = (grid, constraint, problem_for(grid, constraint.regions if constraint is not None else None))
        problem = made[2]
        if watched[0] is not grid:
            watched = (grid, callback_for(grid) if callback_for is not None else None)
        banded = narrow_band and rebuilds < MAX_BAND_REBUILDS and (constraint is None or BODIES_ON_BAND)
        if banded:
            band, whole = discrete.narrow_band(problem, phi, pressure or 0.0, with_parts=True)
            problem = discrete.NarrowBand(problem, phi, band, previous=previous_band, whole_parts=whole)
            previous_band = problem
        user = watched[1]
        # a relaxation that stops at the rupture also stops where a bridge loses its neck without its body
        # splitting (the 1-2 bridge of a pulled trimer): the measures call that a rupture too
        necks = (
            body_volumes.axis_bridged(scene, watch_field[0], watch_field[1], mirrors)
            if stop_on_rupture and watch is not None and watch_field[0] is grid
            else None
        )
        events = {"stopped": False, "ruptured": False, "reached": False, "band": False}

        def check(
            it, x, info, _g=grid, _user=user, _watch=watch, _growths=growths, _p=problem, _banded=banded, _necks=necks
        ):
            # the solver's unknowns: the whole field, or the band's cells of it (expanded only when looked at)
            wanted = _user is not None or _watch is not None or grow_early
            phi_now = _p.expand(x) if _banded and wanted else x
            if _user is not None and bool(_user(it, phi_now, info)):
                events["stopped"] = True
                return True
            if _watch is not None:
                if body_volumes.ruptures(_watch, body_volumes.topology_signature(scene, _g, phi_now)) or (
                    _necks and _necks - body_volumes.axis_bridged(scene, _g, phi_now, mirrors)
                ):
                    events["ruptured"] = True
                    return True
                last_bridged[0] = phi_now.copy()
            # liquid at the box boundary: the box grows now rather than after a relaxation that cannot
            # converge to the free state (a wetting film creeping along the spheres towards the boundary
            # of an (r, z) box took 4000 iterations on 89k cells before the box grew)
            if grow_early and _growths < gridmod.MAX_BOX_GROWTHS and _g.liquid_at_boundary(phi_now, mirrors).any():
                events["reached"] = True
                return True
            if _banded and _p.at_edge(x):
                events["band"] = True
                return True
            return False

        res = relax(
            problem,
            problem.values(phi) if banded else phi,
            solver,
            volume_target=volume if constraint is None else problem.body_volumes(constraint) if banded else constraint,
            pressure=pressure,
            start_iteration=iterations,
            callback=check,
            **options,
        )
        iterations = res.iterations
        solve_time += res.wall_time_s
        evaluations += res.evaluations
        if banded:
            res.phi = problem.expand(res.phi)
        phi = res.phi
        if events["stopped"]:
            break
        if events["band"]:
            rebuilds += 1
            continue
        if events["ruptured"] and stop_on_rupture:
            stopped = True
            break
        if events["ruptured"]:
            # A bridge broke during this relaxation.  With one shared volume constraint the pieces would
            # exchange liquid until one drains into the other (L-BFGS does it between two checks); each
            # piece keeps instead the liquid on its side of the neck of the last field that was still
            # bridged, and the relaxation starts again from there.
            carried = last_bridged[0] if last_bridged[0] is not None else phi
            seen = body_volumes.topology_signature(scene, grid, phi)
            split = body_volumes.split_body_volumes(scene, grid, carried, watch, seen, constraint, volume)
            if split is not None:
                # cut each broken bridge at its neck, or the pieces' constraints would hold it together
                constraint, within = split
                phi = topology.cut_at_region_boundaries(
                    grid, carried, constraint.regions, grid.interface_width, within=within
                )
            else:
                phi = carried
            watch = None
            continue
        if constraint is not None:
            merged = body_volumes.merged_body_volumes(scene, grid, phi, constraint)
            if merged is not None and merges < gridmod.MAX_BOX_GROWTHS:
                # bodies coalesced: they now share one volume; relax again with that constraint
                merges += 1
                constraint = merged if merged.count > 1 else None
                continue
        faces = grid.liquid_at_boundary(phi, mirrors)
        if not faces.any():
            break
        if growths >= gridmod.MAX_BOX_GROWTHS:
            warnings.append(
                "the liquid still reaches the box boundary after "
                f"{gridmod.MAX_BOX_GROWTHS} box enlargements: results are not those of a free liquid"
            )
            break
        growths += 1
        bodies_before = topology.liquid_bodies(scene, grid, phi, mirrors) if constraint is not None else None
        grid, phi = grid.enlarged(scene, phi, faces, mirrors)
        if constraint is not None:
            constraint = body_volumes.carried_body_volumes(scene, grid, phi, mirrors, bodies_before, constraint.total)
    return Relaxation(
        result=res,
        grid=grid,
        phi=phi,
        constraint=constraint,
        box_enlargements=growths,
        solve_time_s=solve_time,
        evaluations=evaluations,
        band_rebuilds=rebuilds,
        stopped_at_rupture=stopped,
    )

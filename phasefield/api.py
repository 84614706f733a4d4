"""The two calls a user makes: one equilibrium state, or a quasi-static sweep, each to the scene's
accuracy target where it has one.

:func:`simulate` and :func:`sweep` are the public entry points (re-exported by :mod:`phasefield`).
They send a scene with ``accuracy`` set to the accuracy layer (:mod:`phasefield.studies.accuracy`:
the run at the preset's resolution plus a coarser companion for the error estimate) and any other
scene to the solver at its own resolution (:func:`phasefield.equilibrium.relax_scene`,
:func:`phasefield.studies.sweep.run_sweep`).
"""

from __future__ import annotations

import os
import time
from collections.abc import Mapping

from .equilibrium import Result, relax_scene
from .errors import ConfigError
from .io.config import load_scene
from .scene import Scene
from .studies.accuracy import simulate_to_accuracy, sweep_to_accuracy
from .studies.sweep import SweepResult, run_sweep


def _scene(scene) -> Scene:
    """``scene`` itself, or the scene of a YAML file path or a config mapping (:func:`load_scene`)."""
    if isinstance(scene, Scene):
        return scene
    if isinstance(scene, (Mapping, str, os.PathLike)):
        return load_scene(scene)
    raise TypeError(f"expected a Scene, a config mapping or a YAML path, not {type(scene).__name__}")


def simulate(
    scene, *, restart=None, warm_start=None, snapshot_path=None, progress: bool = False, checkpoint_every=None
) -> Result:
    """Relax ``scene`` to equilibrium and measure it; returns a :class:`~phasefield.equilibrium.Result`
    (forces on every sphere, Laplace pressure, volume, energy, wetted areas, liquid bodies, shape).

    ``restart`` is a :class:`~phasefield.io.snapshot.Snapshot` to continue from; ``warm_start`` a pair
    (:class:`~phasefield.equilibrium.EquilibriumState`, displacements of shape (n_spheres, 3)): the
    equilibrium of the same spheres before they moved, carried onto ``scene``; ``snapshot_path`` gets an
    HDF5 snapshot at the end, and checkpoints every ``checkpoint_every`` seconds of a 3-D relaxation
    (default 10; 0: at every convergence check).  With an accuracy target the run starts
    afresh (no restart, no warm start) and ``result.accuracy`` holds the error estimates.  ``scene`` may
    also be a config mapping or a YAML path, read by :func:`~phasefield.io.config.load_scene`.
    """
    scene = _scene(scene)
    if scene.accuracy is not None:
        if restart is not None or warm_start is not None:
            raise ConfigError("accuracy", "a run with an accuracy target starts afresh: rerun it without --restart")
        started = time.perf_counter()
        result = simulate_to_accuracy(
            scene, snapshot_path=snapshot_path, progress=progress, checkpoint_every=checkpoint_every
        )
        result.wall_time_s = time.perf_counter() - started  # both solves, not the fine one alone
        return result
    return relax_scene(
        scene,
        restart=restart,
        warm_start=warm_start,
        snapshot_path=snapshot_path,
        progress=progress,
        checkpoint_every=checkpoint_every,
    )


def sweep(scene, *, progress: bool = False, on_step=None, snapshot_path=None) -> SweepResult:
    """Run the scene's ``sweep:`` (spheres moved step by step, each state relaxed from the previous
    equilibrium, the rupture located); returns a :class:`~phasefield.studies.sweep.SweepResult` with one
    record per state, the topology events and the rupture.  With an accuracy target a companion sweep at
    half the resolution gives every state and the rupture an error estimate.  With ``progress`` each
    relaxed state is logged (logger ``phasefield``, level INFO); ``on_step`` is called with each record.
    ``scene`` may also be a config mapping or a YAML path."""
    scene = _scene(scene)
    kwargs = {"progress": progress, "on_step": on_step, "snapshot_path": snapshot_path}
    if scene.accuracy is not None:
        return sweep_to_accuracy(scene, **kwargs)
    return run_sweep(scene, **kwargs)

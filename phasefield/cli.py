"""Command line: ``phasefield run CONFIG --out DIR``, ``phasefield render SNAPSHOT`` and
``phasefield export SNAPSHOT --out DIR`` (also as ``python -m phasefield``).

Exit codes: 0 converged with no warning (warnings alone exit 0 unless ``--strict``), 1 not converged or
an accuracy target not confirmed (or, with ``--strict``, any warning), 2 bad input, 130 interrupted by
SIGINT and 143 by SIGTERM.  Errors in the user's input (:class:`~phasefield.errors.PhasefieldError`)
are one line ``phasefield: error: <message>`` on stderr; anything else is a bug and keeps its
traceback.  Progress and warnings go through :mod:`logging` (logger ``phasefield``) to stderr, each
warning once; a sweep shows a progress bar when stderr is a terminal.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import math
import signal
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from . import interrupts
from .errors import (
    ConfigError,
    Interrupted,
    OutputExistsError,
    PhasefieldError,
    SnapshotError,
)
from .io.config import load_scene, scene_to_config
from .io.results import atomic_target, write_json_atomic
from .io.snapshot import Snapshot, phasefield_version, read_snapshot
from .scene import Scene

RESULT_NAME = "result.json"
SNAPSHOT_NAME = "snapshot.h5"
RENDER_NAME = "bridge.png"  # written by run --render
SWEEP_JSON = "sweep.json"  # a scene with a sweep: section writes these instead of result.json
SWEEP_CSV = "sweep.csv"
SWEEP_PLOT = "force_distance.png"
OUTPUT_NAMES = (RESULT_NAME, SNAPSHOT_NAME, SWEEP_JSON, SWEEP_CSV, SWEEP_PLOT)
DEFAULT_PICTURE_SIZE = (1200, 900)

log = logging.getLogger("phasefield")
EXIT_OK = 0
EXIT_FAILED = 1  # not converged, an accuracy target not confirmed, or (--strict) a warning
EXIT_USER_ERROR = 2
EXIT_INTERRUPTED = 130  # the shell convention for SIGINT (128 + 2)
EXIT_TERMINATED = 143  # and for SIGTERM (128 + 15)


def _picture_size(text: str) -> tuple[int, int]:
    """``WxH`` (e.g. 800x600) as (width, height); argparse reports a bad value as a usage error."""
    parts = text.lower().split("x")
    if len(parts) == 2 and all(p.strip().isdigit() for p in parts):
        w, h = int(parts[0]), int(parts[1])
        if 16 <= w <= 8192 and 16 <= h <= 8192:
            return w, h
    raise argparse.ArgumentTypeError(f"{text!r}: expected WIDTHxHEIGHT in pixels, each 16 to 8192 (e.g. 800x600)")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (exposed for documentation tools and tests)."""
    parser = argparse.ArgumentParser(
        prog="phasefield",
        description="Diffuse-interface simulator of capillary liquid bridges between spheres.",
    )
    parser.add_argument("--version", action="version", version=f"phasefield {phasefield_version()}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")
    commands.required = True

    run = commands.add_parser(
        "run",
        help="relax a scene and measure forces, pressure and volume",
        description=(
            f"Relax the liquid of a scene to equilibrium; write DIR/{RESULT_NAME} and DIR/{SNAPSHOT_NAME}. "
            "CONFIG may be left out with --restart, whose snapshot then supplies the scene."
        ),
    )
    run.add_argument("config", nargs="?", metavar="CONFIG", help="scene file (YAML)")
    run.add_argument("--out", "-o", required=True, metavar="DIR", help="output directory (created if needed)")
    run.add_argument("--restart", metavar="SNAPSHOT", help="continue from this snapshot")
    run.add_argument(
        "--overwrite", action="store_true", help=f"replace {RESULT_NAME} and {SNAPSHOT_NAME} already in DIR"
    )
    run.add_argument("--quiet", "-q", action="store_true", help="no progress output and no summary (warnings still)")
    run.add_argument("--strict", action="store_true", help="exit 1 on any warning, not only when not converged")
    run.add_argument(
        "--checkpoint-every",
        type=_seconds,
        default=None,
        metavar="SECONDS",
        help="write DIR/snapshot.h5 at a convergence check this long after the last one (3-D runs; default 10, 0: "
        "every check); the final state is always written",
    )
    run.add_argument(
        "--render",
        action="store_true",
        help=f"also write DIR/{RENDER_NAME}, a picture of the spheres, the liquid and the contact lines",
    )
    run.set_defaults(handler=cmd_run)

    render = commands.add_parser(
        "render",
        help="draw a snapshot (spheres, liquid surface, contact lines) into a PNG",
        description=(
            "Draw the spheres, the liquid-gas surface and the contact lines of a snapshot off-screen "
            "into a PNG (no display needed)."
        ),
    )
    render.add_argument("snapshot", metavar="SNAPSHOT", help="snapshot file written by phasefield run (HDF5)")
    render.add_argument("--out", "-o", metavar="PNG", help="picture to write (default: beside SNAPSHOT, <stem>.png)")
    render.add_argument("--overwrite", action="store_true", help="replace the PNG if it exists")
    render.add_argument(
        "--size",
        type=_picture_size,
        default=DEFAULT_PICTURE_SIZE,
        metavar="WxH",
        help=f"picture size in pixels (default {DEFAULT_PICTURE_SIZE[0]}x{DEFAULT_PICTURE_SIZE[1]})",
    )
    render.set_defaults(handler=cmd_render)

    export = commands.add_parser(
        "export",
        help="write a snapshot as VTK files for ParaView (field .vti, liquid surface .vtp, spheres .vtp)",
        description=(
            "Write the field of a snapshot, unfolded across its mirror planes, as DIR/field.vti (point data "
            "phi, fluid_fraction, liquid_fraction at the cell centres), the liquid-gas surface as "
            "DIR/surface.vtp and the spheres as DIR/spheres.vtp."
        ),
    )
    export.add_argument("snapshot", metavar="SNAPSHOT", help="snapshot file written by phasefield run (HDF5)")
    export.add_argument("--out", "-o", required=True, metavar="DIR", help="output directory (created if needed)")
    export.add_argument("--overwrite", action="store_true", help="replace files already in DIR")
    export.set_defaults(handler=cmd_export)

    study = commands.add_parser(
        "study",
        help="run a parameter study (a scene over the product of varied keys) on dask.distributed",
        description=(
            "Run every point of a study (a scene and the lists of values of some of its keys) in "
            "DIR/points/<id>/ on a dask.distributed cluster, and write DIR/study.csv (one row per state), "
            "DIR/ruptures.csv (one row per sweep) and DIR/failures.csv. Running it again on the same DIR "
            "skips the finished points."
        ),
    )
    study.add_argument("study", metavar="STUDY", help="study file (YAML): scene and vary")
    study.add_argument("--out", "-o", required=True, metavar="DIR", help="output directory (created if needed)")
    study.add_argument(
        "--scheduler", metavar="ADDRESS", help="an existing dask scheduler (default: a local cluster of this machine)"
    )
    study.add_argument(
        "--workers",
        type=_positive_int,
        metavar="N",
        help="worker processes of the local cluster (default: one per core)",
    )
    study.add_argument("--snapshots", action="store_true", help="keep each point's HDF5 snapshot")
    study.add_argument("--quiet", "-q", action="store_true", help="no progress output and no summary (warnings still)")
    study.set_defaults(handler=cmd_study)
    return parser


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {value}")
    return value


def cmd_study(args: argparse.Namespace) -> int:
    """``phasefield study``: check every point, run the unfinished ones, write the tables, summarise."""
    # imported on use: the study module is only needed by this command
    study_mod = importlib.import_module("phasefield.study")
    study = study_mod.load_study(args.study)
    summary = study_mod.run_study(
        study,
        args.out,
        scheduler=args.scheduler,
        workers=args.workers,
        snapshots=args.snapshots,
        progress=not args.quiet,
    )
    if not args.quiet:
        print(
            f"phasefield {phasefield_version()}: study of {summary.points} points "
            f"({', '.join(study.keys)})\n"
            f"points:            {summary.finished} run now, {summary.skipped} finished before, "
            f"{len(summary.failed)} failed, {summary.not_converged} not converged\n"
            f"wall time:         {format_duration(summary.wall_time_s)}\n"
            f"tables:            {', '.join(summary.tables.values())}"
        )
    return EXIT_FAILED if summary.failed or summary.not_converged else EXIT_OK


# --------------------------------------------------------------------------
# run
# --------------------------------------------------------------------------


def _scene_for_run(config: str | None, snapshot: Snapshot | None) -> Scene:
    """The scene: from CONFIG when given, else from the restart snapshot's stored config."""
    if config is not None:
        return load_scene(config)
    if snapshot is None:
        raise PhasefieldError("run: give a CONFIG file, or --restart SNAPSHOT to continue a run")
    try:
        return load_scene(snapshot.config)
    except ConfigError as exc:
        raise SnapshotError(f"{snapshot.path}: the config stored in the snapshot is invalid: {exc}") from None


def _prepare_output_dir(out: Path, *, overwrite: bool) -> Path:
    """Create ``out`` if needed; refuse one that already holds results unless ``overwrite``.

    Done before the simulation starts, so a long run is never lost at the end
    to an output problem.
    """
    if out.exists() and not out.is_dir():
        raise PhasefieldError(f"--out {out}: exists and is not a directory")
    existing = [name for name in OUTPUT_NAMES if (out / name).exists()]
    if existing and not overwrite:
        raise OutputExistsError(
            f"{out} already holds {' and '.join(existing)}; pass --overwrite to replace, or choose another --out"
        )
    try:
        out.mkdir(parents=True, exist_ok=True)
        # A stale result.json next to the new run's snapshot would describe another run.
        # (The old snapshot stays until the simulator replaces it atomically: it may be the restart.)
        for name in (RESULT_NAME, SWEEP_JSON, SWEEP_CSV, SWEEP_PLOT):
            (out / name).unlink(missing_ok=True)
    except OSError as exc:
        raise PhasefieldError(f"--out {out}: cannot prepare the directory ({exc.strerror or exc})") from None
    return out


def _simulator() -> Callable[..., Any]:
    """:func:`phasefield.api.simulate`, looked up at call time.

    Importing lazily keeps ``--version`` and config errors fast (the simulator
    pulls in numba) and lets tests substitute the module.
    """
    return importlib.import_module("phasefield.api").simulate


def _seconds(text: str) -> float:
    """A number of seconds >= 0 (argparse type: a bad value exits 2 naming the option)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of seconds, got {text!r}") from None
    if not (value >= 0.0 and value < float("inf")):
        raise argparse.ArgumentTypeError(f"expected a number of seconds >= 0, got {text!r}")
    return value


def cmd_run(args: argparse.Namespace) -> int:
    """``phasefield run``: load, check the output dir, simulate, write result.json, summarise."""
    snapshot = read_snapshot(args.restart) if args.restart else None
    scene = _scene_for_run(args.config, snapshot)
    out = _prepare_output_dir(Path(args.out), overwrite=args.overwrite)
    render_path = out / RENDER_NAME if getattr(args, "render", False) else None
    if render_path is not None and render_path.exists() and not args.overwrite:
        raise OutputExistsError(
            f"{render_path} already exists; pass --overwrite to replace it, or choose another --out"
        )

    if scene.sweep is not None:
        if snapshot is not None:
            raise PhasefieldError(
                "run: --restart continues a single relaxation, not a sweep; rerun the sweep from its CONFIG"
            )
        return _run_sweep(scene, out, args, render_path)

    simulate = _simulator()
    started = time.perf_counter()
    result = simulate(
        scene,
        restart=snapshot,
        snapshot_path=out / SNAPSHOT_NAME,
        progress=not args.quiet,
        checkpoint_every=getattr(args, "checkpoint_every", None),
    )
    elapsed = time.perf_counter() - started

    data = dict(result.to_dict())
    data.setdefault("wall_time_s", elapsed)
    # Make result.json self-describing: what was run, with which version.
    data.setdefault("phasefield_version", phasefield_version())
    data.setdefault("config", scene_to_config(scene))
    if args.restart:
        data.setdefault("restart", str(args.restart))
    result_path = out / RESULT_NAME
    try:
        write_json_atomic(result_path, data)
    except OSError as exc:
        raise PhasefieldError(f"cannot write {result_path}: {exc.strerror or exc}") from None

    warnings = _log_warnings(data.get("warnings"))
    status = exit_status(bool(data.get("converged")), data.get("accuracy"), warnings, strict=args.strict)
    if render_path is not None:
        status = max(
            status, _render_after_run(lambda: _render_result(result, out / SNAPSHOT_NAME, render_path), render_path)
        )
    if not args.quiet:
        print(format_summary(data, scene, out))
    return status


def _log_warnings(warnings) -> list[str]:
    """Log each distinct warning once (logger ``phasefield``, level WARNING); returns them."""
    unique = list(dict.fromkeys(warnings or []))
    for warning in unique:
        log.warning(warning)
    return unique


def exit_status(converged: bool, accuracy: dict | None, warnings: Sequence[str], *, strict: bool) -> int:
    """The exit code of a finished run or sweep: :data:`EXIT_FAILED` when it did not converge, when its
    accuracy target is not confirmed, or (``strict``) when it warned; else :data:`EXIT_OK`."""
    if not converged:
        return EXIT_FAILED
    if isinstance(accuracy, dict) and accuracy.get("target_confirmed") is False:
        return EXIT_FAILED
    if strict and warnings:
        return EXIT_FAILED
    return EXIT_OK


def _render_after_run(render: Callable[[], Any], render_path: Path) -> int:
    """Draw the picture of a finished run; a failure is reported in one line but loses no results."""
    try:
        render()
    except PhasefieldError as exc:
        print(
            f"phasefield: error: cannot render {render_path} (the results are written): {_one_line(exc)}",
            file=sys.stderr,
        )
        return EXIT_USER_ERROR
    return EXIT_OK


def _run_sweep(scene: Scene, out: Path, args: argparse.Namespace, render_path: Path | None) -> int:
    """A scene with a ``sweep:`` section: sweep.json and sweep.csv rewritten (atomically) after every
    relaxed state, so an interrupted sweep keeps the steps it finished; then the force-distance plot."""
    sweep = importlib.import_module("phasefield.studies.sweep")
    header = {"phasefield_version": phasefield_version(), "config": scene_to_config(scene)}
    done: list[dict] = []

    def save(partial: dict, final=None) -> None:
        """sweep.json and sweep.csv of the steps done so far, or of the ``final`` result."""
        table = (
            final
            if final is not None
            else sweep.SweepResult(
                steps=sorted(done, key=lambda r: (r["displacement"], r["step"])),
                events=[],
                rupture_displacement=None,
                rupture_uncertainty=None,
                rupture_gaps=None,
                settings={},
                wall_time_s=0.0,
            )
        )
        try:
            write_json_atomic(out / SWEEP_JSON, {**partial, **header})
            with atomic_target(out / SWEEP_CSV) as tmp:
                tmp.write_text(sweep.sweep_csv(table), encoding="utf-8")
        except OSError as exc:
            raise PhasefieldError(f"cannot write to {out}: {exc.strerror or exc}") from None

    bar = _progress_bar(scene, quiet=args.quiet)

    def on_step(record: dict) -> None:
        done.append(record)
        save({"complete": False, "steps": sorted(done, key=lambda r: (r["displacement"], r["step"]))})
        if bar is not None:
            bar.update(record)

    try:
        result = importlib.import_module("phasefield.api").sweep(
            scene, progress=not args.quiet and bar is None, on_step=on_step, snapshot_path=out / SNAPSHOT_NAME
        )
    finally:
        if bar is not None:
            bar.close()
    save({"complete": True, **result.to_dict()}, final=result)
    sweep.plot_force_distance(result, out / SWEEP_PLOT)
    warnings = _log_warnings(result.warnings)
    converged = all(s.get("converged", True) for s in result.steps)
    status = exit_status(converged, result.accuracy, warnings, strict=args.strict)
    if render_path is not None and result.last_state is not None:
        st = result.last_state
        status = max(
            status,
            _render_after_run(
                lambda: _renderer().render_scene(st.scene, st.grid, st.phi, st.mirrors, render_path, overwrite=True),
                render_path,
            ),
        )
    if render_path is not None and result.last_state is None:
        # sweep.exact_rings: the last state is the exact rings', which has no field on a grid
        log.warning(
            f"--render: the sweep's last state is solved exactly (sweep.exact_rings), not on a grid: {render_path} not drawn"
        )
    if not args.quiet:
        print(format_sweep_summary(result.to_dict(), out))
    return status


class _SweepBar:
    """A tqdm bar over a sweep's displacement (0 to ``sweep.max_displacement``), with the state just
    relaxed as its postfix; for a terminal only (plain log lines otherwise)."""

    def __init__(self, scene: Scene):
        # imported on use: tqdm only when stderr is a terminal
        from tqdm import tqdm

        self.total = float(scene.sweep.max_displacement)
        self.bar = tqdm(
            total=self.total,
            unit="",
            desc="sweep",
            file=sys.stderr,
            dynamic_ncols=True,
            bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.4g}/{total:.4g} [{elapsed}<{remaining}] {postfix}",
        )

    def update(self, record: dict) -> None:
        x = min(float(record.get("displacement", 0.0)), self.total)
        if x > self.bar.n:
            self.bar.update(x - self.bar.n)
        dp = record.get("laplace_pressure")
        dp = f"{dp:.4g}" if isinstance(dp, (int, float)) else "n/a"
        self.bar.set_postfix_str(
            f"{record.get('kind', '')} {record.get('step')}: dp={dp}, {len(record.get('bodies') or [])} bodies"
        )

    def close(self) -> None:
        self.bar.close()


def _progress_bar(scene: Scene, *, quiet: bool) -> _SweepBar | None:
    """A progress bar for a sweep when stderr is a terminal and the run is not quiet, else None."""
    if quiet or not sys.stderr.isatty():
        return None
    return _SweepBar(scene)


def _rupture_how(rupture: dict, checked: str) -> str:
    """How a rupture estimated from two sweeps was obtained, for the summary."""
    if rupture.get("extrapolated"):
        return "extrapolated to zero interface width (the fold governs)"
    return f"as found ({rupture.get('governed_by') or 'no fold'} governs), {checked}"


def format_sweep_summary(data: dict[str, Any], out: Path | None = None) -> str:
    """Human summary of a sweep: states relaxed, events, rupture displacement and gaps."""
    steps = data.get("steps") or []
    lines = [f"sweep:             {len(steps)} relaxed states in {data.get('wall_time_s', 0.0):.1f} s"]
    for e in data.get("events") or []:
        lines.append(
            f"  {e['type']:<12s} {e['what']:<14s} spheres {e['spheres']}"
            + (f" walls {e['walls']}" if e.get("walls") else "")
            + " at displacement "
            f"{e['displacement']:.6g} (step {e['step']})"
        )
    rup = data.get("rupture_displacement")
    if rup is None:
        lines.append("rupture:           none within the sweep")
    else:
        gaps = ", ".join(f"{k}: {v:.6g}" for k, v in (data.get("rupture_gaps") or {}).items())
        lines.append(
            f"rupture:           displacement {rup:.6g} +- {data.get('rupture_uncertainty'):.2g}  (gaps {gaps})"
        )
    ex = data.get("rupture_extrapolation")
    if isinstance(ex, dict) and isinstance(ex.get("rupture_gap"), (int, float)):
        est = ex.get("error_estimate")
        how = _rupture_how(ex, f"checked at {ex['ratio']:.3g} times the spacing")
        lines.append(
            f"rupture gap {ex['pair']}:   {ex['rupture_gap']:.6g}"
            + (f" +- {est:.2g}" if isinstance(est, (int, float)) else "")
            + f"  ({how})"
        )
    acc = data.get("accuracy")
    if isinstance(acc, dict) and acc.get("companion") is None:
        lines.append(
            f"accuracy:          {acc.get('preset')} ({_num(acc.get('cells_per_meniscus'))} cells per "
            f"meniscus); error estimates {acc.get('estimates')}"
        )
    elif isinstance(acc, dict):
        w = acc.get("worst_force_estimate")
        worst = (
            f", the largest force estimate {100 * w['force_relative']:.2g}% (displacement {w['displacement']:.6g})"
            if isinstance(w, dict)
            else ""
        )
        lines.append(
            f"accuracy:          {acc.get('preset')} ({_num(acc.get('cells_per_meniscus'))} cells per meniscus, "
            f"checked against a sweep at {_num(acc.get('companion_cells_per_meniscus'))}): "
            f"{acc.get('states_estimated', 0)} states with an error estimate{worst}"
        )
        rup = acc.get("rupture")
        if isinstance(rup, dict) and isinstance(rup.get("displacement"), (int, float)):
            how = _rupture_how(rup, "checked against the companion")
            gaps = ", ".join(f"{k}: {v:.6g}" for k, v in (rup.get("gaps") or {}).items())
            lines.append(
                f"  rupture:         displacement {rup['displacement']:.6g} +- {rup['error_estimate']:.2g}  "
                f"(gaps {gaps}; {how})"
            )
    if out is not None:
        written = [
            str(out / n) for n in (SWEEP_JSON, SWEEP_CSV, SWEEP_PLOT, SNAPSHOT_NAME, RENDER_NAME) if (out / n).exists()
        ]
        lines.append(f"output:            {', '.join(written)}")
    return "\n".join(lines)


def _renderer():
    """``phasefield.render``, imported on use (it pulls in VTK)."""
    return importlib.import_module("phasefield.render")


def _render_result(result: Any, snapshot_path: Path, png: Path) -> Path:
    """Picture of a finished run: from its in-memory state when it has one, else from its snapshot."""
    render = _renderer()
    state = getattr(result, "state", None)
    if state is not None:
        return render.render_scene(state.scene, state.grid, state.phi, state.mirrors, png, overwrite=True)
    return render.render_snapshot(snapshot_path, png, overwrite=True)


# --------------------------------------------------------------------------
# render
# --------------------------------------------------------------------------


def cmd_render(args: argparse.Namespace) -> int:
    """``phasefield render``: read the snapshot, draw it, write the PNG atomically."""
    snapshot_path = Path(args.snapshot)
    png = Path(args.out) if args.out else snapshot_path.with_suffix(".png")
    snapshot = read_snapshot(snapshot_path)  # a bad snapshot is reported before anything else
    if png.exists() and not args.overwrite:
        raise OutputExistsError(f"{png} already exists; pass --overwrite to replace it, or choose another --out")
    written = _renderer().render_snapshot(
        snapshot, png, overwrite=args.overwrite, window_size=getattr(args, "size", DEFAULT_PICTURE_SIZE)
    )
    print(written)
    return EXIT_OK


def cmd_export(args: argparse.Namespace) -> int:
    """``phasefield export``: the snapshot as VTK files (:mod:`phasefield.io.export`); prints their paths."""
    export = importlib.import_module("phasefield.io.export")
    written = export.export_snapshot(args.snapshot, args.out, overwrite=args.overwrite)
    for path in written.values():
        print(path)
    return EXIT_OK


# --------------------------------------------------------------------------
# Summary
# --------------------------------------------------------------------------


def _num(value: Any) -> str:
    """A number for humans; lists element-wise; missing values as n/a."""
    if value is None:
        return "n/a"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_num(v) for v in value) + "]"
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return str(value)
    return f"{value:.6g}"


def format_duration(seconds: Any) -> str:
    """``12.3 s`` or ``1 h 02 min 05 s``."""
    if not isinstance(seconds, (int, float)) or not math.isfinite(seconds):
        return "n/a"
    if seconds < 60:
        return f"{seconds:.3g} s"
    minutes, secs = divmod(int(round(seconds)), 60)
    hours, minutes = divmod(minutes, 60)
    return f"{hours} h {minutes:02d} min {secs:02d} s" if hours else f"{minutes} min {secs:02d} s"


def _force_table(spheres: list[dict[str, Any]], what: str = "sphere") -> list[str]:
    """One line per sphere (or wall): force components and magnitude."""
    lines = [f"  {what:>6} {'Fx':>12} {'Fy':>12} {'Fz':>12} {'|F|':>12}"]
    for index, sphere in enumerate(spheres):
        force = sphere.get("force") or []
        if len(force) == 3 and all(isinstance(c, (int, float)) for c in force):
            magnitude = math.sqrt(sum(c * c for c in force))
            cells = [f"{c:12.5g}" for c in force] + [f"{magnitude:12.5g}"]
        else:
            cells = [f"{'n/a':>12}"] * 4
        lines.append(f"  {index:>6} " + " ".join(cells))
    return lines


def _walls_phrase(scene) -> str:
    """', 1 wall' (or none) for the summary's first line."""
    k = len(getattr(scene, "walls", ()))
    return f", {k} wall{'s' if k != 1 else ''}" if k else ""


def _grid_line(settings: Any) -> str:
    """The grid a run used, for the summary: (r, z) or 3-D, its active cells and spacing, the part of a
    3-D box that mirrors leave, and what chose the (r, z) grid."""
    if not isinstance(settings, dict):
        return "-"
    cells = settings.get("active_cells")
    size = f"{cells:,} active cells" if isinstance(cells, int) else "-"
    spacing = f"spacing {_num(settings.get('spacing'))}"
    if settings.get("geometry") == "axisymmetric":
        choice = (settings.get("axisymmetric") or {}).get("requested")
        why = " (chosen by grid.axisymmetric: auto)" if choice == "auto" else ""
        return f"(r, z) of the coaxial scene, {size}, {spacing}{why}"
    factor = (settings.get("symmetry") or {}).get("factor")
    part = f", 1/{factor} of the box by mirror symmetry" if isinstance(factor, int) and factor > 1 else ""
    return f"3-D, {size}, {spacing}{part}"


def format_summary(data: dict[str, Any], scene: Scene, out: Path | None = None) -> str:
    """Human summary of a result dict (as in result.json).

    Robust to missing keys: by the time it runs the results are on disk, and a
    summary glitch must not turn a finished run into a traceback.
    """
    n = len(scene.spheres)
    if scene.volume is not None:
        mode = f"fixed volume V = {_num(scene.volume)}"
    else:
        mode = f"fixed pressure dp = {_num(scene.pressure)}"
    iterations = _num(data.get("iterations"))
    status = (
        f"converged after {iterations} iterations"
        if data.get("converged")
        else f"NOT converged after {iterations} iterations"
    )
    lines = [
        f"phasefield {phasefield_version()}: {n} sphere{'s' if n != 1 else ''}{_walls_phrase(scene)}, {mode}, "
        f"method {scene.solver.method}",
        f"status:            {status}",
        f"wall time:         {format_duration(data.get('wall_time_s'))}",
        f"grid:              {_grid_line(data.get('settings'))}",
        f"liquid volume:     {_num(data.get('volume'))}",
        f"Laplace pressure:  {_num(data.get('laplace_pressure'))}   (p_liquid - p_gas)",
        f"energy:            {_num(data.get('energy'))}",
    ]
    gravity = (data.get("settings") or {}).get("gravity")
    if gravity:
        ref = ", ".join(_num(c) for c in gravity["reference_point"])
        lines[5] += f" at the reference point ({ref})"
        lines[6] += " (with the hydrostatic energy)"
        lines.insert(5, f"gravity:           Bond number {_num(gravity['bond_number'])}")
    clusters = data.get("clusters") or []
    if len(clusters) > 1:
        lines.append(f"liquid clusters:   {len(clusters)}")
        for k, cluster in enumerate(clusters):
            on_walls = f", walls {cluster['walls']}" if cluster.get("walls") else ""
            lines.append(
                f"  cluster {k}: volume {_num(cluster.get('volume'))}, spheres {cluster.get('spheres', [])}{on_walls}"
            )
    spheres = data.get("spheres") or []
    if spheres:
        lines.append("forces on the spheres:")
        lines.extend(_force_table(spheres))
    walls = data.get("walls") or []
    if walls:
        lines.append("forces on the walls:")
        lines.extend(_force_table(walls, "wall"))
    stab = data.get("stability")
    if isinstance(stab, dict) and stab.get("skipped"):
        lines.append(f"stability:         not tested ({stab['skipped']})")
    elif isinstance(stab, dict) and isinstance(stab.get("lowest_eigenvalue"), (int, float)):
        what = "a minimum" if stab.get("stable") else "a SADDLE: unstable"
        lines.append(
            f"stability:         {what} (lowest eigenvalue of the constrained Hessian {stab['lowest_eigenvalue']:.3g})"
        )
    acc = data.get("accuracy")
    if isinstance(acc, dict) and isinstance(acc.get("error_estimate"), dict):
        est = acc["error_estimate"]
        how = "extrapolated with" if acc.get("extrapolated") else "checked against"
        worst = max(est.get("force_relative") or [0.0])
        lines.append(
            f"accuracy:          {acc.get('preset')} ({_num(acc.get('cells_per_meniscus'))} cells per meniscus, "
            f"{how} a solve at {_num(acc.get('companion_cells_per_meniscus'))})"
        )
        bias = acc.get("lattice_bias") if isinstance(acc.get("lattice_bias"), dict) else {}
        with_bias = ", each with the 3-D lattice bias" if any(bias.values()) else ""
        lines.append(
            f"  error estimate:  force {100 * worst:.2g}% (largest sphere), Laplace pressure "
            f"+-{_num(est.get('laplace_pressure'))}{with_bias}"
        )
    if out is not None:
        written = [str(out / name) for name in (RESULT_NAME, SNAPSHOT_NAME, RENDER_NAME) if (out / name).exists()]
        lines.append(f"output:            {', '.join(written) if written else 'none'}")
    return "\n".join(lines)


# --------------------------------------------------------------------------
# Entry point
# --------------------------------------------------------------------------


def _one_line(exc: BaseException) -> str:
    """An error message on one line."""
    return " ".join(str(exc).split()) or type(exc).__name__


class _Formatter(logging.Formatter):
    """``phasefield: warning: ...`` for warnings, an indented line for progress."""

    def format(self, record: logging.LogRecord) -> str:
        if record.levelno >= logging.WARNING:
            return f"phasefield: {record.levelname.lower()}: {record.getMessage()}"
        return f"  {record.getMessage()}"


def _log_handler(*, quiet: bool) -> logging.Handler:
    """Send the ``phasefield`` logger to stderr for this command (progress at INFO unless ``quiet``)."""
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(_Formatter())
    log.addHandler(handler)
    log.setLevel(logging.WARNING if quiet else logging.INFO)
    log.propagate = False
    return handler


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line with ``argv`` (default ``sys.argv[1:]``); returns the exit code."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version and usage errors; return instead of exiting
        if exc.code is None:
            return EXIT_OK
        return exc.code if isinstance(exc.code, int) else EXIT_USER_ERROR
    interrupts.clear()

    def terminate(signum, frame):
        # SIGTERM (a batch scheduler, kill) unwinds like Ctrl-C: the simulator saves its last state.  The
        # signal is recorded too: an exception raised here is lost if it lands in a weakref callback, and
        # the next convergence check raises it again (phasefield.interrupts)
        interrupts.record(signum)
        raise KeyboardInterrupt

    default_unraisable = sys.unraisablehook

    def unraisable(info):
        # the interrupt a weakref callback swallowed: recorded, raised again at the next check, not a crash
        if isinstance(info.exc_value, KeyboardInterrupt) and interrupts.received():
            return
        default_unraisable(info)

    sys.unraisablehook = unraisable
    previous = {}
    for sig in (signal.SIGTERM, signal.SIGINT):
        try:
            previous[sig] = signal.signal(sig, terminate)
        except ValueError:  # not the main thread: leave signals alone
            break
    handler = _log_handler(quiet=getattr(args, "quiet", False))
    try:
        return args.handler(args)
    except PhasefieldError as exc:
        print(f"phasefield: error: {_one_line(exc)}", file=sys.stderr)
        return EXIT_USER_ERROR
    except KeyboardInterrupt as exc:
        received = interrupts.received()
        terminated = bool(received) and received[0] == signal.SIGTERM
        name = "SIGTERM" if terminated else "SIGINT"
        message = f"phasefield: interrupted by {name}"
        sweep_json = Path(args.out) / SWEEP_JSON if getattr(args, "out", None) else None
        if sweep_json is not None and sweep_json.exists():
            message += f"; the finished sweep steps are in {sweep_json}"
        elif isinstance(exc, Interrupted) and exc.snapshot is not None:
            message += (
                f"; the last complete state (iteration {exc.iteration}) is in {exc.snapshot}; resume with: "
                f"phasefield run --restart {exc.snapshot} --out {Path(exc.snapshot).parent} --overwrite"
            )
        print(message, file=sys.stderr)
        return EXIT_TERMINATED if terminated else EXIT_INTERRUPTED
    finally:
        log.removeHandler(handler)
        for sig, before in previous.items():
            signal.signal(sig, before)
        sys.unraisablehook = default_unraisable
        interrupts.clear()


if __name__ == "__main__":  # python -m phasefield.cli (python -m phasefield: phasefield/__main__.py)
    sys.exit(main())

"""A parameter study: one scene, the cartesian product of some of its keys, every point run in a folder
of its own on dask.distributed, resumable, summed up in tidy tables.

A study file names a scene and what to vary::

    scene: trimer.yaml          # a scene file (relative to this file) or an inline scene mapping
    vary:                       # the cartesian product of these lists
      spheres.*.contact_angle: [0, 20, 40]    # spheres.* = every sphere; spheres.1.center = sphere 1's
      liquid.volume: [0.05, 0.1, 0.2, 0.3]
      liquid.initial: [funicular, rings]

Each point is the scene with those keys set (:func:`set_key`), checked like any scene before anything
runs.  Its folder ``DIR/points/<id>/`` (the id is a hash of the point's values, so it survives edits of
the study that keep the point) gets the point's ``scene.yaml`` and, when it is finished, its
``result.json`` (one state) or ``sweep.json`` and ``sweep.csv`` (a scene with a sweep), each written
atomically.  A point is finished when that file exists and its scene is the one asked for: running the
study again on the same folder skips finished points and rewrites only the tables.  A failed point is
retried once; one that fails again is listed in ``DIR/failures.csv`` and the rest go on.  The scheduler
moves the point of a worker that dies to another worker; nothing of it had been written but its scene.

Tables (:func:`write_tables`): ``study.csv``, one row per relaxed state (a sweep's every state, or the
one state of a static point), the varied keys as columns under their dotted names; ``ruptures.csv``, one
row per sweep, the first rupture, every rupture in order (``rupture<n>_displacement``, its uncertainty, its
events and the gaps there) and every event with the displacement at which it happened; where the study
varies ``liquid.initial``, ``branches.csv``, one row per state relaxed from every start, with each branch's
energy and morphology and the lower one (:func:`branch_rows`).
"""

from __future__ import annotations

import copy
import csv
import dataclasses
import hashlib
import io
import itertools
import json
import logging
import os
import sys
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

from .errors import ConfigError
from .geometry import labelled_gaps
from .io.config import load_scene, read_config_file, scene_to_config
from .io.results import atomic_target, read_json, write_json_atomic
from .io.snapshot import phasefield_version
from .scene import solid_ids, solids_label

log = logging.getLogger("phasefield")

STUDY_KEYS = ("scene", "vary")
POINTS_DIR = "points"
POINT_SCENE = "scene.yaml"
RESULT_JSON = "result.json"
SWEEP_JSON = "sweep.json"
SWEEP_CSV = "sweep.csv"
SNAPSHOT = "snapshot.h5"
STUDY_CSV = "study.csv"
RUPTURES_CSV = "ruptures.csv"
BRANCHES_CSV = "branches.csv"
#: the key whose values are the branches a study compares (the morphology each relaxation starts from)
BRANCH_KEY = "liquid.initial"
FAILURES_CSV = "failures.csv"
#: a failed point is run this many more times before it is reported
RETRIES = 1


@dataclasses.dataclass(frozen=True)
class StudyPoint:
    """One point of a study: its ``id``, the ``values`` of the varied keys (dotted name -> value) and the
    scene ``config`` with them set."""

    id: str
    values: dict
    config: dict


@dataclasses.dataclass(frozen=True)
class Study:
    """A scene config (``base``), the varied keys with their values (``vary``, in the file's order) and
    the ``points`` of their cartesian product (the last key varying fastest)."""

    base: dict
    vary: tuple
    points: tuple

    @property
    def keys(self) -> list[str]:
        return [k for k, _ in self.vary]


@dataclasses.dataclass
class StudySummary:
    """What a run of a study did: ``points`` in all, ``skipped`` (finished before), ``finished`` now,
    ``failed`` (with their errors in failures.csv), the ``tables`` written and the wall time."""

    points: int
    skipped: int
    finished: int
    failed: list
    not_converged: int
    tables: dict
    wall_time_s: float


# --------------------------------------------------------------------------
# The study file
# --------------------------------------------------------------------------


def set_key(config: dict, key: str, value: Any) -> None:
    """Set the dotted ``key`` of a scene ``config`` (in place): ``liquid.volume``, ``grid.spacing``,
    ``spheres.1.contact_angle`` (sphere 1), ``spheres.*.contact_angle`` (every sphere).  Mappings on the
    way are created where missing (``sweep.step`` in a scene without a sweep block creates one); list
    indices must exist."""
    parts = key.split(".")
    if not key or any(not p for p in parts):
        raise ConfigError("vary", f"{key!r} is not a dotted key (e.g. liquid.volume, spheres.*.contact_angle)")
    _set(config, parts, value, key)


def _set(node, parts, value, key):
    head, rest = parts[0], parts[1:]
    if isinstance(node, list):
        if head == "*":
            targets = range(len(node))
        else:
            try:
                index = int(head)
            except ValueError:
                raise ConfigError(f"vary.{key}", f"{head!r} is not a list index (a number or *)") from None
            if not -len(node) <= index < len(node):
                raise ConfigError(f"vary.{key}", f"index {index} is out of range (the list has {len(node)} items)")
            targets = [index]
        for t in targets:
            if rest:
                _set(node[t], rest, value, key)
            else:
                node[t] = copy.deepcopy(value)
        return
    if not isinstance(node, dict):
        raise ConfigError(f"vary.{key}", f"{head!r} does not name a part of the scene (reached a value)")
    if not rest:
        node[head] = copy.deepcopy(value)
        return
    if head not in node or node[head] is None:
        node[head] = {}
    _set(node[head], rest, value, key)


def point_id(values: Mapping[str, Any]) -> str:
    """The id of a point: 12 hex digits of the SHA-1 of its values as canonical JSON."""
    text = json.dumps({k: values[k] for k in sorted(values)}, sort_keys=True, default=repr)
    return hashlib.sha1(text.encode()).hexdigest()[:12]


def load_study(source: str | os.PathLike | Mapping) -> Study:
    """Read and check a study (a YAML file or a mapping, module docstring): every point's scene is checked
    as a scene is, a bad one raising :class:`~phasefield.errors.ConfigError` that names the point."""
    if isinstance(source, Mapping):
        raw, here = dict(source), Path.cwd()
        origin = "study"
    else:
        raw, here = read_config_file(source), Path(source).resolve().parent
        origin = os.fspath(source)
    if not isinstance(raw, Mapping):
        raise ConfigError(origin, "a study is a mapping with the keys scene and vary")
    unknown = sorted(set(raw) - set(STUDY_KEYS))
    if unknown:
        raise ConfigError(unknown[0], f"is not a study key (expected {', '.join(STUDY_KEYS)})")
    for k in STUDY_KEYS:
        if k not in raw:
            raise ConfigError(k, "is required")
    scene = raw["scene"]
    if isinstance(scene, (str, os.PathLike)):
        path = Path(scene) if Path(scene).is_absolute() else here / scene
        base = read_config_file(path)
    elif isinstance(scene, Mapping):
        base = copy.deepcopy(dict(scene))
    else:
        raise ConfigError("scene", "expected a scene file name or a scene mapping")
    if not isinstance(base, Mapping):
        raise ConfigError("scene", "the scene is not a mapping")
    vary = raw["vary"]
    if not isinstance(vary, Mapping) or not vary:
        raise ConfigError("vary", "expected a mapping of dotted scene keys to lists of values")
    axes = []
    for key, values in vary.items():
        if not isinstance(key, str):
            raise ConfigError("vary", f"{key!r} is not a dotted key")
        if not isinstance(values, list) or not values:
            raise ConfigError(f"vary.{key}", "expected a non-empty list of values")
        axes.append((key, tuple(values)))
    points = []
    seen = set()
    for combo in itertools.product(*(v for _, v in axes)):
        values = {k: v for (k, _), v in zip(axes, combo)}
        config = copy.deepcopy(dict(base))
        for k, v in values.items():
            set_key(config, k, v)
        pid = point_id(values)
        if pid in seen:
            raise ConfigError("vary", f"the point {values} appears twice")
        seen.add(pid)
        try:
            load_scene(config)
        except ConfigError as exc:
            raise ConfigError(f"vary (point {_describe_values(values)})", str(exc)) from None
        points.append(StudyPoint(pid, values, config))
    return Study(base=dict(base), vary=tuple(axes), points=tuple(points))


def _describe_values(values) -> str:
    return ", ".join(f"{k} = {v}" for k, v in values.items())


# --------------------------------------------------------------------------
# One point
# --------------------------------------------------------------------------


def _canonical(config) -> str:
    return yaml.safe_dump(config, sort_keys=True)


def point_finished(folder: Path, config: dict) -> bool:
    """Whether the point in ``folder`` is finished for ``config``: its result file exists, and its scene
    file holds ``config``."""
    scene_file = folder / POINT_SCENE
    if not scene_file.exists() or not ((folder / RESULT_JSON).exists() or (folder / SWEEP_JSON).exists()):
        return False
    try:
        stored = yaml.safe_load(scene_file.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError):
        return False
    if _canonical(stored) != _canonical(config):
        return False
    if (folder / SWEEP_JSON).exists():
        return bool(read_json(folder / SWEEP_JSON).get("complete"))
    return True


def run_point(config: dict, folder: str | os.PathLike, snapshot: bool = False) -> dict:
    """Run one point (the scene ``config``) in ``folder``: its scene.yaml, then its result.json, or its
    sweep.json and sweep.csv (each atomically; the result file last).  ``snapshot`` keeps the HDF5
    snapshot of its final state.  Returns {"converged", "wall_time_s", "status"}."""
    # imported here: a worker process imports the solver when it runs its first point
    from . import api
    from .studies import sweep as sweep_mod

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    for stale in (RESULT_JSON, SWEEP_JSON, SWEEP_CSV):
        (folder / stale).unlink(missing_ok=True)
    with atomic_target(folder / POINT_SCENE) as tmp:
        tmp.write_text(yaml.safe_dump(config, sort_keys=False), encoding="utf-8")
    scene = load_scene(config)
    snapshot_path = folder / SNAPSHOT if snapshot else None
    header = {"phasefield_version": phasefield_version(), "config": scene_to_config(scene)}
    started = time.perf_counter()
    if scene.sweep is not None:
        result = api.sweep(scene, snapshot_path=snapshot_path)
        with atomic_target(folder / SWEEP_CSV) as tmp:
            tmp.write_text(sweep_mod.sweep_csv(result), encoding="utf-8")
        data = {"complete": True, **result.to_dict(), **header}
        write_json_atomic(folder / SWEEP_JSON, data)
        converged = all(s.get("converged", True) for s in result.steps)
    else:
        result = api.simulate(scene, snapshot_path=snapshot_path)
        data = {**result.to_dict(), **header}
        data.setdefault("wall_time_s", time.perf_counter() - started)
        write_json_atomic(folder / RESULT_JSON, data)
        converged = bool(result.converged)
    return {"converged": converged, "status": data.get("status"), "wall_time_s": time.perf_counter() - started}


# --------------------------------------------------------------------------
# The study on dask.distributed
# --------------------------------------------------------------------------


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def local_cluster(workers: int | None = None):
    """A dask ``LocalCluster`` sized to this machine: ``workers`` processes (default: one per core), each
    with one dask thread and cores // workers numba threads, so that they never oversubscribe the cores."""
    # imported on use: dask.distributed takes a second to import; only a study needs it
    from distributed import LocalCluster

    cores = _cores()
    workers = max(1, min(int(workers or cores), cores))
    return LocalCluster(
        n_workers=workers,
        threads_per_worker=1,
        processes=True,
        dashboard_address=":0",  # any free port: two studies on one machine do not collide
        env={"NUMBA_NUM_THREADS": str(max(1, cores // workers))},
    )


def run_study(
    study: Study,
    out: str | os.PathLike,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    snapshots: bool = False,
    progress: bool = True,
) -> StudySummary:
    """Run every unfinished point of ``study`` in ``out/points/<id>/`` on dask.distributed (a
    :func:`local_cluster`, or the cluster at ``scheduler``), then write the tables (:func:`write_tables`).
    The points are retried :data:`RETRIES` time(s); a point that still fails is reported in failures.csv
    and in the summary.  With ``progress`` a bar over the points (tqdm) on a terminal, a log line per point
    otherwise."""
    started = time.perf_counter()
    out = Path(out)
    (out / POINTS_DIR).mkdir(parents=True, exist_ok=True)
    todo = [p for p in study.points if not point_finished(out / POINTS_DIR / p.id, p.config)]
    skipped = len(study.points) - len(todo)
    failed: list[tuple[StudyPoint, str]] = []
    finished = 0
    if todo:
        finished, failed = _run_points(todo, out, scheduler, workers, snapshots, progress, skipped, len(study.points))
    tables = write_tables(study, out, failed)
    not_converged = sum(1 for _, kind, data in _point_records(study, out) if not _converged(kind, data))
    return StudySummary(
        points=len(study.points),
        skipped=skipped,
        finished=finished,
        failed=[(p.id, err) for p, err in failed],
        not_converged=not_converged,
        tables=tables,
        wall_time_s=time.perf_counter() - started,
    )


def _run_points(todo, out, scheduler, workers, snapshots, progress, skipped, total):
    # imported on use: dask.distributed takes a second to import; only a study needs it
    from distributed import Client, as_completed

    cluster = None if scheduler else local_cluster(workers)
    client = Client(scheduler) if scheduler else Client(cluster)
    bar = None
    if progress and sys.stderr.isatty():
        # imported on use: tqdm only when stderr is a terminal
        from tqdm import tqdm

        bar = tqdm(total=total, initial=skipped, unit="point", desc="study", file=sys.stderr, dynamic_ncols=True)
    failed, finished = [], 0
    try:
        futures = {
            client.submit(
                run_point,
                p.config,
                str(out / POINTS_DIR / p.id),
                snapshots,
                key=f"phasefield-point-{p.id}",
                pure=False,
                retries=RETRIES,
            ): p
            for p in todo
        }
        for future in as_completed(futures):
            p = futures[future]
            if future.status == "error":
                err = future.exception()
                failed.append((p, _one_line(err)))
                log.warning("point %s (%s) failed: %s", p.id, _describe_values(p.values), _one_line(err))
            else:
                finished += 1
                if bar is None and progress:
                    log.info(
                        "point %s (%s) done in %.1f s", p.id, _describe_values(p.values), future.result()["wall_time_s"]
                    )
            if bar is not None:
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
        client.close()
        if cluster is not None:
            cluster.close()
    return finished, failed


def _converged(kind, data) -> bool:
    if kind == "sweep":
        return all(bool(s.get("converged", True)) for s in data.get("steps", []))
    return bool(data.get("converged"))


def _one_line(exc) -> str:
    text = f"{type(exc).__name__}: {exc}"
    return " ".join(text.split())


# --------------------------------------------------------------------------
# Tables
# --------------------------------------------------------------------------


def _point_records(study: Study, out: Path):
    """(point, kind, data) of every finished point: kind "sweep" (sweep.json) or "state" (result.json)."""
    for p in study.points:
        folder = out / POINTS_DIR / p.id
        if not point_finished(folder, p.config):
            continue
        if (folder / SWEEP_JSON).exists():
            yield p, "sweep", read_json(folder / SWEEP_JSON)
        else:
            yield p, "state", read_json(folder / RESULT_JSON)


def _cell(value) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, tuple, dict)):
        return json.dumps(value)
    return str(value)


def _morphology(bodies) -> str:
    """The bodies of a state as one label each, sorted: the same bodies give the same text, whatever order the
    state lists them in (the grid lists them by volume, which round-off can reorder)."""
    return " ".join(sorted(f"{b.get('morphology', '')}[{solids_label(solid_ids(b))}]" for b in bodies))


def _state_rows(p: StudyPoint, kind: str, data: dict) -> list[dict]:
    rows = []
    if kind == "sweep":
        for r in sorted(data.get("steps", []), key=lambda r: (r["displacement"], r["step"])):
            row = {"point": p.id, **p.values, "kind": r["kind"], "displacement": r["displacement"]}
            row.update({f"gap_{k}": v for k, v in r["gaps"].items()})
            row.update({f"F{s}_{c}": f[a] for s, f in enumerate(r["forces"]) for a, c in enumerate("xyz")})
            row.update({f"W{k}_{c}": f[a] for k, f in enumerate(r.get("wall_forces", ())) for a, c in enumerate("xyz")})
            row.update(
                laplace_pressure=r["laplace_pressure"],
                volume=r["volume"],
                energy=r["energy"],
                morphology=_morphology(r["bodies"]),
                events=" ".join(f"{e.get('what', e['type'])}[{solids_label(solid_ids(e))}]" for e in r["events"]),
                converged=int(bool(r["converged"])),
                model=r.get("model", "grid"),
            )
            rows.append(row)
        return rows
    row = {"point": p.id, **p.values, "kind": "state", "displacement": 0.0}
    scene = load_scene(p.config)
    # the columns of a sweep's states (studies.sweep.surface_gaps): gap_<i>-<j>, gap_<i>-w<k>
    row.update({f"gap_{k}": v for k, v in labelled_gaps(scene).items()})
    row.update({f"F{s}_{c}": sph["force"][a] for s, sph in enumerate(data["spheres"]) for a, c in enumerate("xyz")})
    row.update({f"W{k}_{c}": w["force"][a] for k, w in enumerate(data.get("walls", ())) for a, c in enumerate("xyz")})
    row.update(
        laplace_pressure=data["laplace_pressure"],
        volume=data["volume"],
        energy=data["energy"],
        morphology=_morphology(data.get("clusters", [])),
        events="",
        converged=int(bool(data["converged"])),
        model="grid",
    )
    return [row]


def _rupture_row(p: StudyPoint, data: dict) -> dict:
    row = {"point": p.id, **p.values}
    row["rupture_displacement"] = data.get("rupture_displacement")
    row["rupture_uncertainty"] = data.get("rupture_uncertainty")
    row["rupture_by"] = data.get("rupture_by")
    for k, v in (data.get("rupture_gaps") or {}).items():
        row[f"rupture_gap_{k}"] = v
    # every rupture in order (the first is the one above), each with its gaps
    for n, rup in enumerate(data.get("ruptures") or [], start=1):
        row[f"rupture{n}_displacement"] = rup["displacement"]
        row[f"rupture{n}_uncertainty"] = rup["uncertainty"]
        row[f"rupture{n}_events"] = "; ".join(
            f"{e.get('what', e.get('type'))} {solids_label(solid_ids(e)).replace(',', '-')}" for e in rup["events"]
        )
        for k, v in rup["gaps"].items():
            row[f"rupture{n}_gap_{k}"] = v
    row["events"] = "; ".join(
        f"{e.get('what', e.get('type'))}[{solids_label(solid_ids(e))}] at {e.get('displacement')!r}"
        for e in data.get("events", [])
    )
    return row


def _csv(rows: list[dict], first: list[str]) -> str:
    columns = list(first)
    for row in rows:
        columns.extend(k for k in row if k not in columns)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for row in rows:
        w.writerow([_cell(row.get(k)) for k in columns])
    return buf.getvalue()


def branch_rows(study: Study, states: list[dict]) -> list[dict]:
    r"""The branches of a study that varies ``liquid.initial``: one row per state (a static point, or a sweep's
    start or step) relaxed from every start at the same other values and displacement, with each branch's
    energy, morphology and point, the branch of the lowest energy (``lower``) and the energy difference
    :math:`E_{funicular} - E_{rings}` where both were run (``energy_difference``, negative where the funicular
    body is the lower), both only where the branches' states come from one model (``models``: the grid, or
    the exact rings of :mod:`phasefield.studies.rings`).  ``same_morphology`` is 1 where the branches ended in the same bodies: then they are
    one state, their energies differ by the solver's tolerance only, and ``lower`` is left empty.  Empty when
    the study does not vary ``liquid.initial``."""
    if BRANCH_KEY not in study.keys:
        return []
    others = [k for k in study.keys if k != BRANCH_KEY]
    groups: dict[tuple, dict] = {}
    for row in states:
        if row["kind"] not in ("state", "start", "step") or not row["converged"]:
            continue
        key = (*(_cell(row[k]) for k in others), row["displacement"])
        groups.setdefault(key, {})[str(row[BRANCH_KEY])] = row
    out = []
    for rows in groups.values():
        if len(rows) < 2:
            continue
        first = next(iter(rows.values()))
        line = {k: first[k] for k in others}
        line["displacement"] = first["displacement"]
        for branch, row in sorted(rows.items()):
            line[f"energy_{branch}"] = row["energy"]
            line[f"morphology_{branch}"] = row["morphology"]
            line[f"point_{branch}"] = row["point"]
        same = len({row["morphology"] for row in rows.values()}) == 1
        # energies compare within one model: the grid's diffuse energy is a few percent off the exact
        # rings' (studies.rings), more than the branches differ by near their crossover
        one_model = len({row.get("model", "grid") for row in rows.values()}) == 1
        line["models"] = " ".join(sorted({row.get("model", "grid") for row in rows.values()}))
        # one state reached from both starts: which energy is lower is the solvers' round-off (1e-9-1e-7)
        comparable = one_model and all(row["energy"] is not None for row in rows.values())
        line["lower"] = None if same or not comparable else min(rows, key=lambda b: rows[b]["energy"])
        if "funicular" in rows and "rings" in rows and comparable:
            line["energy_difference"] = rows["funicular"]["energy"] - rows["rings"]["energy"]
        line["same_morphology"] = int(same)
        out.append(line)
    return out


def write_tables(study: Study, out: str | os.PathLike, failed=()) -> dict:
    """study.csv, ruptures.csv, failures.csv and (where the study varies ``liquid.initial``) branches.csv of
    the finished points of ``study`` in ``out`` (each atomically; module docstring); ``failed`` is
    [(point, error)] of this run.  Returns their paths."""
    out = Path(out)
    states, ruptures = [], []
    for p, kind, data in _point_records(study, out):
        states.extend(_state_rows(p, kind, data))
        if kind == "sweep":
            ruptures.append(_rupture_row(p, data))
    first = ["point", *study.keys]
    paths = {"study": out / STUDY_CSV, "ruptures": out / RUPTURES_CSV, "failures": out / FAILURES_CSV}
    failures = [{"point": p.id, **p.values, "error": err} for p, err in failed]
    tables = [("study", states, first), ("ruptures", ruptures, first), ("failures", failures, first)]
    if BRANCH_KEY in study.keys:
        paths["branches"] = out / BRANCHES_CSV
        tables.append(("branches", branch_rows(study, states), [k for k in study.keys if k != BRANCH_KEY]))
    for name, rows, columns in tables:
        with atomic_target(paths[name]) as tmp:
            tmp.write_text(_csv(rows, columns), encoding="utf-8")
    return {k: str(v) for k, v in paths.items()}

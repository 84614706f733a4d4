"""HDF5 snapshots of a simulation: enough to restart it or to analyse the field later.

Layout of a snapshot file (format version 1)::

    /                      attrs: format = "phasefield-snapshot", format_version = 1,
                                  phasefield_version, created (ISO 8601, UTC), iteration
    /phi                   order parameter, gzip-compressed and chunked
    /grid                  group, attrs: origin (3,), spacing, shape (3,)
    /config                YAML text of the scene config
    /solver_state          JSON text of the solver state (scalars, small lists)
    /solver_state_arrays/  numpy arrays found at the top level of solver_state
    /measures              JSON text of the measured quantities
    /extra/<name>          further arrays, e.g. psi (the solid indicator)

Text is kept in scalar string datasets rather than attributes because HDF5
attributes are limited to 64 KiB, which a config with many spheres can exceed.
Files are written to a temporary file and renamed over the target, so a crash
during a write never destroys the previous snapshot.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import threading
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import h5py
import numpy as np
import yaml

from .._version import __version__
from ..errors import ConfigError, SnapshotError
from .config import parse_yaml
from .results import commit_temporary, temporary_beside, to_jsonable

__all__ = [
    "FORMAT_NAME",
    "FORMAT_VERSION",
    "PendingSnapshot",
    "Snapshot",
    "phasefield_version",
    "read_snapshot",
    "start_snapshot",
    "write_snapshot",
]

#: Value of the root attribute ``format`` that marks our files.
FORMAT_NAME = "phasefield-snapshot"
#: Bumped whenever the layout changes incompatibly; readers refuse newer versions.
FORMAT_VERSION = 1

_REQUIRED_DATASETS = ("phi", "config", "solver_state", "measures")
_GRID_ATTRS = ("origin", "spacing", "shape")


def phasefield_version() -> str:
    """Version of the running phasefield (:data:`phasefield.__version__`)."""
    return __version__


@dataclass(eq=False)  # eq would compare numpy arrays elementwise and fail
class Snapshot:
    """The content of a snapshot file (see the module docstring for the layout)."""

    config: dict[str, Any]
    phi: np.ndarray
    grid_origin: np.ndarray
    grid_spacing: float
    iteration: int
    solver_state: dict[str, Any]
    measures: dict[str, Any]
    extra_arrays: dict[str, np.ndarray] = field(default_factory=dict)
    format_version: int = FORMAT_VERSION
    phasefield_version: str = ""
    created: str = ""
    path: Path | None = None

    @property
    def shape(self) -> tuple[int, ...]:
        """Grid shape (cells along x, y, z)."""
        return tuple(self.phi.shape)


# --------------------------------------------------------------------------
# Writing
# --------------------------------------------------------------------------


def _check_name(name: Any, what: str) -> str:
    """An HDF5-safe dataset name."""
    if not isinstance(name, str) or not name or "/" in name or name in (".", ".."):
        raise ValueError(f"{what} name must be a non-empty string without '/', got {name!r}")
    return name


def _write_text(group: h5py.Group, name: str, text: str) -> None:
    """A scalar UTF-8 string dataset."""
    group.create_dataset(name, data=text, dtype=h5py.string_dtype(encoding="utf-8"))


def _write_array(group: h5py.Group, name: str, array: np.ndarray) -> None:
    """An array dataset, compressed and chunked when it is not trivially small."""
    array = np.asarray(array)
    if array.ndim == 0 or array.size < 1024:
        group.create_dataset(name, data=array)
    else:
        # gzip is in every HDF5 build (lzf is h5py-only); shuffle helps on smooth float fields.  Level 1
        # compresses a field to within 2% of level 4's size in 85% of its time.
        group.create_dataset(name, data=array, chunks=True, compression="gzip", compression_opts=1, shuffle=True)


def _split_arrays(state: dict[str, Any]) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Top-level numpy arrays of ``state`` (e.g. L-BFGS history) go to datasets, not into JSON."""
    plain = {k: v for k, v in state.items() if not isinstance(v, np.ndarray)}
    arrays = {_check_name(k, "solver_state array"): v for k, v in state.items() if isinstance(v, np.ndarray)}
    return plain, arrays


def write_snapshot(
    path: str | os.PathLike,
    *,
    config: dict[str, Any],
    phi: np.ndarray,
    grid_origin: Any,
    grid_spacing: float,
    iteration: int,
    solver_state: dict[str, Any],
    measures: dict[str, Any],
    extra_arrays: dict[str, np.ndarray] | None = None,
) -> None:
    """Write a snapshot atomically to ``path`` (replacing any previous one).

    ``config`` should be the full scene config (``scene.config``, or
    :func:`~phasefield.io.config.scene_to_config` for scenes built in Python),
    so that a restart can rebuild the scene from the snapshot alone.
    Arguments are checked before anything is written; bad ones raise
    ValueError / TypeError (they are programming errors, not user input).
    """
    start_snapshot(
        path,
        config=config,
        phi=phi,
        grid_origin=grid_origin,
        grid_spacing=grid_spacing,
        iteration=iteration,
        solver_state=solver_state,
        extra_arrays=extra_arrays,
    ).finish(measures)


class PendingSnapshot:
    """A snapshot being written: its arrays are compressed into a temporary file beside the target on a
    thread of their own (HDF5's compression releases the interpreter, so the caller measures the state
    meanwhile), and :meth:`finish` adds the measures and renames the file over the target, atomically as
    :func:`write_snapshot`.  :meth:`abandon` removes the temporary file; until one of them is called
    the target is untouched."""

    def __init__(self, path, write):
        self.path = Path(path)
        self.tmp = temporary_beside(path)
        self._error = None

        def run():
            try:
                write(self.tmp)
            except BaseException as exc:  # re-raised by finish
                self._error = exc

        self._thread = threading.Thread(target=run, name="phasefield-snapshot", daemon=True)
        self._thread.start()

    def finish(self, measures: dict[str, Any]) -> None:
        """Add ``measures`` (JSON text) and replace the target by the snapshot."""
        try:
            measures_text = json.dumps(to_jsonable(dict(measures), nonfinite="keep"))
            self._thread.join()
            if self._error is not None:
                raise self._error
            with h5py.File(self.tmp, "r+") as f:
                _write_text(f, "measures", measures_text)
        except BaseException:
            self.abandon()
            raise
        commit_temporary(self.tmp, self.path)

    def abandon(self) -> None:
        """Stop here: the temporary file is removed (after its writer ends) and the target left as it was (a
        call after :meth:`finish` has nothing left to remove)."""
        self._thread.join()
        with contextlib.suppress(FileNotFoundError):
            self.tmp.unlink()


def start_snapshot(
    path: str | os.PathLike,
    *,
    config: dict[str, Any],
    phi: np.ndarray,
    grid_origin: Any,
    grid_spacing: float,
    iteration: int,
    solver_state: dict[str, Any],
    extra_arrays: dict[str, np.ndarray] | None = None,
) -> PendingSnapshot:
    """Start writing the snapshot of :func:`write_snapshot` (all but its measures) to a temporary file beside
    ``path``, in the background; the :class:`PendingSnapshot` returned finishes it.  The arguments are checked
    and serialised here, before anything is written; ``phi`` and the arrays are copied, so the caller may
    change its own."""
    phi = np.asarray(phi)
    if phi.ndim != 3:
        raise ValueError(f"phi must be a 3-d array, got shape {phi.shape}")
    origin = np.asarray(grid_origin, dtype=float)
    if origin.shape != (3,) or not np.all(np.isfinite(origin)):
        raise ValueError(f"grid_origin must be 3 finite numbers, got {grid_origin!r}")
    spacing = float(grid_spacing)
    if not (math.isfinite(spacing) and spacing > 0):
        raise ValueError(f"grid_spacing must be a positive number, got {grid_spacing!r}")
    if isinstance(iteration, bool) or not isinstance(iteration, (int, np.integer)) or iteration < 0:
        raise ValueError(f"iteration must be a non-negative integer, got {iteration!r}")
    if not isinstance(config, dict):
        raise TypeError(f"config must be a dict, got {type(config).__name__}")
    extras = {_check_name(k, "extra array"): np.array(v) for k, v in (extra_arrays or {}).items()}
    state, state_arrays = _split_arrays(dict(solver_state))
    state_arrays = {k: np.array(v) for k, v in state_arrays.items()}
    phi = np.array(phi)

    # Serialise before opening the file so that a conversion error leaves nothing behind.
    # nan/inf are kept: only phasefield reads these, and Python's json round-trips them.
    config_text = yaml.safe_dump(to_jsonable(config, nonfinite="keep"), sort_keys=False, allow_unicode=True)
    state_text = json.dumps(to_jsonable(state, nonfinite="keep"))
    # an array h5py cannot store (object dtype) is refused here, not on the writer's thread
    for name, array in {"phi": phi, **state_arrays, **extras}.items():
        if array.dtype.hasobject:
            raise TypeError(f"{name}: an array of Python objects cannot be stored in a snapshot")
    created = datetime.now(timezone.utc).isoformat(timespec="seconds")

    def write(tmp):
        with h5py.File(tmp, "w") as f:
            f.attrs["format"] = FORMAT_NAME
            f.attrs["format_version"] = FORMAT_VERSION
            f.attrs["phasefield_version"] = phasefield_version()
            f.attrs["created"] = created
            f.attrs["iteration"] = int(iteration)
            _write_array(f, "phi", phi)
            grid = f.create_group("grid")
            grid.attrs["origin"] = origin
            grid.attrs["spacing"] = spacing
            grid.attrs["shape"] = np.asarray(phi.shape, dtype=np.int64)
            _write_text(f, "config", config_text)
            _write_text(f, "solver_state", state_text)
            arrays_group = f.create_group("solver_state_arrays")
            for name, array in state_arrays.items():
                _write_array(arrays_group, name, array)
            extra_group = f.create_group("extra")
            for name, array in extras.items():
                _write_array(extra_group, name, array)

    return PendingSnapshot(path, write)


# --------------------------------------------------------------------------
# Reading
# --------------------------------------------------------------------------


def _one_line(exc: BaseException) -> str:
    """The first line of an exception message."""
    text = str(exc).strip().splitlines()
    return text[0] if text else type(exc).__name__


def _text_attr(value: Any) -> Any:
    """HDF5 string attributes may come back as bytes (files written by other tools)."""
    return value.decode("utf-8", "replace") if isinstance(value, bytes) else value


def _open(path: Path) -> h5py.File:
    """Open ``path`` read-only, or raise SnapshotError saying why it cannot be."""
    if not path.exists():
        raise SnapshotError(f"{path}: no such snapshot file")
    if path.is_dir():
        raise SnapshotError(f"{path}: is a directory, not a snapshot file")
    try:
        return h5py.File(path, "r")
    except OSError as exc:
        try:
            is_hdf5 = h5py.is_hdf5(path)
        except OSError:
            is_hdf5 = False
        if not os.access(path, os.R_OK):
            reason = "permission denied"
        elif is_hdf5:
            reason = f"HDF5 file is truncated or corrupt ({_one_line(exc)})"
        else:
            reason = "not an HDF5 file"
        raise SnapshotError(f"{path}: cannot read snapshot: {reason}") from None


def _check_format(f: h5py.File, path: Path) -> int:
    """The format version, after checking that this is one of our files and not too new."""
    fmt = _text_attr(f.attrs.get("format"))
    if fmt is None:
        raise SnapshotError(f"{path}: HDF5 file is not a phasefield snapshot (no 'format' attribute)")
    if fmt != FORMAT_NAME:
        raise SnapshotError(f"{path}: HDF5 file is not a phasefield snapshot (format is {fmt!r})")
    version = f.attrs.get("format_version")
    if (
        version is None
        or isinstance(version, (bool, np.bool_))
        or not np.issubdtype(np.asarray(version).dtype, np.integer)
    ):
        raise SnapshotError(f"{path}: snapshot has no valid 'format_version' attribute")
    version = int(version)
    if version > FORMAT_VERSION:
        raise SnapshotError(
            f"{path}: snapshot format version {version} is newer than this phasefield "
            f"({phasefield_version()}) can read (up to {FORMAT_VERSION}); upgrade phasefield"
        )
    if version < 1:
        raise SnapshotError(f"{path}: invalid snapshot format version {version}")
    return version


def _read_text(f: h5py.File, name: str) -> str:
    """A scalar string dataset as str."""
    value = f[name][()]
    return value.decode("utf-8") if isinstance(value, bytes) else str(value)


def _read_json(f: h5py.File, name: str, path: Path) -> dict[str, Any]:
    """A JSON-text dataset holding an object."""
    try:
        value = json.loads(_read_text(f, name))
    except json.JSONDecodeError as exc:
        raise SnapshotError(f"{path}: dataset '{name}' is not valid JSON ({exc.msg})") from None
    if not isinstance(value, dict):
        raise SnapshotError(f"{path}: dataset '{name}' does not hold a JSON object")
    return value


def _read_config(f: h5py.File, path: Path) -> dict[str, Any]:
    """The YAML scene config."""
    try:
        config = parse_yaml(_read_text(f, "config"), origin="config")
    except ConfigError as exc:
        raise SnapshotError(f"{path}: stored config is unreadable ({exc.reason})") from None
    if not isinstance(config, dict):
        raise SnapshotError(f"{path}: stored config is not a mapping")
    return config


def _read_group_arrays(f: h5py.File, name: str) -> dict[str, np.ndarray]:
    """All datasets of an optional group."""
    group = f.get(name)
    if not isinstance(group, h5py.Group):
        return {}
    return {key: group[key][()] for key in group if isinstance(group[key], h5py.Dataset)}


def _read_contents(f: h5py.File, path: Path) -> Snapshot:
    """Everything after the format check."""
    version = _check_format(f, path)
    for name in _REQUIRED_DATASETS:
        if not isinstance(f.get(name), h5py.Dataset):
            raise SnapshotError(f"{path}: snapshot is missing the dataset '{name}'")
    grid = f.get("grid")
    if not isinstance(grid, h5py.Group):
        raise SnapshotError(f"{path}: snapshot is missing the group 'grid'")
    for name in _GRID_ATTRS:
        if name not in grid.attrs:
            raise SnapshotError(f"{path}: snapshot is missing the attribute 'grid/{name}'")

    phi = f["phi"][()]
    shape = tuple(int(n) for n in np.ravel(grid.attrs["shape"]))
    if phi.ndim != 3 or phi.shape != shape:
        raise SnapshotError(f"{path}: phi has shape {phi.shape} but grid/shape says {shape}")
    origin = np.asarray(grid.attrs["origin"], dtype=float).reshape(-1)
    if origin.shape != (3,):
        raise SnapshotError(f"{path}: grid/origin must hold 3 numbers, got {origin.size}")

    solver_state = _read_json(f, "solver_state", path)
    solver_state.update(_read_group_arrays(f, "solver_state_arrays"))
    return Snapshot(
        config=_read_config(f, path),
        phi=phi,
        grid_origin=origin,
        grid_spacing=float(np.asarray(grid.attrs["spacing"]).reshape(())),
        iteration=int(f.attrs.get("iteration", 0)),
        solver_state=solver_state,
        measures=_read_json(f, "measures", path),
        extra_arrays=_read_group_arrays(f, "extra"),
        format_version=version,
        phasefield_version=str(_text_attr(f.attrs.get("phasefield_version", ""))),
        created=str(_text_attr(f.attrs.get("created", ""))),
        path=path,
    )


def read_snapshot(path: str | os.PathLike) -> Snapshot:
    """Read a snapshot written by :func:`write_snapshot`.

    Raises :class:`~phasefield.errors.SnapshotError` with a one-line reason if
    the file is missing, is not HDF5, is truncated, is some other HDF5 file, has
    a newer format version, or lacks required data.
    """
    path = Path(path)
    with _open(path) as f:
        try:
            return _read_contents(f, path)
        except SnapshotError:
            raise
        except (OSError, KeyError, ValueError, TypeError, RuntimeError) as exc:
            # h5py reports damaged chunks, bad dtypes etc. through these.
            raise SnapshotError(f"{path}: snapshot is damaged ({_one_line(exc)})") from None

"""JSON results and atomic file replacement.

Results are written so that a reader never sees a half-written file, even if the
process is killed or the disk fills up: the data go to a temporary file in the
same directory, are fsync'ed, and the temporary file is renamed over the target
with :func:`os.replace` (atomic on POSIX and Windows when both lie on one file
system, which is why the temporary file sits next to the target).
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import re
import tempfile
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["atomic_target", "to_jsonable", "write_json_atomic", "read_json"]


def _default_file_mode() -> int:
    """Permissions of a newly created file under the current umask.

    mkstemp() creates 0600 files; results are meant to be shared like any file
    the user creates, so the final file gets 0666 & ~umask.  The umask is read
    from /proc where possible because os.umask() can only be read by setting it,
    which races with other threads.
    """
    try:
        status = Path("/proc/self/status").read_text()
        match = re.search(r"^Umask:\s*([0-7]+)", status, re.MULTILINE)
        if match:
            return 0o666 & ~int(match.group(1), 8)
    except OSError:
        pass
    return 0o644


def _fsync_directory(directory: Path) -> None:
    """Make the rename durable; silently skipped where directories cannot be opened (Windows)."""
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def temporary_beside(path: str | os.PathLike, *, suffix: str = ".tmp") -> Path:
    """A new empty temporary file in the directory of ``path`` (to be renamed over it by
    :func:`commit_temporary`, or removed)."""
    target = Path(path)
    directory = target.parent if str(target.parent) else Path(".")
    fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=suffix, dir=directory)
    os.close(fd)
    return Path(tmp_name)


def commit_temporary(tmp: Path, path: str | os.PathLike) -> None:
    """Replace ``path`` by the closed temporary file ``tmp`` atomically: fsync, the permissions of the file
    it replaces (or the umask's), rename, fsync of the directory.  On failure ``tmp`` is removed and
    ``path`` is left as it was."""
    target = Path(path)
    try:
        # fsync before the rename: otherwise a crash could leave the new name on a file with no data.
        with open(tmp, "rb+") as handle:
            os.fsync(handle.fileno())
        try:
            mode = target.stat().st_mode & 0o7777  # keep the permissions of the file we replace
        except FileNotFoundError:
            mode = _default_file_mode()
        os.chmod(tmp, mode)
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
        raise
    _fsync_directory(target.parent if str(target.parent) else Path("."))


@contextlib.contextmanager
def atomic_target(path: str | os.PathLike, *, suffix: str = ".tmp") -> Iterator[Path]:
    """Yield a temporary path to write to; on success it atomically replaces ``path``.

    On any exception the temporary file is removed and ``path`` is left as it was.
    The caller must have closed the temporary file when the block ends.  ``suffix`` ends the temporary
    name (a writer that picks its format from the extension needs the target's).
    """
    tmp = temporary_beside(path, suffix=suffix)
    try:
        yield tmp
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
        raise
    commit_temporary(tmp, path)


def to_jsonable(obj: Any, *, nonfinite: str = "null", _where: str = "") -> Any:
    """Convert ``obj`` into plain JSON types (dict, list, str, int, float, bool, None).

    numpy scalars become Python scalars, arrays and tuples become lists, paths
    become strings.  ``nonfinite="null"`` replaces nan and inf by None (strict
    JSON, readable by any tool); ``"keep"`` leaves them as floats.
    """
    if obj is None or isinstance(obj, (bool, str)):
        return obj
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist(), nonfinite=nonfinite, _where=_where)
    if isinstance(obj, np.generic):
        return to_jsonable(obj.item(), nonfinite=nonfinite, _where=_where)
    if isinstance(obj, int):
        return int(obj)
    if isinstance(obj, float):
        if nonfinite == "null" and not math.isfinite(obj):
            return None
        return float(obj)
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    if isinstance(obj, Mapping):
        out = {}
        for key, value in obj.items():
            if isinstance(key, np.generic):
                key = key.item()
            if not isinstance(key, (str, int, float, bool)) and key is not None:
                raise TypeError(
                    f"JSON keys must be strings or numbers, got {type(key).__name__} at {_where or 'top level'}"
                )
            out[key] = to_jsonable(value, nonfinite=nonfinite, _where=f"{_where}.{key}" if _where else str(key))
        return out
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v, nonfinite=nonfinite, _where=f"{_where}[{i}]") for i, v in enumerate(obj)]
    raise TypeError(f"cannot convert {type(obj).__name__} to JSON at {_where or 'top level'}")


def write_json_atomic(path: str | os.PathLike, obj: Any, *, indent: int = 2) -> None:
    """Write ``obj`` as JSON to ``path`` atomically (temp file, fsync, os.replace).

    numpy scalars and arrays are converted; nan and inf are written as null so
    that the file is strict JSON.
    """
    text = json.dumps(to_jsonable(obj), indent=indent, allow_nan=False) + "\n"
    with atomic_target(path) as tmp:
        with open(tmp, "w", encoding="utf-8") as handle:
            handle.write(text)


def read_json(path: str | os.PathLike) -> Any:
    """Read a JSON file (raises OSError or json.JSONDecodeError as usual)."""
    with open(path, encoding="utf-8") as handle:
        return json.load(handle)

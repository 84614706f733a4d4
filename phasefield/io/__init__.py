"""Input and output: scene files, JSON results and HDF5 snapshots.

The snapshot names are loaded on first use (PEP 562): h5py is not imported by a run that writes none.
"""

from .config import load_scene, scene_to_config
from .results import read_json, write_json_atomic

_SNAPSHOT_NAMES = ("FORMAT_VERSION", "Snapshot", "read_snapshot", "write_snapshot")

__all__ = [
    "FORMAT_VERSION",
    "Snapshot",
    "load_scene",
    "read_json",
    "read_snapshot",
    "scene_to_config",
    "write_json_atomic",
    "write_snapshot",
]


def __getattr__(name):
    if name in _SNAPSHOT_NAMES:
        # imported on use: h5py (0.1 s) only for code that reads or writes snapshots
        from . import snapshot

        return getattr(snapshot, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

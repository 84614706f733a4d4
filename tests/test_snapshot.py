"""HDF5 snapshots and JSON results (phasefield.io.snapshot, phasefield.io.results)."""

from __future__ import annotations

import json
import os

import h5py
import numpy as np
import pytest

from phasefield.errors import PhasefieldError, SnapshotError
from phasefield.io.config import load_scene, scene_to_config
from phasefield.io.results import read_json, write_json_atomic
from phasefield.io.snapshot import (
    FORMAT_NAME,
    FORMAT_VERSION,
    Snapshot,
    read_snapshot,
    start_snapshot,
    write_snapshot,
)

CONFIG = {
    "spheres": [
        {"center": [0, 0, -1.05], "radius": 1.0, "contact_angle": 30},
        {"center": [0, 0, 1.05], "radius": 1.0, "contact_angle": 30},
    ],
    "liquid": {"volume": 0.05},
    "grid": {"axisymmetric": False},
    "solver": {"energy_tol": 1e-9},
}


def snapshot_kwargs(shape=(12, 10, 16)) -> dict:
    """Arguments for write_snapshot with a smooth phi and a solid indicator."""
    rng = np.random.default_rng(0)
    phi = np.tanh(rng.standard_normal(shape)).astype(np.float64)
    psi = (rng.random(shape) > 0.7).astype(np.float32)
    return dict(
        config=CONFIG,
        phi=phi,
        grid_origin=(-0.5, -0.4, -1.2),
        grid_spacing=0.02,
        iteration=1234,
        solver_state={"step": 0.5, "energy_history": [1.0, 0.9], "lbfgs_s": np.ones((2, 3)), "flag": True},
        measures={"volume": np.float64(0.05), "force": np.array([0.0, 0.0, -1.5]), "pressure": float("nan")},
        extra_arrays={"psi": psi},
    )


def list_dir(path):
    return sorted(p.name for p in path.iterdir())


def error_of(path) -> SnapshotError:
    """The SnapshotError of read_snapshot(path); checks it is one line."""
    with pytest.raises(SnapshotError) as info:
        read_snapshot(path)
    assert "\n" not in str(info.value)
    assert isinstance(info.value, PhasefieldError)
    return info.value


# --------------------------------------------------------------------------
# round trip
# --------------------------------------------------------------------------


def test_round_trip(tmp_path):
    path = tmp_path / "snapshot.h5"
    kwargs = snapshot_kwargs()
    write_snapshot(path, **kwargs)
    snap = read_snapshot(path)
    assert isinstance(snap, Snapshot)
    assert snap.config == CONFIG
    np.testing.assert_array_equal(snap.phi, kwargs["phi"])
    assert snap.phi.dtype == np.float64 and snap.shape == (12, 10, 16)
    np.testing.assert_array_equal(snap.grid_origin, [-0.5, -0.4, -1.2])
    assert snap.grid_spacing == 0.02 and snap.iteration == 1234
    assert snap.solver_state["step"] == 0.5 and snap.solver_state["energy_history"] == [1.0, 0.9]
    assert snap.solver_state["flag"] is True
    np.testing.assert_array_equal(snap.solver_state["lbfgs_s"], np.ones((2, 3)))
    assert snap.measures["volume"] == 0.05 and snap.measures["force"] == [0.0, 0.0, -1.5]
    assert np.isnan(snap.measures["pressure"])
    np.testing.assert_array_equal(snap.extra_arrays["psi"], kwargs["extra_arrays"]["psi"])
    assert snap.extra_arrays["psi"].dtype == np.float32
    assert snap.format_version == FORMAT_VERSION and snap.phasefield_version and snap.created
    assert snap.path == path


def test_config_in_snapshot_rebuilds_the_scene(tmp_path):
    scene = load_scene(CONFIG)
    path = tmp_path / "s.h5"
    write_snapshot(path, **{**snapshot_kwargs(), "config": scene_to_config(scene)})
    again = load_scene(read_snapshot(path).config)
    assert again.spheres == scene.spheres and again.solver == scene.solver and again.grid == scene.grid


def test_layout_is_documented_one(tmp_path):
    path = tmp_path / "s.h5"
    write_snapshot(path, **snapshot_kwargs())
    with h5py.File(path, "r") as f:
        assert f.attrs["format"] == FORMAT_NAME and f.attrs["format_version"] == 1
        assert f["phi"].compression == "gzip" and f["phi"].chunks is not None
        assert tuple(f["grid"].attrs["shape"]) == (12, 10, 16)
        assert json.loads(f["measures"].asstr()[()])["volume"] == 0.05
        assert "psi" in f["extra"]


def test_optional_extra_arrays_and_float32(tmp_path):
    path = tmp_path / "s.h5"
    kwargs = snapshot_kwargs(shape=(2, 3, 4))
    kwargs["phi"] = kwargs["phi"].astype(np.float32)
    kwargs.pop("extra_arrays")
    write_snapshot(path, **kwargs)
    snap = read_snapshot(str(path))
    assert snap.extra_arrays == {} and snap.phi.dtype == np.float32


def test_invalid_arguments_write_nothing(tmp_path):
    path = tmp_path / "s.h5"
    with pytest.raises(ValueError):
        write_snapshot(path, **{**snapshot_kwargs(), "phi": np.zeros((3, 3))})
    with pytest.raises(ValueError):
        write_snapshot(path, **{**snapshot_kwargs(), "grid_spacing": -1})
    with pytest.raises(ValueError):
        write_snapshot(path, **{**snapshot_kwargs(), "extra_arrays": {"a/b": np.zeros(3)}})
    assert list_dir(tmp_path) == []


# --------------------------------------------------------------------------
# atomic writes
# --------------------------------------------------------------------------


def test_atomic_write_leaves_no_temp_file(tmp_path):
    path = tmp_path / "snapshot.h5"
    write_snapshot(path, **snapshot_kwargs())
    write_snapshot(path, **{**snapshot_kwargs(), "iteration": 2000})  # replace an existing one
    assert list_dir(tmp_path) == ["snapshot.h5"]
    assert read_snapshot(path).iteration == 2000


def test_a_snapshot_written_in_the_background_is_the_same_file_and_atomic(tmp_path):
    """start_snapshot writes the arrays on a thread while the caller goes on (here: changes its phi), finish
    adds the measures and renames: the same content as write_snapshot, and until then the previous file
    stays; abandon leaves it too, and nothing else behind."""
    path = tmp_path / "snapshot.h5"
    kwargs = snapshot_kwargs()
    write_snapshot(path, **{**kwargs, "iteration": 7})
    measures = kwargs.pop("measures")
    phi = kwargs["phi"].copy()
    pending = start_snapshot(path, **{**kwargs, "phi": phi})
    phi[...] = 0.0  # the snapshot holds the field as it was given
    assert read_snapshot(path).iteration == 7
    pending.finish(measures)
    snap = read_snapshot(path)
    assert snap.iteration == 1234 and snap.measures["force"] == [0.0, 0.0, -1.5]
    np.testing.assert_array_equal(snap.phi, kwargs["phi"])
    np.testing.assert_array_equal(snap.extra_arrays["psi"], kwargs["extra_arrays"]["psi"])
    start_snapshot(path, **{**kwargs, "iteration": 99}).abandon()
    assert list_dir(tmp_path) == ["snapshot.h5"] and read_snapshot(path).iteration == 1234
    # measures that cannot be serialised: refused at finish, the previous file kept
    with pytest.raises(TypeError):
        start_snapshot(path, **{**kwargs, "iteration": 5}).finish({"bad": object()})
    assert list_dir(tmp_path) == ["snapshot.h5"] and read_snapshot(path).iteration == 1234


def test_failed_write_keeps_previous_snapshot(tmp_path):
    path = tmp_path / "snapshot.h5"
    write_snapshot(path, **snapshot_kwargs())
    bad = snapshot_kwargs()
    bad["extra_arrays"] = {"junk": np.array([object(), object()], dtype=object)}  # h5py cannot store this
    with pytest.raises(TypeError):
        write_snapshot(path, **{**bad, "iteration": 99})
    assert list_dir(tmp_path) == ["snapshot.h5"]
    assert read_snapshot(path).iteration == 1234


def test_json_round_trip_and_numpy(tmp_path):
    path = tmp_path / "result.json"
    obj = {
        "a": np.float32(1.5),
        "b": np.arange(3),
        "c": (1, 2),
        "d": np.bool_(True),
        "e": float("nan"),
        "f": {"g": [np.int64(7)]},
        "p": tmp_path,
    }
    write_json_atomic(path, obj)
    assert list_dir(tmp_path) == ["result.json"]
    data = read_json(path)
    assert data == {"a": 1.5, "b": [0, 1, 2], "c": [1, 2], "d": True, "e": None, "f": {"g": [7]}, "p": str(tmp_path)}
    json.loads(path.read_text())  # strict JSON: no NaN tokens
    assert "NaN" not in path.read_text()


def test_json_replaces_existing_keeps_mode(tmp_path):
    path = tmp_path / "result.json"
    path.write_text("{}")
    os.chmod(path, 0o640)
    write_json_atomic(path, {"x": 1})
    assert read_json(path) == {"x": 1}
    assert path.stat().st_mode & 0o777 == 0o640


def test_json_unserialisable_leaves_nothing(tmp_path):
    path = tmp_path / "result.json"
    with pytest.raises(TypeError):
        write_json_atomic(path, {"x": object()})
    assert list_dir(tmp_path) == []


# --------------------------------------------------------------------------
# unreadable snapshots
# --------------------------------------------------------------------------


def test_missing_file(tmp_path):
    err = error_of(tmp_path / "nope.h5")
    assert "no such" in str(err)


def test_directory(tmp_path):
    assert "directory" in str(error_of(tmp_path))


def test_truncated_file(tmp_path):
    path = tmp_path / "snapshot.h5"
    write_snapshot(path, **snapshot_kwargs(shape=(30, 30, 30)))
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    err = error_of(path)
    assert "truncated" in str(err) or "damaged" in str(err)


def test_empty_file(tmp_path):
    path = tmp_path / "snapshot.h5"
    path.write_bytes(b"")
    assert "not an HDF5 file" in str(error_of(path))


def test_plain_text_file(tmp_path):
    path = tmp_path / "snapshot.h5"
    path.write_text("spheres: []\n")
    assert "not an HDF5 file" in str(error_of(path))


def test_foreign_hdf5(tmp_path):
    path = tmp_path / "other.h5"
    with h5py.File(path, "w") as f:
        f["data"] = np.zeros(3)
    err = error_of(path)
    assert "not a phasefield snapshot" in str(err)


def test_other_format_name(tmp_path):
    path = tmp_path / "other.h5"
    with h5py.File(path, "w") as f:
        f.attrs["format"] = "something-else"
    assert "something-else" in str(error_of(path))


def test_newer_format_version(tmp_path):
    path = tmp_path / "snapshot.h5"
    write_snapshot(path, **snapshot_kwargs())
    with h5py.File(path, "r+") as f:
        f.attrs["format_version"] = FORMAT_VERSION + 1
    err = error_of(path)
    assert "newer" in str(err) and "upgrade" in str(err)


@pytest.mark.parametrize("name", ["phi", "config", "solver_state", "measures", "grid"])
def test_missing_dataset(tmp_path, name):
    path = tmp_path / "snapshot.h5"
    write_snapshot(path, **snapshot_kwargs())
    with h5py.File(path, "r+") as f:
        del f[name]
    err = error_of(path)
    assert f"'{name}'" in str(err) and "missing" in str(err)


def test_missing_grid_attribute(tmp_path):
    path = tmp_path / "snapshot.h5"
    write_snapshot(path, **snapshot_kwargs())
    with h5py.File(path, "r+") as f:
        del f["grid"].attrs["spacing"]
    assert "grid/spacing" in str(error_of(path))


def test_shape_mismatch(tmp_path):
    path = tmp_path / "snapshot.h5"
    write_snapshot(path, **snapshot_kwargs())
    with h5py.File(path, "r+") as f:
        f["grid"].attrs["shape"] = np.array([1, 2, 3])
    assert "shape" in str(error_of(path))


def test_corrupt_json(tmp_path):
    path = tmp_path / "snapshot.h5"
    write_snapshot(path, **snapshot_kwargs())
    with h5py.File(path, "r+") as f:
        del f["measures"]
        f.create_dataset("measures", data="{not json", dtype=h5py.string_dtype())
    assert "measures" in str(error_of(path))

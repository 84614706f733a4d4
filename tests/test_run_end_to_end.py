"""The command line on a real (coarse) scene, snapshots and restart."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

from phasefield.cli import main
from phasefield.io.snapshot import read_snapshot

SCENE = {
    "spheres": [
        {"center": [0, 0, -1.04], "radius": 1.0, "contact_angle": 20},
        {"center": [0, 0, 1.04], "radius": 1.0, "contact_angle": 20},
    ],
    "liquid": {"volume": 0.04},
    "grid": {"cells_per_meniscus": 10, "axisymmetric": False},  # a restart continues a 3-D run
}


@pytest.fixture()
def scene_file(tmp_path):
    p = tmp_path / "scene.yaml"
    p.write_text(yaml.safe_dump(SCENE))
    return p


def test_run_writes_result_and_snapshot(scene_file, tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", str(scene_file), "--out", str(out)]) == 0
    data = json.loads((out / "result.json").read_text())
    for key in (
        "converged",
        "iterations",
        "wall_time_s",
        "volume",
        "laplace_pressure",
        "energy",
        "spheres",
        "clusters",
    ):
        assert key in data
    assert data["converged"] is True
    assert data["volume"] == pytest.approx(0.04, rel=1e-8)
    assert len(data["spheres"]) == 2 and len(data["spheres"][0]["force"]) == 3
    assert data["clusters"][0]["spheres"] == [0, 1]
    summary = capsys.readouterr().out
    assert "pressure" in summary.lower()
    snap = read_snapshot(out / "snapshot.h5")
    assert snap.phi.ndim == 3 and snap.config["liquid"]["volume"] == 0.04
    # a second run into the same directory is refused without --overwrite
    assert main(["run", str(scene_file), "--out", str(out)]) == 2


def test_restart_continues_to_the_same_equilibrium(scene_file, tmp_path):
    cfg = dict(SCENE, solver={"max_iterations": 20, "check_every": 10})
    short = tmp_path / "short.yaml"
    short.write_text(yaml.safe_dump(cfg))
    a = tmp_path / "a"
    assert main(["run", str(short), "--out", str(a), "--quiet"]) == 1  # not converged: exit 1, state kept
    first = json.loads((a / "result.json").read_text())
    assert first["converged"] is False and first["status"] != 0
    b = tmp_path / "b"
    assert main(["run", str(scene_file), "--restart", str(a / "snapshot.h5"), "--out", str(b), "--quiet"]) == 0
    resumed = json.loads((b / "result.json").read_text())
    c = tmp_path / "c"
    assert main(["run", str(scene_file), "--out", str(c), "--quiet"]) == 0
    direct = json.loads((c / "result.json").read_text())
    assert resumed["converged"] is True
    assert resumed["iterations"] > 20
    np.testing.assert_allclose(resumed["spheres"][1]["force"], direct["spheres"][1]["force"], rtol=2e-3, atol=1e-6)
    assert resumed["laplace_pressure"] == pytest.approx(direct["laplace_pressure"], rel=2e-3)


def test_run_with_a_sweep_writes_sweep_files(tmp_path, capsys):
    """A pull-off sweep from the command line: sweep.json (rupture located by bisection, gaps at
    rupture, every step's forces and bodies), sweep.csv, the force-distance plot and the snapshot."""
    import csv

    scene = dict(SCENE)
    scene["spheres"] = [
        {"center": [0, 0, -1.15], "radius": 1.0, "contact_angle": 20},
        {"center": [0, 0, 1.15], "radius": 1.0, "contact_angle": 20},
    ]
    scene["grid"] = {"cells_per_meniscus": 8}
    scene["sweep"] = {
        "move": [0, 1],
        "direction": "radial",
        "step": 0.1,
        "max_displacement": 0.4,
        "rupture_tolerance": 0.02,
    }
    path = tmp_path / "sweep.yaml"
    path.write_text(yaml.safe_dump(scene))
    out = tmp_path / "run"
    assert main(["run", str(path), "--out", str(out), "--quiet"]) == 0
    data = json.loads((out / "sweep.json").read_text())
    assert data["complete"] is True
    # both spheres move: the gap grows by twice the displacement; this bridge breaks near gap 0.45
    rup = data["rupture_displacement"]
    assert rup is not None and 0.0 < rup < 0.4
    assert data["rupture_uncertainty"] <= 0.01 + 1e-12
    assert data["rupture_gaps"]["0-1"] == pytest.approx(0.3 + 2 * rup)
    assert data["events"][0]["type"] == "rupture" and data["events"][0]["what"] == "bridge lost"
    assert all(e["type"] == "rupture" for e in data["events"])
    kinds = [s["kind"] for s in data["steps"]]
    assert kinds[0] == "start" and "bisection" in kinds
    for s in data["steps"]:
        assert s["volume"] == pytest.approx(0.04, rel=1e-9)
        assert len(s["forces"]) == 2
    bridged = [s for s in data["steps"] if s["displacement"] < rup]
    ruptured = [s for s in data["steps"] if s["displacement"] > rup]
    assert all(len(s["bodies"]) == 1 and s["bodies"][0]["morphology"] == "pendular ring" for s in bridged)
    assert ruptured and all(not s["bridges"] for s in ruptured)
    assert all(abs(s["forces"][1][2]) < 0.02 * abs(bridged[0]["forces"][1][2]) for s in ruptured)
    rows = list(csv.DictReader((out / "sweep.csv").open()))
    assert len(rows) == len(data["steps"]) and "gap_0-1" in rows[0] and "F1_z" in rows[0]
    assert (out / "force_distance.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert read_snapshot(out / "snapshot.h5").phi.ndim == 3
    assert main(["run", str(path), "--out", str(out), "--quiet"]) == 2  # not overwritten unasked

"""phasefield study: the study file, its points, one folder per point, the tables, and a study on a real
dask LocalCluster of two workers that loses one of them mid-study and still finishes every point, then
skips them all when run again.

The points are two-sphere bridges on the (r, z) grid at 8 cells per meniscus (a tenth of a second each
once a worker has loaded the kernels): what is tested is the bookkeeping, not the physics, which the
tables copy from result.json and sweep.json unchanged (checked against a direct run).
"""

from __future__ import annotations

import csv
import json
import os
import signal
import threading
import time
from pathlib import Path

import pytest
import yaml

from phasefield import ConfigError, cli, simulate
from phasefield.builders import triangle_centers
from phasefield.io.config import load_scene
from phasefield.study import load_study, point_id, run_study, set_key

BASE = {
    "spheres": [
        {"center": [0.0, 0.0, -1.05], "radius": 1.0, "contact_angle": 30.0},
        {"center": [0.0, 0.0, 1.05], "radius": 1.0, "contact_angle": 30.0},
    ],
    "liquid": {"volume": 0.05},
    "grid": {"cells_per_meniscus": 8},
}


def _write(path: Path, data) -> Path:
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


def _rows(path: Path) -> list[dict]:
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def test_set_key_reaches_every_part_of_a_scene():
    cfg = {"spheres": [{"contact_angle": 0}, {"contact_angle": 0}], "liquid": {"volume": 1}}
    set_key(cfg, "spheres.*.contact_angle", 40)
    set_key(cfg, "spheres.1.center", [0, 0, 2])
    set_key(cfg, "liquid.volume", 0.2)
    set_key(cfg, "sweep.step", 0.01)  # a missing block is created
    assert cfg == {
        "spheres": [{"contact_angle": 40}, {"contact_angle": 40, "center": [0, 0, 2]}],
        "liquid": {"volume": 0.2},
        "sweep": {"step": 0.01},
    }
    with pytest.raises(ConfigError, match="vary.spheres.5.radius.*out of range"):
        set_key(cfg, "spheres.5.radius", 1.0)
    with pytest.raises(ConfigError, match="not a list index"):
        set_key(cfg, "spheres.first.radius", 1.0)
    with pytest.raises(ConfigError, match="dotted key"):
        set_key(cfg, "liquid..volume", 1.0)


def test_a_study_is_checked_point_by_point_before_anything_runs(tmp_path):
    scene = _write(tmp_path / "base.yaml", BASE)
    study = load_study(_write(tmp_path / "s.yaml", {"scene": "base.yaml", "vary": {"liquid.volume": [0.02, 0.04]}}))
    assert [p.values for p in study.points] == [{"liquid.volume": 0.02}, {"liquid.volume": 0.04}]
    assert study.points[0].id == point_id({"liquid.volume": 0.02}) != study.points[1].id
    assert load_scene(study.points[1].config).volume == 0.04
    inline = load_study(
        {"scene": BASE, "vary": {"spheres.*.contact_angle": [0, 20, 40], "liquid.volume": [0.02, 0.04]}}
    )
    assert len(inline.points) == 6 and inline.points[1].values == {"spheres.*.contact_angle": 0, "liquid.volume": 0.04}
    with pytest.raises(ConfigError, match=r"vary \(point liquid.volume = -1\).*liquid.volume"):
        load_study({"scene": str(scene), "vary": {"liquid.volume": [0.02, -1]}})
    with pytest.raises(ConfigError, match="vary.liquid.volume.*non-empty list"):
        load_study({"scene": BASE, "vary": {"liquid.volume": []}})
    with pytest.raises(ConfigError, match="varry.*not a study key"):
        load_study({"scene": BASE, "varry": {}})
    with pytest.raises(ConfigError, match="^vary: is required"):
        load_study({"scene": BASE})


@pytest.mark.slow  # a static point and a pull-off sweep (about 4 s)
def test_the_tables_hold_every_state_and_every_sweep(tmp_path):
    """A static point and a sweep point (a pull-off to rupture on the (r, z) grid): study.csv has the
    state and every state of the sweep with the varied keys as columns; ruptures.csv the sweep's rupture;
    the numbers are those of result.json and of a direct run."""
    sweep = {"move": [1], "direction": [0, 0, 1], "step": 0.1, "max_displacement": 0.6, "rupture_tolerance": 0.05}
    study = load_study({"scene": BASE, "vary": {"sweep": [None, sweep]}})
    out = tmp_path / "out"
    summary = run_study(study, out, workers=1, progress=False)
    assert (summary.finished, summary.skipped, summary.failed) == (2, 0, [])
    static, swept = study.points
    rows = _rows(out / "study.csv")
    assert rows[0]["point"] == static.id and rows[0]["kind"] == "state"
    direct = simulate(load_scene(static.config))
    assert float(rows[0]["F0_z"]) == pytest.approx(direct.spheres[0]["force"][2], rel=1e-9)
    assert float(rows[0]["laplace_pressure"]) == pytest.approx(direct.laplace_pressure, rel=1e-9)
    assert rows[0]["morphology"] == "pendular ring[0,1]"
    sweep_rows = [r for r in rows if r["point"] == swept.id]
    assert len(sweep_rows) >= 5
    assert [float(r["displacement"]) for r in sweep_rows] == sorted(float(r["displacement"]) for r in sweep_rows)
    (rupture,) = _rows(out / "ruptures.csv")
    assert rupture["point"] == swept.id and 0.1 < float(rupture["rupture_displacement"]) < 0.6
    assert "bridge lost[0,1]" in rupture["events"]
    # the rupture, listed in order, with its gaps
    assert float(rupture["rupture1_displacement"]) == float(rupture["rupture_displacement"])
    assert "bridge lost 0-1" in rupture["rupture1_events"] and "rupture2_displacement" not in rupture
    assert float(rupture["rupture1_gap_0-1"]) == pytest.approx(float(rupture["rupture_gap_0-1"]))
    assert _rows(out / "failures.csv") == []
    assert (out / "points" / swept.id / "sweep.csv").exists() and not (
        out / "points" / swept.id / "snapshot.h5"
    ).exists()


@pytest.mark.slow  # 11-13 s: the default tier's budget
def test_the_branches_of_a_trimer_are_compared(tmp_path):
    """The trimer (theta 20, gaps 0.05, 6 cells per meniscus) from a funicular and from a rings start, at V 0.3
    (both end in one funicular body) and V 0.06 (the funicular start drains into rings): branches.csv has one
    row per volume with each branch's energy (that of its result.json), its morphology, whether the two ended
    in the same bodies and, where they did not, the lower one."""
    study = load_study(
        {
            "scene": {
                "spheres": [
                    {"center": [float(v) for v in c], "radius": 1.0, "contact_angle": 20.0}
                    for c in triangle_centers(0.05)
                ],
                "liquid": {"volume": 0.3},
                "grid": {"cells_per_meniscus": 6},
            },
            "vary": {"liquid.volume": [0.06, 0.3], "liquid.initial": ["funicular", "rings"]},
        }
    )
    out = tmp_path / "out"
    run_study(study, out, workers=1, progress=False)
    rows = {float(r["liquid.volume"]): r for r in _rows(out / "branches.csv")}
    assert sorted(rows) == [0.06, 0.3]
    for row in rows.values():
        energies = {}
        for branch in ("funicular", "rings"):
            data = json.loads((out / "points" / row[f"point_{branch}"] / "result.json").read_text())
            assert float(row[f"energy_{branch}"]) == pytest.approx(data["energy"], rel=1e-12)
            energies[branch] = data["energy"]
        same = row["morphology_rings"] == row["morphology_funicular"]
        # one state from both starts: no branch is the lower one
        assert row["lower"] == ("" if same else min(energies, key=energies.get))
        assert float(row["energy_difference"]) == pytest.approx(energies["funicular"] - energies["rings"], rel=1e-9)
        assert row["same_morphology"] == str(int(same))
    # at this coarse resolution both starts end in one state at each volume: one body, or rings
    assert rows[0.3]["morphology_funicular"] == "trimer[0,1,2]" and rows[0.3]["same_morphology"] == "1"
    assert "pendular ring" in rows[0.06]["morphology_funicular"] and rows[0.06]["same_morphology"] == "1"


@pytest.mark.slow  # the default tier's budget
def test_a_failing_point_is_reported_and_the_others_finish(tmp_path, capsys):
    """A box larger than grid.max_cells is refused only when the point builds its grid: the point is
    retried, listed in failures.csv with its error, and the command exits 1; the other point is done."""
    study_file = _write(tmp_path / "s.yaml", {"scene": BASE, "vary": {"grid.max_cells": [1_000_000, 100]}})
    code = cli.main(["study", str(study_file), "--out", str(tmp_path / "out"), "--workers", "1", "-q"])
    assert code == 1
    (failure,) = _rows(tmp_path / "out" / "failures.csv")
    assert failure["grid.max_cells"] == "100" and "grid.max_cells" in failure["error"]
    assert [r["grid.max_cells"] for r in _rows(tmp_path / "out" / "study.csv")] == ["1000000"]


@pytest.mark.slow
def test_a_study_survives_a_killed_worker_and_resumes(tmp_path):
    """Eight points on a LocalCluster of two worker processes; one worker is killed (SIGKILL) as soon as
    the first point is written.  The nanny restarts it, the scheduler gives its point to a worker, and
    every point is finished with nothing failed; run again, the study skips all eight."""
    distributed = pytest.importorskip("distributed")
    study = load_study(
        {"scene": BASE, "vary": {"spheres.*.contact_angle": [10, 30], "liquid.volume": [0.02, 0.03, 0.04, 0.05]}}
    )
    out = tmp_path / "out"
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, env={"NUMBA_NUM_THREADS": "1"}
    )
    client = distributed.Client(cluster)
    try:
        pids = sorted(client.run(os.getpid).values())
        killed = []

        def kill_one_worker():
            deadline = time.monotonic() + 300
            while time.monotonic() < deadline:
                if any(out.glob("points/*/result.json")):
                    os.kill(pids[0], signal.SIGKILL)
                    killed.append(pids[0])
                    return
                time.sleep(0.01)

        killer = threading.Thread(target=kill_one_worker, daemon=True)
        killer.start()
        summary = run_study(study, out, scheduler=cluster.scheduler_address, progress=False)
        killer.join(timeout=10)
        assert killed, "no point finished: the worker was never killed"
        assert summary.failed == [] and summary.finished == 8 and summary.skipped == 0
        rows = _rows(out / "study.csv")
        assert sorted(r["point"] for r in rows) == sorted(p.id for p in study.points)
        assert all(r["converged"] == "1" for r in rows)
        again = run_study(study, out, scheduler=cluster.scheduler_address, progress=False)
        assert (again.skipped, again.finished, again.failed) == (8, 0, [])
        assert _rows(out / "study.csv") == rows
    finally:
        client.close()
        cluster.close()


def test_a_states_morphology_does_not_depend_on_the_order_of_its_bodies():
    from phasefield.study import _morphology

    rings = [{"morphology": "pendular ring", "spheres": p} for p in ([0, 2], [0, 1], [1, 2])]
    assert (
        _morphology(rings) == _morphology(rings[::-1]) == ("pendular ring[0,1] pendular ring[0,2] pendular ring[1,2]")
    )

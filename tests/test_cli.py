"""The command line (phasefield.cli), with a fake simulator."""

from __future__ import annotations

import math
import subprocess
import sys
import types
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

from phasefield import cli
from phasefield.io.config import scene_to_config
from phasefield.io.results import read_json
from phasefield.io.snapshot import Snapshot, read_snapshot, write_snapshot

CONFIG_TEXT = """\
spheres:
  - {center: [0, 0, -1.05], radius: 1.0, contact_angle: 30}
  - {center: [0, 0,  1.05], radius: 1.0, contact_angle: 30}
liquid:
  volume: 0.05
"""


@dataclass
class FakeResult:
    """Stands in for phasefield.equilibrium.Result."""

    converged: bool = True
    iterations: int = 321
    extra: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {
            "converged": self.converged,
            "iterations": self.iterations,
            "wall_time_s": 12.5,
            "volume": 0.05,
            "laplace_pressure": -3.25,
            "energy": 1.75,
            "spheres": [
                {"force": [0.0, 0.0, 3.0], "wetted_area": 0.4},
                {"force": [0.0, 4.0, -3.0], "wetted_area": 0.4},
            ],
            "clusters": [{"volume": 0.05, "spheres": [0, 1]}],
            "settings": {"spacing": 0.02},
            "warnings": ["grid is coarse"],
            **self.extra,
        }


@pytest.fixture
def fake_sim(monkeypatch):
    """Install a fake phasefield.api module (the CLI looks it up at call time).

    Returns a namespace with ``calls`` (the recorded keyword arguments) and
    ``options`` (set ``converged`` to False to fake a non-converged run).  The
    fake writes a snapshot through ``snapshot_path`` like the real simulator.
    """
    fake = types.SimpleNamespace(calls=[], options={"converged": True})

    def simulate(scene, *, restart=None, snapshot_path=None, progress=False, checkpoint_every=None):
        fake.calls.append(
            {
                "scene": scene,
                "restart": restart,
                "snapshot_path": snapshot_path,
                "progress": progress,
                "checkpoint_every": checkpoint_every,
            }
        )
        if snapshot_path is not None:
            write_snapshot(
                snapshot_path,
                config=scene_to_config(scene),
                phi=np.zeros((4, 4, 4)),
                grid_origin=(0, 0, 0),
                grid_spacing=0.1,
                iteration=321,
                solver_state={},
                measures={"volume": 0.05},
            )
        return FakeResult(converged=fake.options["converged"])

    module = types.ModuleType("phasefield.api")
    module.simulate = simulate
    # Replacing the module (not just its attribute) keeps the real, numba-heavy simulator unimported.
    monkeypatch.setitem(sys.modules, "phasefield.api", module)
    return fake


@pytest.fixture
def config_file(tmp_path) -> Path:
    path = tmp_path / "scene.yaml"
    path.write_text(CONFIG_TEXT)
    return path


def run_cli(capsys, *argv) -> tuple[int, str, str]:
    """main(argv) with captured output."""
    code = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def assert_one_line_error(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("phasefield: error: ")
    assert "Traceback" not in err
    return lines[0]


# --------------------------------------------------------------------------
# successful runs
# --------------------------------------------------------------------------


def test_run_writes_results_and_prints_summary(fake_sim, config_file, tmp_path, capsys):
    out_dir = tmp_path / "out"
    code, out, err = run_cli(capsys, "run", config_file, "--out", out_dir)
    assert code == 0, err
    assert (out_dir / "result.json").exists() and (out_dir / "snapshot.h5").exists()
    data = read_json(out_dir / "result.json")
    assert data["converged"] is True and data["laplace_pressure"] == -3.25
    assert data["config"]["liquid"] == {"volume": 0.05, "initial": "auto"}  # provenance added by the CLI
    assert "phasefield_version" in data

    (call,) = fake_sim.calls
    assert call["restart"] is None and call["progress"] is True
    assert Path(call["snapshot_path"]) == out_dir / "snapshot.h5"
    assert call["scene"].volume == 0.05

    assert "converged after 321 iterations" in out
    assert "-3.25" in out and "1.75" in out and "0.05" in out
    assert "12.5 s" in out
    sphere_rows = [line.split() for line in out.splitlines() if line.strip().startswith(("0 ", "1 "))]
    assert [row[0] for row in sphere_rows] == ["0", "1"]
    assert float(sphere_rows[0][-1]) == 3.0  # |F| of (0, 0, 3)
    assert float(sphere_rows[1][-1]) == 5.0  # |F| of (0, 4, -3)
    assert "warning: grid is coarse" in err


def test_not_converged_is_reported(fake_sim, config_file, tmp_path, capsys):
    fake_sim.options["converged"] = False
    code, out, _ = run_cli(capsys, "run", config_file, "--out", tmp_path / "out")
    assert code == 1  # not converged: the result is written, the exit says so
    assert "NOT converged after 321 iterations" in out


def test_quiet_prints_no_summary(fake_sim, config_file, tmp_path, capsys):
    code, out, _ = run_cli(capsys, "run", config_file, "--out", tmp_path / "out", "--quiet")
    assert code == 0 and out == ""
    assert fake_sim.calls[0]["progress"] is False


def test_format_summary_tolerates_missing_keys():
    from phasefield.io.config import load_scene

    scene = load_scene(
        {"spheres": [{"center": [0, 0, 0], "radius": 1, "contact_angle": 0}], "liquid": {"pressure": -1}}
    )
    text = cli.format_summary({"spheres": [{"force": None}]}, scene)
    assert "n/a" in text and "fixed pressure" in text


def test_version(capsys):
    code, out, _ = run_cli(capsys, "--version")
    assert code == 0 and out.startswith("phasefield ")


# --------------------------------------------------------------------------
# errors
# --------------------------------------------------------------------------


def test_bad_config_one_line_exit_2(fake_sim, tmp_path, capsys):
    path = tmp_path / "bad.yaml"
    path.write_text(CONFIG_TEXT.replace("radius: 1.0", "radius: -1.0", 1))
    code, out, err = run_cli(capsys, "run", path, "--out", tmp_path / "out")
    assert code == 2
    line = assert_one_line_error(err)
    assert "spheres[0].radius" in line
    assert fake_sim.calls == []
    assert not (tmp_path / "out").exists()


def test_checkpoint_interval_is_passed_on_and_a_negative_one_refused(fake_sim, tmp_path, capsys):
    path = tmp_path / "ok.yaml"
    path.write_text(CONFIG_TEXT)
    code, _, _ = run_cli(capsys, "run", path, "--out", tmp_path / "out", "--checkpoint-every", "2.5")
    assert code == 0 and fake_sim.calls[-1]["checkpoint_every"] == 2.5
    code, _, _ = run_cli(capsys, "run", path, "--out", tmp_path / "out2")
    assert code == 0 and fake_sim.calls[-1]["checkpoint_every"] is None  # the simulator's default
    # argparse's own refusal (as for a missing --out): the usage, then one error line naming the option
    code, _, err = run_cli(capsys, "run", path, "--out", tmp_path / "out3", "--checkpoint-every", "-1")
    assert code == 2
    assert "argument --checkpoint-every: expected a number of seconds >= 0" in err.strip().splitlines()[-1]
    assert not (tmp_path / "out3").exists()


def test_typo_in_config_suggests(fake_sim, tmp_path, capsys):
    path = tmp_path / "typo.yaml"
    path.write_text(CONFIG_TEXT.replace("volume", "volum"))
    code, _, err = run_cli(capsys, "run", path, "--out", tmp_path / "out")
    assert code == 2
    assert "did you mean 'volume'?" in assert_one_line_error(err)


def test_missing_config_file(fake_sim, tmp_path, capsys):
    code, _, err = run_cli(capsys, "run", tmp_path / "nope.yaml", "--out", tmp_path / "out")
    assert code == 2
    assert "nope.yaml" in assert_one_line_error(err)


def test_yaml_syntax_error(fake_sim, tmp_path, capsys):
    path = tmp_path / "broken.yaml"
    path.write_text("spheres: [\n")
    code, _, err = run_cli(capsys, "run", path, "--out", tmp_path / "out")
    assert code == 2
    assert "invalid YAML" in assert_one_line_error(err)


def test_refuses_existing_output(fake_sim, config_file, tmp_path, capsys):
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    (out_dir / "result.json").write_text('{"old": true}')
    code, _, err = run_cli(capsys, "run", config_file, "--out", out_dir)
    assert code == 2
    assert "--overwrite" in assert_one_line_error(err)
    assert fake_sim.calls == []
    assert read_json(out_dir / "result.json") == {"old": True}

    code, _, err = run_cli(capsys, "run", config_file, "--out", out_dir, "--overwrite", "--quiet")
    assert code == 0, err
    assert "old" not in read_json(out_dir / "result.json")


def test_refuses_existing_snapshot_only(fake_sim, config_file, tmp_path, capsys):
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    (out_dir / "snapshot.h5").write_bytes(b"x")
    code, _, err = run_cli(capsys, "run", config_file, "--out", out_dir)
    assert code == 2 and "snapshot.h5" in assert_one_line_error(err)


def test_empty_existing_output_dir_is_fine(fake_sim, config_file, tmp_path, capsys):
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    code, _, _ = run_cli(capsys, "run", config_file, "--out", out_dir, "-q")
    assert code == 0


def test_out_is_a_file(fake_sim, config_file, tmp_path, capsys):
    target = tmp_path / "file"
    target.write_text("")
    code, _, err = run_cli(capsys, "run", config_file, "--out", target)
    assert code == 2 and "not a directory" in assert_one_line_error(err)


def test_run_needs_config_or_restart(fake_sim, tmp_path, capsys):
    code, _, err = run_cli(capsys, "run", "--out", tmp_path / "out")
    assert code == 2
    assert "CONFIG" in assert_one_line_error(err)


def test_usage_error_exit_2(capsys):
    code, _, err = run_cli(capsys, "run", "scene.yaml")  # --out missing
    assert code == 2 and "--out" in err


# --------------------------------------------------------------------------
# restart
# --------------------------------------------------------------------------


def test_restart_takes_scene_from_snapshot(fake_sim, config_file, tmp_path, capsys):
    first = tmp_path / "first"
    assert run_cli(capsys, "run", config_file, "--out", first, "-q")[0] == 0
    second = tmp_path / "second"
    code, _, err = run_cli(capsys, "run", "--restart", first / "snapshot.h5", "--out", second, "-q")
    assert code == 0, err
    call = fake_sim.calls[-1]
    assert isinstance(call["restart"], Snapshot) and call["restart"].iteration == 321
    assert call["scene"].volume == 0.05 and len(call["scene"].spheres) == 2
    assert read_json(second / "result.json")["restart"] == str(first / "snapshot.h5")


def test_restart_with_config_uses_the_config(fake_sim, config_file, tmp_path, capsys):
    first = tmp_path / "first"
    run_cli(capsys, "run", config_file, "--out", first, "-q")
    other = tmp_path / "other.yaml"
    other.write_text(CONFIG_TEXT.replace("volume: 0.05", "pressure: -5.0"))
    code, _, _ = run_cli(capsys, "run", other, "--restart", first / "snapshot.h5", "--out", tmp_path / "b", "-q")
    assert code == 0
    assert fake_sim.calls[-1]["scene"].pressure == -5.0
    assert fake_sim.calls[-1]["restart"] is not None


def test_restart_in_place_with_overwrite(fake_sim, config_file, tmp_path, capsys):
    out_dir = tmp_path / "out"
    run_cli(capsys, "run", config_file, "--out", out_dir, "-q")
    code, _, err = run_cli(capsys, "run", "--restart", out_dir / "snapshot.h5", "--out", out_dir, "--overwrite", "-q")
    assert code == 0, err
    read_snapshot(out_dir / "snapshot.h5")


def test_restart_missing_snapshot(fake_sim, tmp_path, capsys):
    code, _, err = run_cli(capsys, "run", "--restart", tmp_path / "nope.h5", "--out", tmp_path / "out")
    assert code == 2
    assert "nope.h5" in assert_one_line_error(err)


def test_restart_from_non_snapshot(fake_sim, tmp_path, capsys):
    bogus = tmp_path / "bogus.h5"
    bogus.write_text("not hdf5")
    code, _, err = run_cli(capsys, "run", "--restart", bogus, "--out", tmp_path / "out")
    assert code == 2
    assert "not an HDF5 file" in assert_one_line_error(err)


def test_duration_formatting():
    assert cli.format_duration(12.5) == "12.5 s"
    assert cli.format_duration(125) == "2 min 05 s"
    assert cli.format_duration(3725) == "1 h 02 min 05 s"
    assert cli.format_duration(math.nan) == "n/a"


def test_too_large_a_grid_is_one_line_exit_2(tmp_path, capsys, monkeypatch):
    """Not the fake simulator: the real one refuses before allocating, and the CLI says so in one line."""
    from phasefield import grid as gridmod

    monkeypatch.setattr(gridmod, "available_memory", lambda: 2**20)
    cfg = tmp_path / "big.yaml"
    cfg.write_text(
        "spheres:\n  - {center: [0, 0, -1.05], radius: 1, contact_angle: 30}\n"
        "  - {center: [0, 0, 1.05], radius: 1, contact_angle: 30}\nliquid: {volume: 0.05}\n"
        "grid: {axisymmetric: false}\n"
    )
    assert cli.main(["run", str(cfg), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("phasefield: error: grid.spacing:") and "GiB" in err[0]
    assert not (tmp_path / "out" / "result.json").exists()


# --------------------------------------------------------------------------
# exit codes and warnings (the conventions of a command-line science tool)
# --------------------------------------------------------------------------


def test_a_warning_is_printed_once_and_strict_makes_it_fail(fake_sim, config_file, tmp_path, capsys):
    code, _, err = run_cli(capsys, "run", config_file, "--out", tmp_path / "a")
    assert code == 0 and err.count("grid is coarse") == 1
    code, _, err = run_cli(capsys, "run", config_file, "--out", tmp_path / "b", "--strict")
    assert code == 1 and err.count("grid is coarse") == 1


def test_exit_status():
    assert cli.exit_status(True, None, [], strict=True) == 0
    assert cli.exit_status(False, None, [], strict=False) == 1
    assert cli.exit_status(True, {"target_confirmed": False}, [], strict=False) == 1
    assert cli.exit_status(True, {"target_confirmed": True}, ["w"], strict=False) == 0
    assert cli.exit_status(True, None, ["w"], strict=True) == 1


@pytest.mark.parametrize("axisymmetric", [True, False])
def test_a_run_that_does_not_converge_exits_1_and_says_so_once(axisymmetric, tmp_path, capsys):
    """The real solver, stopped after 5 iterations: the results are written, the exit code is 1, and
    the non-convergence is said once (summary on stdout, one warning on stderr)."""
    cfg = tmp_path / "scene.yaml"
    cfg.write_text(
        CONFIG_TEXT + f"grid: {{cells_per_meniscus: 8, axisymmetric: {str(axisymmetric).lower()}}}\n"
        "solver: {max_iterations: 5}\n"
    )
    code, out, err = run_cli(capsys, "run", cfg, "--out", tmp_path / "out", "--quiet")
    assert code == 1
    assert read_json(tmp_path / "out" / "result.json")["converged"] is False
    warnings = [line for line in err.splitlines() if "warning" in line]
    assert len(warnings) == len(set(warnings)) and sum("converge" in w for w in warnings) == 1, err


def test_python_dash_m_phasefield():
    done = subprocess.run([sys.executable, "-m", "phasefield", "--help"], capture_output=True, text=True)
    assert done.returncode == 0 and "usage: phasefield" in done.stdout and "export" in done.stdout
    done = subprocess.run(
        [sys.executable, "-m", "phasefield", "run", "no-such-file.yaml", "--out", "x"], capture_output=True, text=True
    )
    assert done.returncode == 2 and done.stderr.strip().count("\n") == 0 and "no-such-file.yaml" in done.stderr

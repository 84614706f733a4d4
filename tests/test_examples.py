"""The examples run (at smoke size) and meet their own tolerance; every script answers ``--help``.

Each example compares what it simulates with an exact or independent value and returns 1 when the
comparison fails, so a smoke run is a physics test at a coarse grid and a loose tolerance.  The
scripts of ``validation/`` and ``benchmarks/`` take minutes to hours; here only their command line is
checked (they import, parse their arguments and describe themselves).
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((ROOT / "examples").glob("*.py"))
SCRIPTS = sorted((ROOT / "validation").glob("*.py")) + sorted((ROOT / "benchmarks").glob("*.py"))
#: smoke runs that take longer than the default tier affords (each still well under a minute)
SLOW_EXAMPLES = {"trimer.py", "pull_off_rupture.py", "funicular_study.py"}


def load(path: Path):
    """The script at ``path`` as a module (its ``if __name__ == "__main__"`` block not run)."""
    spec = importlib.util.spec_from_file_location(f"_script_{path.parent.name}_{path.stem}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_example_and_script_is_collected():
    assert [p.name for p in EXAMPLES] == [
        "funicular_study.py",
        "pendular_bridge.py",
        "pressure_bridge.py",
        "pull_off_rupture.py",
        "trimer.py",
    ]
    assert len(SCRIPTS) >= 19  # the globs find the scripts: validation/ and benchmarks/ hold 19


@pytest.mark.parametrize("path", SCRIPTS + EXAMPLES, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_help(path, capsys):
    with pytest.raises(SystemExit) as stop:
        load(path).main(["--help"])
    assert stop.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith("usage:") and len(out.splitlines()) > 2


@pytest.mark.parametrize(
    "path",
    [pytest.param(p, marks=pytest.mark.slow) if p.name in SLOW_EXAMPLES else p for p in EXAMPLES],
    ids=lambda p: p.name,
)
def test_example_smoke_run_meets_its_tolerance(path, capsys):
    status = load(path).main(["--smoke"])
    out = capsys.readouterr().out
    assert status == 0, out

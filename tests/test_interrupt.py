"""A run killed mid-way (SIGTERM from a scheduler, Ctrl-C) leaves a readable, resumable snapshot.

The run is a real ``phasefield run`` in a child process whose tolerances are zero, so it relaxes until its
energy is flat to round-off (seconds); it checkpoints at every check (``--checkpoint-every 0``) and is
signalled once its first checkpoint exists.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pytest
import yaml
from _tiers import sample

from phasefield.cli import main
from phasefield.io.snapshot import read_snapshot

SCENE = {
    "spheres": [
        {"center": [0, 0, -1.04], "radius": 1.0, "contact_angle": 20},
        {"center": [0, 0, 1.04], "radius": 1.0, "contact_angle": 20},
    ],
    "liquid": {"volume": 0.04},
}
# the 3-D grid, fine enough to be still relaxing seconds after the first checkpoint (an (r, z) run of the
# coaxial pair would be over in a fraction of a second; at 40 cells per meniscus the preconditioned solver
# reaches the round-off of the energy in about 140 iterations, a few seconds; at 64 it runs about 18 s on one
# thread)
GRID = {"cells_per_meniscus": 64, "axisymmetric": False}


def _start(tmp_path, name):
    endless = dict(
        SCENE,
        grid=GRID,
        solver={"energy_tol": 0, "pressure_tol": 0, "force_tol": 0, "check_every": 5, "max_iterations": 10**7},
    )
    cfg = tmp_path / f"{name}.yaml"
    cfg.write_text(yaml.safe_dump(endless))
    out = tmp_path / name
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "phasefield.cli",
            "run",
            str(cfg),
            "--out",
            str(out),
            "--quiet",
            "--checkpoint-every",
            "0",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )
    deadline = time.monotonic() + 120
    while not (out / "snapshot.h5").exists():
        if proc.poll() is not None or time.monotonic() > deadline:
            proc.kill()
            pytest.fail(f"the run never wrote a checkpoint: {proc.communicate()}")
        time.sleep(0.05)
    time.sleep(1.0)  # let it iterate past the first checkpoint
    assert proc.poll() is None, proc.communicate()
    return proc, out


@pytest.mark.slow
@pytest.mark.parametrize(
    "sig,code", sample([(signal.SIGTERM, 143), (signal.SIGINT, 130)], 2), ids=["SIGTERM", "SIGINT"]
)
def test_killed_run_leaves_a_resumable_snapshot(tmp_path, sig, code):
    proc, out = _start(tmp_path, "run")
    proc.send_signal(sig)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == code, stderr
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in stderr, stderr
    assert "resume with: phasefield run --restart" in lines[0]
    # the snapshot is complete and holds the state of the last check, not of the first checkpoint
    snap = read_snapshot(out / "snapshot.h5")
    assert snap.measures.get("interrupted") is True
    assert snap.iteration > 5
    assert not [p.name for p in out.iterdir() if p.name not in ("snapshot.h5",)], "a temporary file was left"
    # resume with ordinary tolerances: the run converges to the bridge's volume from the saved state
    cfg = tmp_path / "scene.yaml"
    cfg.write_text(yaml.safe_dump(dict(SCENE, grid=GRID)))
    assert (
        main(["run", str(cfg), "--restart", str(out / "snapshot.h5"), "--out", str(out), "--overwrite", "--quiet"]) == 0
    )
    data = json.loads((out / "result.json").read_text())
    assert data["converged"] is True and data["iterations"] > snap.iteration
    assert data["volume"] == pytest.approx(0.04, rel=1e-8)


def test_a_recorded_signal_stops_a_relaxation_at_its_next_check():
    """A signal whose KeyboardInterrupt was lost (raised inside a weakref callback) is raised again at the
    next convergence check; with none recorded the same relaxation runs to its end."""
    from phasefield import interrupts
    from phasefield.equilibrium import relax_scene
    from phasefield.io.config import load_scene

    scene = load_scene({**SCENE, "grid": {"cells_per_meniscus": 10}})
    interrupts.record(signal.SIGTERM)
    try:
        with pytest.raises(KeyboardInterrupt):
            relax_scene(scene)
    finally:
        interrupts.clear()
    assert relax_scene(scene).converged

"""Whole-process start-up: a fresh Python process that imports phasefield, loads its cached kernels and
solves one coarse bridge on the (r, z) grid, timed from outside (wall clock, best and median of
--repeat), with the phases timed inside the process; and the same process for `phasefield run` of a
coaxial scene (which also measures the shape on the revolved field and writes result.json and the
snapshot); and, as the floor set by the dependencies, a process that only imports numba and scipy.linalg
(numba's first compiled call imports the latter for its BLAS probe), and one that calls a single cached
numba function (numba's own start: its registries and the cache).  Run it twice: the first run may
compile the kernels into numba's cache.

The processes run with Python's bytecode cache on, as on an installed system: an environment that sets
PYTHONDONTWRITEBYTECODE (this project's sandbox does) makes every fresh process compile the sources of
phasefield again (0.25 s measured), which a user's installation does not pay.

    python benchmarks/startup.py

It prints the table of docs/startup.txt (docs/performance.md, "Start-up").  Cost: about half a minute on 2 cores
(each fresh process takes 0.5-1.3 s, five rounds of four processes and six CLI runs).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

PHASES = r"""
import time
t0 = time.perf_counter()
from phasefield.builders import two_spheres
t1 = time.perf_counter()
from phasefield import axisymmetric
t2 = time.perf_counter()
scene = two_spheres(30.0, 0.1, volume=0.1, grid={"cells_per_meniscus": 14, "axisymmetric": True})
first = axisymmetric.relax_coaxial(scene)
t3 = time.perf_counter()
second = axisymmetric.relax_coaxial(scene)
t4 = time.perf_counter()
import json, sys
json.dump({"import phasefield (numpy, yaml)": t1 - t0, "import the solver (numba)": t2 - t1,
           "first solve (cache loads)": t3 - t2, "second solve": t4 - t3,
           "force": float(first.axial_forces[0])}, sys.stdout)
"""

FLOOR = "import numba, scipy.linalg"

TRIVIAL = """import numba

@numba.njit(cache=True)
def one(x):
    return x + 1.0
"""
CACHED_CALL = "import trivial_kernel; trivial_kernel.one(1.0)"  # trivial_kernel.py's folder on PYTHONPATH

SCENE = """spheres:
  - {center: [0, 0, -1.05], radius: 1.0, contact_angle: 30}
  - {center: [0, 0,  1.05], radius: 1.0, contact_angle: 30}
liquid: {volume: 0.1}
grid: {axisymmetric: true, cells_per_meniscus: 14}
"""


ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


def wall(cmd, env=ENV):
    t = time.perf_counter()
    out = subprocess.run(cmd, capture_output=True, text=True, check=True, env=env)
    return time.perf_counter() - t, out.stdout


def _console_script():
    """The ``phasefield`` console script beside this interpreter (where pip installed it)."""
    script = Path(sys.executable).with_name("phasefield")
    if not script.exists():
        raise SystemExit(f"no console script at {script}: install phasefield (pip install -e .) first")
    return str(script)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)
    tmp_kernel = tempfile.TemporaryDirectory()
    Path(tmp_kernel.name, "trivial_kernel.py").write_text(TRIVIAL)
    kernel_env = dict(ENV, PYTHONPATH=os.pathsep.join(p for p in (tmp_kernel.name, ENV.get("PYTHONPATH")) if p))
    cached_call = [sys.executable, "-c", CACHED_CALL]
    wall([sys.executable, "-c", PHASES])  # fill numba's and Python's caches if they are empty
    wall(cached_call, kernel_env)
    api, phases, floor, numba_floor = [], [], [], []
    for _ in range(args.repeat):
        t, out = wall([sys.executable, "-c", PHASES])
        api.append(t)
        phases.append(json.loads(out))
        # the floor set by the dependencies alone: numba's first use imports scipy.linalg (its BLAS probe),
        # and its first call loads its registries and the cache
        floor.append(wall([sys.executable, "-c", FLOOR])[0])
        numba_floor.append(wall(cached_call, kernel_env)[0])
    tmp_kernel.cleanup()
    with tempfile.TemporaryDirectory() as tmp:
        cfg = Path(tmp) / "bridge.yaml"
        cfg.write_text(SCENE)
        cli = []
        for k in range(args.repeat + 1):
            t, _ = wall(
                [sys.executable, "-m", "phasefield.cli", "run", str(cfg), "--out", str(Path(tmp) / f"r{k}"), "--quiet"]
            )
            cli.append(t)
        cli = cli[1:]
        # the README's first example, as a user types it (the console script) and through python -m
        example = Path(__file__).resolve().parents[1] / "configs" / "pendular.yaml"
        first, first_m = [], []
        for k in range(args.repeat + 1):
            out = str(Path(tmp) / f"e{k}")
            first.append(wall([_console_script(), "run", str(example), "--out", out, "--quiet"])[0])
            first_m.append(
                wall([sys.executable, "-m", "phasefield", "run", str(example), "--out", out + "m", "--quiet"])[0]
            )
        first, first_m = first[1:], first_m[1:]
    print(f"fresh process, best of {args.repeat} (median):")
    print(
        f"  python -c 'import numba, scipy.linalg'   {min(floor):.2f} s ({statistics.median(floor):.2f} s)"
        "   (the dependencies' floor)"
    )
    print(
        f"  one cached numba function, called        {min(numba_floor):.2f} s "
        f"({statistics.median(numba_floor):.2f} s)   (numba's own start)"
    )
    print(f"  import + solve one (r, z) bridge (API)   {min(api):.2f} s ({statistics.median(api):.2f} s)")
    print(f"  phasefield run of the same scene (CLI)   {min(cli):.2f} s ({statistics.median(cli):.2f} s)")
    print(
        f"  phasefield run configs/pendular.yaml     {min(first):.2f} s ({statistics.median(first):.2f} s)"
        "   (the README's first example)"
    )
    print(f"  python -m phasefield run (the same)      {min(first_m):.2f} s ({statistics.median(first_m):.2f} s)")
    print("phases inside the API process (median):")
    for key in phases[0]:
        if key != "force":
            print(f"  {key:34s} {statistics.median(p[key] for p in phases):.3f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Whole-process start-up: a fresh Python process that imports phasefield, loads its cached kernels and
solves one coarse bridge on the (r, z) grid, timed from outside (wall clock, best and median of
--repeat), with the phases timed inside the process; and the same process for `phasefield run` of a
coaxial scene (which also measures the shape on the revolved field and writes result.json and the
snapshot); and, as the floor set by the dependencies, a process that only imports numba and scipy.linalg
(numba's first compiled call imports the latter for its BLAS probe).  Run it twice: the first run may
compile the kernels into numba's cache.

    python scripts/startup.py
"""
from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

PHASES = r"""
import time
t0 = time.perf_counter()
from phasefield.scenes import two_spheres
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

SCENE = """spheres:
  - {center: [0, 0, -1.05], radius: 1.0, contact_angle: 30}
  - {center: [0, 0,  1.05], radius: 1.0, contact_angle: 30}
liquid: {volume: 0.1}
grid: {axisymmetric: true, cells_per_meniscus: 14}
"""


def wall(cmd):
    t = time.perf_counter()
    out = subprocess.run(cmd, capture_output=True, text=True, check=True)
    return time.perf_counter() - t, out.stdout


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)
    wall([sys.executable, "-c", PHASES])          # fill numba's cache if it is empty
    api, phases, floor = [], [], []
    for _ in range(args.repeat):
        t, out = wall([sys.executable, "-c", PHASES])
        api.append(t)
        phases.append(json.loads(out))
        # the floor set by the dependencies alone: numba's first use imports scipy.linalg (its BLAS probe)
        floor.append(wall([sys.executable, "-c", FLOOR])[0])
    with tempfile.TemporaryDirectory() as tmp:
        cfg = Path(tmp) / "bridge.yaml"
        cfg.write_text(SCENE)
        cli = []
        for k in range(args.repeat + 1):
            t, _ = wall([sys.executable, "-m", "phasefield.cli", "run", str(cfg), "--out", str(Path(tmp) / f"r{k}"),
                         "--quiet"])
            cli.append(t)
        cli = cli[1:]
    print(f"fresh process, best of {args.repeat} (median):")
    print(f"  python -c 'import numba, scipy.linalg'   {min(floor):.2f} s ({statistics.median(floor):.2f} s)"
          "   (the dependencies' floor)")
    print(f"  import + solve one (r, z) bridge (API)   {min(api):.2f} s ({statistics.median(api):.2f} s)")
    print(f"  phasefield run of the same scene (CLI)   {min(cli):.2f} s ({statistics.median(cli):.2f} s)")
    print("phases inside the API process (median):")
    for key in phases[0]:
        if key != "force":
            print(f"  {key:34s} {statistics.median(p[key] for p in phases):.3f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())

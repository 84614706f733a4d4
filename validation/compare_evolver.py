"""phasefield against Surface Evolver on the same two-sphere bridges, at matched force accuracy.

Both sides are scored against the exact Young-Laplace bridge (phasefield.exact).  Evolver solves one
symmetric eighth of the bridge (validation/evolver/bridge_eighth.fe: mirror planes as constraints,
the wetted cap as contact-line integrals), started from a cylinder holding the volume, and every refinement level ends with two Hessian (Newton) steps; its force is the neck force
2 pi r_n - pi r_n^2 dp of the whole bridge.  Its time at level k is Evolver's own clock after
level k (the levels before it are part of the cost), and the whole process is timed too.
phasefield solves the same bridge on the axisymmetric (r, z) grid (phasefield.axisymmetric) from
its own initial lens, at a range of cells per meniscus length; its time is the wall time of
``relax_coaxial`` (grid, relaxation, measures) in a process whose JIT cache is warm.  The start-up
of a fresh process (imports and the cached JIT) is measured separately.

Every time is the best of ``--repeat`` (3) runs.  For each target force error (1% and 0.3%) the table gives the cheapest setting on each side that
meets it on that case, both times and their ratio (ours / Evolver's).

    python validation/compare_evolver.py            # skips cleanly when `evolver` is not installed

It prints the table of docs/compare_evolver.txt (docs/validation.md, "Against Surface Evolver").  Cost: under a minute
on 2 cores (there the 40 phasefield solves took 1.3 s together, each timed 3 times; Evolver's levels 0-4
take hundredths of a second each).  Evolver is driven through phasefield.evolver; install it on
Debian/Ubuntu with ``apt-get install -y --no-install-recommends evolver-nox``.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time

from phasefield import evolver

MODEL = evolver.template("bridge_eighth.fe")
CASES = [(30.0, 0.1, 0.1), (60.0, 0.1, 0.0), (30.0, 0.01, 0.1), (10.0, 0.01, 0.0)]
LEVELS = (8, 10, 12, 14, 17, 20, 24, 28, 34, 40)
TARGETS = (0.01, 0.003)


def evolver_run(theta, volume, gap, levels):
    """Run the eighth model through ``levels`` refinements from the cylinder holding the volume
    (:func:`phasefield.evolver.cylinder_guess`); returns (rows, process wall time), rows = [(level,
    vertices, force, pressure, clock_s)]."""
    cmds = ["lev := 0", "g 5", "hessian", "hessian", "report"]
    cmds += evolver.refinement_commands(levels, after=["report"]) + ["q"]
    out, wall = evolver.run(evolver.bridge_datafile(MODEL, theta, volume, gap), cmds, timeout=600)
    rows = [
        (int(r["level"]), int(r["vertices"]), r["force"], r["pressure"], r["seconds"])
        for r in evolver.records(out, "RESULT")
    ]
    if not rows:
        raise RuntimeError("Evolver printed no result:\n" + (out[-2000:] if out is not None else "(timed out)"))
    return rows, wall


def ours_run(theta, volume, gap, level, repeat=1):
    """(force, pressure, best wall time of ``repeat`` solves, result) on the (r, z) grid."""
    from phasefield import axisymmetric
    from phasefield.builders import two_spheres

    scene = two_spheres(theta, gap, volume=volume, grid={"cells_per_meniscus": level})
    walls = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        res = axisymmetric.relax_coaxial(scene)
        walls.append(time.perf_counter() - t0)
    return 0.5 * (res.axial_forces[0] - res.axial_forces[1]), res.laplace_pressure, min(walls), res


def startup_time():
    """Wall time of a fresh process that imports phasefield and solves one coarse bridge (warm JIT cache)."""
    code = (
        "import time; t=time.perf_counter(); from phasefield import axisymmetric; "
        "from phasefield.builders import two_spheres; t1=time.perf_counter(); "
        "axisymmetric.relax_coaxial(two_spheres(30.0, 0.1, volume=0.1, grid={'cells_per_meniscus': 10})); "
        "print(t1-t, time.perf_counter()-t1)"
    )
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    total = time.perf_counter() - t0
    imp, solve = (float(x) for x in out.split())
    return total, imp, solve


def cheapest(rows, target):
    """(setting, time, error) of the first row (rows in increasing cost) with |error| <= target."""
    for setting, err, t in rows:
        if abs(err) <= target:
            return setting, t, err
    return None


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--evolver-levels", type=int, default=4)
    ap.add_argument("--repeat", type=int, default=3, help="best of this many timings on both sides")
    args = ap.parse_args(argv)
    if not evolver.available():
        print(
            "compare_evolver: Surface Evolver (`evolver`) is not installed; skipping "
            "(apt-get install -y --no-install-recommends evolver-nox)"
        )
        return 0
    from phasefield.exact import young_laplace as yl

    ours_run(30.0, 0.1, 0.1, 10)  # compile / load the JIT cache before timing
    total, imp, solve = startup_time()
    print(f"fresh-process start-up: {total:.3f} s wall (imports {imp:.3f} s, first coarse solve {solve:.3f} s)\n")
    summary = []
    for theta, volume, gap in CASES:
        ex = yl.bridge_fixed_volume(volume, gap, theta)
        print(f"case theta={theta:g} V={volume:g} gap={gap:g}: exact F={ex.force:.6f} dp={ex.laplace_pressure:.6f}")
        runs = [evolver_run(theta, volume, gap, args.evolver_levels) for _ in range(args.repeat)]
        ev = [min(rows, key=lambda row: row[4]) for rows in zip(*(r[0] for r in runs))]
        ev_wall = min(r[1] for r in runs)
        ev_rows = []
        for lev, nv, f, dp, clock in ev:
            err = f / ex.force - 1
            ev_rows.append((f"level {lev} ({nv} vertices)", err, clock))
            print(
                f"  evolver  level {lev}  vertices {nv:6d}  force err {100 * err:+8.3f}%  "
                f"dp err {100 * (dp - ex.laplace_pressure) / max(abs(ex.laplace_pressure), 1):+8.3f}%  "
                f"clock {clock:.4f} s"
            )
        print(f"  evolver  whole process {ev_wall:.3f} s")
        our_rows = []
        for level in LEVELS:
            f, dp, wall, res = ours_run(theta, volume, gap, level, repeat=args.repeat)
            err = f / ex.force - 1
            our_rows.append((f"{level} cells/meniscus ({res.grid.n_active} cells)", err, wall))
            print(
                f"  ours     {level:3d} cells/meniscus  cells {res.grid.n_active:6d}  force err {100 * err:+8.3f}%  "
                f"dp err {100 * (dp - ex.laplace_pressure) / max(abs(ex.laplace_pressure), 1):+8.3f}%  "
                f"time {wall:.4f} s  iterations {res.iterations}"
            )
        for target in TARGETS:
            summary.append(((theta, volume, gap), target, cheapest(ev_rows, target), cheapest(our_rows, target)))
        print()
    print(
        f"{'case':>18} {'target':>7} {'evolver setting':>26} {'time s':>8} {'ours setting':>32} {'time s':>8} "
        f"{'ratio':>6}"
    )
    for case, target, e, o in summary:
        name = "{:g}deg V{:g} g{:g}".format(*case)
        es = f"{e[0]:>26} {e[1]:8.4f}" if e else f"{'not reached':>26} {'':>8}"
        os_ = f"{o[0]:>32} {o[1]:8.4f}" if o else f"{'not reached':>32} {'':>8}"
        ratio = f"{o[1] / e[1]:6.2f}" if e and o else f"{'':>6}"
        print(f"{name:>18} {100 * target:6.1f}% {es} {os_} {ratio}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""A pull-off sweep in Surface Evolver, done level by level, beside phasefield's (r, z) pull-off.

Both pull two equal spheres apart from gap 0.05 in steps of 0.02 and locate where the bridge
breaks to step / 64: by bisection, or (phasefield's pull-off, and the Evolver rows marked "secant")
with trials either side of the zero of the lowest eigenvalue predicted by the secant through the two
last stable states (phasefield.studies.rupture.next_trial), bisecting where no zero is predicted inside
the bracket; the secant rows report that zero.  The reference is the exact physical rupture: the onset of the
antisymmetric mode (phasefield.exact.unequal.antisymmetric_onset) where there is one, else the fold.

Evolver (one process, validation/evolver/bridge_quarter.fe: a quarter of the bridge with no mid-plane
mirror, refined to ``level`` with Hessian steps) moves the upper sphere by changing the gap
parameter, re-converges with `g 5; hessian; hessian` from the previous state, and counts the
Hessian's negative eigenvalues (`eigenprobe 0`).  The first step with a negative eigenvalue
brackets the rupture, which is then bisected the same way.  The rows "level k, fresh" do the same
sweep with every state solved afresh in its own Evolver process: from the cylinder holding the
volume at that gap, refined level by level to k, each level finished with Hessian steps (one solve
of compare_evolver.py); their time is the sum of Evolver's clocks.  In the "secant" rows each state
also reports Evolver's lowest Hessian eigenvalue (``ritz(-0.001, 1)``, 1-2 ms a state), so the same
refinement as phasefield's can be used.  Evolver cannot change topology, so its
rupture is this stability limit; past a fold its Newton steps keep returning a surface, and the
count is all it has.

Two times per row.  "cpu s" is what the comparison rests on: Evolver's ``clock`` is its process's CPU
time (a state under a 2-core load read 0.07-0.09 s on its clock against 0.09-0.18 s of wall time), so
phasefield's is its CPU time too (``time.process_time``, all threads; its (r, z) kernels are serial),
and a noisy machine moves neither much.  "wall s" is the wall time: for Evolver the sum over its
processes, start-up included; for phasefield that of the call.  phasefield's rows time ``pull_off`` in
a warm process (the scene's sweep through ``run_sweep``: every state relaxed and fully measured, shape
measures included), with its stability test (the default: the lowest eigenvalue of
the constrained Hessian, as Evolver's) and, in the rows marked "topology", without it (only the change
of topology ends the bridge).  The rows "8+14" are ``extrapolated_rupture``: the pull-offs at 8 and 14
cells per meniscus, extrapolated with order 2 where the fold governs (their time is that of both).  Each
time is the best of ``--repeat`` runs (default 3; the CPU and the wall minima are taken separately).

    python validation/compare_evolver_sweep.py          # skips the Evolver rows without `evolver`
    python validation/compare_evolver_sweep.py --repeat 5

It prints the table of docs/compare_evolver_sweep.txt (docs/validation.md, "Against Surface Evolver"); the
wall time of a repeat is the sum of the table's rows (docs/notes/measurement-history.md has the figures).
Evolver is driven through phasefield.evolver.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from phasefield import evolver

MODEL = evolver.template("bridge_quarter.fe")
CASES = [(60.0, 0.01), (30.0, 0.01)]
START, STEP = 0.05, 0.02

SWEEP = """
{levels}
stable_gap := gap
tol := {step}/64
found := 0
nsteps := 0
while found == 0 do {{
  gap := gap + {step}; zc := 1 + gap/2; recalc; g 5; hessian; hessian; eigenprobe 0; nsteps := nsteps + 1;
  if eigenneg > 0 then found := 1 else stable_gap := gap
}}
hi := gap
lo := stable_gap
while hi - lo > tol do {{
  gap := (lo + hi)/2; zc := 1 + gap/2; recalc; g 5; hessian; hessian; eigenprobe 0; nsteps := nsteps + 1;
  if eigenneg > 0 then hi := gap else lo := gap
}}
printf "RUPTURE lo %.8g hi %.8g steps %d clock %g\\n", lo, hi, nsteps, clock
q
"""


def _run_evolver(theta, volume, gap, level, commands, timeout):
    """(Evolver's stdout or None on a timeout, the wall time of its process) for the quarter model at ``gap``
    started from the cylinder holding ``volume``, running ``commands`` (with ``{levels}``: the refinements
    up to ``level``)."""
    levels = "\n".join(evolver.refinement_commands(level))
    return evolver.run(
        evolver.bridge_datafile(MODEL, theta, volume, gap), commands.format(levels=levels), timeout=timeout
    )


def evolver_sweep(theta, volume, level):
    """(rupture gap, states relaxed, Evolver clock s, process wall s) of the continued pull-off, or None."""
    out, wall = _run_evolver(theta, volume, START, level, SWEEP.replace("{step}", repr(STEP)), 600)
    found = evolver.records(out, "RUPTURE")
    if not found:
        return None
    r = found[0]
    return 0.5 * (r["lo"] + r["hi"]), int(r["steps"]), r["clock"], wall


STATE = """
{levels}
eigenprobe 0
neg := eigenneg
{ritz}
printf "STATE negative %d low %.10g clock %g\\n", neg, {lowest}, clock
q
"""


def evolver_state(theta, volume, gap, level, lowest=False):
    """(stable?, lowest eigenvalue or None, Evolver clock s, process wall s) of one state solved from its own cylinder,
    refined level by level with Hessian steps (the per-solve protocol of compare_evolver.py), or None if
    Evolver failed.  ``lowest``: also the lowest eigenvalue of the Hessian (``ritz``, 1-2 ms a state)."""
    commands = STATE.replace("{ritz}", "ritz(-0.001, 1)" if lowest else "").replace(
        "{lowest}", "eigenvalues[1]" if lowest else "0"
    )
    out, wall = _run_evolver(theta, volume, gap, level, commands, 120)
    found = evolver.records(out, "STATE")
    if not found:
        return None
    r = found[0]
    return r["negative"] == 0, r["low"] if lowest else None, r["clock"], wall


def evolver_sweep_level_by_level(theta, volume, level, secant=False):
    """The same pull-off with every state solved afresh, level by level (:func:`evolver_state`):
    (rupture gap, states, summed Evolver clock s, summed process wall s), or None where a state failed.  With ``secant`` the
    bracket is refined as phasefield's pull-off refines it (:func:`phasefield.studies.rupture.next_trial`:
    trials either side of the zero of the lowest eigenvalue predicted from the two last stable states),
    with Evolver's lowest eigenvalue of every state, and the predicted zero is reported."""
    from phasefield.studies.rupture import eigenvalue_root, next_trial

    total, walls, states = 0.0, 0.0, 0
    eigen = {}

    def stable(gap):
        nonlocal total, walls, states
        r = evolver_state(theta, volume, gap, level, lowest=secant)
        if r is None:
            raise RuntimeError(gap)
        total += r[2]
        walls += r[3]
        states += 1
        if secant:
            eigen[gap] = r[1]
        return r[0]

    try:
        gap = START
        if not stable(gap):
            return None
        while True:
            if not stable(gap + STEP):
                lo, hi = gap, gap + STEP
                break
            gap += STEP
            if gap > START + 2.0:
                return None
        guided = 0
        while hi - lo > STEP / 64:
            if secant:
                mid, kind = next_trial({g: v for g, v in eigen.items() if v > 0}, lo, hi, STEP / 64, guided)
                guided += kind == "refinement"
            else:
                mid = 0.5 * (lo + hi)
            if stable(mid):
                lo = mid
            else:
                hi = mid
    except RuntimeError:
        return None
    root = eigenvalue_root({g: v for g, v in eigen.items() if v > 0}, lo, hi) if secant else None
    return (0.5 * (lo + hi) if root is None else root), states, total, walls


def main(argv=None):
    import argparse

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=3, help="time each sweep this many times, keep the best")
    args = ap.parse_args(argv)
    from phasefield.builders import two_spheres
    from phasefield.exact import young_laplace as yl
    from phasefield.exact.unequal import antisymmetric_onset
    from phasefield.studies.pull_off import extrapolated_rupture, pull_off

    have = evolver.available()
    if not have:
        print("compare_evolver_sweep: Surface Evolver is not installed; its rows are skipped")
    pull_off(
        two_spheres(30.0, START, volume=0.01, grid={"cells_per_meniscus": 8}), step=0.1, max_displacement=0.3
    )  # load the JIT cache before timing
    print(
        f"{'theta':>5} {'V':>5} {'exact rupture':>14} {'tool':>9} {'setting':>22} {'rupture gap':>11} "
        f"{'error':>8} {'states':>6} {'cpu s':>6} {'wall s':>7}"
    )
    for theta, volume in CASES:
        onset = antisymmetric_onset(volume, theta)
        exact = onset if onset is not None else yl.rupture_gap(volume, theta).gap
        kind = "onset" if onset is not None else "fold"
        rows = []
        if have:
            for level in (2, 3):
                runs = [evolver_sweep(theta, volume, level) for _ in range(args.repeat)]
                r = min(runs, key=lambda x: x[2]) if all(runs) else None
                rows.append(("evolver", f"level {level}", *(r if r else (None,) * 4)))
            # every state from its own cylinder, refined level by level (as one solve of compare_evolver.py)
            for level, secant in ((1, False), (2, False), (3, False), (2, True), (3, True)):
                runs = [evolver_sweep_level_by_level(theta, volume, level, secant) for _ in range(args.repeat)]
                r = min(runs, key=lambda x: x[2]) if all(runs) else None
                rows.append(
                    ("evolver", f"level {level}, fresh{', secant' if secant else ''}", *(r if r else (None,) * 4))
                )

        def timed(run):
            """(result, best CPU time, best wall time) of ``--repeat`` calls."""
            cpu = wall = np.inf
            for _ in range(args.repeat):
                c0, w0 = time.process_time(), time.perf_counter()
                out = run()
                cpu, wall = min(cpu, time.process_time() - c0), min(wall, time.perf_counter() - w0)
            return out, cpu, wall

        est, cpu, wall = timed(
            lambda: extrapolated_rupture(
                two_spheres(theta, START, volume=volume, grid={"cells_per_meniscus": 14}),
                step=STEP,
                max_displacement=2.0,
            )
        )
        rows.append(
            (
                "phasefield",
                f"8+14, {'extrapolated' if est.extrapolated else 'as found'}",
                est.rupture_gap,
                len(est.fine.steps) + len(est.coarse.steps),
                cpu,
                wall,
            )
        )
        for cells, stability in ((8, False), (8, True), (14, False), (14, True), (22, False), (22, True)):
            res, cpu, wall = timed(
                lambda: pull_off(
                    two_spheres(theta, START, volume=volume, grid={"cells_per_meniscus": cells}),
                    step=STEP,
                    max_displacement=2.0,
                    stability=stability,
                )
            )
            rows.append(
                (
                    "phasefield",
                    f"{cells} cells{'' if stability else ', topology'}",
                    res.rupture_gap,
                    len(res.steps),
                    cpu,
                    wall,
                )
            )
        for tool, setting, gap, n, cpu, wall in rows:
            if gap is None:
                print(f"{theta:5g} {volume:5g} {exact:9.4f} {kind:>4} {tool:>9} {setting:>22} {'failed':>11}")
                continue
            print(
                f"{theta:5g} {volume:5g} {exact:9.4f} {kind:>4} {tool:>9} {setting:>22} {gap:11.4f} "
                f"{100 * (gap / exact - 1):+7.2f}% {n:6d} {cpu:6.2f} {wall:7.2f}",
                flush=True,
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Where a pulled bridge really breaks: the symmetric fold against the onset of the antisymmetric
mode, found independently by Surface Evolver and by the (r, z) pull-off of phasefield.

Between two equal spheres the mirror-symmetric bridge exists up to the fold of its family (the
largest gap, phasefield.exact.rupture_gap).  It can lose stability earlier to a mode that moves
liquid from one sphere to the other.  This script finds, for each (contact angle, volume):

* the fold (exact Young-Laplace solver), and the exact onset of the antisymmetric mode
  (phasefield.exact.unequal.antisymmetric_onset: where the Jacobian of the unmirrored shooting
  problem turns singular along the symmetric family);
* Evolver: the smallest gap at which the Hessian of the symmetric bridge has a negative
  eigenvalue (``eigenprobe 0``), on one quarter of the bridge with no mid-plane mirror
  (validation/evolver/bridge_quarter.fe, refinement level 3 with Hessian steps), by bisection to 1e-3;
* phasefield: the rupture gap of the (r, z) pull-off (phasefield.studies.pull_off.pull_off), which has
  no mid-plane mirror either, at 22 cells per meniscus.

    python validation/asymmetric_stability.py           # skips the Evolver column without `evolver`

It prints the table of docs/asymmetric_stability.txt (docs/validation.md, "Where a pulled bridge breaks"),
and tests/test_exact_axisymmetric.py checks the exact onsets against its Evolver column.  Cost: six
pull-offs (their times are printed) and, with Evolver, a bisection of about ten level-3 solves per onset.  The Evolver models are driven through phasefield.evolver.
"""

from __future__ import annotations

import argparse
import sys
import time

from phasefield import evolver

MODEL = evolver.template("bridge_quarter.fe")
CASES = [(60.0, 0.01), (60.0, 0.05), (45.0, 0.01), (35.0, 0.01), (30.0, 0.01), (0.0, 0.05)]


def evolver_negative_modes(theta, volume, gap, level=3):
    """Number of negative eigenvalues of the Hessian of the relaxed quarter bridge (None if Evolver failed)."""
    cmds = evolver.refinement_commands(level) + ["eigenprobe 0", "q"]
    out, _ = evolver.run(evolver.bridge_datafile(MODEL, theta, volume, gap), cmds, timeout=300)
    return evolver.negative_eigenvalues(out)


def evolver_onset(theta, volume, lo, hi, tol=1e-3):
    """Smallest gap in [lo, hi] with a negative mode (bisection), or None if none at hi."""
    if not evolver_negative_modes(theta, volume, hi):
        return None
    if evolver_negative_modes(theta, volume, lo):
        return lo
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        n = evolver_negative_modes(theta, volume, mid)
        if n is None:
            return None
        lo, hi = (lo, mid) if n else (mid, hi)
    return 0.5 * (lo + hi)


def main(argv=None):
    argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter).parse_args(argv)
    from phasefield.builders import two_spheres
    from phasefield.exact import young_laplace as yl
    from phasefield.exact.unequal import antisymmetric_onset
    from phasefield.studies.pull_off import pull_off

    have_evolver = evolver.available()
    if not have_evolver:
        print("asymmetric_stability: Surface Evolver is not installed; the Evolver column is skipped")
    print(
        f"{'theta':>5} {'V':>5} {'fold gap':>9} {'exact onset':>12} {'Evolver onset':>14} {'phasefield rupture':>19} "
        f"{'pf vs fold':>10} {'pf vs onset':>11} {'pf time s':>9}"
    )
    for theta, volume in CASES:
        fold = yl.rupture_gap(volume, theta).gap
        exact = antisymmetric_onset(volume, theta) if theta >= 5.0 else None
        onset = evolver_onset(theta, volume, 0.5 * fold, 0.995 * fold) if have_evolver else None
        t0 = time.perf_counter()
        res = pull_off(
            two_spheres(theta, 0.05, volume=volume, grid={"cells_per_meniscus": 22}), step=0.02, max_displacement=2.0
        )
        wall = time.perf_counter() - t0
        rg = res.rupture_gap
        ev = f"{onset:14.4f}" if onset is not None else f"{'none < fold' if have_evolver else 'n/a':>14}"
        ex = f"{exact:12.4f}" if exact is not None else f"{'none':>12}"
        vs = f"{100 * (rg / exact - 1):+10.2f}%" if exact is not None else f"{'':>11}"
        print(
            f"{theta:5g} {volume:5g} {fold:9.4f} {ex} {ev} {rg:19.4f} {100 * (rg / fold - 1):+9.2f}% {vs} {wall:9.1f}",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Three spheres: their pendular rings coalesce into one funicular trimer as the spheres close in.

Physics.  Three equal spheres with their centres on an equilateral triangle each hold a pendular ring
of liquid with each neighbour: three separate bodies, each keeping its own volume (the liquid cannot
cross the dry sphere surface between them) and its own Laplace pressure.  As the spheres approach, the
menisci of the rings grow towards the centre of the triangle; when they meet, the three rings merge
into one body that wets all three spheres, a funicular trimer, with a single pressure.  That change of
topology is not a small perturbation of the rings: the merged body spreads over a larger wetted area at
a weaker suction, and pulls each sphere harder towards the others.  No closed-form solution exists;
what can be checked is the bookkeeping (the total volume conserved to round-off, the number of bodies,
which spheres each one wets) and the direction of the forces (towards the centroid, by symmetry).

The sweep (``phasefield.studies.sweep.run_sweep``) moves the three spheres towards their centroid in steps that
shrink each gap by 0.04 (configs/trimer_coalesce.yaml, 0.08 of liquid per ring, contact angle
10 deg), relaxes each state from the last on the 3-D grid, and reports the merger as a "coalescence"
event.  ``grid.mirror_swaps: true`` keeps the mirror plane that swaps two spheres, halving the box.

What it shows: three pendular rings at the larger gaps, one trimer at gap 0.04, and the force on each
sphere, which grows at the merger.

Cost on 2 cores: about 2 min at 10 cells per meniscus (four states, gaps 0.16 to 0.04); ``--smoke``
(the last step only, gap 0.08 to 0.04, at the same 10 cells) about a minute.  A coarser grid gets the
topology wrong: at 6 cells the three rings are already one trimer at gap 0.08, at 8 cells they merge
only partly at 0.04.

    python examples/trimer.py
    python examples/trimer.py --smoke
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from phasefield.builders import triangle_centers
from phasefield.io.config import load_scene, read_config_file
from phasefield.studies.sweep import run_sweep

CONFIG = Path(__file__).resolve().parents[1] / "configs" / "trimer_coalesce.yaml"
STEP_GAP = 0.04  # each gap shrinks by this much per step


def scene(start_gap, end_gap, cells_per_meniscus):
    """configs/trimer_coalesce.yaml with the spheres ``start_gap`` apart, swept inwards to ``end_gap``."""
    cfg = read_config_file(CONFIG)
    for sphere, center in zip(cfg["spheres"], triangle_centers(start_gap)):
        sphere["center"] = [float(x) for x in center]
    cfg["grid"].update(cells_per_meniscus=cells_per_meniscus, mirror_swaps=True)
    step = STEP_GAP / np.sqrt(3.0)  # a centre moves this far to shrink a gap by STEP_GAP
    cfg["sweep"].update(step=step, max_displacement=(start_gap - end_gap) / np.sqrt(3.0) + 1e-9)
    return load_scene(cfg)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--smoke", action="store_true", help="a coarse grid and one step only")
    args = ap.parse_args(argv)
    cells, start = (10, 0.08) if args.smoke else (10, 0.16)

    res = run_sweep(scene(start, 0.04, cells))
    print(f"three unit spheres, contact angle 10 deg, V 0.24 in all, {cells} cells per meniscus; F in sigma R")
    print(f"{'gap':>5} {'bodies':>6} {'morphology':>28} {'volumes':>20} {'|F| each':>9} {'dp':>7}")
    for rec in res.steps:
        shapes = ", ".join(sorted({b["morphology"] for b in rec["bodies"]}))
        volumes = " ".join(f"{b['volume']:.3f}" for b in rec["bodies"])
        forces = np.linalg.norm(np.array(rec["forces"]), axis=1)
        print(
            f"{rec['gaps']['0-1']:5.2f} {len(rec['bodies']):6d} {shapes:>28} {volumes:>20} {forces.mean():9.4f} "
            f"{rec['laplace_pressure']:7.3f}"
        )
    for event in res.events:
        print(f"event: {event['type']} ({event['what']}) at displacement {event['displacement']:.4f}")
    last = res.steps[-1]
    merged = [b["spheres"] for b in last["bodies"]] == [[0, 1, 2]]
    conserved = abs(last["volume"] / 0.24 - 1) < 1e-9
    print(f"one body wetting all three spheres at the end: {merged}; volume conserved: {conserved}")
    return 0 if merged and conserved else 1


if __name__ == "__main__":
    sys.exit(main())

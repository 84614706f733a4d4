"""The funicular study: three spheres pulled apart with one funicular body or three pendular rings between them.

Physics.  Three equal spheres (radius R, contact angle θ) with their centres on an equilateral triangle hold a
volume V of liquid, either as one funicular body wetting all three or as three pendular rings of V/3 each (the
reference study: Wang, Gallo, François, Gabrieli, Lambert, Powder Technology 305 (2017) 89-98).  Two motions
pull them apart quasi-statically: spheres 1 and 2 radially away from the centroid with sphere 0 fixed, or all
three.  At fixed volume each body keeps its liquid; the capillary force on each sphere, the Laplace pressure
(the suction is its opposite) and the energy follow the shape.  As the gaps open, the funicular body loses the
bridge between the moving spheres, splits into rings and the rings break: each event is located by bisection.
A ring that a split leaves between two spheres is an axisymmetric two-sphere bridge: from there on the sweep
takes each state from the exact bridge of the ring's volume (``sweep.exact_rings``, :mod:`phasefield.studies.rings`),
which breaks at its exact fold or antisymmetric onset, and compares the grid's last state with the exact one at
the same place (the hand-over).  The ruptures are compared with Lian's law D = (1 + θ/2) V^(1/3) (Lian, Thornton
& Adams 1993).

What it does.  It runs the study ``examples/funicular_study.yaml`` in ``--study DIR`` (or reads what a run of it
has finished: the study is resumable), then writes to ``--figures DIR`` (default ``docs/funicular``):

* ``force_distance.png`` / ``.csv``: the force on the fixed sphere 0 and on the moving sphere 1 against the gap
  between spheres 0 and 1, funicular against rings at equal total volume, one panel per contact angle
  (``force_distance_all``: the same of the motion of all three);
* ``pressure_distance.png``: the Laplace pressure of every body against the same gap (``_all`` likewise);
* ``ruptures.png`` / ``ruptures.csv``: the gap at the first rupture (the bridge between the moving spheres) and
  at the last (the rings on sphere 0) against the volume, with the fitted criterion, the exact fold of a ring of
  the volume it held and Lian's law for a ring of V/3;
* ``criterion.txt``: the rupture criterion D/R = (a + b θ)(V/R^3)^c fitted to the first and to the last
  rupture, with its residuals, and what broke each ring;
* ``handover.csv``: at every hand-over from the grid to the exact rings, the grid's force, ring pressures and
  energy against the exact ones (a check of the 3-D grid on the study's own ring states);
* ``branches.csv``: where both starts were run, the energy of each branch at the start and which is lower, and
  the volume above which the funicular body has the lower energy at each contact angle (interpolated).

With ``--pressure-study DIR`` it does the same for ``examples/funicular_study_pressure.yaml`` (the trimer at fixed
Laplace pressure, funicular against rings at equal pressure): ``force_distance_pressure.png`` / ``.csv``,
``volume_distance_pressure.png`` (the liquid the bodies hold at that pressure), ``ruptures_pressure.csv`` (each
sweep's first and last rupture, the last against the exact end of a ring's stable branch at that pressure) and
``handover_pressure.csv``.

Only the points a run has finished enter the figures; the note ``--figures``/``status.txt`` lists what is
missing.  ``--smoke`` runs a tiny study (one contact angle and volume, both starts, a coarse grid, two steps) in
a temporary folder and checks what must hold whatever the resolution: the forces on the three spheres add up to
zero (no external body touches the liquid), each branch keeps its total volume, and the fixed sphere is pulled
towards the moving pair.

    phasefield study examples/funicular_study.yaml --out runs/funicular_study
    python examples/funicular_study.py --study runs/funicular_study
    python examples/funicular_study.py --study runs/funicular_study --pressure-study runs/funicular_study_pressure
    python examples/funicular_study.py --smoke
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
STUDY = HERE / "funicular_study.yaml"
DOCS = HERE.parent / "docs" / "funicular"
ANGLE, VOLUME, INITIAL, MOVE = "spheres.*.contact_angle", "liquid.volume", "liquid.initial", "sweep.move"
TWO = "[1, 2]"  # the motion of spheres 1 and 2 (sphere 0 fixed), as study.csv writes it
ALL = "[0, 1, 2]"  # all three pulled radially
PRESSURE = "liquid.pressure"
PRESSURE_STUDY = HERE / "funicular_study_pressure.yaml"


def read_rows(path: Path) -> list[dict]:
    """The rows of a study table (empty when the file does not exist yet)."""
    if not path.exists():
        return []
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def number(text):
    """A table's cell as a float (NaN when empty)."""
    return float(text) if text not in ("", None) else math.nan


def lian_gap(volume, contact_angle_deg):
    """Lian, Thornton & Adams (1993): the rupture gap of a pendular bridge, D/R = (1 + θ/2)(V/R^3)^(1/3)."""
    return (1.0 + 0.5 * math.radians(contact_angle_deg)) * volume ** (1.0 / 3.0)


def criterion(x, a, b, c):
    """D/R = (a + b θ)(V/R^3)^c, θ in radians: ``x`` = (θ, V)."""
    theta, volume = x
    return (a + b * theta) * volume**c


def fit_criterion(theta_deg, volume, gap):
    """Least squares of :func:`criterion` in the gaps: (a, b, c), their standard errors, the rms residual."""
    from scipy.optimize import curve_fit

    x = (np.radians(np.asarray(theta_deg, float)), np.asarray(volume, float))
    p, cov = curve_fit(criterion, x, np.asarray(gap, float), p0=(1.0, 0.5, 1.0 / 3.0))
    residual = np.asarray(gap) - criterion(x, *p)
    return p, np.sqrt(np.diag(cov)), float(np.sqrt(np.mean(residual**2)))


def ruptures_of(sweep: dict) -> list[dict]:
    """The ruptures of a sweep.json in order, each with its displacement, gaps, events and the volume of the body
    that broke (from the last state before it)."""
    steps = sorted(sweep["steps"], key=lambda r: r["displacement"])
    out = []
    for rup in sweep.get("ruptures") or []:
        before = [s for s in steps if s["displacement"] <= rup["bracket"][0] + 1e-12]
        pairs = [tuple(e["spheres"]) for e in rup["events"] if e.get("spheres") and len(e["spheres"]) == 2]
        held = None
        if before and pairs:
            i, j = pairs[0]
            bodies = [b for b in before[-1]["bodies"] if set(b.get("spheres", ())) == {i, j}]
            held = bodies[0]["volume"] if bodies else None
        out.append({**rup, "pairs": pairs, "body_volume": held})
    return out


def collect(study_dir: Path, study) -> dict:
    """What the finished points of ``study`` in ``study_dir`` give: per point its values, states and ruptures."""
    points = {}
    for p in study.points:
        path = study_dir / "points" / p.id / "sweep.json"
        if not path.exists():
            continue
        data = json.loads(path.read_text(encoding="utf-8"))
        if not data.get("complete"):
            continue
        points[p.id] = {
            "values": p.values,
            "steps": data["steps"],
            "ruptures": ruptures_of(data),
            "handovers": (data["settings"].get("exact_rings") or {}).get("handovers", []),
            "wall_time_s": data.get("wall_time_s"),
        }
    return points


def _curves(points, motion=None, level=VOLUME):
    """(θ, level, initial) -> states sorted by displacement, of the points with this motion (None: every
    point; a study that does not vary the motion has the scene's); ``level`` the varied key of the liquid."""
    out = {}
    for pt in points.values():
        v = pt["values"]
        if motion is not None and json.dumps(v.get(MOVE, [1, 2])) != motion:
            continue
        key = (float(v[ANGLE]), float(v[level]), v[INITIAL])
        out[key] = sorted(pt["steps"], key=lambda r: r["displacement"])
    return out


#: the figures of each motion: (motion as study.csv writes it, the suffix of its files, its title)
MOTIONS = ((TWO, "", "spheres 1 and 2 pulled away from the centroid"), (ALL, "_all", "all three pulled radially"))


def write_force_distance(points, out: Path, motion=TWO, suffix="", title=MOTIONS[0][2], level=VOLUME):
    """force_distance{suffix}.png/.csv and pressure_distance{suffix}.png/.csv of one motion (``level``:
    ``liquid.volume``, or ``liquid.pressure`` for a study at fixed pressure)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    curves = _curves(points, motion, level)
    short = "volume" if level == VOLUME else "pressure"
    rows = []
    for (theta, value, initial), steps in sorted(curves.items()):
        for s in steps:
            f = np.asarray(s["forces"])
            rows.append(
                {
                    "contact_angle": theta,
                    short: value,
                    "initial": initial,
                    "displacement": s["displacement"],
                    "gap_0-1": s["gaps"]["0-1"],
                    "gap_1-2": s["gaps"]["1-2"],
                    "F0": float(np.linalg.norm(f[0])),
                    "F1": float(np.linalg.norm(f[1])),
                    "F_total": float(np.linalg.norm(f.sum(axis=0))),
                    "liquid_volume": s.get("volume"),
                    "laplace_pressures": " ".join(
                        "" if b["laplace_pressure"] is None else f"{b['laplace_pressure']:.6g}" for b in s["bodies"]
                    ),
                    "bodies": " ".join(f"{b.get('morphology')}{b.get('spheres')}" for b in s["bodies"]),
                    "model": s.get("model", "grid"),
                    "converged": int(bool(s["converged"])),
                }
            )
    if not rows:
        return rows
    _write_csv(out / f"force_distance{suffix}.csv", rows)
    thetas = sorted({k[0] for k in curves})
    values = sorted({k[1] for k in curves})
    colours = dict(zip(values, plt.cm.viridis(np.linspace(0.0, 0.85, len(values)))))
    tag = "V" if level == VOLUME else "Δp"
    second = "volume" if level != VOLUME else "pressure"
    for name, quantity, label in (
        ("force_distance", lambda s: np.linalg.norm(np.asarray(s["forces"])[[0, 1]], axis=1), "|F| / σR"),
        (
            f"{second}_distance",
            (
                (lambda s: np.array([b["laplace_pressure"] for b in s["bodies"] if b["laplace_pressure"] is not None]))
                if level == VOLUME
                else (lambda s: np.array([s["volume"]]))
            ),
            "Δp R / σ" if level == VOLUME else "V / R³ (all bodies)",
        ),
    ):
        fig, axes = plt.subplots(1, len(thetas), figsize=(4.2 * len(thetas), 3.6), squeeze=False)
        for ax, theta in zip(axes[0], thetas):
            for (t, value, initial), steps in sorted(curves.items()):
                if t != theta:
                    continue
                style = "-" if initial == "funicular" else "--"
                gap = [s["gaps"]["0-1"] for s in steps]
                if name == "force_distance":
                    vals = np.array([quantity(s) for s in steps])
                    ax.plot(gap, vals[:, 0], style, color=colours[value], label=f"{tag} {value:g} {initial}, sphere 0")
                    ax.plot(gap, vals[:, 1], style, color=colours[value], marker=".", ms=3, lw=0.8)
                else:
                    for g, s in zip(gap, steps):
                        p = quantity(s)
                        ax.plot([g] * len(p), p, "o" if initial == "funicular" else "x", color=colours[value], ms=3)
            ax.set_title(f"θ = {theta:g}°")
            ax.set_xlabel("gap between spheres 0 and 1 / R")
            ax.set_ylabel(label)
        if name == "force_distance":
            axes[0][0].legend(fontsize=6)
        fig.suptitle(
            f"{title}\nsolid: funicular start, dashed: three rings"
            + ("; dots: sphere 1" if name == "force_distance" else ""),
            fontsize=9,
        )
        fig.tight_layout()
        fig.savefig(out / f"{name}{suffix}.png", dpi=120)
        plt.close(fig)
    return rows


def _sweep_ends(pt):
    """A point's rupture columns (what its start relaxed into: "funicular", one body over the three, or "rings",
    as a funicular start at a small volume drains into rings and a rings start at a large one merges into the
    body; its first and last rupture), its last rupture and that one's pair; None for a sweep without a
    rupture."""
    rup = pt["ruptures"]
    if not rup:
        return None
    start = min(pt["steps"], key=lambda r: r["displacement"])
    first, last = rup[0], rup[-1]
    pair = last["pairs"][0] if last["pairs"] else None
    columns = {
        "start_state": "funicular" if any(len(b["spheres"]) >= 3 for b in start["bodies"]) else "rings",
        "first_displacement": first["displacement"],
        "first_gap_1-2": first["gaps"]["1-2"],
        "first_events": "; ".join(e.get("what", e["type"]) + str(e.get("spheres")) for e in first["events"]),
        "last_displacement": last["displacement"],
        "last_pair": "" if pair is None else f"{pair[0]}-{pair[1]}",
        "last_gap": None if pair is None else last["gaps"][f"{pair[0]}-{pair[1]}"],
        "ruptures": len(rup),
    }
    return columns, last, pair


def write_ruptures(points, out: Path) -> list[str]:
    """ruptures.png/.csv and criterion.txt; returns the criterion's lines."""
    from phasefield.exact.young_laplace import rupture_gap

    rows = []
    for pt in points.values():
        v = pt["values"]
        motion = json.dumps(v[MOVE])
        ends = _sweep_ends(pt)
        if ends is None:
            continue
        columns, last, pair = ends
        ring = last["body_volume"]
        theta = float(v[ANGLE])
        rows.append(
            {
                "motion": "spheres 1, 2" if motion == TWO else "all three",
                "contact_angle": theta,
                "volume": float(v[VOLUME]),
                "initial": v[INITIAL],
                **columns,
                "ring_volume": ring,
                "last_by": last.get("by"),
                "exact_ring_fold_gap": None if ring is None else rupture_gap(ring, theta).gap,
                "lian_gap_ring_V/3": lian_gap(float(v[VOLUME]) / 3.0, theta),
            }
        )
    rows.sort(key=lambda r: (r["motion"] != "spheres 1, 2", r["initial"], r["contact_angle"], r["volume"]))
    _write_csv(out / "ruptures.csv", rows)
    lines = []
    for motion in ("spheres 1, 2", "all three"):
        # the funicular body's ruptures: the sweeps whose start is one body over the three spheres
        funicular = [
            r for r in rows if r["motion"] == motion and r["initial"] == "funicular" and r["start_state"] == "funicular"
        ]
        last_key = "last rupture (gap 0-1)" if motion == "spheres 1, 2" else "last rupture"
        for which, key in (("first rupture (gap 1-2)", "first_gap_1-2"), (last_key, "last_gap")):
            which = f"{motion} pulled, {which}"
            data = [r for r in funicular if r[key] is not None]
            if len({r["contact_angle"] for r in data}) < 2 or len({r["volume"] for r in data}) < 2 or len(data) < 4:
                lines.append(
                    f"{which}: not fitted ({len(data)} sweeps; two angles, two volumes and four sweeps are needed)"
                )
                continue
            p, err, rms = fit_criterion(
                [r["contact_angle"] for r in data], [r["volume"] for r in data], [r[key] for r in data]
            )
            lines.append(
                f"{which}: D/R = ({p[0]:.4f} ± {err[0]:.4f} + ({p[1]:.4f} ± {err[1]:.4f}) θ) (V/R^3)^({p[2]:.4f} ± "
                f"{err[2]:.4f}), θ in radians; rms residual {rms:.4f} R over {len(data)} sweeps"
            )
    checked = [r for r in rows if r["exact_ring_fold_gap"] is not None and r["last_gap"] is not None]
    for r in checked:
        # a ring solved exactly breaks at its fold or, before it, at its antisymmetric onset; one on the grid
        # where the rings are not separate (they touch) breaks where the grid has it
        lines.append(
            f"{r['motion']} pulled, ring {r['last_pair']} of θ {r['contact_angle']:g}°, V {r['volume']:g} "
            f"({r['initial']}): it held "
            f"{r['ring_volume']:.4f} and broke at gap {r['last_gap']:.4f} ({r['last_by']}); the fold of that ring "
            f"is at {r['exact_ring_fold_gap']:.4f} ({100 * (r['last_gap'] / r['exact_ring_fold_gap'] - 1):+.1f}%)"
        )
    (out / "criterion.txt").write_text("\n".join(lines) + "\n", encoding="utf-8")
    _plot_ruptures([r for r in rows if r["motion"] == "spheres 1, 2"], out)
    return lines


def write_pressure_ruptures(points, out: Path) -> list[str]:
    """ruptures_pressure.csv of the study at fixed pressure and its lines: each sweep's first and last rupture
    and, for the last (a ring on sphere 0), the exact end of the ring's stable branch at that pressure."""
    from phasefield.studies.rings import _pressure_breaks_at

    rows, lines = [], []
    for pt in points.values():
        v = pt["values"]
        ends = _sweep_ends(pt)
        if ends is None:
            continue
        columns, last, pair = ends
        start = min(pt["steps"], key=lambda r: r["displacement"])
        theta, dp = float(v[ANGLE]), float(v[PRESSURE])
        end, by = _pressure_breaks_at(dp, theta, 1.0)
        rows.append(
            {
                "contact_angle": theta,
                "pressure": dp,
                "initial": v[INITIAL],
                "start_volume": start["volume"],
                **columns,
                "last_by": last.get("by"),
                "exact_ring_end_gap": end,
                "exact_ring_end_by": by,
            }
        )
    rows.sort(key=lambda r: (r["initial"], r["contact_angle"], r["pressure"]))
    _write_csv(out / "ruptures_pressure.csv", rows)
    for r in rows:
        lines.append(
            f"fixed pressure {r['pressure']:g}, θ {r['contact_angle']:g}° ({r['initial']} start, {r['start_state']} "
            f"at the start, V {r['start_volume']:.4f}): first rupture at gap 1-2 {r['first_gap_1-2']:.4f}, last at gap "
            f"{r['last_pair']} {r['last_gap']:.4f} ({r['last_by']}; the exact ring's end {r['exact_ring_end_gap']:.4f},"
            f" {r['exact_ring_end_by']})"
        )
    return lines


def write_handovers(points, out: Path, name="handover.csv", level=VOLUME) -> list[str]:
    """handover.csv: every comparison of the grid's rings with the exact ones where the exact description took
    over, and a line with the largest differences."""
    rows = []
    for pt in points.values():
        v = pt["values"]
        for h in pt["handovers"]:
            pressures = h.get("laplace_pressure") or {}
            rows.append(
                {
                    "contact_angle": float(v[ANGLE]),
                    ("volume" if level == VOLUME else "pressure"): float(v[level]),
                    "initial": v[INITIAL],
                    "move": json.dumps(v.get(MOVE, [1, 2])),
                    "displacement": h["displacement"],
                    "force_difference": h["force"],
                    "pressure_difference_max": max((abs(x) for x in pressures.values()), default=None),
                    # at fixed pressure each ring holds what the pressure gives: its volume is what differs
                    "volume_difference_max": max((abs(x) for x in (h.get("volume") or {}).values()), default=None),
                    "energy_difference": h["energy"],
                    "energy_difference_per_area": h.get("energy_per_area"),
                }
            )
    key = "volume" if level == VOLUME else "pressure"
    rows.sort(key=lambda r: (r["contact_angle"], r[key], r["initial"], r["move"]))
    _write_csv(out / name, rows)
    if not rows:
        return ["no hand-over from the grid to the exact rings yet"]

    def worst(key):
        vals = [abs(r[key]) for r in rows if r[key] is not None]
        return f"{100 * max(vals):.2f}% (median {100 * float(np.median(vals)):.2f}%)" if vals else None

    # at fixed volume a ring's pressure is what differs, at fixed pressure its volume
    parts = [("force", "force_difference")]
    parts.append(
        ("ring pressures", "pressure_difference_max") if level == VOLUME else ("ring volumes", "volume_difference_max")
    )
    parts += [("energy", "energy_difference"), ("energy per σ A_lg", "energy_difference_per_area")]
    found = [f"{what} within {worst(key)}" for what, key in parts if worst(key) is not None]
    where = "" if level == VOLUME else "at fixed pressure, "
    return [f"{where}the grid's rings against the exact ones at {len(rows)} hand-overs: " + ", ".join(found)]


def _plot_ruptures(rows, out: Path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if not rows:
        return
    fig, ax = plt.subplots(figsize=(6, 4))
    thetas = sorted({r["contact_angle"] for r in rows})
    colours = dict(zip(thetas, plt.cm.plasma(np.linspace(0.0, 0.8, len(thetas)))))
    vv = np.linspace(0.05, max(r["volume"] for r in rows) * 1.1, 50)
    for theta in thetas:
        sel = sorted(
            (r for r in rows if r["contact_angle"] == theta and r["start_state"] == "funicular"),
            key=lambda r: r["volume"],
        )
        c = colours[theta]
        for key, marker, which in (("first_gap_1-2", "o-", "first (gap 1-2)"), ("last_gap", "s-", "last (gap 0-1)")):
            if sel:
                gaps = [r[key] for r in sel]
                ax.plot([r["volume"] for r in sel], gaps, marker, color=c, label=f"θ {theta:g}°: {which}")
        ax.plot(vv, [lian_gap(v / 3.0, theta) for v in vv], ":", color=c, lw=0.8)
    ax.set_xlabel("V / R³ (total)")
    ax.set_ylabel("gap at rupture / R")
    ax.set_title("one body at the start, spheres 1 and 2 pulled\ndotted: Lian's law for a ring of V/3", fontsize=9)
    ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(out / "ruptures.png", dpi=120)
    plt.close(fig)


def write_branches(study_dir: Path, out: Path) -> list[str]:
    """branches.csv of the start of every sweep (the two-sphere motion) and the crossover volumes."""
    rows = [
        r
        for r in read_rows(study_dir / "branches.csv")
        if number(r["displacement"]) == 0.0 and r.get(MOVE, TWO) == TWO and r.get("energy_difference")
    ]
    rows.sort(key=lambda r: (number(r[ANGLE]), number(r[VOLUME])))
    _write_csv(out / "branches.csv", rows)
    lines = []
    for theta in sorted({number(r[ANGLE]) for r in rows}):
        one = [number(r[VOLUME]) for r in rows if number(r[ANGLE]) == theta and r.get("same_morphology") == "1"]
        if one:
            lines.append(
                f"θ {theta:g}°: both starts end in one state at V = "
                + ", ".join(f"{v:g}" for v in one)
                + " (the rings coalesce, or the body splits into them)"
            )
        sel = [r for r in rows if number(r[ANGLE]) == theta and r.get("same_morphology") != "1"]
        if not sel:
            continue
        v = np.array([number(r[VOLUME]) for r in sel])
        de = np.array([number(r["energy_difference"]) for r in sel])
        cross = [
            v[k] - de[k] * (v[k + 1] - v[k]) / (de[k + 1] - de[k])
            for k in range(len(v) - 1)
            if np.sign(de[k]) != np.sign(de[k + 1])
        ]
        where = ", ".join(f"{x:.3f}" for x in cross) if cross else "none in the volumes run"
        lines.append(
            f"θ {theta:g}°: E_funicular - E_rings at the start = "
            + ", ".join(f"{d:+.4f} (V {x:g})" for x, d in zip(v, de))
            + f"; the funicular body is the lower above V = {where}"
        )
    return lines


def _write_csv(path: Path, rows: list[dict]):
    from phasefield.io.results import atomic_target

    columns = []
    for r in rows:
        columns.extend(k for k in r if k not in columns)
    with atomic_target(path, suffix=".csv") as tmp:
        with open(tmp, "w", newline="", encoding="utf-8") as f:
            w = csv.writer(f, lineterminator="\n")
            w.writerow(columns)
            for r in rows:
                w.writerow(["" if r.get(k) is None else r.get(k) for k in columns])


def smoke() -> int:
    """A tiny study on a coarse grid; the checks of the module docstring."""
    from phasefield.study import load_study, run_study

    study = load_study(
        {
            "scene": str(HERE / "funicular_trimer.yaml"),
            "vary": {
                ANGLE: [20],
                VOLUME: [0.2],
                INITIAL: ["funicular", "rings"],
                MOVE: [[1, 2]],
                "grid.cells_per_meniscus": [7],
                "sweep.max_displacement": [0.1],
                "sweep.stop_when_apart": [False],
            },
        }
    )
    ok = True
    with tempfile.TemporaryDirectory() as tmp:
        summary = run_study(study, tmp, workers=1, progress=False)
        print(f"smoke study: {summary.finished} points finished, {len(summary.failed)} failed")
        ok &= not summary.failed
        points = collect(Path(tmp), study)
        for pt in points.values():
            for s in pt["steps"]:
                f = np.asarray(s["forces"])
                total = float(np.linalg.norm(f.sum(axis=0)) / np.linalg.norm(f, axis=1).max())
                volume = float(s["volume"])
                # sphere 0 is pulled towards the moving pair: along -y, where spheres 1 and 2 lie
                towards = f[0, 1] < 0
                print(
                    f"{pt['values'][INITIAL]:9s} displacement {s['displacement']:.3f}: |sum F| / max|F| {total:.1e}, "
                    f"volume {volume:.6f}, F0_y {f[0, 1]:+.4f}"
                )
                # the lattice breaks translation invariance, and each state is converged to its tolerances:
                # the forces add up to zero within 1e-4 of the largest (a wrong term in one sphere's force
                # would leave a sum of its own size)
                ok &= total < 1e-4 and abs(volume / 0.2 - 1.0) < 1e-6 and bool(towards)
        ok &= len(points) == 2
        # the figures and tables of this study (one angle: the criterion is not fitted)
        figures = Path(tmp) / "figures"
        figures.mkdir()
        write_force_distance(points, figures)
        lines = write_ruptures(points, figures) + write_handovers(points, figures) + write_branches(Path(tmp), figures)
        print("\n".join(lines))
        made = sorted(p.name for p in figures.iterdir())
        print("made:", ", ".join(made))
        ok &= {"force_distance.png", "pressure_distance.png", "ruptures.png", "criterion.txt"} <= set(made)
    print("ok" if ok else "FAILED")
    return 0 if ok else 1


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--study", type=Path, help="the study's folder (run there first unless --figures-only)")
    ap.add_argument(
        "--figures", type=Path, default=DOCS, help="where the figures and tables go (default docs/funicular)"
    )
    ap.add_argument("--figures-only", action="store_true", help="do not run the study: use what its folder holds")
    ap.add_argument(
        "--pressure-study",
        type=Path,
        help="the folder of examples/funicular_study_pressure.yaml as well (run there first unless --figures-only)",
    )
    ap.add_argument("--workers", type=int, default=None, help="worker processes of the local cluster")
    ap.add_argument("--smoke", action="store_true", help="a tiny study on a coarse grid, checked")
    args = ap.parse_args(argv)
    if args.smoke:
        return smoke()
    if args.study is None:
        ap.error("--study DIR is required (or --smoke)")
    from phasefield.study import load_study, run_study

    study = load_study(STUDY)
    if not args.figures_only:
        run_study(study, args.study, workers=args.workers, progress=True)
    args.figures.mkdir(parents=True, exist_ok=True)
    points = collect(args.study, study)
    for motion, suffix, title in MOTIONS:
        write_force_distance(points, args.figures, motion, suffix, title)
    lines = write_ruptures(points, args.figures) + write_handovers(points, args.figures)
    lines += write_branches(args.study, args.figures)
    missing = [p for p in study.points if p.id not in points]
    status = [f"{len(points)} of {len(study.points)} points finished"] + [
        "missing: " + ", ".join(f"{k} = {json.dumps(v)}" for k, v in p.values.items()) for p in missing
    ]
    if args.pressure_study is not None:
        at_pressure = load_study(PRESSURE_STUDY)
        if not args.figures_only:
            run_study(at_pressure, args.pressure_study, workers=args.workers, progress=True)
        pressure_points = collect(args.pressure_study, at_pressure)
        write_force_distance(
            pressure_points, args.figures, None, "_pressure", "at fixed pressure, spheres 1 and 2 pulled", PRESSURE
        )
        lines += write_pressure_ruptures(pressure_points, args.figures)
        lines += write_handovers(pressure_points, args.figures, "handover_pressure.csv", level=PRESSURE)
        status.append(f"at fixed pressure: {len(pressure_points)} of {len(at_pressure.points)} points finished")
        status += [
            "missing at fixed pressure: " + ", ".join(f"{k} = {json.dumps(v)}" for k, v in p.values.items())
            for p in at_pressure.points
            if p.id not in pressure_points
        ]
    (args.figures / "status.txt").write_text("\n".join(status + lines) + "\n", encoding="utf-8")
    print("\n".join(status[:1] + lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Surface Evolver model of the equilateral funicular trimer: force, Laplace pressure, areas, energy.

Three equal unit spheres (surface tension 1) with centres on an equilateral triangle in z = 0, their
surfaces ``gap`` apart, share one liquid body of volume V that wets each with contact angle theta.
Evolver solves one twelfth of it (validation/evolver/trimer_twelfth.fe: the wedge z >= 0 between the
mirror x = 0 through sphere 0 and the bisector mirror of spheres 0 and 2; mirrors as constraints,
the wetted cap of sphere 0 as contact-line integrals, one-sided guards that keep the vertices outside
the sphere and the contact line in the wedge; its header gives the derivation).  This script writes
the wedge's starting mesh (a Coons patch between four guessed corners, ``--ns`` x ``--nt``
quadrilaterals, by default about square, each split into four triangles by Evolver), and, in a
separate Evolver process for every level k = 0..``--levels``, relaxes it (gradient steps with vertex
averaging and equiangulation, then Newton steps to convergence), refines it k times (each level
refined, averaged, equiangulated and again relaxed by Newton steps until the energy changes by less
than 1e-11 per wedge), and measures

* the Laplace pressure (the volume constraint's multiplier),
* the force on one sphere, towards the centroid (attractive positive), by virtual work: all three
  spheres moved radially by +-dcs at fixed volume, each relaxed by Newton steps, F = (1/3) dE/dc by
  the central difference -- with two cross-checks, the pull across the bisector mirror planes
  (tension along the free surface's trace less pressure times the liquid's section) and pressure
  plus tension on the sphere itself (Young's angle at the contact line),
* the liquid-gas area A_lg, the wetted area per sphere A_wet, the energy E = A_lg - cos(theta) 3 A_wet,
  the height h_axis of the free surface on the z axis (the centre of the pore; it stays positive
  for a funicular body),
* the Newton steps of the last level and the energy change of the last one,
* the whole-process wall time of that Evolver run (start-up, the levels below, the force).

A level counts only where every Newton solve (the level's and the force's two) converged, the Hessian
stayed positive definite and no vertex lies inside sphere 0 or outside the wedge.  Per case it prints one row per level, a Richardson
extrapolation of the last two levels (error ~ h^2, i.e. 1/4 per refinement; its error estimate is
the larger of the difference from the last level and the change of the extrapolation between the
last two pairs), the ratio of the last two level-to-level changes (4 for an h^2 error), and the time
to reach 1% in force: the whole-process time of the cheapest level whose force lies within 1% of the
extrapolated value.

Checks: (a, ``--check``) the same model with a pendular ring's mesh (the bridge of spheres 0 and 2
alone, at small V) against the exact Young-Laplace bridge of phasefield.exact (energy, pressure, the
three forces, areas of one bridge); it passes where the extrapolation lies within 0.5% and the finest
level within 1% of every exact value.  (b, every level, column ``chk V``) the body's volume recomputed
from the dumped mesh without Evolver's constraint integrals, by the divergence theorem with another
field ((0, 0, z) instead of r/3) and quadratures over the cap and the thin strips between the contact
line's chords and the sphere; the cap area likewise (in the JSON).

    python validation/compare_evolver_trimer.py                       # the main case, levels 0-3
    python validation/compare_evolver_trimer.py --all --levels 4 --check --json out.json
    python validation/compare_evolver_trimer.py --case 20,0.05,0.3 --levels 2
    python validation/compare_evolver_trimer.py --all --levels 4 --phasefield   # docs/validation.md's table
    python validation/compare_evolver_trimer.py --all --phasefield --fixed-pressure \
        --from-json docs/compare_evolver_trimer.json                            # and at fixed pressure

With ``--phasefield`` each case is also solved by phasefield at its default settings and its force, pressure,
energy and areas are printed against Evolver's extrapolated values.  With ``--fixed-pressure`` too, each case
is solved again at the fixed Laplace pressure of Evolver's state (its extrapolated pressure), from a funicular
start: the same equilibrium, reached under the other condition, so phasefield's force and volume there are
compared with Evolver's force and the case's volume.  ``--from-json`` takes Evolver's values from an earlier
run's JSON and solves only phasefield.

Surface Evolver is driven through phasefield.evolver; install it on Debian/Ubuntu with
``apt-get install -y --no-install-recommends evolver-nox``.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from pathlib import Path

import numpy as np

from phasefield import evolver

MODEL = Path(__file__).resolve().parent / "evolver" / "trimer_twelfth.fe"
MAIN = (20.0, 0.05, 0.3)
CASES = [MAIN, (20.0, 0.05, 0.2), (0.0, 0.05, 0.3), (40.0, 0.05, 0.3), (20.0, 0.1, 0.3)]
#: the spheres' radial displacement of the virtual-work force's central difference
DCS = 5e-4
#: Newton steps end when the wedge's energy changes by less than this (the template's tol)
TOL = 1e-11
BEGIN = "// ---- mesh begin"
END = "// ---- mesh end ----"
E30 = np.array([math.cos(math.pi / 6), math.sin(math.pi / 6), 0.0])  # the bisector mirror's in-plane direction


def centre_distance(gap):
    """Distance of each sphere's centre from the centroid."""
    return (2.0 + gap) / math.sqrt(3.0)


def _unit(v):
    return v / np.linalg.norm(v)


def funicular_guess(theta, gap, volume):
    """Corner guesses of the wedge's free surface: (alpha, phi, h, sd).

    alpha: polar angle (from the direction to the centroid) of the contact line's point on x = 0;
    phi: that of its point on z = 0 (towards sphere 2 and beyond); h: the height of the surface on the
    z axis; sd: the distance from the z axis of the free surface's outer point on the bisector mirror
    at z = 0.  Taken from the pendular bridge holding a third of the volume (its half-filling angle
    beta and neck radius r_n), as a user would guess them; Evolver's volume constraint does the rest.
    """
    from phasefield.exact import young_laplace as yl

    b = yl.bridge_fixed_volume(volume / 3.0, gap, theta)
    beta = math.radians(b.half_filling_angle)
    return 0.8 * beta, math.pi / 6 + 0.85 * beta, 0.8 * b.neck_radius, 0.5 * centre_distance(gap) + b.neck_radius


def funicular_points(theta, gap, volume, ns, nt):
    """Vertices (ns+1, nt+1, 3) of the Coons patch of the funicular wedge: s from the x = 0 side (0) to
    the z = 0 side (1), t from the contact line (0) to the bisector mirror (1)."""
    c = centre_distance(gap)
    alpha, phi, h, sd = funicular_guess(theta, gap, volume)
    c0 = np.array([0.0, c, 0.0])
    db = np.array([0.0, -math.cos(alpha), math.sin(alpha)])
    dc = np.array([math.sin(phi), -math.cos(phi), 0.0])
    B, C = c0 + db, c0 + dc
    A, D = np.array([0.0, 0.0, h]), sd * E30

    def bc(s):
        return c0 + _unit((1 - s) * db + s * dc)

    def ad(s):
        return sd * math.sin(0.5 * math.pi * s) * E30 + np.array([0.0, 0.0, h * math.cos(0.5 * math.pi * s)])

    P = np.zeros((ns + 1, nt + 1, 3))
    for i in range(ns + 1):
        s = i / ns
        for j in range(nt + 1):
            t = j / nt
            P[i, j] = (
                (1 - t) * bc(s)
                + t * ad(s)
                + (1 - s) * (B + t * (A - B))
                + s * (C + t * (D - C))
                - ((1 - s) * (1 - t) * B + s * (1 - t) * C + (1 - s) * t * A + s * t * D)
            )
    return P


def pendular_points(theta, gap, volume, ns, nt):
    """Vertices (ns+1, nt+1, 3) of the wedge's piece of the pendular ring of spheres 0 and 2 (volume
    ``volume`` / 3 each): s from the outer z = 0 side (0) over the top to the inner one (1), t from the
    contact line (0) to the bisector mirror (1); a ruled surface between the exact bridge's contact
    circle and its neck circle."""
    from phasefield.exact import young_laplace as yl

    c = centre_distance(gap)
    b = yl.bridge_fixed_volume(volume / 3.0, gap, theta)
    beta, rn = math.radians(b.half_filling_angle), 0.8 * b.neck_radius
    c0 = np.array([0.0, c, 0.0])
    axis = np.array([math.sin(math.pi / 6), -math.cos(math.pi / 6), 0.0])  # sphere 0 towards sphere 2
    out = np.array([math.cos(math.pi / 6), math.sin(math.pi / 6), 0.0])  # perpendicular, away from the centroid
    ez = np.array([0.0, 0.0, 1.0])
    P = np.zeros((ns + 1, nt + 1, 3))
    for i in range(ns + 1):
        psi = math.pi * i / ns
        ring = math.cos(psi) * out + math.sin(psi) * ez
        cl = c0 + math.cos(beta) * axis + math.sin(beta) * ring
        nk = 0.5 * c * E30 + rn * ring
        for j in range(nt + 1):
            t = j / nt
            P[i, j] = (1 - t) * cl + t * nk
    return P


def mesh_text(P, side_constraints, liquid_up):
    """The vertices, edges, faces and bodies sections for the grid of points P (ns+1, nt+1, 3).

    ``side_constraints`` = (constraint of the s = 0 side, of the s = 1 side); t = 0 is the contact line
    (constraint 4), t = 1 the bisector mirror (constraint 2).  Faces are oriented with their normal
    away from the liquid: ``liquid_up(P)`` tells whether the quads (i, j) -> (i+1, j) -> (i+1, j+1)
    -> (i, j+1) must be reversed for that.  The one-sided guards (for the first gradient steps; see the
    template): the contact line's vertices and
    edges carry x >= 0 (6) and z >= 0 (7) (a corner vertex only the guard of the mirror it is not on),
    every other vertex, edge and face stays outside sphere 0 (5); the vertices that refinement
    creates inherit them from their edge or face.
    """
    ns, nt = P.shape[0] - 1, P.shape[1] - 1
    s0, s1 = side_constraints
    vid = {}
    lines = ["vertices"]
    for i in range(ns + 1):
        for j in range(nt + 1):
            cons = set()
            if j == 0:
                cons.add(4)
            if j == nt:
                cons.add(2)
            if i == 0:
                cons.add(s0)
            if i == ns:
                cons.add(s1)
            if 4 in cons:
                cons |= {6, 7} - {{1: 6, 3: 7}.get(k) for k in cons}
            else:
                cons.add(5)
            vid[i, j] = len(vid) + 1
            x, y, z = (float(q) for q in P[i, j])
            extra = (" constraints " + " ".join(map(str, sorted(cons)))) if cons else ""
            lines.append(f"{vid[i, j]} {x!r} {y!r} {z!r}{extra}")
    # orientation: the quads (i, j) -> (i+1, j) -> (i+1, j+1) -> (i, j+1), reversed where need be;
    # every edge is then defined in the direction its facet traverses it -- on the contact line
    # Evolver integrates the constraint's integrands along an edge's own direction
    flip = liquid_up(P)
    lines.append("")
    lines.append("edges")
    eid = {}

    def add_edge(a, b, cons, quantities=""):
        eid[a, b] = len(eid) + 1
        extra = (" constraints " + " ".join(map(str, sorted(cons)))) if cons else ""
        first, second = (b, a) if flip else (a, b)
        lines.append(f"{eid[a, b]} {vid[first]} {vid[second]}{extra}{quantities}")

    for i in range(ns):  # along s
        for j in range(nt + 1):
            cons = {4, 6, 7} if j == 0 else ({2, 5} if j == nt else {5})
            add_edge((i, j), (i + 1, j), cons, " quantity capa quantity capp" if j == 0 else "")
    for i in range(ns + 1):  # along t
        for j in range(nt):
            cons = {s0, 5} if i == 0 else ({s1, 5} if i == ns else {5})
            add_edge((i, j), (i, j + 1), cons)
    lines += ["", "faces"]
    nf = 0
    for i in range(ns):
        for j in range(nt):
            loop = [
                eid[(i, j), (i + 1, j)],
                eid[(i + 1, j), (i + 1, j + 1)],
                -eid[(i, j + 1), (i + 1, j + 1)],
                -eid[(i, j), (i, j + 1)],
            ]
            if flip:  # the reverse traversal of the reversed edges
                loop = loop[::-1]
            nf += 1
            lines.append(f"{nf} " + " ".join(map(str, loop)) + " constraints 5")
    lines += ["", "bodies", "1 " + " ".join(str(k) for k in range(1, nf + 1)) + " volume vol/12", ""]
    return "\n".join(lines)


def check_points(P, gap):
    """Raises ValueError where a starting vertex lies inside sphere 0 or outside the wedge."""
    c = centre_distance(gap)
    r = np.linalg.norm(P - np.array([0.0, c, 0.0]), axis=-1)
    if (r[:, 1:] < 1.0).any():
        raise ValueError("a starting vertex lies inside sphere 0")
    if (P[..., 0] < -1e-12).any() or (P[..., 0] / 2 - math.sqrt(3) * P[..., 1] / 2 > 1e-12).any():
        raise ValueError("a starting vertex lies outside the wedge")


def square_nt(points, ns):
    """The number of quads from the contact line to the bisector mirror that makes the starting quads
    about square with ``ns`` of them along the contact line (at least 1): thin quads, once split into
    triangles, make the gradient steps collapse edges at the contact line's corners."""
    P = points(ns, 4 * ns)
    length = lambda a: float(np.linalg.norm(np.diff(a, axis=0), axis=1).sum())  # noqa: E731
    along = 0.5 * (length(P[:, 0]) + length(P[:, -1]))
    across = 0.5 * (length(P[0, :]) + length(P[-1, :]))
    return max(1, round(ns * across / along))


def datafile(theta, gap, volume, ns=10, nt=None, topology="funicular", dcs=DCS):
    """The wedge model's datafile for a case: the template's fixed parts with the parameters set and
    the starting mesh of ``topology`` ("funicular": the body over the central pore, reaching the z axis;
    "pendular": the ring of spheres 0 and 2 alone), ``ns`` x ``nt`` quads (``nt`` None: about square
    ones, :func:`square_nt`)."""
    points = {"funicular": funicular_points, "pendular": pendular_points}.get(topology)
    if points is None:
        raise ValueError(f"unknown topology {topology!r}")
    if nt is None:
        nt = square_nt(lambda a, b: points(theta, gap, volume, a, b), ns)
    text = MODEL.read_text()
    head, rest = text.split(BEGIN, 1)
    marker_line, rest = rest.split("\n", 1)
    _, tail = rest.split(END, 1)
    head = evolver.set_parameters(head, {"gap": gap, "theta": theta, "vol": volume, "dcs": dcs})
    P = points(theta, gap, volume, ns, nt)
    if topology == "funicular":
        # the s = 0 side lies on x = 0 (constraint 1), s = 1 on z = 0 (constraint 3); near the z axis
        # the liquid lies below the surface
        mesh = mesh_text(P, (1, 3), _funicular_flip)
    else:
        mesh = mesh_text(P, (3, 3), lambda P: _pendular_flip(P, gap))
    check_points(P, gap)
    return head + BEGIN + marker_line + "\n" + mesh + END + tail


def _quad_normal(P, i, j):
    return np.cross(P[i + 1, j] - P[i, j], P[i, j + 1] - P[i, j])


def _funicular_flip(P):
    """Whether the quads' orientation must be reversed: the quad at the z axis lies on the surface
    over the central pore, the liquid below it, so its outward normal must point up."""
    return bool(_quad_normal(P, 0, P.shape[1] - 2)[2] < 0)


def _pendular_flip(P, gap):
    """Whether the quads' orientation must be reversed: the ring's outward normal points away from
    the axis of spheres 0 and 2."""
    ns, nt = P.shape[0] - 1, P.shape[1] - 1
    i, j = ns // 2, nt // 2
    c0 = np.array([0.0, centre_distance(gap), 0.0])
    axis = np.array([math.sin(math.pi / 6), -math.cos(math.pi / 6), 0.0])
    p = P[i, j] - c0
    return bool(np.dot(_quad_normal(P, i, j), p - np.dot(p, axis) * axis) < 0)


def run_level(theta, gap, volume, level, ns=10, nt=None, topology="funicular", dcs=DCS, timeout=900.0):
    """One Evolver process: the start, ``level`` refinements, the report, the virtual-work force, the mesh.

    Returns a dict of the whole-trimer measures (or of one ring, for ``topology="pendular"``, see
    :func:`pendular_check`), the Newton convergence of the last level and of the force's two solves,
    the independent recomputation of :func:`independent_check` and the process's wall time ``wall``;
    None where Evolver failed."""
    cmds = ["relax0"]
    for k in range(1, level + 1):
        cmds += [f"lev := {k}", "level"]
    cmds += ["report", "vw", "meshdump", "q"]
    out, wall = evolver.run(datafile(theta, gap, volume, ns, nt, topology, dcs), cmds, timeout=timeout)
    res, frc, vwr = (evolver.records(out, tag) for tag in ("RESULT", "FORCE", "VW"))
    if not res or not frc or not vwr:
        return None
    r, f, v = res[-1], frc[-1], vwr[-1]
    newton = evolver.records(out, "NEWTON")
    last = [n for n in newton if n["stage"] == 0 and n["level"] == level][-1]
    force_solves = [n for n in newton if n["stage"] > 0]
    converged = all(abs(n["de_last"]) <= TOL for n in [last, *force_solves])
    c = centre_distance(gap)
    xyz = np.array([[float(q) for q in m.groups()] for m in re.finditer(r"^V \d+ (\S+) (\S+) (\S+)$", out, flags=re.M)])
    ind = independent_check(out, c)
    valid = (
        bool(len(xyz))
        and bool((xyz[:, 1] < c + 1e-9).all() or topology == "pendular")
        and r["violations"] == 0
        and converged
        and "not positive definite" not in out
    )
    return {
        "level": level,
        "facets": int(r["facets"]),
        "energy": 12 * r["energy"],
        "pressure": r["pressure"],
        "force": v["fvw"],
        "force_bisector": f["bisector"],
        "force_contact_line": f["contact_line"],
        "force_contact_line_facets": f["contact_line_facets"],
        "liquid_gas_area": 12 * r["area"],
        "wetted_area": 4 * r["capa"],
        "volume": 12 * r["volume"],
        "axis_height": r["haxis"],
        "newton": {
            "steps": int(last["steps"]),
            "de_prev": 12 * last["de_prev"],
            "de_last": 12 * last["de_last"],
            "force_solves_de_last": [12 * n["de_last"] for n in force_solves],
        },
        "check": {
            "volume": 12 * ind["volume"] / (12 * r["volume"]) - 1,
            "wetted_area": ind["cap_area"] / r["capa"] - 1,
            "liquid_gas_area": ind["area"] / r["area"] - 1,
            "volume_without_curtains": ind["volume_z"] / r["volume"] - 1,
        },
        "guard_violations": int(r["violations"]),
        "converged": converged,
        "wall": wall,
        "valid": valid,
        "raw": r,
    }


def _fan_integral(f, a, b, n=10):
    """The integral of f(u, w) over the triangle (0, a, b) of the (u, w) plane, signed by its orientation
    (Gauss-Legendre on the collapsed square)."""
    x, wt = np.polynomial.legendre.leggauss(n)
    x, wt = 0.5 * (x + 1), 0.5 * wt
    s, t = np.meshgrid(x, x, indexing="ij")
    W = np.outer(wt, wt) * (1 - s)
    t = t * (1 - s)
    u, w = s * a[0] + t * b[0], s * a[1] + t * b[1]
    return float((W * f(u, w)).sum() * (a[0] * b[1] - a[1] * b[0]))


def independent_check(out, c, n=10):
    """The wedge's liquid-gas area, wetted area and volume recomputed from the mesh Evolver dumped
    (``meshdump``), without its constraint integrals.

    In sphere 0's frame (u, v, w) = (x, y - c, z) the wetted cap is the sphere over the polygon D that
    the contact-line vertices span in the (u, w) plane with the origin (the same cap Evolver's
    integrals describe); its area is the quadrature of 1/T over D (T = sqrt(1 - u^2 - w^2)).  The
    facets end at the contact line's chords, inside the sphere: between each chord and the sphere lies
    a thin vertical (along v) strip, the curtain, which closes the liquid's boundary (the sliver the
    facets enclose inside the sphere counts negatively, so the curtain's outward normal points into D,
    and the flux through it is minus that of the strip's side away from D).  The volume is
    the divergence theorem with the field (0, 0, z) (zero flux through all three mirrors):
    facets sum(z n_z A), cap -int w^2/T over D, and the curtains' flux by quadrature along the chords.
    Evolver's volume (SYMMETRIC_CONTENT, the field r/3) leaves the curtains out instead: its closure
    differs, so the check adds the r/3 flux of the curtains to Evolver's side.  Returns the area, the
    cap area, the volume with the field (0, 0, z) brought to Evolver's closure (``volume``), and that
    volume without the curtains (``volume_z``; differs from Evolver's by O(h^2))."""
    V = {
        int(m[1]): np.array([float(m[2]), float(m[3]), float(m[4])])
        for m in re.finditer(r"^V (\d+) (\S+) (\S+) (\S+)$", out, re.M)
    }
    F = [tuple(map(int, m.groups())) for m in re.finditer(r"^F (\d+) (\d+) (\d+)$", out, re.M)]
    C = [tuple(map(int, m.groups())) for m in re.finditer(r"^C (\d+) (\d+)$", out, re.M)]
    area = vol_z = 0.0
    for i, j, k in F:
        a, b, d = V[i], V[j], V[k]
        nA = 0.5 * np.cross(b - a, d - a)
        area += float(np.linalg.norm(nA))
        vol_z += float(nA[2] * (a[2] + b[2] + d[2]) / 3)
    T = lambda u, w: np.sqrt(1 - u * u - w * w)  # noqa: E731
    cap = capw = 0.0
    for i, j in C:
        a, b = V[i][[0, 2]], V[j][[0, 2]]
        cap += _fan_integral(lambda u, w: 1 / T(u, w), a, b, n)
        capw += _fan_integral(lambda u, w: w * w / T(u, w), a, b, n)
    sgn = 1.0 if cap > 0 else -1.0  # the contact-line edges' orientation around D
    cap, capw = sgn * cap, sgn * capw
    x, wt = np.polynomial.legendre.leggauss(n)
    x, wt = 0.5 * (x + 1), 0.5 * wt
    cur_z = cur_sym = 0.0
    for i, j in C:
        p, q = V[i] - [0, c, 0], V[j] - [0, c, 0]
        d = q - p
        L = math.hypot(d[0], d[2])
        nu, nw = -sgn * d[2] / L, sgn * d[0] / L  # the curtain's outward normal, into D
        pts = p[None, :] + x[:, None] * d[None, :]
        gapv = pts[:, 1] + T(pts[:, 0], pts[:, 2])  # from the sphere (v = -T) up to the chord
        cur_z += float(L * (wt * nw * pts[:, 2] * gapv).sum())
        # r = (u, v + c, w): r.n = u nu + w nw along the curtain (n has no v part)
        cur_sym += float(L * (wt * (pts[:, 0] * nu + pts[:, 2] * nw) * gapv).sum()) / 3
    volume_z = vol_z - capw
    return {"area": area, "cap_area": cap, "volume": volume_z + cur_z - cur_sym, "volume_z": volume_z}


QUANTITIES = ("energy", "pressure", "force", "force_bisector", "force_contact_line", "liquid_gas_area", "wetted_area")


def extrapolate(rows):
    """Richardson extrapolation (error ~ h^2: 1/4 per refinement) of the last two levels: {name: (value,
    error estimate, observed ratio)}; the estimate is the largest of |extrapolated - last| and, with three
    levels or more, the change of the extrapolation from the pair before and its difference from the
    geometric extrapolation with the observed ratio (where that ratio exceeds 1); the ratio is that of
    the last two level-to-level changes (4 where the error is ~ h^2; None with fewer than three levels)."""
    out = {}
    if len(rows) < 2:
        return out
    for q in QUANTITIES:
        a, b = rows[-2][q], rows[-1][q]
        ex = b + (b - a) / 3.0
        err = abs(ex - b)
        ratio = None
        if len(rows) >= 3:
            z = rows[-3][q]
            err = max(err, abs(ex - (a + (a - z) / 3.0)))
            ratio = (a - z) / (b - a) if b != a else math.inf
            if 1 < ratio < math.inf:
                err = max(err, abs(ex - (b + (b - a) / (ratio - 1))))
        out[q] = (ex, err, ratio)
    return out


def time_to(rows, ex, target=0.01):
    """(level, whole-process time) of the cheapest level whose force is within ``target`` of ``ex``."""
    for r in rows:
        if abs(r["force"] / ex - 1) <= target:
            return r["level"], r["wall"]
    return None


def pendular_check(theta=20.0, gap=0.05, volume=0.03, levels=3, ns=12):
    """The model's machinery on three separate pendular rings against the exact bridge
    (phasefield.exact): the wedge then holds a quarter of the ring of spheres 0 and 2.  Prints each
    level's relative errors and those of the extrapolation; passes where the extrapolated energy,
    pressure and forces lie within 0.5% of the exact values and the finest level within 1%."""
    from phasefield.exact import young_laplace as yl

    ex = yl.bridge_fixed_volume(volume / 3.0, gap, theta)
    exact = {
        "energy": ex.surface_energy,
        "pressure": ex.laplace_pressure,
        "force": ex.force,
        "force_bisector": ex.force,
        "force_contact_line": ex.force,
        "liquid_gas_area": ex.liquid_gas_area,
        "wetted_area": ex.wetted_area,
    }
    print(
        f"check (a): pendular rings theta={theta:g} gap={gap:g} V={volume:g} (each ring V/3) against the exact bridge"
    )
    print("  exact: " + "  ".join(f"{q} {v:.6f}" for q, v in exact.items()))
    print(
        f"  {'level':>5} {'facets':>6} "
        + " ".join(f"{q[:12]:>12}" for q in exact)
        + f" {'newton dE':>10} {'wall s':>7}"
    )
    rows = []
    for lev in range(levels + 1):
        r = run_level(theta, gap, volume, lev, ns=ns, topology="pendular")
        if r is None or not r["valid"]:
            print(f"  level {lev}: Evolver failed or the result is not valid")
            break
        s3 = math.sqrt(3.0)
        ring = {  # one ring: the wedge is a quarter of it; the trimer force is sqrt(3) times the ring's
            "level": lev,
            "energy": r["energy"] / 3,
            "pressure": r["pressure"],
            "force": r["force"] / s3,
            "force_bisector": r["force_bisector"] / s3,
            "force_contact_line": r["force_contact_line"] / s3,
            "liquid_gas_area": r["liquid_gas_area"] / 3,
            "wetted_area": r["raw"]["capa"] * 2,
            "wall": r["wall"],
            "check": r["check"],
        }
        rows.append(ring)
        print(
            f"  {lev:5d} {r['facets']:6d} "
            + " ".join(f"{ring[q] / v - 1:+12.4%}" for q, v in exact.items())
            + f" {r['newton']['de_last']:10.1e} {r['wall']:7.2f}"
        )
    exr = extrapolate(rows)
    if exr:
        print(f"  {'extr.':>5} {'':6} " + " ".join(f"{exr[q][0] / v - 1:+12.4%}" for q, v in exact.items()))
    ok = (
        bool(exr)
        and all(abs(exr[q][0] / v - 1) <= 0.005 for q, v in exact.items())
        and all(abs(rows[-1][q] / v - 1) <= 0.01 for q, v in exact.items())
    )
    print(f"  check (a) {'PASSED' if ok else 'FAILED'} (extrapolation within 0.5%, finest level within 1%)")
    return {"exact": exact, "rows": rows, "extrapolated": {q: v[0] for q, v in exr.items()}, "passed": ok}


def run_case(theta, gap, volume, levels, ns, nt):
    """The table of one case; returns its rows, extrapolation and time to 1%."""
    print(f"\ncase theta={theta:g} gap={gap:g} V={volume:g}")
    print(
        f"{'level':>5} {'facets':>6} {'E':>11} {'dp':>10} {'F (vw)':>10} {'F bisect':>10} {'F c.line':>10} "
        f"{'A_lg':>9} {'A_wet':>9} {'h_axis':>7} {'Newton':>6} {'last dE':>9} {'chk V':>8} {'wall s':>7}"
    )
    rows = []
    for lev in range(levels + 1):
        r = run_level(theta, gap, volume, lev, ns, nt)
        if r is None:
            print(f"{lev:5d}  Evolver failed")
            break
        if not r["valid"]:
            fs = ", ".join(f"{d:.2g}" for d in r["newton"]["force_solves_de_last"])
            print(
                f"{lev:5d}  not valid: Newton converged {r['converged']} (last dE {r['newton']['de_last']:.2g}, "
                f"force solves {fs}), guard violations {r['guard_violations']} (or a vertex past sphere 0's "
                "equator, or an indefinite Hessian)"
            )
            break
        rows.append(r)
        print(
            f"{lev:5d} {r['facets']:6d} {r['energy']:11.6f} {r['pressure']:10.5f} {r['force']:10.5f} "
            f"{r['force_bisector']:10.5f} {r['force_contact_line']:10.5f} {r['liquid_gas_area']:9.5f} "
            f"{r['wetted_area']:9.5f} {r['axis_height']:7.4f} {r['newton']['steps']:6d} "
            f"{r['newton']['de_last']:9.1e} {r['check']['volume']:8.1e} {r['wall']:7.2f}"
        )
    ex = extrapolate(rows)
    if ex:
        print("extrap " + "  ".join(f"{q} {v:.6g} +- {e:.2g}" for q, (v, e, _) in ex.items()))
        if len(rows) >= 3:
            print("ratio of the last two changes (4: ~h^2) " + "  ".join(f"{q} {k:.2f}" for q, (_, _, k) in ex.items()))
        t = time_to(rows, ex["force"][0])
        if t:
            print(f"time to 1% in force: level {t[0]}, {t[1]:.3f} s whole process")
    else:
        t = None
    return {
        "case": {"theta": theta, "gap": gap, "volume": volume},
        "rows": [{k: v for k, v in r.items() if k != "raw"} for r in rows],
        "extrapolated": {q: {"value": v, "error": e, "ratio": k} for q, (v, e, k) in ex.items()},
        "time_to_1pct": {"level": t[0], "wall_s": t[1]} if t else None,
    }


def _mean(values):
    """The mean of ``values``, None if any is None."""
    values = list(values)
    return None if not values or any(v is None for v in values) else float(np.mean(values))


def phasefield_case(theta, gap, volume, accuracy=None, pressure=None):
    """phasefield's funicular trimer of the same case at the default settings (or ``accuracy``): the force
    on each sphere (mean magnitude), the Laplace pressure, the volume, the energy, the liquid-gas area and the
    wetted area per sphere (sharp measures), the bodies, the wall time.  With ``pressure``, at that fixed
    Laplace pressure (from a funicular start) instead of the fixed ``volume``."""
    from phasefield import simulate
    from phasefield.builders import triangle_centers
    from phasefield.io.config import load_scene

    liquid = {"volume": volume} if pressure is None else {"pressure": float(pressure), "initial": "funicular"}
    config = {
        "spheres": [
            {"center": [float(v) for v in c], "radius": 1.0, "contact_angle": theta} for c in triangle_centers(gap)
        ],
        "liquid": liquid,
    }
    if accuracy is not None:
        config["accuracy"] = accuracy
    res = simulate(load_scene(config))
    surface = res.surface or {}
    return {
        "force": float(np.mean([np.linalg.norm(s["force"]) for s in res.spheres])),
        "pressure": float(res.laplace_pressure),
        "volume": float(res.volume),
        "energy": float(res.energy),
        "liquid_gas_area": surface.get("liquid_gas_area"),
        "wetted_area": float(np.mean([s["wetted_area"] for s in res.spheres])),
        "liquid_gas_area_sharp": surface.get("liquid_gas_area_sharp"),
        "wetted_area_sharp": _mean(s.get("wetted_area_sharp") for s in res.spheres),
        "bodies": [c["spheres"] for c in res.clusters],
        "converged": bool(res.converged),
        "wall": float(res.wall_time_s),
        # with an accuracy target: the relative error estimates of the force (the largest sphere's) and pressure
        "estimate": None
        if res.accuracy is None
        else {
            "force": float(max(res.accuracy["error_estimate"]["force_relative"])),
            "pressure": float(res.accuracy["error_estimate"]["laplace_pressure_relative"]),
            **({"volume": float(res.accuracy["error_estimate"]["volume"])} if pressure is not None else {}),
        },
    }


def compare(case, pf, what="fixed volume"):
    """Print phasefield's values against Evolver's extrapolated ones (relative differences).  At fixed
    pressure (``what``) phasefield's volume is compared with the volume of Evolver's state at that pressure."""
    ex = dict(case["extrapolated"])
    ex["volume"] = {"value": case["case"]["volume"], "error": 0.0}
    print(f"phasefield at {what}: bodies {pf['bodies']}, converged {pf['converged']}, {pf['wall']:.1f} s")
    for q in (
        "force",
        "pressure",
        "volume",
        "energy",
        "liquid_gas_area",
        "liquid_gas_area_sharp",
        "wetted_area",
        "wetted_area_sharp",
    ):
        key = q.removesuffix("_sharp")  # Evolver's surface is sharp: the same quantity
        if pf.get(q) is None or key not in ex:
            continue
        ref = ex[key]["value"]
        line = (
            f"  {q:22s} phasefield {pf[q]:11.5f}  Evolver {ref:11.5f} +- {ex[key]['error']:.1g}  {pf[q] / ref - 1:+.2%}"
        )
        est = (pf.get("estimate") or {}).get(q)
        if est is not None:
            # the estimate is relative (force, pressure) or absolute (volume); Evolver's own error widens it
            bound = (est if q != "volume" else est / abs(pf[q])) + ex[key]["error"] / abs(ref)
            line += f"  estimate {est if q != 'volume' else est / abs(pf[q]):.2%}: "
            line += "brackets it" if abs(pf[q] / ref - 1) <= bound else "does NOT bracket it"
        print(line)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument(
        "--case", action="append", default=[], help="THETA,GAP,V (repeatable); default the main case 20,0.05,0.3"
    )
    ap.add_argument("--all", action="store_true", help="the five cases of the benchmark")
    ap.add_argument("--levels", type=int, default=3, help="refinements (levels 0..LEVELS are run)")
    ap.add_argument("--ns", type=int, default=10, help="starting quads along the contact line")
    ap.add_argument(
        "--nt",
        type=int,
        default=None,
        help="starting quads from the contact line to the bisector mirror (default: about square quads)",
    )
    ap.add_argument(
        "--check", action="store_true", help="also run check (a), the pendular rings against the exact bridge"
    )
    ap.add_argument("--check-levels", type=int, default=3, help="refinements of check (a)")
    ap.add_argument("--json", help="write the results here")
    ap.add_argument("--phasefield", action="store_true", help="also solve each case with phasefield at the defaults")
    ap.add_argument(
        "--fixed-pressure",
        action="store_true",
        help="with --phasefield: also solve each case at the fixed pressure of Evolver's state (its extrapolated "
        "pressure), and compare the force and the volume",
    )
    ap.add_argument(
        "--accuracy",
        help="with --phasefield: solve phasefield's states at this accuracy preset (fast, default, accurate) "
        "instead of the default settings",
    )
    ap.add_argument(
        "--from-json",
        help="Evolver's results of an earlier run (its --json file) instead of running Evolver again: "
        "only phasefield is solved",
    )
    ap.add_argument(
        "--write-model",
        action="store_true",
        help="rewrite the mesh of validation/evolver/trimer_twelfth.fe for the main case",
    )
    args = ap.parse_args(argv)
    if args.write_model:
        MODEL.write_text(datafile(*MAIN, ns=args.ns, nt=args.nt))
        return 0
    cases = CASES if args.all else ([tuple(map(float, c.split(","))) for c in args.case] or [MAIN])
    stored = None
    if args.from_json:
        stored = {
            tuple(c["case"][k] for k in ("theta", "gap", "volume")): c
            for c in json.loads(Path(args.from_json).read_text())["cases"]
        }
        missing = [c for c in cases if c not in stored]
        if missing:
            print(f"compare_evolver_trimer: --from-json {args.from_json} has no case {missing[0]}", file=sys.stderr)
            return 2
    elif not evolver.available():
        print("compare_evolver_trimer: Surface Evolver (`evolver`) is not installed; skipping")
        return 0
    report = {"cases": []}
    if args.check and stored is None:
        report["pendular_check"] = pendular_check(levels=args.check_levels)
    for theta, gap, volume in cases:
        if stored is not None:
            case = {
                k: v
                for k, v in stored[(theta, gap, volume)].items()
                if k not in ("phasefield", "phasefield_fixed_pressure")
            }
            print(f"\ncase theta={theta:g} gap={gap:g} V={volume:g} (Evolver from {args.from_json})")
        else:
            case = run_case(theta, gap, volume, args.levels, args.ns, args.nt)
        if args.phasefield and case["extrapolated"]:
            case["phasefield"] = phasefield_case(theta, gap, volume, accuracy=args.accuracy)
            compare(case, case["phasefield"], "fixed volume" + (f", accuracy {args.accuracy}" if args.accuracy else ""))
            if args.fixed_pressure:
                p = case["extrapolated"]["pressure"]["value"]
                case["phasefield_fixed_pressure"] = phasefield_case(
                    theta, gap, volume, accuracy=args.accuracy, pressure=p
                )
                compare(case, case["phasefield_fixed_pressure"], f"fixed pressure {p:.5f}")
        report["cases"].append(case)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(report, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())

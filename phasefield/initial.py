r"""The initial liquid of a fresh relaxation, in the morphology the scene asks for (``liquid.initial``).

Which equilibrium a relaxation ends in depends on where it starts: three spheres holding some water
have a funicular minimum (one body wetting all three) and a pendular one (a ring at each contact), and
in much of the parameter space both are local minima.  The start is therefore the user's choice:

``auto``
    a lens between every pair of spheres closer than one common reach t (the reach that holds the
    volume), and a film of thickness t on a sphere with no partner; the lenses of close pairs overlap
    into one body or stay apart as rings, as the geometry has it.
``funicular``
    the same lenses, and in the pore of every three mutually close spheres a core that joins them:
    one body over each such triple.
``rings``
    one lens per close pair, each with its own reach so that it holds its share of the volume (equal
    shares, or ``liquid.ring_volumes``); at fixed volume each ring then keeps its own volume.

The level function of the liquid (negative inside, about a distance near the meniscus) is built from
the signed distances :math:`d_s = |x - c_s| - R_s` to the spheres' surfaces (and
:math:`d_w = \mathbf n\cdot(\mathbf x - \mathbf p)` to a wall's, a solid like a sphere):

.. math:: q = \min\Big(\min_{\text{lenses } ij} \tfrac12 (d_i + d_j - t_{ij}),\
          \min_{\text{films } s} (d_s - t_s),\ \min_{\text{cores } G} (\max_{s \in G} d_s - t_G)\Big).

A lens is the prolate ellipsoid with foci at the two centres; a core the points within :math:`t_G` of
every sphere of its triple.  Close pairs are those whose gap is below the auto reach (the pairs the
auto start bridges).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import geometry
from .errors import ConfigError

#: the core of a funicular triple reaches at least this many times the radius of its pore's throat
#: (the smallest distance at which one point is within reach of all three spheres), so that it is
#: never empty and joins the three lenses
CORE_THROAT_FACTOR = 1.15


@dataclass(frozen=True)
class InitialLiquid:
    """Lenses ``((i, j, t), ...)``, films ``((s, t), ...)`` and cores ``(((i, j, k), t), ...)`` of the
    initial liquid (module docstring); ``morphology`` is the scene's ``liquid.initial``, and
    ``ring_volumes`` the volume of each lens of a ``rings`` start (None otherwise)."""

    lenses: tuple = ()
    films: tuple = ()
    cores: tuple = ()
    morphology: str = "auto"
    ring_volumes: tuple | None = None

    @classmethod
    def of_reach(cls, scene, reach) -> InitialLiquid:
        """The ``auto`` start of ``reach`` t: a lens of reach t between every pair of solids whose gap is
        below t (two spheres, or a sphere and a wall: :func:`phasefield.geometry.solid_gaps`), a film of
        thickness t on every other sphere."""
        pairs = geometry.solid_pairs_within(scene, reach)
        paired = {s for p in pairs for s in p}
        return cls(
            lenses=tuple((i, j, float(reach)) for i, j in pairs),
            films=tuple((s, float(reach)) for s in range(len(scene.spheres)) if s not in paired),
        )

    def level(self, distances) -> np.ndarray:
        """The level function q of the liquid (module docstring) from the signed ``distances``
        (n_spheres, ...) to the spheres; +inf where nothing is placed."""
        q = np.full(np.shape(distances)[1:], np.inf)
        for i, j, t in self.lenses:
            q = np.minimum(q, 0.5 * (distances[i] + distances[j] - t))
        for s, t in self.films:
            q = np.minimum(q, distances[s] - t)
        for group, t in self.cores:
            q = np.minimum(q, np.max([distances[s] for s in group], axis=0) - t)
        return q

    def box(self, scene) -> tuple[np.ndarray, np.ndarray]:
        """A box (lo, hi) certain to hold the liquid.

        A lens of pair ij lies where d_i < t and d_j < t (each distance is positive in the fluid and
        their sum is below t), i.e. in the intersection of the two spheres inflated by t: a solid of
        revolution about the pair's axis whose axial span and radius are known in closed form; a core
        in the same intersection for any two of its spheres; a film, or a lens between a sphere and a
        wall, within R_s + t of the sphere's centre.
        """
        c, r = scene.centers, scene.radii
        n = len(r)
        los, his = [], []
        for i, j, t in list(self.lenses) + [(g[0], g[1], t) for g, t in self.cores]:
            if j >= n:
                # a sphere and a wall: within t of the sphere (the lens of a wall lies in the inflated ball)
                los.append(c[i] - r[i] - t)
                his.append(c[i] + r[i] + t)
                continue
            dist = float(np.linalg.norm(c[j] - c[i]))
            u = (c[j] - c[i]) / dist
            ai, aj = r[i] + t, r[j] + t
            s0, s1 = dist - aj, ai  # axial span, measured from c_i
            x0 = (dist * dist + ai * ai - aj * aj) / (2 * dist)  # plane of the intersection circle
            rad = np.sqrt(max(ai * ai - x0 * x0, 0.0)) if s0 <= x0 <= s1 else min(ai, aj)
            p0, p1 = c[i] + s0 * u, c[i] + s1 * u
            half = rad * np.sqrt(np.maximum(1.0 - u * u, 0.0))
            los.append(np.minimum(p0, p1) - half)
            his.append(np.maximum(p0, p1) + half)
        for s, t in self.films:
            los.append(c[s] - r[s] - t)
            his.append(c[s] + r[s] + t)
        return np.min(los, axis=0), np.max(his, axis=0)

    def pairs(self) -> list[tuple[int, int]]:
        """The pairs the lenses bridge."""
        return [(i, j) for i, j, _ in self.lenses]

    def describe(self, n_spheres: int | None = None) -> dict:
        """For ``result.settings["initial_liquid"]`` (``n_spheres``: the scene's, where a lens may end on a wall,
        solid ``n_spheres + k``)."""
        out = {
            "morphology": self.morphology,
            "lenses": [{**_pair_entry(i, j, n_spheres), "reach": t} for i, j, t in self.lenses],
            "cores": [{**_group_entry(g, n_spheres), "reach": t} for g, t in self.cores],
        }
        if self.films:
            out["films"] = [{"sphere": s, "thickness": t} for s, t in self.films]
        if self.ring_volumes is not None:
            out["ring_volumes"] = list(self.ring_volumes)
        return out

    def ring_bodies(self, n_spheres: int | None = None) -> list[dict] | None:
        """The rings of a ``rings`` start as bodies ``{"spheres": [i, j], "volume": V}`` (the volume each
        keeps at fixed volume; a ring on a wall ``{"spheres": [i], "walls": [k]}``, given ``n_spheres``);
        None for another start."""
        if self.ring_volumes is None:
            return None
        return [{**_pair_entry(i, j, n_spheres), "volume": v} for (i, j, _), v in zip(self.lenses, self.ring_volumes)]


def _group_entry(group, n_spheres) -> dict:
    """``{"spheres": [...]}`` of a core's solids, and ``"walls"`` where one is a wall (solid n + k)."""
    if n_spheres is None:
        return {"spheres": list(group)}
    out = {"spheres": [s for s in group if s < n_spheres]}
    walls = [s - n_spheres for s in group if s >= n_spheres]
    return {**out, "walls": walls} if walls else out


def _pair_entry(i, j, n_spheres) -> dict:
    """``{"spheres": [i, j]}`` of a lens, or ``{"spheres": [i], "walls": [k]}`` when solid j is wall k."""
    if n_spheres is not None and j >= n_spheres:
        return {"spheres": [i], "walls": [j - n_spheres]}
    return {"spheres": [i, j]}


def close_triples(pairs) -> list[tuple[int, int, int]]:
    """The triples (i < j < k) of spheres every two of which are in ``pairs``."""
    linked = {tuple(sorted(p)) for p in pairs}
    nodes = sorted({s for p in linked for s in p})
    return [
        (i, j, k)
        for a, i in enumerate(nodes)
        for b, j in enumerate(nodes[a + 1 :], a + 1)
        for k in nodes[b + 1 :]
        if (i, j) in linked and (i, k) in linked and (j, k) in linked
    ]


def throat(scene, group) -> float:
    r"""The radius of the throat of the pore between the spheres of ``group``:
    :math:`\min_x \max_{s\in G} d_s(x)`, the smallest t at which one point lies within t of every one
    of them (for three equal spheres at mutual distance D, :math:`D/\sqrt3 - R`)."""
    # imported on use: scipy.optimize alone takes 0.2 s to import
    from scipy import optimize

    c, r = scene.centers[list(group)], scene.radii[list(group)]

    def worst(x):
        return float(np.max(np.linalg.norm(c - x, axis=1) - r))

    start = np.average(c, axis=0, weights=1.0 / r)
    res = optimize.minimize(worst, start, method="Nelder-Mead", options={"xatol": 1e-10, "fatol": 1e-12})
    return float(min(res.fun, worst(start)))


def funicular(scene, reach_of, pairs) -> InitialLiquid:
    """The ``funicular`` start: lenses of a common reach t on ``pairs`` and a core on every close triple,
    of reach max(t, :data:`CORE_THROAT_FACTOR` x its throat); ``reach_of(make)`` picks t for the
    liquid ``make(t)`` (a bisection on its volume, or the fixed-pressure rule)."""
    # pores between three spheres.  (A pore of two spheres and a wall was tried: on
    # configs/spheres_on_wall.yaml its body drained into the two floor rings, the state the spheres' pore alone
    # reaches, and the start then warned that it did not hold.)
    triples = [g for g in close_triples(pairs) if max(g) < len(scene.spheres)]
    throats = [throat(scene, g) for g in triples]

    def make(t):
        return InitialLiquid(
            lenses=tuple((i, j, float(t)) for i, j in pairs),
            cores=tuple((g, float(max(t, CORE_THROAT_FACTOR * w))) for g, w in zip(triples, throats)),
            morphology="funicular",
        )

    return reach_of(make)


def pair_label(scene, i, j) -> str:
    """'i-j' for two spheres, 'i-wk' for sphere i and wall k (solid j = n + k)."""
    n = len(scene.spheres)
    return f"{i}-{j}" if j < n else f"{i}-w{j - n}"


def ring_shares(scene, pairs) -> tuple[float, ...]:
    """The volume of each ring of a ``rings`` start: ``liquid.ring_volumes`` (one per close pair, in the
    order of ``pairs``), else the volume shared equally."""
    given = scene.ring_volumes
    if given is None:
        return tuple(scene.volume / len(pairs) for _ in pairs)
    if len(given) != len(pairs):
        raise ConfigError(
            "liquid.ring_volumes",
            f"gives {len(given)} volumes for {len(pairs)} close pairs "
            f"({', '.join(pair_label(scene, i, j) for i, j in pairs)}): give one per pair, in that order",
        )
    return tuple(float(v) for v in given)


def morphology_warnings(liquid: InitialLiquid, bodies, n_spheres: int | None = None) -> list[str]:
    """What the relaxed ``bodies`` (:func:`phasefield.analysis.topology.liquid_bodies`) say about the start
    the scene asked for: a funicular triple no longer held by one body, or rings that merged (``n_spheres``:
    the scene's, where a core's solids may include a wall, solid ``n_spheres + k``)."""
    out = []
    n = 10**9 if n_spheres is None else n_spheres
    held = [set(b["spheres"]) | {n + k for k in b.get("walls", ())} for b in bodies]
    if liquid.morphology == "funicular":
        for group, _ in liquid.cores:
            if not any(set(group) <= h for h in held):
                entry = _group_entry(group, n_spheres)
                over = f"spheres {entry['spheres']}" + (f" and walls {entry['walls']}" if "walls" in entry else "")
                out.append(
                    f"liquid.initial is funicular, but the body over {over} did not hold: the "
                    f"liquid relaxed into {_describe(bodies)}"
                )
    elif liquid.morphology == "rings":
        merged = [b for b in bodies if len(b["spheres"]) + len(b.get("walls", ())) > 2]
        if merged:
            out.append(f"liquid.initial is rings, but rings merged: the liquid relaxed into {_describe(bodies)}")
    return out


def _describe(bodies) -> str:
    if not bodies:
        return "no body"
    return ", ".join(
        f"a {b['morphology']} on spheres {b['spheres']}" + (f" and walls {b['walls']}" if b.get("walls") else "")
        for b in bodies
    )

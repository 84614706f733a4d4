r"""Separate pendular rings solved exactly: the states of a sweep whose liquid lies in rings and drops.

A pendular ring that wets two spheres and touches nothing else (no other sphere, no other body of
liquid) is a bridge of revolution about its spheres' line of centres: without gravity, at fixed volume,
it is the exact Young–Laplace bridge of its volume at its gap (:func:`phasefield.exact.bridge_fixed_volume`),
and the force on each of its spheres is that bridge's attractive force along the line of centres.  With
``sweep.exact_rings: true`` a sweep takes such states from it instead of relaxing them on the 3-D grid
(:func:`exact_state`): a state of rings then costs milliseconds, not a minute, and carries no
discretisation error.  The first state of a sweep is always relaxed on the grid; the exact description
takes over from a grid state whose bodies are all separate rings (:func:`liquid_of`), and where it takes
over both are compared at the same displacement (:func:`handover_check`).

Where a ring breaks
    A ring between equal spheres breaks at the smaller of its fold (the largest gap at which a bridge of
    its volume exists, :func:`phasefield.exact.rupture_gap`) and the onset of the axisymmetric mode that
    moves its liquid towards one sphere (:func:`phasefield.exact.unequal.antisymmetric_onset`), which the
    3-D grid of a sweep (no mirror plane between two spheres) sees too (docs/validation.md, "Where a
    pulled bridge breaks").  The onset is followed by shooting, which does not start at a contact angle
    below ``ONSET_MIN_ANGLE``: there it is taken at that angle (it appears only at large angles).
What it leaves
    Broken at its fold, a ring leaves half its liquid on each sphere, a drop (:mod:`phasefield.exact.drop`)
    centred where the ring wetted it and carried with its sphere (a drop has no preferred place on a
    sphere).  Past the onset the liquid drains towards one sphere by an amount no static model gives: the
    two drops' volumes are unknown (``None``) and each may hold up to the whole ring.  A drop exerts no net
    force on its sphere.
Contact
    A body whose free surface reaches a sphere it does not wet or another body's liquid, or whose wetted
    cap meets another's on a shared sphere, is in contact (:func:`contacts`; the sharp surfaces, sampled,
    within ``CONTACT_MARGIN``).  A drop in contact with exactly one ring drains into it (the drop's
    pressure is positive, the ring's lower); two drops in contact on one sphere merge.  Any other contact
    (rings that meet, a drop of unknown volume that could reach a body, a drop against two bodies or
    against a drop on another sphere) ends the exact description: :func:`exact_state` returns None and the
    sweep relaxes the state on the grid.

At fixed pressure
    Every ring holds the volume of the stable bridge at the scene's pressure and its gap
    (:func:`phasefield.exact.bridge_fixed_pressure`).  It breaks at the smaller of the largest gap at which
    that bridge exists (the end of the branch stable under pressure control) and the antisymmetric onset:
    the odd mode changes no volume to first order, so it turns unstable where it does at fixed volume, at the
    gap where the symmetric bridge of the volume the pressure gives there reaches its onset (the sign change of
    the determinant that :func:`~phasefield.exact.unequal.antisymmetric_onset` follows).  At a negative
    pressure no drop is in equilibrium with the reservoir: a broken ring's liquid leaves.

Only scenes without gravity, walls or contact-angle hysteresis, on the 3-D grid, at fixed volume or at a
negative fixed pressure, and rings between spheres of one radius and one contact angle below 90 degrees
qualify (:func:`applies`).
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from .. import geometry
from .. import grid as gridmod
from ..equilibrium import Result
from ..errors import PhasefieldError
from ..exact import BridgeNotResolvedError, NoBridgeError, bridge_fixed_pressure, bridge_fixed_volume, rupture_gap
from ..exact.drop import drop_on_sphere
from ..exact.unequal import _symmetric_jacobian_det, antisymmetric_onset
from ..symmetry import scene_mirrors

#: bodies closer than this (in units of the smallest radius) are in contact
CONTACT_MARGIN = 1e-3
#: the antisymmetric onset is computed at no smaller contact angle (degrees): its shooting does not start
#: at zero, and the onset appears only at large angles (none below 30 degrees at the volumes of the study)
ONSET_MIN_ANGLE = 1.0
#: points along a ring's meridian and around its axis where its surface is sampled for contact
MERIDIAN_SAMPLES, AZIMUTH_SAMPLES = 96, 72
#: a ring whose gap is below this fraction of (V/R^3)^(1/3) R is far inside half its fold (:func:`_holds`)
FOLD_LOWER_FRACTION = 0.25
#: a hand-over whose grid state differs from the exact one by more than this in force is reported
HANDOVER_FORCE_TOLERANCE = 0.05


@dataclass(frozen=True)
class Ring:
    """A pendular ring on spheres ``spheres`` = (i, j), i < j, holding ``volume``."""

    spheres: tuple[int, int]
    volume: float


@dataclass(frozen=True)
class Drop:
    """A drop on sphere ``sphere``: its ``volume`` (None where unknown), the most it may hold (``max_volume``:
    its volume where known) and the unit vector from the sphere's centre to the middle of its wetted cap
    (``direction``)."""

    sphere: int
    volume: float | None
    direction: tuple[float, float, float]
    max_volume: float


@dataclass(frozen=True)
class RingLiquid:
    """The liquid of a state described exactly: its rings and its drops."""

    rings: tuple[Ring, ...]
    drops: tuple[Drop, ...] = ()

    def to_dict(self) -> dict:
        return {
            "rings": [{"spheres": list(r.spheres), "volume": r.volume} for r in self.rings],
            "drops": [
                {"sphere": d.sphere, "volume": d.volume, "direction": list(d.direction), "max_volume": d.max_volume}
                for d in self.drops
            ],
        }

    @classmethod
    def from_dict(cls, data: dict) -> RingLiquid:
        return cls(
            rings=tuple(Ring(tuple(r["spheres"]), float(r["volume"])) for r in data["rings"]),
            drops=tuple(
                Drop(int(d["sphere"]), d["volume"], tuple(d["direction"]), float(d["max_volume"]))
                for d in data["drops"]
            ),
        )


def applies(scene) -> str | None:
    """Why the scene's states cannot be described exactly (a sentence), or None where they can."""
    if scene.volume is None and scene.pressure >= 0:
        return "at a fixed pressure that is not negative"
    if scene.gravity is not None:
        return "with gravity"
    if scene.walls:
        return "with walls"
    if scene.hysteresis:
        return "with contact-angle hysteresis"
    if scene.grid.axisymmetric:
        return "on the (r, z) grid"
    return None


def _ring_pair_ok(scene, i, j) -> bool:
    a, b = scene.spheres[i], scene.spheres[j]
    return a.radius == b.radius and a.contact_angle == b.contact_angle and a.contact_angle < 90.0


def liquid_of(result, scene) -> RingLiquid | None:
    """The liquid of ``result`` as separate rings: an exact state's own, or that of a grid state whose
    every body wets two spheres it bridges (of one radius and angle below 90 degrees); None otherwise."""
    exact = result.settings.get("exact_rings")
    if exact is not None:
        return RingLiquid.from_dict(exact["liquid"])
    bridged = {
        tuple(br["spheres"]) for br in result.bridges if br.get("neck_radius") is not None and not br.get("walls")
    }
    rings = []
    for b in result.clusters:
        pair = tuple(b["spheres"])
        if len(pair) != 2 or b.get("walls") or pair not in bridged or not _ring_pair_ok(scene, *pair):
            return None
        rings.append(Ring(pair, float(b["volume"])))
    return RingLiquid(tuple(rings)) if rings else None


@functools.lru_cache(maxsize=256)
def _fold(volume: float, contact_angle: float, radius: float) -> float:
    return rupture_gap(volume, contact_angle, radius).gap


@functools.lru_cache(maxsize=256)
def _breaks_at(volume: float, contact_angle: float, radius: float) -> tuple[float, str]:
    """The gap at which a ring of ``volume`` breaks and by what: ("fold" or "antisymmetric onset")."""
    fold = _fold(volume, contact_angle, radius)
    # the onset is that of unit spheres: the volume scales with the cube of the radius, the gap with it
    onset = antisymmetric_onset(volume / radius**3, max(contact_angle, ONSET_MIN_ANGLE))
    if onset is not None and onset * radius < fold:
        return onset * radius, "antisymmetric onset"
    return fold, "fold"


def _pressure_bridge(pressure, gap, contact_angle, radius, surface_tension=1.0):
    try:
        return bridge_fixed_pressure(pressure, gap, contact_angle, radius, surface_tension)
    except (NoBridgeError, BridgeNotResolvedError):
        return None


#: the gaps between half the largest gap and just below it where the odd mode's determinant is sampled
PRESSURE_ONSET_SAMPLES = 12


@functools.lru_cache(maxsize=64)
def _pressure_breaks_at(pressure: float, contact_angle: float, radius: float) -> tuple[float, str]:
    """Under pressure control: the gap at which a ring breaks and by what ("pressure fold", the largest gap
    with a stable bridge, found by bisection on its existence; or "antisymmetric onset", module docstring)."""
    lo, hi = 0.0, 0.05 * radius
    while _pressure_bridge(pressure, hi, contact_angle, radius) is not None:
        lo, hi = hi, 2.0 * hi
        if hi > 8.0 * radius:
            raise _NotSeparate(f"no end found to the bridges at pressure {pressure:g}")
    while hi - lo > 1e-10 * radius:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _pressure_bridge(pressure, mid, contact_angle, radius) is not None else (lo, mid)
    end = lo
    angle = max(contact_angle, ONSET_MIN_ANGLE)

    def det(g):
        b = _pressure_bridge(pressure, g, contact_angle, radius)
        if b is None:
            raise _NotSeparate(f"no stable bridge at pressure {pressure:g} and gap {g:g}")
        return _symmetric_jacobian_det(b.volume / radius**3, g / radius, angle)

    gaps = np.linspace(0.5 * end, 0.998 * end, PRESSURE_ONSET_SAMPLES)
    dets = [det(g) for g in gaps]
    for (g0, d0), (g1, d1) in zip(zip(gaps, dets), zip(gaps[1:], dets[1:])):
        if d0 * d1 < 0:
            return float(brentq(det, g0, g1, xtol=1e-9 * radius)), "antisymmetric onset"
    return float(end), "pressure fold"


def ring_rupture(scene, ring: Ring) -> dict:
    """The gap at which ``ring`` breaks in ``scene`` and by what (module docstring)."""
    sp = scene.spheres[ring.spheres[0]]
    if scene.volume is None:
        gap, by = _pressure_breaks_at(float(scene.pressure), float(sp.contact_angle), float(sp.radius))
    else:
        gap, by = _breaks_at(float(ring.volume), float(sp.contact_angle), float(sp.radius))
    return {"gap": gap, "by": by}


def _holds(scene, ring: Ring) -> dict | None:
    """None where ``ring`` holds at the scene's gap, else :func:`ring_rupture`.  At fixed volume the onset lies
    past half the fold (where :func:`~phasefield.exact.unequal.antisymmetric_onset` starts looking), so a ring
    closer than that holds without it (the onset takes seconds to find)."""
    sp = scene.spheres[ring.spheres[0]]
    gap = _gap(scene, *ring.spheres)
    if scene.volume is not None:
        # the fold lies beyond (V/R^3)^(1/3) R at every angle below 90 degrees (tests/test_rings.py checks it from
        # V = 0.001 to 0.5): a ring closer than a quarter of that holds without finding its fold (a second)
        if gap < FOLD_LOWER_FRACTION * sp.radius * (ring.volume / sp.radius**3) ** (1.0 / 3.0):
            return None
        if gap < 0.5 * _fold(float(ring.volume), float(sp.contact_angle), float(sp.radius)):
            return None
    end = ring_rupture(scene, ring)
    return None if gap < end["gap"] else end


# ---------------------------------------------------------------------------------------------------------
# the bodies' shapes: sample points of their free surfaces, and whether a point lies in their liquid


def _frame(axis):
    """Two unit vectors completing ``axis`` to an orthonormal frame."""
    a = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(axis, a)
    u /= np.linalg.norm(u)
    return u, np.cross(axis, u)


class _RingShape:
    """A ring's exact bridge placed in the scene: its meridian about the axis from sphere i to j."""

    def __init__(self, scene, ring, bridge):
        i, j = ring.spheres
        ci, cj = scene.centers[i], scene.centers[j]
        d = cj - ci
        self.axis = d / np.linalg.norm(d)
        radius = scene.spheres[i].radius
        self.mid = ci + (radius + 0.5 * bridge.gap) * self.axis
        r, z = bridge.profile(MERIDIAN_SAMPLES)
        if np.any(np.diff(z) <= 0):
            raise _NotSeparate("a ring's meridian turns back along its axis")
        self.r, self.z = r, z
        self.spheres = (i, j)
        self.centers, self.radius = (ci, cj), radius
        self.caps = {
            i: (self.axis, math.radians(bridge.half_filling_angle)),
            j: (-self.axis, math.radians(bridge.half_filling_angle)),
        }

    def surface(self):
        u, v = _frame(self.axis)
        phi = np.linspace(0.0, 2 * np.pi, AZIMUTH_SAMPLES, endpoint=False)
        ring = np.cos(phi)[:, None] * u + np.sin(phi)[:, None] * v  # (A, 3)
        pts = self.mid + self.z[:, None, None] * self.axis + self.r[:, None, None] * ring[None]
        return pts.reshape(-1, 3)

    def holds(self, p, margin):
        """Whether the points ``p`` lie in the ring's liquid (within ``margin``)."""
        q = p - self.mid
        z = q @ self.axis
        r = np.linalg.norm(q - z[:, None] * self.axis, axis=1)
        inside = (z > self.z[0] - margin) & (z < self.z[-1] + margin)
        inside &= r < np.interp(z, self.z, self.r) + margin
        for c in self.centers:
            inside &= np.linalg.norm(p - c, axis=1) > self.radius - margin
        return inside


class _DropShape:
    """A drop of known volume placed on its sphere."""

    def __init__(self, scene, drop, solution):
        self.spheres = (drop.sphere,)
        self.center = scene.centers[drop.sphere]
        self.radius = scene.spheres[drop.sphere].radius
        self.axis = np.asarray(drop.direction, float)
        self.cap_center = self.center + solution.center_distance * self.axis
        self.rho = solution.cap_radius
        self.caps = {drop.sphere: (self.axis, math.radians(solution.half_filling_angle))}

    def surface(self):
        u, v = _frame(self.axis)
        # the drop's sphere beyond the solid: polar angles psi about its centre from the axis with
        # |c + (d + rho cos psi) e + rho sin psi n - c| > R, i.e. cos psi > (R^2 - d^2 - rho^2) / (2 d rho)
        d = float(np.linalg.norm(self.cap_center - self.center))
        top = (
            math.pi
            if d == 0
            else math.acos(float(np.clip((self.radius**2 - d**2 - self.rho**2) / (2 * d * self.rho), -1, 1)))
        )
        psi = np.linspace(0.0, top, MERIDIAN_SAMPLES)
        phi = np.linspace(0.0, 2 * np.pi, AZIMUTH_SAMPLES, endpoint=False)
        around = np.cos(phi)[:, None] * u + np.sin(phi)[:, None] * v
        dirs = np.cos(psi)[:, None, None] * self.axis + np.sin(psi)[:, None, None] * around[None]
        return (self.cap_center + self.rho * dirs).reshape(-1, 3)

    def holds(self, p, margin):
        return (np.linalg.norm(p - self.cap_center, axis=1) < self.rho + margin) & (
            np.linalg.norm(p - self.center, axis=1) > self.radius - margin
        )


class _NotSeparate(Exception):
    """The liquid is not in separate rings and drops (the exact description does not hold)."""


def _contact(scene, a, b, margin) -> str | None:
    """How the shapes ``a`` and ``b`` touch (a phrase), or None where they do not: caps that meet on a
    shared sphere, or a free surface in the other's liquid."""
    for s in sorted(set(a.caps) & set(b.caps)):
        (ea, ba), (eb, bb) = a.caps[s], b.caps[s]
        if math.acos(float(np.clip(ea @ eb, -1, 1))) < ba + bb + margin / scene.spheres[s].radius:
            return f"their wetted caps meet on sphere {s}"
    if np.any(b.holds(a.surface(), margin)) or np.any(a.holds(b.surface(), margin)):
        return "a free surface reaches the other's liquid"
    return None


def _in_contact(scene, a, b, margin) -> bool:
    """Whether the shapes ``a`` and ``b`` touch (:func:`_contact`)."""
    return _contact(scene, a, b, margin) is not None


def _touches_a_sphere(scene, shape, margin) -> bool:
    pts = shape.surface()
    for k, sp in enumerate(scene.spheres):
        if k not in shape.spheres and np.any(np.linalg.norm(pts - scene.centers[k], axis=1) < sp.radius + margin):
            return True
    return False


def contacts(scene, shapes, margin) -> list[tuple[int, int]]:
    """The pairs (a, b), a < b, of ``shapes`` in contact."""
    return [
        (a, b)
        for a in range(len(shapes))
        for b in range(a + 1, len(shapes))
        if _in_contact(scene, shapes[a], shapes[b], margin)
    ]


# ---------------------------------------------------------------------------------------------------------
# the exact state


def _gap(scene, i, j) -> float:
    return geometry.surface_gap(scene.centers, scene.radii, i, j)


def _broken(scene, liquid: RingLiquid) -> tuple[list[Ring], list[Drop], list[dict]]:
    """The rings of ``liquid`` that hold at the scene's gaps, the drops (old and new) and the ruptures."""
    rings, drops, broke = [], list(liquid.drops), []
    for ring in liquid.rings:
        i, j = ring.spheres
        end = _holds(scene, ring)
        if end is None:
            rings.append(ring)
            continue
        broke.append({"spheres": [i, j], **end})
        if scene.volume is None:
            continue  # at a negative pressure the liquid of a broken ring leaves for the reservoir
        e = scene.centers[j] - scene.centers[i]
        e = e / np.linalg.norm(e)
        half = 0.5 * ring.volume if end["by"] == "fold" else None
        most = ring.volume if half is None else half
        drops.append(Drop(i, half, tuple(e), most))
        drops.append(Drop(j, half, tuple(-e), most))
    return rings, drops, broke


def _solve_bodies(scene, rings, drops):
    """The exact bridge of every ring and solution of every drop of known volume."""
    bridges = []
    for ring in rings:
        i, j = ring.spheres
        sp = scene.spheres[i]
        if scene.volume is None:
            br = _pressure_bridge(scene.pressure, _gap(scene, i, j), sp.contact_angle, sp.radius, scene.surface_tension)
            if br is None:
                raise _NotSeparate(f"ring {i}-{j}: no stable bridge at pressure {scene.pressure:g}")
            bridges.append(br)
            continue
        try:
            bridges.append(
                bridge_fixed_volume(ring.volume, _gap(scene, i, j), sp.contact_angle, sp.radius, scene.surface_tension)
            )
        except (NoBridgeError, BridgeNotResolvedError) as exc:
            raise _NotSeparate(f"ring {i}-{j}: {exc}") from None
    sols = [
        None
        if d.volume is None
        else drop_on_sphere(
            d.volume, scene.spheres[d.sphere].contact_angle, scene.spheres[d.sphere].radius, scene.surface_tension
        )
        for d in drops
    ]
    return bridges, sols


def _settle(scene, rings, drops, margin):
    """Drain or merge the drops that touch (module docstring) until no two bodies touch: (rings, drops,
    bridges, drop solutions, shapes); raises :class:`_NotSeparate` on any other contact."""
    for _ in range(4 * (len(rings) + len(drops)) + 4):
        bridges, sols = _solve_bodies(scene, rings, drops)
        shapes = [_RingShape(scene, r, b) for r, b in zip(rings, bridges)]
        for d, sol in zip(drops, sols):
            if sol is None:
                # the largest the drop can be: if that touches nothing, neither does the drop
                biggest = drop_on_sphere(
                    d.max_volume,
                    scene.spheres[d.sphere].contact_angle,
                    scene.spheres[d.sphere].radius,
                    scene.surface_tension,
                )
                shapes.append(_DropShape(scene, d, biggest))
            else:
                shapes.append(_DropShape(scene, d, sol))
        touching = contacts(scene, shapes, margin)
        if not touching:
            # bodies that drain or merge are one first: then none may reach a sphere it does not wet
            for k, sh in enumerate(shapes):
                if _touches_a_sphere(scene, sh, margin):
                    raise _NotSeparate(f"{'a ring' if k < len(rings) else 'a drop'} reaches a sphere it does not wet")
            return rings, drops, bridges, sols, shapes
        a, b = touching[0]
        nr = len(rings)
        if b < nr:
            (i, j), (k, m) = rings[a].spheres, rings[b].spheres
            raise _NotSeparate(f"rings {i}-{j} and {k}-{m} touch: {_contact(scene, shapes[a], shapes[b], margin)}")
        drop = drops[b - nr]
        partners = [x for x, y in touching if y == b] + [y for x, y in touching if x == b]
        if len(partners) > 1:
            raise _NotSeparate("a drop touches two bodies")
        if a < nr:
            if drop.volume is None:
                raise _NotSeparate("a drop of unknown volume could reach a ring")
            if drop.sphere not in rings[a].spheres:
                raise _NotSeparate("a drop reaches a ring that does not wet its sphere (a body over three spheres)")
            # the drop drains into the ring
            rings = [Ring(r.spheres, r.volume + drop.volume) if k == a else r for k, r in enumerate(rings)]
            drops = [d for k, d in enumerate(drops) if k != b - nr]
            continue
        other = drops[a - nr]
        if other.sphere != drop.sphere:
            raise _NotSeparate("drops on two spheres touch (a bridge would form)")
        # two drops on one sphere merge, centred between them (weighted by what they hold, or may hold); of
        # unknown volume if either is
        w = np.asarray(other.direction) * other.max_volume + np.asarray(drop.direction) * drop.max_volume
        volume = None if other.volume is None or drop.volume is None else other.volume + drop.volume
        merged = Drop(drop.sphere, volume, tuple(w / np.linalg.norm(w)), other.max_volume + drop.max_volume)
        drops = [d for k, d in enumerate(drops) if k not in (a - nr, b - nr)] + [merged]
    raise _NotSeparate("the drops did not settle")


def exact_state(scene, liquid: RingLiquid, margin: float | None = None):
    """The state of ``scene`` whose liquid is ``liquid`` (carried from the state before), solved exactly:
    a :class:`~phasefield.equilibrium.Result` (``settings["exact_rings"]`` holds the liquid, the rings that
    broke since ``liquid`` and the reason), or None where the exact description does not hold (module
    docstring)."""
    t0 = time.perf_counter()
    margin = CONTACT_MARGIN * float(scene.radii.min()) if margin is None else margin
    try:
        rings, drops, broke = _broken(scene, liquid)
        rings, drops, bridges, sols, _ = _settle(scene, rings, drops, margin)
    except (_NotSeparate, PhasefieldError):
        # not separate rings and drops, or an exact solution not found (a shooting that fails near a fold):
        # either way the grid takes the state
        return None
    if scene.volume is None:
        rings = [Ring(r.spheres, float(b.volume)) for r, b in zip(rings, bridges)]
    n = len(scene.spheres)
    forces = np.zeros((n, 3))
    wetted = np.zeros(n)
    bodies, necks = [], []
    for ring, br in zip(rings, bridges):
        i, j = ring.spheres
        e = scene.centers[j] - scene.centers[i]
        e /= np.linalg.norm(e)
        # the bridge pulls each sphere towards the other (attractive force positive)
        forces[i] += br.force * e
        forces[j] -= br.force * e
        wetted[i] += br.wetted_area
        wetted[j] += br.wetted_area
        bodies.append(
            {
                "volume": ring.volume,
                "spheres": [i, j],
                "morphology": "pendular ring",
                "laplace_pressure": br.laplace_pressure,
                "energy": br.surface_energy,
                "liquid_gas_area": br.liquid_gas_area,
                "wetted_area": 2 * br.wetted_area,
            }
        )
        necks.append({"spheres": [i, j], "neck_radius": br.neck_radius})
    for d, sol in zip(drops, sols):
        if sol is None:
            wetted[d.sphere] = math.nan  # the sphere's wetted area is not known
        else:
            wetted[d.sphere] += sol.wetted_area
        bodies.append(
            {
                "volume": d.volume,
                "spheres": [d.sphere],
                "morphology": "isolated drop",
                "laplace_pressure": None if sol is None else sol.laplace_pressure,
                "energy": None if sol is None else sol.surface_energy,
                "liquid_gas_area": None if sol is None else sol.liquid_gas_area,
                "wetted_area": None if sol is None else sol.wetted_area,
            }
        )
    # largest body first, as the grid's bodies are listed
    bodies.sort(key=lambda b: -(b["volume"] if b["volume"] is not None else 0.0))
    energies = [b["energy"] for b in bodies]
    known = all(e is not None for e in energies)
    held = RingLiquid(tuple(rings), tuple(drops))
    settings = {
        "model": "exact rings",
        "exact_rings": {"liquid": held.to_dict(), "broke": broke},
    }
    warnings = []
    if not known:
        warnings.append(
            "a ring broke past its antisymmetric onset: how its liquid split between its spheres "
            "is not known, nor the energy, area or pressure of its drops (the forces are exact)"
        )
    elapsed = time.perf_counter() - t0
    return Result(
        converged=True,
        iterations=0,
        wall_time_s=elapsed,
        mode=scene.mode,
        # at fixed volume the total is the scene's (each body keeps its own); at fixed pressure the rings'
        volume=float(scene.volume) if scene.volume is not None else float(sum(r.volume for r in rings)),
        laplace_pressure=scene.pressure if scene.volume is None else bodies[0]["laplace_pressure"] if bodies else None,
        energy=float(sum(energies)) if known else None,
        spheres=[
            {
                "force": [float(v) for v in forces[s]],
                "wetted_area": float(wetted[s]) if math.isfinite(wetted[s]) else None,
            }
            for s in range(n)
        ],
        clusters=bodies,
        bridges=necks,
        settings=settings,
        convergence={"reason": "exact", "solve_time_s": elapsed, "evaluations": 0},
        warnings=warnings,
        status=0 if not warnings else 1,
    )


def why_not_exact(scene, liquid: RingLiquid, margin: float | None = None) -> str | None:
    """Why ``liquid`` at the scene's spheres is not separate rings and drops described exactly (a phrase:
    the contact, or the exact solution not found), or None where it is (:func:`exact_state`)."""
    margin = CONTACT_MARGIN * float(scene.radii.min()) if margin is None else margin
    try:
        rings, drops, _ = _broken(scene, liquid)
        _settle(scene, rings, drops, margin)
    except _NotSeparate as exc:
        return str(exc)
    except PhasefieldError as exc:
        return f"its exact solution was not found: {exc}"
    return None


def grid_start(scene, liquid: RingLiquid | None):
    """The initial liquid (:func:`phasefield.grid.rings_liquid`) of a fresh grid relaxation of ``scene`` from
    the rings of ``liquid`` where they are, each lens sized to its ring's volume (at fixed volume; rings about
    to touch then share one volume constraint): where the exact description ends in a contact it cannot
    follow, the grid starts from the rings where they are, not from a grid state carried over the way
    since.  None where ``liquid`` holds drops (which a fresh start does not place) or no ring, where no lens
    can be placed, or where a mirror plane of the scene's grid maps a ring onto one of another volume (the
    reduced box would impose a symmetry the liquid does not have)."""
    if liquid is None or liquid.drops or not liquid.rings:
        return None
    ordered = sorted(liquid.rings, key=lambda r: r.spheres)
    volume = {r.spheres: r.volume for r in ordered}
    for perm in scene_mirrors(scene).permutations:
        for (i, j), v in volume.items():
            image = volume.get(tuple(sorted((perm[i], perm[j]))))
            if image is None or abs(image - v) > 1e-9 * abs(v):
                return None
    try:
        return gridmod.rings_liquid(
            scene, [r.spheres for r in ordered], None if scene.volume is None else [r.volume for r in ordered]
        )
    except PhasefieldError:
        return None


def met_before_breaking(scene_at, liquid: RingLiquid, lo: float, hi: float) -> str | None:
    """Whether the bodies of ``liquid`` touched just before a ring of it broke between the displacements
    ``lo`` and ``hi`` (``scene_at(x)``, the scene at x): the contact (:func:`why_not_exact`) or None.  A state
    is checked only where a sweep visits it, and at complete wetting two rings on one sphere meet in a window
    just before their fold (docs/theory.md): a step across both would otherwise break the rings at their
    folds as if they had stayed apart."""
    for ring in liquid.rings:
        try:
            if _holds(scene_at(hi), ring) is None:
                continue
        except (_NotSeparate, PhasefieldError):
            continue
        found = rupture_displacement(scene_at, liquid, ring.spheres, lo, hi)
        if found is None:
            continue
        before = lo + (found[0] - lo) * (1.0 - 1e-9)
        why = why_not_exact(scene_at(before), liquid)
        if why is not None:
            return why
    return None


def seen_broken(scene, liquid: RingLiquid):
    """Where a ring of ``liquid`` has broken at the scene's gaps: a result that shows the rupture and no
    more (``settings["stopped_at_rupture"]``, as a relaxation stopped where it saw one), its bodies the rings
    that hold and the drops (its forces, necks, pressure and energy not evaluated: NaN or None); None where
    every ring holds.  A sweep's
    bisection needs no more of a trial past a rupture, also where what the rupture leaves is not known."""
    try:
        rings, drops, broke = _broken(scene, liquid)
    except (_NotSeparate, PhasefieldError):
        return None
    if not broke:
        return None
    n = len(scene.spheres)
    bodies = [
        {"volume": r.volume, "spheres": list(r.spheres), "morphology": "pendular ring", "laplace_pressure": None}
        for r in rings
    ]
    bodies += [
        {"volume": d.volume, "spheres": [d.sphere], "morphology": "isolated drop", "laplace_pressure": None}
        for d in drops
    ]
    return Result(
        converged=False,
        iterations=0,
        wall_time_s=0.0,
        mode=scene.mode,
        volume=float(scene.volume) if scene.volume is not None else float(sum(r.volume for r in rings)),
        laplace_pressure=scene.pressure,
        energy=None,
        spheres=[{"force": [math.nan] * 3, "wetted_area": None} for _ in range(n)],
        clusters=bodies,
        bridges=[{"spheres": list(r.spheres), "neck_radius": math.nan} for r in rings],
        settings={
            "model": "exact rings",
            "stopped_at_rupture": True,
            "exact_rings": {"liquid": RingLiquid(tuple(rings), tuple(drops)).to_dict(), "broke": broke},
        },
        convergence={"reason": "exact", "solve_time_s": 0.0, "evaluations": 0},
    )


def handover_check(grid_result, exact_result, surface_tension: float = 1.0) -> dict:
    """A grid state and the exact state of the same liquid at the same place, compared: the largest force
    difference over the spheres relative to the largest exact force, each ring's pressure and volume (at fixed
    volume the grid's by construction, at fixed pressure the exact bridge's) and the energy relative to the
    exact ones (signed, grid minus exact); and the energy difference per σ A_lg of the exact bodies
    (``energy_per_area``: the energy σ(A_lg − cos θ A_wet) of a ring goes through zero as its gap grows, where
    the relative difference means little)."""
    fg = np.array([s["force"] for s in grid_result.spheres], float)
    fe = np.array([s["force"] for s in exact_result.spheres], float)
    scale = float(np.linalg.norm(fe, axis=1).max())
    pressures, volumes = {}, {}
    area = sum(b.get("liquid_gas_area") or 0.0 for b in exact_result.clusters)
    for b in exact_result.clusters:
        if len(b["spheres"]) != 2:
            continue
        mine = [g for g in grid_result.clusters if g["spheres"] == b["spheres"]]
        key = "-".join(map(str, b["spheres"]))
        if mine and mine[0].get("laplace_pressure") is not None:
            pressures[key] = (mine[0]["laplace_pressure"] - b["laplace_pressure"]) / abs(b["laplace_pressure"])
        if mine:
            volumes[key] = (mine[0]["volume"] - b["volume"]) / b["volume"]
    return {
        "force": float(np.linalg.norm(fg - fe, axis=1).max() / scale) if scale > 0 else None,
        "laplace_pressure": pressures,
        "volume": volumes,
        "energy": None
        if exact_result.energy is None
        else (grid_result.energy - exact_result.energy) / abs(exact_result.energy),
        "energy_per_area": None
        if exact_result.energy is None or not area
        else (grid_result.energy - exact_result.energy) / (surface_tension * area),
    }


def rupture_displacement(scene_at, liquid: RingLiquid, pair, lo: float, hi: float):
    """The displacement in [lo, hi] at which the ring of ``liquid`` on ``pair`` reaches the gap at which it
    breaks, ``scene_at(lam)`` being the scene at displacement lam: (displacement, what breaks it), or None
    where the bracket does not hold that gap (another cause broke the bridge)."""
    ring = next((r for r in liquid.rings if tuple(r.spheres) == tuple(pair)), None)
    if ring is None:
        return None
    try:
        end = ring_rupture(scene_at(lo), ring)
    except (_NotSeparate, PhasefieldError):
        return None

    def past(lam):
        return _gap(scene_at(lam), *ring.spheres) - end["gap"]

    if not (past(lo) < 0 <= past(hi)):
        return None
    return float(brentq(past, lo, hi, xtol=1e-12, rtol=1e-14)), end["by"]

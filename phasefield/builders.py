"""Ready-made scenes for examples, scripts and tests: the two-sphere bridge in any placement, three equal
spheres on an equilateral triangle, clusters (a tetrahedron, a pyramid, a sphere resting on two on a wall) and
their centres.

These build ordinary validated scenes (:func:`phasefield.io.config.load_scene`),
so what they return is exactly what the same YAML would give.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from .io.config import load_scene
from .scene import Scene


def two_spheres(
    contact_angle: float | Sequence[float],
    gap: float,
    *,
    volume: float | None = None,
    pressure: float | None = None,
    radii: Sequence[float] = (1.0, 1.0),
    center: Sequence[float] = (0.0, 0.0, 0.0),
    axis: Sequence[float] = (0.0, 0.0, 1.0),
    grid: Mapping[str, Any] | None = None,
    solver: Mapping[str, Any] | None = None,
    sweep: Mapping[str, Any] | None = None,
) -> Scene:
    """Two spheres whose surfaces are ``gap`` apart (negative: overlapping) along ``axis``.

    Sphere 0 (radius ``radii[0]``) lies on the -axis side, sphere 1 on the +axis side, and the
    point of the axis mid-way between their surfaces is ``center``; ``contact_angle`` is one angle
    or a pair (sphere 0, sphere 1), in degrees.  Give exactly one of ``volume`` and ``pressure``.
    """
    angles = (contact_angle, contact_angle) if np.ndim(contact_angle) == 0 else tuple(contact_angle)
    u = np.asarray(axis, float)
    u = u / np.linalg.norm(u)
    mid = np.asarray(center, float)
    r0, r1 = float(radii[0]), float(radii[1])
    c0 = mid - (r0 + gap / 2) * u
    c1 = mid + (r1 + gap / 2) * u
    spheres = [
        {"center": [float(x) for x in c0], "radius": r0, "contact_angle": float(angles[0])},
        {"center": [float(x) for x in c1], "radius": r1, "contact_angle": float(angles[1])},
    ]
    return _scene(spheres, {}, volume, pressure, grid, solver, sweep)


def _scene(spheres, liquid, volume, pressure, grid, solver, sweep, walls=None) -> Scene:
    """The checked scene of ``spheres`` (config mappings), the ``liquid`` keys besides ``volume`` and
    ``pressure`` (each set when given), and the optional ``grid``, ``solver`` and ``sweep`` blocks and
    ``walls``."""
    liquid = dict(liquid)
    if volume is not None:
        liquid["volume"] = volume
    if pressure is not None:
        liquid["pressure"] = pressure
    cfg: dict[str, Any] = {"spheres": spheres, "liquid": liquid}
    if walls:
        cfg["walls"] = [dict(w) for w in walls]
    for key, block in (("grid", grid), ("solver", solver), ("sweep", sweep)):
        if block:
            cfg[key] = dict(block)
    return load_scene(cfg)


def triangle_centers(gap: float, radius: float = 1.0) -> np.ndarray:
    """Centres, shape (3, 3), of three spheres of ``radius`` on an equilateral triangle in the z = 0
    plane, their surfaces ``gap`` apart: centroid at the origin, sphere 0 on the +y axis, sphere 1 at
    210 and sphere 2 at 330 degrees from +x (mirror images in x = 0).  Each centre is
    (2 radius + gap) / sqrt(3) from the centroid, so moving all three inwards by d shrinks every gap
    by sqrt(3) d."""
    rc = (2.0 * radius + gap) / np.sqrt(3.0)
    angles = np.pi / 2 + 2 * np.pi * np.arange(3) / 3
    return np.stack([rc * np.cos(angles), rc * np.sin(angles), np.zeros(3)], axis=1)


def three_spheres(
    contact_angle: float,
    gap: float,
    *,
    volume: float | None = None,
    pressure: float | None = None,
    initial: str = "auto",
    ring_volumes: Sequence[float] | None = None,
    radius: float = 1.0,
    grid: Mapping[str, Any] | None = None,
    solver: Mapping[str, Any] | None = None,
    sweep: Mapping[str, Any] | None = None,
) -> Scene:
    """Three equal spheres on an equilateral triangle (:func:`triangle_centers`), their surfaces ``gap``
    apart, all of ``contact_angle`` (degrees); ``initial`` and ``ring_volumes`` are ``liquid.initial`` and
    ``liquid.ring_volumes``.  Give exactly one of ``volume`` and ``pressure``."""
    return cluster(
        triangle_centers(gap, radius),
        contact_angle,
        volume=volume,
        pressure=pressure,
        initial=initial,
        ring_volumes=ring_volumes,
        radius=radius,
        grid=grid,
        solver=solver,
        sweep=sweep,
    )


def tetrahedron_centers(gap: float, radius: float = 1.0) -> np.ndarray:
    """Centres, shape (4, 3), of four spheres of ``radius`` on a regular tetrahedron, every two surfaces
    ``gap`` apart (edge L = 2 radius + gap): (+-L/2, 0, -L/(2 sqrt 2)) and (0, +-L/2, L/(2 sqrt 2)),
    centroid at the origin, the mirror planes x = 0 and y = 0 on the grid's axes."""
    edge = 2.0 * radius + gap
    a, b = 0.5 * edge, edge / (2.0 * np.sqrt(2.0))
    return np.array([[a, 0.0, -b], [-a, 0.0, -b], [0.0, a, b], [0.0, -a, b]])


def pyramid_centers(gap: float, radius: float = 1.0) -> np.ndarray:
    """Centres, shape (5, 3), of five spheres of ``radius`` on a square pyramid whose eight edges are all
    2 radius + gap long (every neighbour's surface ``gap`` away; the base's diagonals are not close):
    the base (+-L/2, +-L/2, 0) (spheres 0-3, in order around it) and the apex (0, 0, L/sqrt 2) (sphere 4);
    the mirror planes x = 0 and y = 0 on the grid's axes."""
    edge = 2.0 * radius + gap
    a = 0.5 * edge
    base = [[a, a, 0.0], [-a, a, 0.0], [-a, -a, 0.0], [a, -a, 0.0]]
    return np.array(base + [[0.0, 0.0, edge / np.sqrt(2.0)]])


def on_wall_centers(gap: float, wall_gap: float, radius: float = 1.0) -> np.ndarray:
    """Centres, shape (3, 3), of a sphere resting on two spheres that rest on the floor z = 0: spheres 0 and 1
    at (+-L/2, 0, radius + wall_gap), sphere 2 above them at (0, 0, radius + wall_gap + L sqrt(3)/2), every two
    surfaces ``gap`` apart (L = 2 radius + gap) and the lower two ``wall_gap`` above the floor; the mirror
    planes x = 0 and y = 0 on the grid's axes."""
    edge = 2.0 * radius + gap
    z0 = radius + wall_gap
    return np.array([[0.5 * edge, 0.0, z0], [-0.5 * edge, 0.0, z0], [0.0, 0.0, z0 + edge * np.sqrt(3.0) / 2.0]])


def cluster(
    centers,
    contact_angle: float,
    *,
    volume: float | None = None,
    pressure: float | None = None,
    initial: str = "auto",
    ring_volumes: Sequence[float] | None = None,
    radius: float = 1.0,
    grid: Mapping[str, Any] | None = None,
    solver: Mapping[str, Any] | None = None,
    sweep: Mapping[str, Any] | None = None,
    walls: Sequence[Mapping[str, Any]] | None = None,
) -> Scene:
    """Equal spheres of ``radius`` and ``contact_angle`` (degrees) at ``centers`` (for example
    :func:`triangle_centers`, :func:`tetrahedron_centers`, :func:`pyramid_centers`, :func:`on_wall_centers`),
    ``initial`` and ``ring_volumes`` as ``liquid.initial`` and ``liquid.ring_volumes``, the optional ``grid``,
    ``solver`` and ``sweep`` blocks and ``walls`` (entries of the ``walls`` list).  Give exactly one of
    ``volume`` and ``pressure``."""
    liquid: dict[str, Any] = {"initial": initial}
    if ring_volumes is not None:
        liquid["ring_volumes"] = [float(v) for v in ring_volumes]
    spheres = [
        {"center": [float(x) for x in c], "radius": float(radius), "contact_angle": float(contact_angle)}
        for c in np.asarray(centers, float)
    ]
    return _scene(spheres, liquid, volume, pressure, grid, solver, sweep, walls)

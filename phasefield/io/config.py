"""Scene files: read, validate and write back the YAML description of a problem.

A scene file (or an equivalent dict) looks like::

    spheres:                      # any number >= 1
      - {center: [0, 0, -1.05], radius: 1.0, contact_angle: 30}
      - {center: [0, 0,  1.05], radius: 1.0, contact_angle: 30}
    liquid:
      volume: 0.05                # or  pressure: -3.0  (exactly one of the two)
    surface_tension: 1.0          # optional
    grid: {spacing: 0.02}         # optional, keys of GridSettings
    solver: {method: lbfgs}       # optional, keys of SolverSettings

:func:`load_scene` turns it into a validated :class:`~phasefield.scene.Scene`;
every problem is reported as a :class:`~phasefield.errors.ConfigError` naming
the offending key by its dotted path (``spheres[1].radius``) and saying in one
line what is wrong.  :func:`scene_to_config` goes the other way.
"""

from __future__ import annotations

import copy
import dataclasses
import difflib
import math
import os
import re
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import yaml

from ..errors import ConfigError
from ..geometry import coaxial_frame
from ..presets import MIN_TARGET, NAMES
from ..scene import _CHECK as _SCENE_CHECK
from ..scene import (
    INITIAL_MORPHOLOGIES,
    SWEEP_DIRECTIONS,
    SWEEP_TILT,
    Gravity,
    GridSettings,
    Scene,
    SolverSettings,
    Sphere,
    SweepSettings,
    Wall,
)

__all__ = [
    "MAX_OVERLAP",
    "SOLVER_METHODS",
    "load_scene",
    "parse_scene",
    "read_config_file",
    "parse_yaml",
    "scene_to_config",
]

#: Solver methods accepted in ``solver.method``.
SOLVER_METHODS: tuple[str, ...] = ("lbfgs", "cahn-hilliard")

#: Initial inverse Hessians of L-BFGS accepted in ``solver.preconditioner``.
PRECONDITIONERS: tuple[str, ...] = ("bulk_hessian", "diagonal")

#: Largest allowed interpenetration of two spheres, as a fraction of the smaller
#: radius.  A little overlap is tolerated because users often place touching
#: spheres with rounded coordinates; more is almost surely a typo.
MAX_OVERLAP = 0.05

#: The keys of a scene, of its ``sweep`` block, of each sphere and of ``liquid`` (``grid`` and ``solver``
#: keys are those of :data:`GRID_SPEC` and :data:`SOLVER_SPEC`).
SCENE_KEYS = ("spheres", "walls", "liquid", "surface_tension", "grid", "solver", "sweep", "accuracy", "gravity")
SWEEP_KEYS = (
    "move",
    "direction",
    "step",
    "max_displacement",
    "stop_at_rupture",
    "rupture_tolerance",
    "locate_rupture",
    "tilt",
    "extrapolate_rupture",
    "stability_test",
    "return",
    "stop_when_apart",
    "exact_rings",
)
_SWEEP_REQUIRED = ("move", "direction", "step", "max_displacement")
_TOP_REQUIRED = ("spheres", "liquid")
# contact_angle is required although Sphere has a default: the wetting of the
# spheres decides the answer, so a forgotten angle must not silently mean 0.
SPHERE_KEYS = ("center", "radius", "contact_angle")
LIQUID_KEYS = ("volume", "pressure", "initial", "ring_volumes")
# as for a sphere, a wall's angle is required
WALL_KEYS = ("point", "normal", "contact_angle")
GRAVITY_KEYS = ("acceleration", "density", "reference_point")
_GRAVITY_REQUIRED = ("acceleration", "density")

Validator = Callable[[Any, str], Any]

#: ``grid.axisymmetric: auto``: the (r, z) grid where the scene allows it (the default with ``accuracy``)
AXISYMMETRIC_AUTO = "auto"


# --------------------------------------------------------------------------
# YAML reading
# --------------------------------------------------------------------------


class _SceneLoader(yaml.SafeLoader):
    """SafeLoader that reads ``1e-9`` as a float and rejects duplicate keys.

    PyYAML follows YAML 1.1, where a float needs a dot (``1.0e-9``); ``1e-9``
    would silently become a string and then fail validation with a confusing
    message.  Duplicate keys are silently "last one wins" in PyYAML, which hides
    copy-paste mistakes in sphere lists.
    """

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict:
        seen: dict[tuple[str, str], yaml.Node] = {}
        for key_node, _ in node.value:
            # Only plain scalar keys can be compared cheaply; merge keys (<<) may repeat.
            if not isinstance(key_node, yaml.ScalarNode) or key_node.tag == "tag:yaml.org,2002:merge":
                continue
            ident = (key_node.tag, key_node.value)
            if ident in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f"duplicate key {key_node.value!r}", key_node.start_mark
                )
            seen[ident] = key_node
        return super().construct_mapping(node, deep=deep)


_SceneLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)$"),
    list("-+0123456789"),
)


def _one_line(text: str) -> str:
    """Collapse whitespace so that a message fits on one line."""
    return " ".join(str(text).split())


def parse_yaml(text: str, origin: str = "config") -> Any:
    """Parse YAML ``text`` with the scene loader; syntax errors become ConfigError(origin, ...)."""
    try:
        return yaml.load(text, Loader=_SceneLoader)  # noqa: S506 - a SafeLoader subclass
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = exc.problem or exc.context or "syntax error"
        raise ConfigError(origin, _one_line(f"invalid YAML{where}: {problem}")) from None
    except yaml.YAMLError as exc:
        raise ConfigError(origin, _one_line(f"invalid YAML: {exc}")) from None


def read_config_file(path: str | os.PathLike) -> Any:
    """Read and parse a YAML scene file; I/O and syntax problems become ConfigError(file name, ...)."""
    name = os.fspath(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(name, "no such file") from None
    except IsADirectoryError:
        raise ConfigError(name, "is a directory, not a scene file") from None
    except UnicodeDecodeError:
        raise ConfigError(name, "not a UTF-8 text file") from None
    except OSError as exc:
        raise ConfigError(name, _one_line(f"cannot read file: {exc.strerror or exc}")) from None
    raw = parse_yaml(text, origin=name)
    if raw is None:
        raise ConfigError(name, "file is empty")
    return raw


# --------------------------------------------------------------------------
# Value checks.  Each takes (value, field) and returns the converted value.
# --------------------------------------------------------------------------


def _describe(value: Any) -> str:
    """Short description of a bad value for an error message."""
    if value is None:
        return "null"
    if isinstance(value, (bool, np.bool_)):
        return f"boolean {bool(value)}"
    if isinstance(value, str):
        shown = value if len(value) <= 40 else value[:37] + "..."
        return f"string {shown!r}"
    if isinstance(value, Mapping):
        return "a mapping"
    if isinstance(value, (list, tuple)):
        return f"a list of {len(value)} items"
    if isinstance(value, (int, float, np.integer, np.floating)):
        return f"{value!r}"
    return f"a {type(value).__name__}"


def _is_number(value: Any) -> bool:
    """True for ints and floats (Python or numpy) but not for booleans."""
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, (bool, np.bool_))


def _path(parent: str, key: Any) -> str:
    """Dotted path of ``key`` inside ``parent``."""
    return f"{parent}.{key}" if parent else str(key)


def _as_float(value: Any, field: str, what: str = "a number") -> float:
    """A finite float from an int or float; booleans, strings, nan and inf are refused."""
    if not _is_number(value):
        raise ConfigError(field, f"expected {what}, got {_describe(value)}")
    try:
        result = float(value)
    except OverflowError:  # a huge Python int
        raise ConfigError(field, f"number is too large: {value}") from None
    if not math.isfinite(result):
        raise ConfigError(field, f"must be a finite number, got {result}")
    return result


def _fmt(x: float) -> str:
    """Compact number formatting for messages."""
    return f"{x:g}"


def number(
    *, gt: float | None = None, ge: float | None = None, le: float | None = None, optional: bool = False, unit: str = ""
) -> Validator:
    """Validator for a finite float with optional bounds (``optional``: null means "auto")."""

    def check(value: Any, field: str) -> float | None:
        if value is None and optional:
            return None
        what = "a number or null" if optional else "a number"
        x = _as_float(value, field, what)
        suffix = f" {unit}" if unit else ""
        if ge is not None and le is not None and not (ge <= x <= le):
            raise ConfigError(field, f"must be within [{_fmt(ge)}, {_fmt(le)}]{suffix}, got {_fmt(x)}")
        if gt is not None and not x > gt:
            raise ConfigError(field, f"must be > {_fmt(gt)}{suffix}, got {_fmt(x)}")
        if ge is not None and le is None and not x >= ge:
            raise ConfigError(field, f"must be >= {_fmt(ge)}{suffix}, got {_fmt(x)}")
        return x

    return check


def integer(*, ge: int) -> Validator:
    """Validator for an integer >= ``ge``.

    Integral floats such as ``4.0e7`` are accepted (people write cell counts
    that way); ``2.5`` and booleans are not.
    """

    def check(value: Any, field: str) -> int:
        if isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_)):
            n = int(value)
        elif _is_number(value) and math.isfinite(float(value)) and float(value).is_integer():
            n = int(value)
        else:
            raise ConfigError(field, f"expected an integer, got {_describe(value)}")
        if n < ge:
            raise ConfigError(field, f"must be >= {ge}, got {n}")
        return n

    return check


def boolean() -> Validator:
    """Validator for true/false (numbers and strings are refused)."""

    def check(value: Any, field: str) -> bool:
        if not isinstance(value, (bool, np.bool_)):
            raise ConfigError(field, f"expected true or false, got {_describe(value)}")
        return bool(value)

    return check


def boolean_or(word: str) -> Validator:
    """Validator for true/false or the one string ``word`` (numbers and other strings are refused)."""

    def check(value: Any, field: str) -> bool | str:
        if isinstance(value, str) and value == word:
            return word
        if not isinstance(value, (bool, np.bool_)):
            raise ConfigError(field, f"expected true, false or {word!r}, got {_describe(value)}")
        return bool(value)

    return check


def choice(options: Sequence[str]) -> Validator:
    """Validator for one string out of ``options`` (with a did-you-mean hint)."""

    def check(value: Any, field: str) -> str:
        allowed = ", ".join(repr(o) for o in options)
        if not isinstance(value, str):
            raise ConfigError(field, f"expected one of {allowed}, got {_describe(value)}")
        if value not in options:
            hint = _suggest(value, options)
            raise ConfigError(field, f"unknown value {value!r}, expected one of {allowed}{hint}")
        return value

    return check


def _suggest(word: Any, options: Sequence[str]) -> str:
    """``"; did you mean 'x'?"`` for the closest option, or ``""``."""
    close = difflib.get_close_matches(str(word).lower(), [o.lower() for o in options], n=1, cutoff=0.6)
    if not close:
        return ""
    original = next(o for o in options if o.lower() == close[0])
    return f"; did you mean {original!r}?"


def _mapping(value: Any, field: str) -> Mapping:
    """The value itself if it is a mapping, else ConfigError."""
    if not isinstance(value, Mapping):
        raise ConfigError(field, f"expected a mapping (key: value pairs), got {_describe(value)}")
    return value


def _check_keys(block: Mapping, field: str, allowed: Sequence[str], required: Sequence[str] = ()) -> None:
    """Unknown keys first (a typo also makes a required key "missing"; the typo is the real news)."""
    for key in block:
        if key not in allowed:
            hint = _suggest(key, allowed)
            if not hint:
                hint = f"; allowed keys: {', '.join(allowed)}"
            raise ConfigError(_path(field, key), f"unknown key{hint}")
    for key in required:
        if key not in block:
            raise ConfigError(_path(field, key), "required key is missing")


# Validators of the flat optional blocks; keys must match the dataclass fields
# (tests/test_config.py checks this, so a new setting cannot be forgotten here).
GRID_SPEC: dict[str, Validator] = {
    "spacing": number(gt=0, optional=True),
    "interface_width": number(gt=0, optional=True),
    "cells_per_width": number(gt=0),
    "cells_per_meniscus": number(gt=0),
    "wall_width": number(gt=0),
    "solid_margin": number(ge=0),
    "box_margin": number(ge=0),
    "max_cells": integer(ge=1),
    "symmetry": boolean(),
    "mirror_swaps": boolean(),
    "axisymmetric": boolean_or(AXISYMMETRIC_AUTO),
}

SOLVER_SPEC: dict[str, Validator] = {
    "method": choice(SOLVER_METHODS),
    "max_iterations": integer(ge=0),  # 0: only evaluate a restarted state
    "energy_tol": number(ge=0),  # 0 disables the criterion
    "pressure_tol": number(ge=0),
    "force_tol": number(ge=0),
    "check_every": integer(ge=1),
    "history": integer(ge=1),
    "time_step": number(gt=0, optional=True),
    "narrow_band": boolean(),
    "coarse_start": boolean(),
    "preconditioner": choice(PRECONDITIONERS),
}


# --------------------------------------------------------------------------
# Block parsers
# --------------------------------------------------------------------------


def _parse_center(value: Any, field: str) -> tuple[float, float, float]:
    """A list of exactly three finite numbers."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        raise ConfigError(field, f"expected a list of 3 numbers [x, y, z], got {_describe(value)}")
    x, y, z = (_as_float(c, f"{field}[{i}]") for i, c in enumerate(value))
    return (x, y, z)


def _parse_sphere(value: Any, field: str) -> Sphere:
    """One entry of ``spheres``."""
    block = _mapping(value, field)
    _check_keys(block, field, SPHERE_KEYS, required=SPHERE_KEYS)
    center = _parse_center(block["center"], f"{field}.center")
    radius = number(gt=0)(block["radius"], f"{field}.radius")
    angle, receding = _parse_contact_angle(block["contact_angle"], f"{field}.contact_angle")
    return Sphere(center=center, radius=radius, contact_angle=angle, receding_angle=receding)


def _parse_contact_angle(value: Any, field: str) -> tuple[float, float | None]:
    """A sphere's ``contact_angle``: a number (degrees), or ``{advancing: a, receding: r}`` with r <= a
    (contact-angle hysteresis).  Returns (angle or advancing angle, receding angle or None)."""
    angle = number(ge=0, le=180, unit="degrees")
    if not isinstance(value, Mapping):
        return angle(value, field), None
    _check_keys(value, field, ("advancing", "receding"), required=("advancing", "receding"))
    advancing = angle(value["advancing"], f"{field}.advancing")
    receding = angle(value["receding"], f"{field}.receding")
    if receding > advancing:
        raise ConfigError(
            f"{field}.receding",
            f"the receding angle {_fmt(receding)} is larger than the advancing angle {_fmt(advancing)}",
        )
    return advancing, receding


def _parse_spheres(value: Any) -> tuple[Sphere, ...]:
    """The sphere list: at least one sphere, no two overlapping much."""
    if isinstance(value, Mapping) or not isinstance(value, (list, tuple)):
        raise ConfigError("spheres", f"expected a list of spheres, got {_describe(value)}")
    if not value:
        raise ConfigError("spheres", "the list is empty; at least one sphere is needed")
    spheres = tuple(_parse_sphere(s, f"spheres[{i}]") for i, s in enumerate(value))
    _check_overlaps(spheres)
    return spheres


def _check_overlaps(spheres: Sequence[Sphere]) -> None:
    """Refuse pairs interpenetrating by more than MAX_OVERLAP of the smaller radius.

    All pairs for a few spheres; a k-d tree keeps this O(n log n) for packings of many (scipy.spatial
    takes 0.2 s to import, more than the check of a small scene).
    """
    if len(spheres) < 2:
        return
    centers = np.array([s.center for s in spheres], dtype=float)
    radii = np.array([s.radius for s in spheres], dtype=float)
    if len(spheres) <= 64:
        pairs = np.array(np.triu_indices(len(spheres), k=1)).T
    else:
        # imported on use: scipy.spatial adds to start-up; only this step needs it
        from scipy.spatial import cKDTree

        pairs = cKDTree(centers).query_pairs(r=2.0 * radii.max(), output_type="ndarray")
    if len(pairs) == 0:
        return
    i, j = pairs[:, 0], pairs[:, 1]
    dist = np.linalg.norm(centers[i] - centers[j], axis=1)
    overlap = radii[i] + radii[j] - dist
    limit = MAX_OVERLAP * np.minimum(radii[i], radii[j])
    # A relative slack so that "exactly 5%" written in decimal is not refused by rounding.
    bad = np.flatnonzero(overlap > limit + 1e-9 * (radii[i] + radii[j]))
    if bad.size == 0:
        return
    k = bad[np.lexsort((j[bad], i[bad]))[0]]  # report the first pair in file order
    a, b = sorted((int(i[k]), int(j[k])))
    raise ConfigError(
        "spheres",
        f"spheres[{a}] and spheres[{b}] overlap by {_fmt(overlap[k])}, more than "
        f"{MAX_OVERLAP:.0%} of the smaller radius ({_fmt(limit[k])} allowed)",
    )


def _parse_walls(value: Any, spheres: Sequence[Sphere]) -> tuple[Wall, ...]:
    """``walls``: a list of flat walls, each a point of its surface, its normal (not zero; made a unit
    vector, pointing into the fluid) and its contact angle; every sphere on the fluid side of every wall,
    overlapping it by at most :data:`MAX_OVERLAP` of its radius."""
    if value is None:
        return ()
    if isinstance(value, Mapping) or not isinstance(value, (list, tuple)):
        raise ConfigError("walls", f"expected a list of walls, got {_describe(value)}")
    walls = []
    for k, entry in enumerate(value):
        field = f"walls[{k}]"
        block = _mapping(entry, field)
        _check_keys(block, field, WALL_KEYS, required=WALL_KEYS)
        point = _parse_center(block["point"], f"{field}.point")
        normal = np.array(_parse_center(block["normal"], f"{field}.normal"))
        length = float(np.linalg.norm(normal))
        if length == 0.0:
            raise ConfigError(f"{field}.normal", "is zero: give the wall's normal, pointing into the fluid")
        normal = tuple(float(c) for c in normal / length)
        angle = number(ge=0, le=180, unit="degrees")(block["contact_angle"], f"{field}.contact_angle")
        wall = Wall(point=point, normal=normal, contact_angle=angle)
        for i, sp in enumerate(spheres):
            gap = float(wall.distance(sp.center)) - sp.radius
            if gap < -MAX_OVERLAP * sp.radius - 1e-9 * sp.radius:
                raise ConfigError(
                    field,
                    f"spheres[{i}] reaches {_fmt(-gap)} into the wall, more than {MAX_OVERLAP:.0%} of its radius "
                    f"(the wall's normal points into the fluid, towards the spheres)",
                )
        walls.append(wall)
    return tuple(walls)


def _parse_liquid(value: Any) -> tuple[float | None, float | None, str, tuple[float, ...] | None]:
    """``(volume, pressure, initial, ring_volumes)``: exactly one of volume and pressure set; the initial
    morphology (:mod:`phasefield.initial`), and the volume of each ring of a ``rings`` start at fixed
    volume (they add up to the volume)."""
    block = _mapping(value, "liquid")
    _check_keys(block, "liquid", LIQUID_KEYS)
    has_volume, has_pressure = "volume" in block, "pressure" in block
    if has_volume and has_pressure:
        raise ConfigError(
            "liquid", "give either 'volume' (fixed volume) or 'pressure' (fixed Laplace pressure), not both"
        )
    if not (has_volume or has_pressure):
        raise ConfigError("liquid", "give one of 'volume' (fixed volume) or 'pressure' (fixed Laplace pressure)")
    initial = choice(INITIAL_MORPHOLOGIES)(block.get("initial", "auto"), "liquid.initial")
    rings = block.get("ring_volumes")
    if rings is not None:
        if initial != "rings" or not has_volume:
            raise ConfigError(
                "liquid.ring_volumes",
                "is the volume of each ring of a fixed-volume rings start: set "
                "liquid.initial: rings and liquid.volume, or drop it",
            )
        if not isinstance(rings, (list, tuple)) or not rings:
            raise ConfigError(
                "liquid.ring_volumes", f"expected a list of volumes, one per close pair, got {_describe(rings)}"
            )
        rings = tuple(number(gt=0)(v, f"liquid.ring_volumes[{k}]") for k, v in enumerate(rings))
    if has_volume:
        volume = number(gt=0)(block["volume"], "liquid.volume")
        if rings is not None and abs(sum(rings) - volume) > 1e-9 * volume:
            raise ConfigError(
                "liquid.ring_volumes", f"add up to {_fmt(sum(rings))}, not to liquid.volume {_fmt(volume)}"
            )
        return volume, None, initial, rings
    return None, number()(block["pressure"], "liquid.pressure"), initial, None


def _parse_gravity(value: Any, spheres: Sequence[Sphere]) -> Gravity | None:
    """``gravity``: the acceleration vector (not zero), the liquid's density (> 0) and the reference point
    of the Laplace pressure (default: the centroid of the sphere centres); None when the key is absent."""
    if value is None:
        return None
    block = _mapping(value, "gravity")
    _check_keys(block, "gravity", GRAVITY_KEYS, required=_GRAVITY_REQUIRED)
    acceleration = _parse_center(block["acceleration"], "gravity.acceleration")
    if not any(acceleration):
        raise ConfigError("gravity.acceleration", "is zero: give the acceleration vector, or drop gravity")
    density = number(gt=0)(block["density"], "gravity.density")
    if block.get("reference_point") is not None:
        reference = _parse_center(block["reference_point"], "gravity.reference_point")
    else:
        reference = tuple(float(c) for c in np.mean([s.center for s in spheres], axis=0))
    return Gravity(acceleration=acceleration, density=density, reference_point=reference)


def _parse_sweep(value: Any, n_spheres: int) -> SweepSettings | None:
    """The ``sweep`` block: which spheres move, along what, how far, in what steps."""
    if value is None:
        return None
    block = _mapping(value, "sweep")
    _check_keys(block, "sweep", SWEEP_KEYS, required=_SWEEP_REQUIRED)
    move = block["move"]
    if isinstance(move, bool) or not isinstance(move, (list, tuple)) or not move:
        raise ConfigError("sweep.move", f"expected a non-empty list of sphere indices, got {_describe(move)}")
    indices = []
    for i, m in enumerate(move):
        if isinstance(m, bool) or not isinstance(m, (int, np.integer)):
            raise ConfigError(f"sweep.move[{i}]", f"expected a sphere index (integer), got {_describe(m)}")
        if not 0 <= int(m) < n_spheres:
            raise ConfigError(
                f"sweep.move[{i}]",
                f"sphere index {m} is out of range (the scene has {n_spheres} "
                f"sphere{'s' if n_spheres != 1 else ''}, indices 0..{n_spheres - 1})",
            )
        indices.append(int(m))
    if len(set(indices)) != len(indices):
        raise ConfigError("sweep.move", "a sphere index is listed twice")
    direction = block["direction"]
    if isinstance(direction, str):
        if direction not in SWEEP_DIRECTIONS:
            raise ConfigError(
                "sweep.direction",
                f"expected a vector [x, y, z] or one of {', '.join(SWEEP_DIRECTIONS)}, "
                f"got {direction!r}{_suggest(direction, SWEEP_DIRECTIONS)}",
            )
        if n_spheres < 2:
            raise ConfigError(
                "sweep.direction", f"'{direction}' needs at least two spheres (it is relative to their centroid)"
            )
    else:
        direction = _parse_center(direction, "sweep.direction")
        if math.hypot(*direction) == 0:
            raise ConfigError("sweep.direction", "the direction vector is zero")
    step = number(gt=0)(block["step"], "sweep.step")
    max_displacement = number(gt=0)(block["max_displacement"], "sweep.max_displacement")
    if step > max_displacement:
        raise ConfigError(
            "sweep.step", f"{_fmt(step)} is larger than sweep.max_displacement ({_fmt(max_displacement)})"
        )
    apart = boolean()(block.get("stop_when_apart", False), "sweep.stop_when_apart")
    if apart and boolean()(block.get("stop_at_rupture", True), "sweep.stop_at_rupture"):
        raise ConfigError(
            "sweep.stop_when_apart", "goes on past the first rupture to the last: it needs sweep.stop_at_rupture: false"
        )
    tol = number(gt=0, optional=True)(block.get("rupture_tolerance"), "sweep.rupture_tolerance")
    if tol is not None and tol >= step:
        raise ConfigError("sweep.rupture_tolerance", f"{_fmt(tol)} must be smaller than sweep.step ({_fmt(step)})")
    return SweepSettings(
        move=tuple(indices),
        direction=direction,
        step=step,
        max_displacement=max_displacement,
        stop_at_rupture=boolean()(block.get("stop_at_rupture", True), "sweep.stop_at_rupture"),
        rupture_tolerance=tol,
        locate_rupture=boolean()(block.get("locate_rupture", True), "sweep.locate_rupture"),
        tilt=number(ge=0)(block.get("tilt", SWEEP_TILT), "sweep.tilt"),
        extrapolate_rupture=boolean()(block.get("extrapolate_rupture", False), "sweep.extrapolate_rupture"),
        stability_test=boolean()(block.get("stability_test", True), "sweep.stability_test"),
        return_to_start=boolean()(block.get("return", False), "sweep.return"),
        stop_when_apart=apart,
        exact_rings=boolean()(block.get("exact_rings", False), "sweep.exact_rings"),
    )


def _parse_settings(value: Any, field: str, spec: Mapping[str, Validator], cls: type) -> Any:
    """A flat block of settings (``grid`` or ``solver``) into its dataclass; missing keys take defaults."""
    if value is None:  # "grid:" with nothing under it
        return cls()
    block = _mapping(value, field)
    _check_keys(block, field, tuple(spec))
    kwargs = {key: spec[key](val, _path(field, key)) for key, val in block.items()}
    return cls(**kwargs)


def parse_scene(raw: Any, origin: str = "config") -> Scene:
    """Validate an already-parsed config (a mapping) into a Scene.

    ``origin`` names the whole document in errors about its top level (the
    file name, or ``"config"`` for a dict).
    """
    if raw is None:
        raise ConfigError(origin, "the scene is empty")
    if not isinstance(raw, Mapping):
        raise ConfigError(origin, f"expected a mapping with keys {', '.join(SCENE_KEYS)}, got {_describe(raw)}")
    _check_keys(raw, "", SCENE_KEYS, required=_TOP_REQUIRED)
    spheres = _parse_spheres(raw["spheres"])
    walls = _parse_walls(raw.get("walls"), spheres)
    volume, pressure, initial, ring_volumes = _parse_liquid(raw["liquid"])
    surface_tension = number(gt=0)(raw.get("surface_tension", 1.0), "surface_tension")
    grid = _parse_settings(raw.get("grid"), "grid", GRID_SPEC, GridSettings)
    solver = _parse_settings(raw.get("solver"), "solver", SOLVER_SPEC, SolverSettings)
    sweep = _parse_sweep(raw.get("sweep"), len(spheres))
    if sweep is not None and isinstance(sweep.direction, str):
        try:
            sweep.unit_directions(np.array([s.center for s in spheres]))
        except ValueError as exc:
            raise ConfigError("sweep.direction", str(exc)) from None
    _check_hysteresis(spheres, sweep, walls, solver)
    accuracy = _parse_accuracy(raw.get("accuracy"), raw.get("grid"), sweep)
    gravity = _parse_gravity(raw.get("gravity"), spheres)
    grid = _resolve_axisymmetric(
        grid, raw.get("grid"), accuracy, spheres, solver, sweep, volume, initial, gravity, walls
    )
    if sweep is not None and sweep.extrapolate_rupture:
        if not (grid.axisymmetric and len(spheres) == 2):
            raise ConfigError(
                "sweep.extrapolate_rupture",
                "the extrapolation of the rupture gap is measured for "
                "two spheres on the (r, z) grid: set grid.axisymmetric: true with two spheres, or "
                "drop it",
            )
        if not sweep.locate_rupture:
            raise ConfigError(
                "sweep.extrapolate_rupture", "extrapolates a located rupture: it needs sweep.locate_rupture: true"
            )
    return Scene(
        spheres=spheres,
        volume=volume,
        pressure=pressure,
        initial_morphology=initial,
        ring_volumes=ring_volumes,
        surface_tension=surface_tension,
        grid=grid,
        solver=solver,
        sweep=sweep,
        accuracy=accuracy,
        gravity=gravity,
        walls=walls,
        # A copy, so that later edits of the caller's dict cannot change what the scene was built from.
        config=copy.deepcopy(dict(raw)),
    )


_RESOLUTION_KEYS = ("spacing", "interface_width", "cells_per_meniscus", "cells_per_width")


def _check_hysteresis(spheres, sweep, walls=(), solver=None) -> None:
    """Contact-angle hysteresis acts along a path (a sweep), and is solved for lines of one angle each: the
    axisymmetric lines of two spheres, without walls (:mod:`phasefield.studies.hysteresis`), each held by a
    constraint of the L-BFGS on its own sphere (a sweep with hysteresis uses no mirror plane that swaps the
    spheres: :func:`phasefield.studies.sweep.sweep_grid`)."""
    for i, sp in enumerate(spheres):
        if not sp.hysteresis:
            continue
        field = f"spheres[{i}].contact_angle"
        if solver is not None and solver.method != "lbfgs":
            raise ConfigError(
                "solver.method",
                "contact-angle hysteresis holds its pinned lines by constraints of the L-BFGS solver: use "
                "solver.method: lbfgs",
            )

        if sweep is None:
            raise ConfigError(
                field,
                "contact-angle hysteresis pins a contact line where an earlier state left it: it needs a sweep "
                "(a static state has no history; give one angle)",
            )
        if walls:
            raise ConfigError(
                field,
                "contact-angle hysteresis is solved for two spheres without walls (the line on a wall is not "
                "pinned): drop the walls, or give one angle",
            )
        if len(spheres) != 2:
            raise ConfigError(
                field,
                f"contact-angle hysteresis is solved for two spheres (one axisymmetric contact line each), not "
                f"{len(spheres)}: the pinned angle of a line that is not circular varies along it",
            )


def _parse_accuracy(value: Any, grid_block: Any, sweep) -> str | float | None:
    """``accuracy``: a preset name or a relative force error in [MIN_TARGET, 1); it sets the
    resolution itself, so it cannot be combined with an explicit one, nor in a sweep with
    ``extrapolate_rupture`` (the target's companion sweep does that)."""
    if value is None:
        return None
    if isinstance(value, str):
        choice(NAMES)(value, "accuracy")
    else:
        try:
            value = number(ge=MIN_TARGET, le=1.0)(value, "accuracy")
        except ConfigError as exc:
            raise ConfigError(
                "accuracy",
                f"expected one of {', '.join(map(repr, NAMES))} or a relative force "
                f"error in [{MIN_TARGET:g}, 1]; {exc.reason}",
            ) from None
    for key in _RESOLUTION_KEYS:
        if isinstance(grid_block, Mapping) and grid_block.get(key) is not None:
            raise ConfigError("accuracy", f"sets the grid resolution itself: remove grid.{key}, or accuracy")
    if sweep is not None and sweep.extrapolate_rupture:
        raise ConfigError(
            "accuracy",
            "a sweep with an accuracy target makes its own companion sweep and "
            "extrapolates the rupture from it: drop sweep.extrapolate_rupture, or accuracy",
        )
    return value


def axisymmetric_choice(grid_block: Any, accuracy: Any) -> bool | str:
    """What decides the grid of a scene: ``grid.axisymmetric`` as given (true, false or "auto"), else
    "auto" when the scene has an accuracy target (the knob picks the cheapest exact route: the (r, z)
    grid of a coaxial scene), else false (the 3-D grid)."""
    if isinstance(grid_block, Mapping) and "axisymmetric" in grid_block:
        return grid_block["axisymmetric"]
    return AXISYMMETRIC_AUTO


def _resolve_axisymmetric(
    grid: GridSettings, grid_block, accuracy, spheres, solver, sweep, volume, initial="auto", gravity=None, walls=()
) -> GridSettings:
    """``grid`` with ``axisymmetric`` a bool, checked: true must pass :func:`_check_axisymmetric`
    (coaxial spheres, L-BFGS, a sweep along the axis that stops at the rupture), and "auto"
    (:func:`axisymmetric_choice`) becomes true where it passes, else false."""
    if axisymmetric_choice(grid_block, accuracy) != AXISYMMETRIC_AUTO:
        if grid.axisymmetric:
            _check_axisymmetric(spheres, solver, sweep, volume, initial, gravity, walls)
        return grid
    try:
        _check_axisymmetric(spheres, solver, sweep, volume, initial, gravity, walls)
    except ConfigError:
        return dataclasses.replace(grid, axisymmetric=False)
    return dataclasses.replace(grid, axisymmetric=True)


def _check_axisymmetric(spheres, solver, sweep, volume, initial="auto", gravity=None, walls=()) -> None:
    """grid.axisymmetric needs coaxial spheres (or one sphere and walls) and the L-BFGS solver; walls, if
    any, normal to the axis; gravity, if any, along it;
    a sweep must keep the spheres on their axis, and at fixed volume stop at the rupture (the (r, z) grid
    holds one volume for all the liquid, not one per piece); its start is the auto lens (with two spheres
    every start is that lens: one pair, one ring, no pore)."""
    pairs = len(spheres) * (len(spheres) - 1) // 2 + len(spheres) * len(walls)
    if initial != "auto" and pairs > 1:
        solids = f"{len(spheres)} spheres" + (f" and {len(walls)} wall(s)" if walls else "")
        raise ConfigError(
            "liquid.initial",
            f"the (r, z) grid starts from the auto lens: a {initial} start of {solids} runs on "
            "the 3-D grid (set grid.axisymmetric: false or auto)",
        )
    frame = coaxial_frame(
        SimpleNamespace(
            centers=np.array([s.center for s in spheres], float),
            radii=np.array([s.radius for s in spheres], float),
            walls=walls,
        )
    )
    if frame is None:
        if walls:
            raise ConfigError(
                "grid.axisymmetric",
                "needs the sphere centres on one line normal to every wall (the walls' normals along it)",
            )
        raise ConfigError("grid.axisymmetric", "needs at least two spheres whose centres lie on one line")
    if solver.method != "lbfgs":
        raise ConfigError("grid.axisymmetric", f"runs with solver.method 'lbfgs', not {solver.method!r}")
    if gravity is not None:
        g = np.asarray(gravity.acceleration, float)
        if np.linalg.norm(g - (g @ frame.axis) * frame.axis) > 1e-9 * np.linalg.norm(g):
            raise ConfigError(
                "gravity.acceleration",
                "is not along the spheres' axis, so the liquid has no axis of revolution: the (r, z) grid "
                "cannot hold it (set grid.axisymmetric: false or auto)",
            )
    if sweep is None:
        return
    unit = sweep.unit_directions(np.array([s.center for s in spheres]))
    off = np.linalg.norm(unit - np.outer(unit @ frame.axis, frame.axis), axis=1)
    if np.max(off) > 1e-9:
        raise ConfigError(
            "sweep.direction",
            "with grid.axisymmetric the spheres must move along their common "
            "axis (the direction off it breaks the symmetry): give a direction along the axis or "
            "set grid.axisymmetric: false",
        )
    if volume is not None and not sweep.stop_at_rupture:
        raise ConfigError(
            "sweep.stop_at_rupture",
            "with grid.axisymmetric a fixed-volume sweep stops at the "
            "rupture (the (r, z) grid does not hold one volume per piece): set it true or "
            "set grid.axisymmetric: false",
        )


def check_scene(scene: Scene) -> None:
    """The check of every new :class:`~phasefield.scene.Scene` (its ``__post_init__``).

    A scene built in Python (no ``config``) is written out as a config (:func:`scene_to_config`) and
    parsed: the same checks and the same :class:`~phasefield.errors.ConfigError` as the YAML scene, and
    ``grid.axisymmetric: "auto"`` resolved.  A scene that has a config was built by the parser, or
    derived from one by the solvers; only an "auto" grid choice left in it is resolved.
    """
    if scene.config:
        if scene.grid.axisymmetric == AXISYMMETRIC_AUTO:
            grid = _resolve_axisymmetric(
                scene.grid,
                None,
                scene.accuracy,
                scene.spheres,
                scene.solver,
                scene.sweep,
                scene.volume,
                scene.initial_morphology,
                scene.gravity,
                scene.walls,
            )
            object.__setattr__(scene, "grid", grid)
        return
    try:
        raw = scene_to_config(scene)
    except (TypeError, ValueError, AttributeError) as exc:
        raise ConfigError("Scene", f"cannot read the scene's values: {exc}") from None
    raw["grid"]["axisymmetric"] = scene.grid.axisymmetric
    checked = parse_scene(raw, origin="Scene")
    # frozen: the checked values replace the given ones (the same numbers, "auto" resolved)
    for f in dataclasses.fields(scene):
        object.__setattr__(scene, f.name, getattr(checked, f.name))


_SCENE_CHECK.append(check_scene)


def load_scene(source: str | os.PathLike | Mapping[str, Any]) -> Scene:
    """Build a validated Scene from a YAML file path or a config dict.

    Raises :class:`~phasefield.errors.ConfigError` for any problem, with the
    dotted path of the offending key (or the file name for unreadable files and
    YAML syntax errors).
    """
    if isinstance(source, Mapping):
        return parse_scene(source, origin="config")
    if isinstance(source, (str, os.PathLike)):
        return parse_scene(read_config_file(source), origin=os.fspath(source))
    raise TypeError(f"load_scene() takes a path or a dict, not {type(source).__name__}")


# --------------------------------------------------------------------------
# Writing back
# --------------------------------------------------------------------------


def _plain(value: Any) -> Any:
    """Plain Python scalar (numpy scalars would not survive yaml.safe_dump)."""
    if isinstance(value, np.generic):
        return value.item()
    return value


def scene_to_config(scene: Scene) -> dict[str, Any]:
    """A complete config dict (every setting spelled out) that load_scene() turns back into ``scene``."""
    liquid: dict[str, Any] = {}
    if scene.volume is not None:
        liquid["volume"] = float(scene.volume)
    if scene.pressure is not None:
        liquid["pressure"] = float(scene.pressure)
    liquid["initial"] = scene.initial_morphology
    if scene.ring_volumes is not None:
        liquid["ring_volumes"] = [float(v) for v in scene.ring_volumes]
    return {
        "spheres": [
            {
                "center": [float(c) for c in s.center],
                "radius": float(s.radius),
                "contact_angle": s.angle_config(),
            }
            for s in scene.spheres
        ],
        "liquid": liquid,
        "surface_tension": float(scene.surface_tension),
        # with an accuracy target the resolution is the target's, not a setting of its own
        "grid": {
            f.name: _plain(getattr(scene.grid, f.name))
            for f in dataclasses.fields(scene.grid)
            if scene.accuracy is None or f.name not in _RESOLUTION_KEYS
        },
        "solver": {f.name: _plain(getattr(scene.solver, f.name)) for f in dataclasses.fields(scene.solver)},
        **({"sweep": _sweep_config(scene.sweep)} if scene.sweep is not None else {}),
        **({"accuracy": scene.accuracy} if scene.accuracy is not None else {}),
        **({"gravity": _gravity_config(scene.gravity)} if scene.gravity is not None else {}),
        **({"walls": [w.config() for w in scene.walls]} if scene.walls else {}),
    }


def _gravity_config(gravity: Gravity) -> dict[str, Any]:
    return {
        "acceleration": [float(c) for c in gravity.acceleration],
        "density": float(gravity.density),
        "reference_point": None if gravity.reference_point is None else [float(c) for c in gravity.reference_point],
    }


def _sweep_config(sweep: SweepSettings) -> dict[str, Any]:
    out = {f.name: _plain(getattr(sweep, f.name)) for f in dataclasses.fields(sweep)}
    out["return"] = out.pop("return_to_start")  # the key of the file ("return" is a Python keyword)
    out["move"] = list(sweep.move)
    if not isinstance(sweep.direction, str):
        out["direction"] = [float(c) for c in sweep.direction]
    return out

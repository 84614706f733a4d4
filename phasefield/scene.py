"""The scene: what the user describes, independent of how it is discretised.

A :class:`Scene` is built from a config file by :func:`phasefield.io.config.load_scene`
(or directly in Python) and holds only validated physical and numerical choices.

Units
-----
All quantities are nondimensional unless the user chooses otherwise: lengths in
any consistent unit (sphere radii by default), energies in ``surface_tension`` x
length^2, pressures in ``surface_tension`` / length, forces in
``surface_tension`` x length.  To work in SI, give lengths in metres and
``surface_tension`` in N/m: forces then come out in newtons and pressures in
pascals.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

import numpy as np


@dataclass(frozen=True)
class Sphere:
    """A rigid solid sphere.

    ``contact_angle`` is Young's angle in degrees, measured through the liquid
    (0 = complete wetting, 180 = complete drying).  With contact-angle hysteresis
    (``receding_angle`` set, below ``contact_angle``) ``contact_angle`` is the
    advancing angle: along a sweep a contact line stays pinned while its angle lies
    between the two, advances at the advancing angle and recedes at the receding one
    (:mod:`phasefield.studies.hysteresis`); a state with no history (the start of a
    sweep) is the equilibrium at the advancing angle.
    """

    center: tuple[float, float, float]
    radius: float
    contact_angle: float = 0.0
    receding_angle: float | None = None

    @property
    def cos_theta(self) -> float:
        return float(np.cos(np.deg2rad(self.contact_angle)))

    @property
    def hysteresis(self) -> bool:
        """Whether the sphere's contact line is pinned between a receding and an advancing angle."""
        return self.receding_angle is not None and self.receding_angle < self.contact_angle

    @property
    def hysteresis_cos_range(self) -> float:
        """cos(receding) - cos(advancing) >= 0: the depth of the pinning (0 without hysteresis)."""
        if not self.hysteresis:
            return 0.0
        return float(np.cos(np.deg2rad(self.receding_angle)) - self.cos_theta)

    def angle_config(self):
        """The ``contact_angle`` entry of a config: the angle, or {advancing, receding} with hysteresis."""
        if self.receding_angle is None:
            return float(self.contact_angle)
        return {"advancing": float(self.contact_angle), "receding": float(self.receding_angle)}


@dataclass(frozen=True)
class Wall:
    r"""A rigid flat wall: the solid half-space :math:`\mathbf n\cdot(\mathbf x - \mathbf p) < 0`.

    ``point`` is a point of its surface, ``normal`` the unit normal pointing out of the solid into the
    fluid, and ``contact_angle`` Young's angle in degrees, measured through the liquid.  Its signed
    distance :math:`d_w(\mathbf x) = \mathbf n\cdot(\mathbf x - \mathbf p)` embeds it on a grid as a
    sphere's does (:mod:`phasefield.geometry`).  A wall does not move: the force on it is what holds it.
    """

    point: tuple[float, float, float]
    normal: tuple[float, float, float]
    contact_angle: float = 0.0

    @property
    def cos_theta(self) -> float:
        return float(np.cos(np.deg2rad(self.contact_angle)))

    def distance(self, x) -> np.ndarray:
        r""":math:`d_w = \mathbf n\cdot(\mathbf x - \mathbf p)` of points ``x`` (..., 3)."""
        return (np.asarray(x, float) - np.asarray(self.point, float)) @ np.asarray(self.normal, float)

    def config(self) -> dict:
        """The ``walls`` entry of a config."""
        return {
            "point": [float(c) for c in self.point],
            "normal": [float(c) for c in self.normal],
            "contact_angle": float(self.contact_angle),
        }


def solid_ids(entry) -> list[int]:
    """The solids an entry of a result (a body of ``Result.clusters``, a bridge, an event) names, as sorted
    ids: sphere i is i, wall k is -(k + 1), so that one set holds both without knowing how many spheres
    there are."""
    return sorted(list(entry.get("spheres", ())) + [-(k + 1) for k in entry.get("walls", ())])


def solids_entry(ids) -> dict:
    """``{"spheres": [...]}`` (and ``"walls": [...]`` where a wall is among them) of the ids of
    :func:`solid_ids`."""
    out = {"spheres": sorted(s for s in ids if s >= 0)}
    walls = sorted(-s - 1 for s in ids if s < 0)
    if walls:
        out["walls"] = walls
    return out


def solids_label(ids) -> str:
    """'0,1' for spheres 0 and 1, 'w0' for wall 0: the ids of :func:`solid_ids` as the CSV tables write them."""
    return ",".join(str(s) if s >= 0 else f"w{-s - 1}" for s in sorted(ids, key=lambda s: (s < 0, abs(s))))


@dataclass(frozen=True)
class GridSettings:
    """Discretisation.  ``None`` means "choose from the scene" (see
    :func:`phasefield.grid.resolve_grid_settings`)."""

    spacing: float | None = None
    interface_width: float | None = None  # epsilon of the Cahn-Hilliard energy
    cells_per_width: float = 1.5  # epsilon / spacing when only one is given
    cells_per_meniscus: float = 22.0  # spacing = meniscus length / this, when neither is given
    wall_width: float = 1.0  # solid indicator width, in units of interface_width
    solid_margin: float = 8.0  # diffuse wall kept this many epsilon inside each solid
    box_margin: float = 6.0  # gas kept this many epsilon around the initial liquid
    max_cells: int = 40_000_000
    symmetry: bool = True  # simulate only the part that mirror symmetries leave
    mirror_swaps: bool = True  # use mirror planes that swap spheres too (sweeps: false by default)
    #: the (r, z) grid (phasefield.axisymmetric) for coaxial spheres: True, False (the 3-D grid), or "auto" (the
    #: (r, z) grid where the scene allows it); a checked Scene holds True or False
    axisymmetric: bool | str = "auto"


@dataclass(frozen=True)
class SolverSettings:
    """Relaxation scheme and stopping rules."""

    method: str = "lbfgs"  # "lbfgs" (default) or "cahn-hilliard"
    max_iterations: int = 20000
    energy_tol: float = 1e-9  # relative energy change per iteration, over a window
    pressure_tol: float = 1e-2  # relative spread of the chemical potential
    force_tol: float = 1e-3  # relative change of force and pressure over a check interval
    check_every: int = 50
    history: int = 4  # L-BFGS memory (benchmarks/lbfgs_memory.py: 4 beats 6 and 10)
    time_step: float | None = None  # Cahn-Hilliard only: initial step (adaptive)
    narrow_band: bool = True  # L-BFGS on the 3-D grid: relax only the cells near an interface
    coarse_start: bool = True  # a fresh 3-D L-BFGS run starts from the scene relaxed on a grid twice as coarse
    #: L-BFGS on the 3-D grid: the initial inverse Hessian, "bulk_hessian" (the screened Laplacian of the bulk,
    #: phasefield.solvers.preconditioner) or "diagonal" (its diagonal only; the (r, z) grid always uses this)
    preconditioner: str = "bulk_hessian"


@dataclass(frozen=True)
class Gravity:
    r"""Uniform gravity acting on the liquid (the gas's density is neglected).

    ``acceleration`` is the vector :math:`\mathbf g` and ``density`` the liquid's :math:`\rho`, in the scene's
    units (nondimensional: :math:`\rho|\mathbf g|` is the Bond number :math:`\rho g R^2/\sigma` when lengths are
    in sphere radii and :math:`\sigma = 1`; SI: kg/m^3 and m/s^2 with lengths in metres and
    :math:`\sigma` in N/m).  The liquid's hydrostatic energy is
    :math:`\int \rho\,\mathbf g\cdot(\mathbf x_{ref} - \mathbf x)\, h(\phi)\, dV`, so the Laplace pressure
    varies as :math:`\Delta p(\mathbf x) = \Delta p_{ref} + \rho\,\mathbf g\cdot(\mathbf x - \mathbf x_{ref})`
    and is given and reported at ``reference_point`` (a fixed point of space: the reservoir's level of a
    fixed-pressure scene; by default the centroid of the sphere centres, which a checked Scene holds).
    """

    acceleration: tuple[float, float, float]
    density: float
    #: None: the centroid of the sphere centres (a checked Scene holds the point)
    reference_point: tuple[float, float, float] | None = None

    @property
    def vector(self) -> np.ndarray:
        r""":math:`\rho\,\mathbf g`, the weight of unit volume of liquid."""
        return self.density * np.asarray(self.acceleration, float)


SWEEP_DIRECTIONS = ("radial", "inward")

#: the starts of ``liquid.initial`` (phasefield.initial): a lens on every close pair ("auto"), a body over
#: every three mutually close spheres ("funicular"), one ring per close pair ("rings")
INITIAL_MORPHOLOGIES = ("auto", "funicular", "rings")

#: the default tilt of a sweep's carry (``sweep.tilt``; :func:`phasefield.axisymmetric.carry`,
#: :func:`phasefield.remap.displacement_field`): the liquid midway between two spheres is moved on by
#: half their relative displacement per step.  Carried symmetrically (tilt 0) a symmetric bridge stays
#: on its mirror-symmetric branch past the point where that branch becomes a saddle (theta 60, V 0.01,
#: (r, z): broken at gap 0.330 instead of the onset 0.313); with 0.25-1.0 the pull-off breaks within
#: 1.4% of the onset and the fold-limited 30 degree case does not change (docs/validation.md,
#: "The tilt of the carry", validation/sweep_tilt.py).
SWEEP_TILT = 0.5


@dataclass(frozen=True)
class SweepSettings:
    """A quasi-static sweep: the spheres ``move`` are displaced by
    ``lambda * direction`` for lambda = step, 2 step, ... up to
    ``max_displacement`` (lengths in scene units), each step relaxed from the
    previous equilibrium.

    ``direction`` is a vector (normalised), ``"radial"`` (each moved sphere
    away from the centroid of all sphere centres at the start) or
    ``"inward"`` (towards it).  A rupture between two steps is located by
    bisection to ``rupture_tolerance`` in lambda (default: step / 64).  ``tilt`` is the
    symmetry-breaking part of the carry from one step to the next (:data:`SWEEP_TILT`).
    ``extrapolate_rupture`` (two spheres on the (r, z) grid) runs the sweep once more at a spacing
    :data:`phasefield.studies.rupture.EXTRAPOLATION_RATIO` times larger and extrapolates the rupture gap to zero
    interface width where the fold governs (:func:`phasefield.studies.rupture.richardson_rupture`).
    ``stability_test`` (the (r, z) grid, whose every state is tested): a bridge that turns into a saddle
    ends the sweep's bridge ("bridge unstable"); ``False`` lets only a change of topology end it (the test
    still runs and is reported, but neither ends the bridge nor guides the bisection).
    ``return_to_start`` (``sweep.return``): the sweep then comes back from where the way out ended (its
    last step, or the step past the first rupture with ``stop_at_rupture``) to the start in the same
    steps, each state carried from the one before; a bridge that forms again on the way back is a
    coalescence, located by bisection to the rupture tolerance.
    ``stop_when_apart`` (with ``stop_at_rupture`` false): the way out ends at the first step where no liquid
    bridges two solids any more (every body a drop on one solid, or free), the last rupture located.
    ``exact_rings``: where the liquid lies in separate pendular rings (and drops), its states are the exact
    bridges of the rings' volumes rather than relaxations on the grid (:mod:`phasefield.studies.rings`).
    """

    move: tuple[int, ...]
    direction: tuple[float, float, float] | str
    step: float
    max_displacement: float
    stop_at_rupture: bool = True
    rupture_tolerance: float | None = None
    locate_rupture: bool = True
    tilt: float = SWEEP_TILT
    extrapolate_rupture: bool = False
    stability_test: bool = True
    #: ``sweep.return``: after the way out, come back along the same path to the start (an approach-retract
    #: cycle in one run), each coalescence on the way back located by bisection
    return_to_start: bool = False
    stop_when_apart: bool = False
    exact_rings: bool = False

    @property
    def tolerance(self) -> float:
        return self.rupture_tolerance if self.rupture_tolerance is not None else self.step / 64.0

    def unit_directions(self, centers: np.ndarray) -> np.ndarray:
        """Displacement per unit lambda of every sphere, shape (n_spheres, 3) (zero for spheres that stay)."""
        centers = np.asarray(centers, float)
        out = np.zeros_like(centers)
        centroid = centers.mean(axis=0)
        for s in self.move:
            if isinstance(self.direction, str):
                v = centers[s] - centroid
                norm = np.linalg.norm(v)
                if norm == 0:
                    raise ValueError(f"sphere {s} sits at the centroid of the spheres: it has no radial direction")
                v = v / norm * (1.0 if self.direction == "radial" else -1.0)
            else:
                v = np.asarray(self.direction, float)
                v = v / np.linalg.norm(v)
            out[s] = v
        return out


#: the check every new Scene passes (:func:`phasefield.io.config.check_scene`, registered on its import;
#: a hook rather than an import, so that the data layer does not depend on the parser above it)
_CHECK: list = []


@dataclass(frozen=True)
class Scene:
    """A validated description of a capillary problem.

    Exactly one of ``volume`` (fixed liquid volume, canonical) and ``pressure``
    (fixed Laplace pressure dp = p_liquid - p_gas, grand-canonical) is set.
    """

    spheres: tuple[Sphere, ...]
    volume: float | None = None
    pressure: float | None = None
    #: the morphology of the initial liquid (``liquid.initial``: "auto", "funicular" or "rings";
    #: phasefield.initial), and for "rings" at fixed volume the volume of each ring (one per close pair)
    initial_morphology: str = "auto"
    ring_volumes: tuple[float, ...] | None = None
    surface_tension: float = 1.0
    grid: GridSettings = field(default_factory=GridSettings)
    solver: SolverSettings = field(default_factory=SolverSettings)
    sweep: SweepSettings | None = None
    accuracy: str | float | None = None  # phasefield.studies.accuracy: "fast", "default", "accurate" or a force error
    gravity: Gravity | None = None  # the hydrostatic energy of the liquid, only when the scene asks for it
    #: flat walls (``walls``); on a grid they are solids after the spheres: solid s >= len(spheres) is
    #: wall s - len(spheres)
    walls: tuple[Wall, ...] = ()
    config: dict[str, Any] = field(default_factory=dict)  # the config as given, for snapshots

    def __post_init__(self):
        # A scene built in Python meets the checks of a YAML scene, with the same one-line errors: the
        # scene parser (phasefield.io.config, imported with the package) registers itself in _CHECK.
        if _CHECK:
            _CHECK[0](self)

    def moved(self, displacements: np.ndarray) -> Scene:
        """The same scene with sphere s moved by ``displacements[s]`` (no sweep, config updated)."""
        spheres = tuple(
            dataclasses.replace(sp, center=tuple(float(c) for c in np.asarray(sp.center) + d))
            for sp, d in zip(self.spheres, np.asarray(displacements, float))
        )
        config = dict(self.config)
        config.pop("sweep", None)
        if "spheres" in config:
            config["spheres"] = [
                {"center": list(sp.center), "radius": sp.radius, "contact_angle": sp.angle_config()} for sp in spheres
            ]
        if self.gravity is not None and "gravity" in config:
            # the reference point is a point of space: it stays where it was when the spheres move
            config["gravity"] = dict(config["gravity"], reference_point=list(self.gravity.reference_point))
        return dataclasses.replace(self, spheres=spheres, sweep=None, config=config)

    @property
    def mode(self) -> str:
        return "fixed_volume" if self.volume is not None else "fixed_pressure"

    @property
    def centers(self) -> np.ndarray:
        return np.array([s.center for s in self.spheres], dtype=float)

    @property
    def radii(self) -> np.ndarray:
        return np.array([s.radius for s in self.spheres], dtype=float)

    @property
    def cos_thetas(self) -> np.ndarray:
        return np.array([s.cos_theta for s in self.spheres], dtype=float)

    @property
    def solid_cos_thetas(self) -> np.ndarray:
        """cos(theta) of every solid: the spheres', then the walls'."""
        return np.array([s.cos_theta for s in self.spheres] + [w.cos_theta for w in self.walls], dtype=float)

    @property
    def n_solids(self) -> int:
        """Spheres and walls: the rows of a grid's signed distances (:meth:`phasefield.grid.Grid.distances`)."""
        return len(self.spheres) + len(self.walls)

    def solid_name(self, s: int) -> str:
        """'sphere i' or 'wall k' for solid index ``s`` (spheres first)."""
        n = len(self.spheres)
        return f"sphere {s}" if s < n else f"wall {s - n}"

    @property
    def hysteresis(self) -> bool:
        """Whether any sphere has contact-angle hysteresis."""
        return any(s.hysteresis for s in self.spheres)

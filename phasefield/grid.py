r"""The voxel grid around the liquid: box sizing, the embedded solids, the initial field.

The grid is cell-centred: cell (i, j, k) sits at ``origin + (ijk + 1/2) h``.
It covers only where liquid can go: a box around the initial liquid (grown
later if the liquid reaches its boundary), and within it only the *active*
cells, those less than ``solid_margin`` interface widths inside every solid,
carry unknowns.  Deeper solid cells are neither stored as unknowns nor visited
by the stencils.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from . import geometry, lattice
from . import initial as initial_mod
from .errors import ConfigError
from .initial import InitialLiquid
from .model import SQRT2, double_well
from .symmetry import NO_MIRRORS


@dataclass
class Grid:
    """A box of cells and the fields that embed the spheres in it."""

    origin: np.ndarray  # (3,) corner of the box
    spacing: float  # h
    shape: tuple[int, int, int]
    interface_width: float  # epsilon (liquid-gas)
    psi: np.ndarray  # fluid indicator at cell centres
    wall: np.ndarray  # w = -sigma sum_s cos(theta_s) g_s
    active: np.ndarray  # uint8 mask of cells carrying unknowns
    wall_width: float = 0.0  # width of the solid indicators' tanh profile

    def __post_init__(self):
        if not self.wall_width:
            self.wall_width = self.interface_width

    @property
    def n_cells(self) -> int:
        return int(np.prod(self.shape))

    @property
    def n_active(self) -> int:
        return int(self.active.sum())

    @property
    def cell_volume(self) -> float:
        """h^3 (the axisymmetric grid has one volume per ring instead)."""
        return self.spacing**3

    def axes(self):
        return [self.origin[a] + (np.arange(n) + 0.5) * self.spacing for a, n in enumerate(self.shape)]

    def points(self) -> np.ndarray:
        """Cell centres, shape (nx, ny, nz, 3)."""
        return np.stack(np.meshgrid(*self.axes(), indexing="ij"), axis=-1)

    def distances(self, scene) -> np.ndarray:
        """Signed distances d_s to every solid, shape (n_solids, nx, ny, nz): the spheres, then the walls
        (:func:`phasefield.geometry.solid_distances`; read-only: kept for the next call with the same
        solids, as embedding the solids, the wetted areas and the liquid bodies all ask)."""
        key = tuple((tuple(float(v) for v in s.center), float(s.radius)) for s in scene.spheres)
        key += tuple((tuple(w.point), tuple(w.normal)) for w in getattr(scene, "walls", ()))
        cached = self.__dict__.get("_distances")
        if cached is not None and cached[0] == key:
            return cached[1]
        d = geometry.solid_distances(self.axes(), scene)
        d.setflags(write=False)
        self._distances = (key, d)
        return d

    def sample_indices(self, points, mirrors=NO_MIRRORS) -> np.ndarray:
        """The fractional cell indices (m, 3) of ``points`` (shape (..., 3)) of the full scene, folded
        into the reduced box of ``mirrors`` first (what :meth:`sample` interpolates at)."""
        idx = (mirrors.fold_points(points) - self.origin) / self.spacing - 0.5
        for a in mirrors.axes:
            # between a mirror plane and the first cell centre phi is constant under
            # linear interpolation (the image cell holds the same value)
            idx[..., a] = np.maximum(idx[..., a], 0.0)
        return idx.reshape(-1, 3)

    def sample(self, phi, points, mirrors=NO_MIRRORS) -> np.ndarray:
        """phi at arbitrary ``points`` (shape (..., 3)) of the full scene: trilinear, gas (-1) outside
        the box; points are folded into the reduced box of ``mirrors`` first (the measures use the
        compiled twin, :func:`phasefield.analysis.measures.sample`)."""
        from scipy import ndimage  # imported on first use (0.2 s): the (r, z) solver does without it

        idx = self.sample_indices(points, mirrors)
        return ndimage.map_coordinates(phi, idx.T, order=1, mode="constant", cval=-1.0).reshape(np.shape(points)[:-1])

    def sample_onto(self, phi, other, mirrors=NO_MIRRORS) -> np.ndarray:
        """:meth:`sample` at the cell centres of the 3-D grid ``other`` (axes parallel to this grid's), the
        same values at a fraction of the cost: trilinear interpolation on a lattice is separable, three
        passes of two-point sums, one axis at a time, instead of eight weights per point.  A centre of
        ``other`` within a rounding error of this grid's first or last centre is that centre
        (:data:`CENTRE_TOLERANCE`), where :meth:`sample` may call it gas."""
        out = np.asarray(phi, float)
        inside = []
        for a, x in enumerate(other.axes()):
            if a in mirrors.axes:
                x = mirrors.planes[a] + np.abs(x - mirrors.planes[a])
            idx = (x - self.origin[a]) / self.spacing - 0.5
            if a in mirrors.axes:
                idx = np.maximum(idx, 0.0)  # as in sample: the image cell holds the same value
            n = self.shape[a]
            idx = _onto_centres(idx, n - 1)
            # map_coordinates' 'constant' mode: gas beyond the first and last cell centres, no blending
            inside.append((idx >= 0.0) & (idx <= n - 1))
            i0 = np.clip(np.floor(idx).astype(np.intp), 0, max(n - 2, 0))
            f = np.clip(idx - i0, 0.0, 1.0)[(slice(None),) + (None,) * (2 - a)]
            low = np.take(out, i0, axis=a)
            high = np.take(out, np.minimum(i0 + 1, n - 1), axis=a)
            out = low + f * (high - low) if n > 1 else low
        out = np.ascontiguousarray(out)
        out[~(inside[0][:, None, None] & inside[1][None, :, None] & inside[2][None, None, :])] = -1.0
        return out

    def liquid_at_boundary(self, phi, mirrors=NO_MIRRORS, layers=2, threshold=-0.9) -> np.ndarray:
        """Which box faces (-x, +x, -y, +y, -z, +z) the liquid reaches: those with an active cell within
        ``layers`` of them where phi is above ``threshold`` (the interface's gas-side tail has arrived).
        A face on a mirror plane of ``mirrors`` is no boundary and never counts."""
        act = self.active.astype(bool)
        hits = []
        for ax in range(3):
            for side in (0, 1):
                sl = [slice(None)] * 3
                sl[ax] = slice(0, layers) if side == 0 else slice(-layers, None)
                sub = phi[tuple(sl)][act[tuple(sl)]]
                hits.append(bool(sub.size and np.max(sub) > threshold))
        hits = np.array(hits)
        for a in mirrors.axes:
            hits[2 * a] = False
        return hits

    def enlarged(self, scene, phi, faces, mirrors=NO_MIRRORS) -> tuple[Grid, np.ndarray]:
        """A larger box, each face reached (``faces``, as :meth:`liquid_at_boundary` gives them) pushed
        out by a third of the box's extent (never across a mirror plane), and phi carried onto it by
        trilinear interpolation; returns (grid, phi)."""
        lo = self.origin.copy()
        hi = self.origin + np.array(self.shape) * self.spacing
        ext = hi - lo
        for ax in range(3):
            if faces[2 * ax] and ax not in mirrors.axes:
                lo[ax] -= ext[ax] / 3
            if faces[2 * ax + 1]:
                hi[ax] += ext[ax] / 3
        new = build_grid(scene, self.spacing, self.interface_width, lo, hi)
        phi_new = self.sample_onto(phi, new)
        phi_new[new.active == 0] = -1.0
        return new, phi_new

    def describe(self) -> dict:
        return {
            "spacing": self.spacing,
            "interface_width": self.interface_width,
            "wall_width": self.wall_width,
            "origin": [float(v) for v in self.origin],
            "shape": [int(n) for n in self.shape],
            "cells": self.n_cells,
            "active_cells": self.n_active,
        }


def close_pairs(scene) -> float:
    """The number of rings the liquid is shared among: the solid pairs whose gap is within R_min / 2 of the
    smallest gap, two spheres counting 1 and a sphere and a wall 1/2 (1 where there is no pair).

    A ring between a sphere and a wall is half of the ring between the sphere and its mirror image through
    the wall, which holds twice its volume and has the same meniscus: counted as half a pair, it gets the
    resolution of that ring."""
    r = scene.radii
    gaps = geometry.solid_gaps(scene)
    if not gaps:
        return 1.0
    n = len(scene.spheres)
    g0 = max(min(gaps.values()), 0.0)
    return float(sum(1.0 if j < n else 0.5 for (_, j), g in gaps.items() if g <= g0 + 0.5 * float(r.min())))


def meniscus_length(scene) -> float:
    r"""The smallest length the liquid shape must resolve.

    For a pendular ring of volume V between spheres of radius R the meniscus
    (meridional) radius scales as sqrt(V/R).  At fixed pressure the ring that
    holds suction dp has V ~ R sigma/|dp| / 4 over the range of the validation
    matrix, hence the length 0.5 sqrt(R sigma/|dp|).  The grid must resolve
    this, not the sphere radius.  With several spheres the volume is shared among
    the rings of the close pairs (:func:`close_pairs`), and each ring must be resolved.
    """
    rmin = float(scene.radii.min())
    if scene.volume is not None:
        # the liquid is shared among the pendular rings of all close pairs
        return float(min(rmin, np.sqrt(scene.volume / (close_pairs(scene) * rmin))))
    return float(min(rmin, 0.5 * np.sqrt(rmin * scene.surface_tension / max(abs(scene.pressure), 1e-12))))


def resolve_resolution(scene) -> tuple[float, float]:
    """(spacing h, interface width eps) from the scene's grid settings.

    Unset values are derived: eps = cells_per_width * h, and
    h = meniscus_length / cells_per_meniscus when neither is given.
    """
    g = scene.grid
    h, eps = g.spacing, g.interface_width
    if h is None and eps is None:
        h = meniscus_length(scene) / g.cells_per_meniscus
    if eps is None:
        eps = g.cells_per_width * h
    if h is None:
        h = eps / g.cells_per_width
    return float(h), float(eps)


def discrete_surface_tension(cells_per_width: float, n: int = 400) -> float:
    r"""Surface tension of a grid-aligned flat interface on the lattice, in units of sigma.

    Minimises the 1-D discrete energy (per unit area, sigma = 1, h = 1)

        sum_i kappa W(phi_i)/eps + kappa eps/2 (phi_{i+1} - phi_i)^2

    with phi -> -1, +1 at the ends and the interface pinned between two cells.
    The ratio to 1 is the lattice correction of the gradient coefficient.
    """
    eps = float(cells_per_width)
    kappa = 3.0 / (2.0 * SQRT2)
    x = np.arange(n) - n / 2 + 0.5

    def energy(inner):
        phi = np.concatenate(([-1.0], inner, [1.0]))
        return np.sum(kappa * double_well(phi) / eps) + np.sum(0.5 * kappa * eps * np.diff(phi) ** 2)

    def grad(inner):
        phi = np.concatenate(([-1.0], inner, [1.0]))
        g = kappa / eps * (phi**3 - phi)
        d = np.diff(phi)
        g[:-1] -= kappa * eps * d
        g[1:] += kappa * eps * d
        return g[1:-1]

    from scipy import optimize  # imported here: scipy.optimize alone takes 0.2 s to import

    x0 = np.tanh(x / (SQRT2 * eps))[1:-1]
    res = optimize.minimize(
        energy, x0, jac=grad, method="L-BFGS-B", options={"gtol": 1e-12, "ftol": 1e-15, "maxiter": 5000}
    )
    return float(res.fun)


def as_initial_liquid(scene, liquid) -> InitialLiquid:
    """``liquid`` as an :class:`~phasefield.initial.InitialLiquid`: a number is the reach of the ``auto``
    start (:meth:`InitialLiquid.of_reach`)."""
    return liquid if isinstance(liquid, InitialLiquid) else InitialLiquid.of_reach(scene, liquid)


@dataclass(frozen=True)
class LiquidSample:
    """The initial liquid marked on a sample lattice (:func:`liquid_region_sample`).

    ``axes`` are the lattice's 1-D coordinates (x, y, z), ``spacing`` its step (the same on all axes),
    ``liquid`` the mask of the initial liquid outside the solids and ``nearest`` the signed distance to
    the nearest sphere, both of shape (len(x), len(y), len(z)).
    """

    axes: tuple
    spacing: float
    liquid: np.ndarray
    nearest: np.ndarray

    def bounds(self, mask) -> tuple[np.ndarray, np.ndarray]:
        """(lo, hi): the corners of the bounding box of the lattice points where ``mask`` holds."""
        lo, hi = [], []
        for a, ax in enumerate(self.axes):
            hit = np.flatnonzero(mask.any(axis=tuple(b for b in range(3) if b != a)))
            lo.append(ax[hit[0]])
            hi.append(ax[hit[-1]])
        return np.array(lo), np.array(hi)


def liquid_region_sample(scene, liquid, n=96) -> LiquidSample:
    """Sample the box of the initial ``liquid`` (an :class:`~phasefield.initial.InitialLiquid`, or the
    reach of the auto start) with about n^3 points and mark the liquid: its level below zero, outside
    every sphere."""
    liquid = as_initial_liquid(scene, liquid)
    lo, hi = liquid.box(scene)
    ext = np.maximum(hi - lo, 1e-12)
    step = float(np.prod(ext) / n**3) ** (1.0 / 3.0)
    # resolve the thinnest dimension, but never more than 2n points along an axis
    step = max(min(step, float(ext.min()) / 16), float(ext.max()) / (2 * n))
    counts = [int(np.ceil(e / step)) + 1 for e in ext]
    axes = tuple(lo[a] + step * np.arange(counts[a]) for a in range(3))
    d = geometry.solid_distances(axes, scene)
    nearest = d.min(axis=0)
    return LiquidSample(axes, step, (liquid.level(d) < 0) & (nearest > 0), nearest)


def sampled_volume(scene, liquid, n=64) -> float:
    """The volume of the initial ``liquid`` outside the solids, counted on a sample lattice of about n^3
    points (:func:`liquid_region_sample`)."""
    sample = liquid_region_sample(scene, liquid, n=n)
    return float(sample.liquid.sum() * sample.spacing**3)


def _pressure_reach(scene, gap) -> float:
    """The reach of a lens at fixed pressure: the gap plus a curvature length 2 sigma/|dp| (thick branch;
    the grand potential then adjusts the volume), at most half the smallest radius."""
    rmin = float(scene.radii.min())
    if scene.pressure < 0:
        return gap + min(2.0 * scene.surface_tension / max(abs(scene.pressure), 1e-12), 0.5 * rmin)
    return gap + 0.5 * rmin


def _reach_by_volume(volume_of, target, min_gap, rmin, what="liquid.volume") -> float:
    """The reach t > ``min_gap`` at which ``volume_of(t)`` (increasing in t) reaches ``target``: a bracket
    grown by doubling, then bisection to 1e-3 of the smallest radius ``rmin`` (the smallest reach when even
    that one holds more)."""
    lo, hi = min_gap + 1e-6, min_gap + 0.05 * rmin
    while volume_of(hi) < target:
        lo, hi = hi, min_gap + 2.0 * (hi - min_gap)
        if hi - min_gap > 10 * rmin + 10 * target ** (1 / 3):
            raise ConfigError(what, "cannot place this much liquid between the spheres")
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        if volume_of(mid) < target:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-3 * rmin:
            break
    return 0.5 * (lo + hi)


def choose_initial_reach(scene, lens_volume=None) -> float:
    """Reach t of the ``auto`` start (:meth:`~phasefield.initial.InitialLiquid.of_reach`): at fixed volume,
    the one that holds the target volume (bisection on a sample lattice, or on ``lens_volume(t)`` when
    given); at fixed pressure, the smallest gap plus a curvature length 2 sigma/|dp| (thick branch; the
    grand potential then adjusts the volume)."""
    gaps = list(geometry.solid_gaps(scene).values())
    min_gap = max(min(gaps), 0.0) if gaps else 0.0
    if scene.volume is None:
        return _pressure_reach(scene, min_gap)
    vol = lens_volume or (lambda t: sampled_volume(scene, t))
    return _reach_by_volume(vol, scene.volume, min_gap, float(scene.radii.min()))


def initial_liquid(scene) -> InitialLiquid:
    """The initial liquid of a fresh 3-D relaxation in the morphology of ``liquid.initial``
    (:mod:`phasefield.initial`): its lenses, films and cores, their reaches chosen to hold the scene's
    volume (by bisection on a sample lattice) or by the fixed-pressure rule."""
    reach = choose_initial_reach(scene)
    auto = InitialLiquid.of_reach(scene, reach)
    morphology = scene.initial_morphology
    if morphology == "auto":
        return auto
    pairs = auto.pairs()
    if not pairs:
        raise ConfigError(
            "liquid.initial",
            f"{morphology} needs spheres close enough for the liquid to bridge them (no gap is below the "
            f"initial reach {reach:.3g}); give more liquid, or liquid.initial: auto",
        )
    rmin = float(scene.radii.min())
    gaps = geometry.solid_gaps(scene)
    if morphology == "funicular":
        min_gap = max(min(gaps[p] for p in pairs), 0.0)

        def reach_of(make):
            if scene.volume is None:
                return make(reach)
            least = sampled_volume(scene, make(min_gap + 1e-6))
            if least >= scene.volume:
                raise ConfigError(
                    "liquid.initial",
                    f"too little liquid for a funicular start: the cores that join its lenses alone hold "
                    f"{least:.4g} (liquid.volume {scene.volume:.4g}); give more liquid, or liquid.initial: auto",
                )
            return make(_reach_by_volume(lambda t: sampled_volume(scene, make(t)), scene.volume, min_gap, rmin))

        return initial_mod.funicular(scene, reach_of, pairs)
    shares = initial_mod.ring_shares(scene, pairs) if scene.volume is not None else None
    return rings_liquid(scene, pairs, shares)


def rings_liquid(scene, pairs, volumes=None) -> InitialLiquid:
    """The initial liquid of a ``rings`` start: a lens on each pair (i, j) of ``pairs``, its reach chosen
    to hold its own volume of ``volumes`` (by bisection on a sample lattice; each ring then keeps it at
    fixed volume), or, at fixed pressure (``volumes`` None), by the fixed-pressure rule."""
    gaps = geometry.solid_gaps(scene)
    rmin = float(scene.radii.min())
    lenses = []
    for k, (i, j) in enumerate(pairs):
        gap = max(gaps[(i, j)], 0.0)
        if volumes is None:
            t = _pressure_reach(scene, gap)
        else:

            def ring_volume(t, i=i, j=j):
                return sampled_volume(scene, InitialLiquid(lenses=((i, j, t),)))

            label = initial_mod.pair_label(scene, i, j)
            t = _reach_by_volume(ring_volume, volumes[k], gap, rmin, what=f"the volume of ring {label}")
        lenses.append((i, j, float(t)))
    return InitialLiquid(
        lenses=tuple(lenses),
        morphology="rings",
        ring_volumes=None if volumes is None else tuple(float(v) for v in volumes),
    )


#: float64 grid-sized arrays a relaxation holds besides the L-BFGS history (counted in
#: lbfgs.relax_lbfgs): the field and its copy, psi, wall, eight trial/gradient/normal/direction/step
#: buffers, five of the objective (gradients and metric), the force work array and the snapshot's copy.
ARRAYS_PER_CELL = 18

#: the same of the bulk-Hessian preconditioner (solvers.preconditioner) on the whole box: its neighbour
#: table (six int32 and six float32 per cell), three work arrays, and the padded index arrays of its build
PRECONDITIONER_ARRAYS_PER_CELL = 12


def memory_estimate(n_cells: int, n_spheres: int, history: int, preconditioner: bool = False) -> int:
    """Bytes a relaxation on ``n_cells`` needs, at its peak: (ARRAYS_PER_CELL + 2 history) float64
    arrays, the preconditioner's (``preconditioner``: a whole-box relaxation with it) and the signed
    distances to every sphere while the grid is built."""
    extra = PRECONDITIONER_ARRAYS_PER_CELL if preconditioner else 0
    return int(n_cells) * 8 * (ARRAYS_PER_CELL + extra + 2 * int(history) + int(n_spheres))


def available_memory() -> int | None:
    """Bytes of memory available to a new allocation (MemAvailable on Linux, else physical
    memory), or None where the platform does not say."""
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return int(os.sysconf("SC_PAGE_SIZE")) * int(os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return None


def _gib(n_bytes: float) -> str:
    return f"{n_bytes / 2**30:.3g} GiB"


def check_grid_size(scene, shape) -> None:
    """Refuse, before anything is allocated, a box over ``grid.max_cells`` or one whose relaxation
    would need more memory than the machine has available."""
    n_cells = int(np.prod([int(n) for n in shape]))
    if n_cells > scene.grid.max_cells:
        raise ConfigError(
            "grid.spacing",
            f"the box needs {n_cells:,} cells (> grid.max_cells = {scene.grid.max_cells:,}); use a larger spacing",
        )
    need = memory_estimate(n_cells, scene.n_solids, scene.solver.history, scene.solver.preconditioner == "bulk_hessian")
    have = available_memory()
    if have is not None and need > have:
        raise ConfigError(
            "grid.spacing",
            f"the box needs {n_cells:,} cells, about {_gib(need)} of memory, more than "
            f"the {_gib(have)} available; use a larger spacing",
        )


#: How many times a relaxation may enlarge its box when the liquid reaches the boundary (both grids)
#: before it reports that the result is not that of a free liquid.
MAX_BOX_GROWTHS = 4


#: a lattice index this close to the first or last cell centre is that centre: the point (x - origin) / h -
#: 1/2 of a cell centre of another lattice lands a rounding error beyond it, which would make it gas
CENTRE_TOLERANCE = 1e-9


def _onto_centres(idx, last):
    """``idx`` with the values within :data:`CENTRE_TOLERANCE` of [0, last] (per axis, broadcast) moved
    onto that interval."""
    clipped = np.clip(idx, 0.0, last)
    return np.where(np.abs(idx - clipped) <= CENTRE_TOLERANCE, clipped, idx)


def wet(grid, scene, tanh=None):
    """Set ``grid.wall`` (a 3-D or an (r, z) grid whose ``psi`` is set) to the wall energy density of the
    solids' contact angles in ``scene`` (:func:`phasefield.geometry.wall_energy_density`; ``tanh``: the
    distances' :func:`~phasefield.geometry.profile_tanh` when the caller has it)."""
    d = grid.distances(scene)
    wall = geometry.wall_energy_density(d, scene.solid_cos_thetas, scene.surface_tension, grid.wall_width, tanh)
    # Where psi is clipped to 0 (only inside interpenetrating walls: the contact point of touching
    # spheres) nothing bounds phi in the wall term -sigma cos(theta) g h(phi), h ~ -phi^3/4: drop it.
    wall[grid.psi <= 0.0] = 0.0
    grid.wall = wall


def build_grid(scene, h, eps, lo, hi, wall_width=None) -> Grid:
    """Cells of spacing h over [lo, hi] with the spheres embedded (walls of
    width ``wall_width``, by default the scene's ``grid.wall_width`` times eps)."""
    if wall_width is None:
        wall_width = scene.grid.wall_width * eps
    shape = tuple(int(np.ceil((hi[a] - lo[a]) / h)) for a in range(3))
    check_grid_size(scene, shape)
    grid = Grid(
        origin=np.asarray(lo, float),
        spacing=h,
        shape=shape,
        interface_width=eps,
        psi=None,
        wall=None,
        active=None,
        wall_width=wall_width,
    )
    d = grid.distances(scene)
    t = geometry.profile_tanh(d, wall_width)
    grid.psi = geometry.fluid_indicator(d, wall_width, t)
    wet(grid, scene, t)
    grid.active = (d.min(axis=0) > -scene.grid.solid_margin * eps).astype(np.uint8)
    return grid


def grid_of_field(scene, h, eps, origin, phi) -> tuple[Grid, np.ndarray]:
    """The grid of a stored 3-D field: cells of spacing ``h`` from ``origin``, as many as ``phi`` has
    (``phi.shape``), the spheres embedded; returns (grid, phi as floats with the cells outside the
    active region set to gas, -1)."""
    lo = np.asarray(origin, float)
    shape = np.array(phi.shape)
    grid = build_grid(scene, h, eps, lo, lo + shape * h)
    if grid.shape != tuple(shape):  # ceil() of an exact multiple can round up
        grid = build_grid(scene, h, eps, lo, lo + (shape - 0.5) * h)
    field = np.array(phi, dtype=float)
    field[grid.active == 0] = -1.0
    return grid, field


def initial_box(scene, h, eps, liquid, sample=None):
    """Box [lo, hi] around the initial liquid, with room for the wall margin
    inside the solids beneath it and for the liquid to spread.

    The box is the bounding box of the initial liquid dilated by
    ``solid_margin`` widths into the solids only (the diffuse wall under the
    wetted caps), padded by ``box_margin`` widths and 15% of the liquid's
    extent all round.  ``liquid`` is the :class:`~phasefield.initial.InitialLiquid` (or the reach of the
    auto start); ``sample`` is ``liquid_region_sample(scene, liquid, n=96)`` when the caller has it (it
    depends on the spheres and the liquid only: a coarse start asks for the boxes of two spacings).
    """
    sample = sample if sample is not None else liquid_region_sample(scene, liquid, n=96)
    mask, cell, dmin = sample.liquid, sample.spacing, sample.nearest
    if not mask.any():
        raise ConfigError("liquid", "the initial liquid region is empty")
    wall = scene.grid.solid_margin * eps
    grown = lattice.dilate(mask, iterations=int(np.ceil(wall / cell)) + 1)
    region = mask | (grown & (dmin < 0) & (dmin > -wall - cell))
    lo, hi = sample.bounds(region)
    extent = np.subtract(*sample.bounds(mask)[::-1])
    pad = scene.grid.box_margin * eps + 0.15 * extent.max() + cell + 2 * h
    lo, hi = lo - pad, hi + pad
    # nothing lies deeper in a wall than its diffuse layer: the box stops there (walls normal to an axis)
    for w in getattr(scene, "walls", ()):
        a = int(np.argmax(np.abs(w.normal)))
        if abs(w.normal[a]) < 1.0 - 1e-12:
            continue
        if w.normal[a] > 0:
            lo[a] = max(lo[a], w.point[a] - wall - 2 * h)
        else:
            hi[a] = min(hi[a], w.point[a] + wall + 2 * h)
    return lo, hi


def initial_field(scene, grid: Grid, liquid) -> np.ndarray:
    """phi_0 = -tanh(q / (sqrt2 eps)) of the level q of the initial ``liquid`` (an
    :class:`~phasefield.initial.InitialLiquid`, or the reach of the auto start); inactive cells are gas."""
    q = as_initial_liquid(scene, liquid).level(grid.distances(scene))
    phi = -np.tanh(q / (SQRT2 * grid.interface_width))
    phi[grid.active == 0] = -1.0
    return phi

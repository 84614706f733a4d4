r"""The discrete problem a solver relaxes: energy, volume and their gradients on a grid.

:class:`DiscreteProblem` binds an :class:`~phasefield.model.EnergyModel` to a
:class:`~phasefield.grid.Grid` and exposes the discrete grand potential
:math:`\Omega_h = E_h - \Delta p\,V_h` (formula in :mod:`phasefield.kernels`),
the volume :math:`V_h`, and the virtual-work force on each sphere,

.. math:: F_s = -\partial\Omega_h/\partial c_s\big|_\phi ,

the derivative of the very energy the solver minimises.  At an equilibrium
(with :math:`\Delta p` the Lagrange multiplier at fixed volume) this is the
total derivative of the equilibrium energy with respect to the sphere's
position, by the envelope theorem, hence the capillary force.
"""

from __future__ import annotations

import numpy as np

from . import kernels
from .geometry import solid_indicator_prime, solid_indicator_second
from .grid import Grid
from .model import EnergyModel, hydrostatic_potential, liquid_fraction
from .symmetry import NO_MIRRORS

#: the parts of the energy the problems return, in the order of :meth:`DiscreteProblem.runs_energy_gradient`
#: ("potential", the hydrostatic energy, only with gravity)
PART_NAMES = ("bulk", "gradient", "wall", "volume", "potential")


def free_energy(parts) -> float:
    """E = E_bulk + E_gradient + E_wall (+ E_potential with gravity): the energy of the parts of a state,
    without the -dp V of the grand potential."""
    return parts["bulk"] + parts["gradient"] + parts["wall"] + parts.get("potential", 0.0)


# smallest diagonal scale, relative to a bulk fluid cell (cells deep in the wall)
DIAGONAL_FLOOR = 1e-3


class DiscreteProblem:
    """Energy, volume, force of a field ``phi`` on ``grid`` for ``model``."""

    #: the solvers' vector operations on this grid: threaded
    vector_kernels = kernels.PARALLEL

    def __init__(self, scene, grid: Grid, model: EnergyModel, mirrors=NO_MIRRORS, regions=None):
        self.scene = scene
        self.regions = regions  # body index of every cell, when each body has its own pressure
        self.mirrors = mirrors
        self.grid = grid
        self.model = model
        self.evaluations = 0

    # -- energy ---------------------------------------------------------
    def energy_gradient(self, phi, dp, grad):
        """Omega_h(phi; dp) and its gradient into ``grad``; also returns the parts.

        Returns (omega, parts) with parts = dict(bulk, gradient, wall, volume).
        """
        g, m = self.grid, self.model
        e_b, e_g, e_w, vol = kernels.energy_gradient(
            phi, g.psi, g.wall, g.active, g.spacing, m.kappa, m.interface_width, float(dp), grad
        )
        self.evaluations += 1
        parts = {"bulk": e_b, "gradient": e_g, "wall": e_w, "volume": vol}
        if m.gravity is not None:
            parts["potential"] = kernels.runs_potential_energy_gradient(
                phi, self.potential_weight(), self.active_runs(), grad
            )
        return free_energy(parts) - dp * vol, parts

    def runs_energy_gradient(self, phi, runs, dp, grad):
        """The terms of Omega_h on the cells of the row ``runs`` (each cell's and its upper faces',
        :func:`phasefield.kernels.runs_energy_gradient`): their parts (E_bulk, E_gradient, E_wall, V, and
        E_potential with gravity: :data:`PART_NAMES`), and d Omega_h / d phi at those cells into ``grad``."""
        g, m = self.grid, self.model
        self.evaluations += 1
        parts = kernels.runs_energy_gradient(
            phi, g.psi, g.wall, g.active, runs, g.spacing, m.kappa, m.interface_width, float(dp), grad
        )
        if m.gravity is None:
            return parts
        return (*parts, kernels.runs_potential_energy_gradient(phi, self.potential_weight(), runs, grad))

    def potential(self) -> np.ndarray:
        r"""The hydrostatic energy per unit volume of liquid, :math:`G_c = \rho\,\mathbf g\cdot(\mathbf x_{ref}
        - \mathbf x_c)`, of every cell (:func:`phasefield.model.hydrostatic_potential`; made once, read-only)."""
        if getattr(self, "_potential", None) is None:
            self._potential = hydrostatic_potential(self.model.gravity, self.grid.axes())
            self._potential.setflags(write=False)
        return self._potential

    def potential_weight(self) -> np.ndarray:
        """h^3 psi_c G_c on the active cells, 0 elsewhere: the weight of
        :func:`phasefield.kernels.runs_potential_energy_gradient` (made once)."""
        if getattr(self, "_potential_weight", None) is None:
            g = self.grid
            self._potential_weight = np.where(g.active.astype(bool), g.spacing**3 * g.psi * self.potential(), 0.0)
        return self._potential_weight

    def cell_volumes(self, phi) -> np.ndarray:
        r"""The liquid volume of every cell, :math:`h^3\psi_c h(\phi_c)` (0 on inactive cells): V_h is their sum."""
        g = self.grid
        return np.where(g.active.astype(bool), g.spacing**3 * g.psi * liquid_fraction(phi), 0.0)

    def volume_gradient(self, phi, out):
        """V_h(phi) and dV_h/dphi into ``out``."""
        g = self.grid
        return kernels.volume_gradient(phi, g.psi, g.active, g.spacing, out)

    # -- measures ---------------------------------------------------------
    def forces(self, phi, dp) -> np.ndarray:
        """Virtual-work force on every sphere of the full scene, shape (n_spheres, 3)
        (symmetrised over the mirror images when the grid is reduced).

        ``dp`` is the Laplace pressure, or an array of one pressure per body
        (region of ``self.regions``): d Omega/d psi is affine in dp, so the
        force is too (:func:`phasefield.kernels.sphere_force`).
        """
        if np.ndim(dp) and self.regions is None:
            raise ValueError("one pressure per body needs the bodies' regions")
        return self.mirrors.symmetrize_forces(combine_force_parts(self.force_parts(phi, self.active_runs()), dp))

    def active_runs(self) -> np.ndarray:
        """The row runs of the grid's active cells (:func:`phasefield.kernels.row_runs`), made once."""
        if getattr(self, "_active_runs", None) is None:
            self._active_runs = kernels.row_runs(self.grid.active.astype(bool))
        return self._active_runs

    def force_parts(self, phi, runs) -> np.ndarray:
        """The force on every sphere of the box (no mirror images) from the cells of ``runs``, as the
        affine function of the pressures of :func:`phasefield.kernels.sphere_force`: shape
        (n_spheres, 1 + n_regions, 3) (one region, the whole box, without ``self.regions``)."""
        g, m = self.grid, self.model
        # one integer type for the regions, so the kernel is compiled once
        if self.regions is None:
            if getattr(self, "_one_region", None) is None:
                self._one_region = np.zeros(g.shape, dtype=np.int32)
            regions, n = self._one_region, 1
        else:
            # made once per problem (a copy of the whole grid): the forces are evaluated at every check
            if getattr(self, "_regions32", None) is None:
                self._regions32 = (self.regions.astype(np.int32, copy=False), int(self.regions.max()) + 1)
            regions, n = self._regions32
        if not self.scene.spheres:
            return np.zeros((0, 1 + n, 3))
        with_potential = m.gravity is not None
        # without gravity the kernel never reads the potential: any 3-D array of the same type will do
        potential = self.potential() if with_potential else _NO_POTENTIAL
        return np.stack(
            [
                kernels.sphere_force(
                    phi,
                    g.psi,
                    g.active,
                    runs,
                    g.origin,
                    g.spacing,
                    np.asarray(s.center, float),
                    float(s.radius),
                    s.cos_theta,
                    m.surface_tension,
                    m.kappa,
                    m.interface_width,
                    g.wall_width,
                    regions,
                    n,
                    potential,
                    with_potential,
                )
                for s in self.scene.spheres
            ]
        )

    def wall_forces(self, phi, dp) -> np.ndarray:
        r"""The virtual-work force on every wall of the full scene, shape (n_walls, 3), from the whole field
        ``phi`` (at the pressure ``dp``, or one per body as in :meth:`forces`).

        Moving wall w by :math:`\delta` changes its distance :math:`d_w = \mathbf n\cdot(\mathbf x -
        \mathbf p)` by :math:`-\mathbf n\cdot\delta`, so with :math:`S_w` its indicator

        .. math:: \mathbf F_w = -\partial\Omega_h/\partial\mathbf p_w
                  = -\mathbf n \sum_c \big[A_c S_w'(d_w) + h^3 h(\bar\phi_c)\,(-\sigma\cos\theta_w)
                  S_w''(d_w)\big],

        the sphere's formula (:func:`phasefield.kernels.sphere_force`) with a constant normal; :math:`A_c =
        \partial\Omega_h/\partial\psi_c` at the cell's pressure (less the hydrostatic energy with gravity).
        It is evaluated once, on the final field, in numpy.  Every mirror in use maps a wall onto itself
        (:func:`phasefield.symmetry.scene_mirrors`), so the full force is :math:`\sum_T R_T \mathbf F^D_w`.
        """
        walls = getattr(self.scene, "walls", ())
        if not walls:
            return np.zeros((0, 3))
        g, m = self.grid, self.model
        a0, a1 = np.zeros(g.shape), np.zeros(g.shape)
        kernels.psi_derivative_weight(phi, g.psi, g.active, g.spacing, m.kappa, m.interface_width, 0.0, a0)
        kernels.psi_derivative_weight(phi, g.psi, g.active, g.spacing, m.kappa, m.interface_width, 1.0, a1)
        local = _cell_pressures(dp, self.regions, g.shape)
        if m.gravity is not None:
            local = local - self.potential()
        weight = a0 + local * (a1 - a0)  # A_c at the local pressure: A(1) - A(0) = -h^3 h(phi)
        return wall_forces_from_weight(self.scene, g, phi, weight, g.spacing**3, m.surface_tension, self.mirrors)

    def diagonal_scale(self) -> np.ndarray:
        r"""A diagonal of the Hessian of Omega_h at the bulk (phi = +-1):

        D_c = h^3 kappa psi_c W''(1)/eps + h kappa eps sum_{faces} psi_f, used to precondition.
        (Computed once per problem: it depends on the grid and the model only; read-only.)
        """
        if getattr(self, "_diagonal", None) is not None:
            return self._diagonal
        g, m = self.grid, self.model
        h = g.spacing
        psi = g.psi
        act = g.active.astype(bool)
        face_sum = np.zeros(g.shape)
        for ax in range(3):
            n = g.shape[ax]
            lo = [slice(None)] * 3
            hi = [slice(None)] * 3
            lo[ax] = slice(0, n - 1)
            hi[ax] = slice(1, n)
            both = act[tuple(lo)] & act[tuple(hi)]
            pf = np.where(both, 0.5 * (psi[tuple(lo)] + psi[tuple(hi)]), 0.0)
            face_sum[tuple(lo)] += pf
            face_sum[tuple(hi)] += pf
        d = h**3 * m.kappa * 2.0 * psi / m.interface_width + h * m.kappa * m.interface_width * face_sum
        d = np.where(act, d, 1.0)
        # cells deep in the wall barely couple; do not let them dominate the metric
        floor = DIAGONAL_FLOOR * h**3 * m.kappa * 2.0 / m.interface_width
        self._diagonal = np.maximum(d, floor)
        self._diagonal.setflags(write=False)
        return self._diagonal


_NO_POTENTIAL = np.zeros((1, 1, 1))


def _cell_pressures(dp, regions, shape):
    """The Laplace pressure of every cell: ``dp``, or ``dp[regions]`` with one pressure per body."""
    if np.ndim(dp) == 0:
        return float(dp)
    if regions is None:
        raise ValueError("one pressure per body needs the bodies' regions")
    return np.asarray(dp, float)[regions]


def wall_forces_from_weight(scene, grid, phi, weight, cell_volume, surface_tension, mirrors=NO_MIRRORS) -> np.ndarray:
    """The wall forces of :meth:`DiscreteProblem.wall_forces` from ``weight`` = A_c on ``grid`` (3-D, or the
    (r, z) grid with ``cell_volume`` its ring volumes, whose forces are axial: walls normal to the axis)."""
    act = grid.active.astype(bool)
    hp = liquid_fraction(np.clip(phi, -1.0, 1.0))
    d = grid.distances(scene)[len(scene.spheres) :]
    out = np.zeros((len(scene.walls), 3))
    for k, w in enumerate(scene.walls):
        dpsi = np.where(grid.psi > 0.0, solid_indicator_prime(d[k], grid.wall_width), 0.0)
        dw = -surface_tension * w.cos_theta * solid_indicator_second(d[k], grid.wall_width)
        magnitude = -float(np.sum(np.where(act, weight * dpsi + cell_volume * hp * dw, 0.0)))
        out[k] = magnitude * np.asarray(w.normal, float)
    if not mirrors.axes:
        return out
    return np.array([sum(r @ f for r, _ in mirrors.images(len(scene.spheres))) for f in out])


def combine_force_parts(parts, dp) -> np.ndarray:
    """The forces (n_spheres, 3) of :meth:`DiscreteProblem.force_parts` at the pressure ``dp`` (one for
    every region, or one per region)."""
    n = parts.shape[1] - 1
    dp = np.asarray(dp, float)
    dp = np.full(n, float(dp)) if dp.ndim == 0 else dp[:n]
    if dp.size != n:
        raise ValueError(f"{n} bodies' regions and {dp.size} pressures")
    return parts[:, 0] + np.einsum("r,srk->sk", dp, parts[:, 1:])


#: a cell is in the core of the narrow band while |phi| < 1 - BAND_DEPTH (tanh reaches 1 - 1e-3 at 5.4
#: interface widths from phi = 0) or its Newton step exceeds BAND_DEPTH (:func:`narrow_band`).  Holding the
#: cells beyond it at their values moves the energy by about BAND_DEPTH^2 / 2 relative, the force and
#: pressure by less (1e-3: 5e-7 in energy and 1e-7 in force on the trimer and the pendular bridge at 22 cells
#: per meniscus, 1.3e-7 in energy on the trimer at 8, against 5e-9 at 1e-4, for a band a quarter smaller;
#: 3e-3: 5e-6 in energy; docs/notes/measurement-history.md)
BAND_DEPTH = 1e-3
#: the band is the core dilated by this many cells (the distance an interface may travel before the band
#: is rebuilt around it)
BAND_MARGIN = 4


def narrow_band(problem: DiscreteProblem, phi, dp=0.0, depth=BAND_DEPTH, margin=BAND_MARGIN, with_parts=False):
    r"""The cells of a narrow band around the interfaces of ``phi`` on ``problem``'s grid: the active cells
    within ``margin`` cells (6-connected steps) of a core cell.  A core cell is short of the bulk,
    :math:`|\phi_c| < 1 -` ``depth``, or not at its own equilibrium: its Newton step
    :math:`|\partial\Omega_h/\partial\phi_c| / D_c` (:meth:`DiscreteProblem.diagonal_scale`, at pressure
    ``dp``) exceeds ``depth`` (a cell inside a solid's diffuse wall that the liquid is about to wet sits
    at -1 with its wall term pulling it to +1).  Returns a boolean mask of the grid's shape, and with
    ``with_parts`` also the parts of the whole box's energy at ``phi`` (which :class:`NarrowBand` needs:
    they do not depend on ``dp``)."""
    g = problem.grid
    act = g.active.astype(bool)
    grad = np.zeros(g.shape)
    _, parts = problem.energy_gradient(phi, dp, grad)
    core = act & ((np.abs(phi) < 1.0 - depth) | (np.abs(grad) > depth * problem.diagonal_scale()))
    band = kernels.dilate(core, margin, act)
    return (band, parts) if with_parts else band


class NarrowBand:
    r"""A :class:`DiscreteProblem` restricted to the cells of a narrow band: the unknowns are the band's
    cells (a flat array), every other cell is held at its value of the field the band was made from.

    Far from every interface the field sits at its bulk value and carries no information; holding those
    cells fixed changes the energy, the volume and the forces by what their departure from a converged
    profile is worth, second order in it (:data:`BAND_DEPTH`), while the vector work of the solver
    shrinks to the band.  The energy is that of the whole box, :math:`\Omega_h(\phi)` with :math:`\phi`
    the band's values scattered into the held field, and its gradient that field's gradient at the band
    cells; the volume is :math:`V_h = V_{held} + \sum_{c\in band} h^3\psi_c h(\phi_c)`
    (:func:`phasefield.kernels.cell_volume_gradient`).  ``edge`` are the band cells next to a held
    cell: when the interface reaches them, the band is rebuilt (:mod:`phasefield.relaxation`).
    ``previous`` is the band this one replaces (its held cells' forces are carried over), ``whole_parts``
    the parts of the whole box's energy at ``phi`` when the caller has them (:func:`narrow_band`).
    """

    vector_kernels = kernels.PARALLEL

    def __init__(self, problem: DiscreteProblem, phi, band: np.ndarray, previous=None, whole_parts=None):
        self.inner = problem
        self.scene, self.mirrors, self.model = problem.scene, problem.mirrors, problem.model
        g = problem.grid
        self.band = band
        self.index = np.flatnonzero(band)
        self.field = np.array(phi, dtype=float, order="C")  # the held values, and the band's scattered into it
        self._grad = np.zeros(g.shape)
        self.weight = (g.spacing**3) * g.psi.ravel()[self.index]
        self.grid = _BandCells(len(self.index))
        # the held cells' volume, summed over them (not as the whole less the band: that loses digits)
        held = g.active.astype(bool) & ~band
        held_cells = g.spacing**3 * g.psi[held] * liquid_fraction(self.field[held])
        self.held_volume = float(np.sum(held_cells))
        # one volume per body: the band's cells keep their bodies' regions, and each region its held volume
        self.regions = None if problem.regions is None else problem.regions.ravel()[self.index]
        self.held_volumes = (
            None
            if problem.regions is None
            else np.bincount(problem.regions[held], weights=held_cells, minlength=int(problem.regions.max()) + 1)
        )
        # band cells with a held neighbour (along one axis)
        near = kernels.dilate(held)
        self.edge = np.flatnonzero((near & band).ravel()[self.index])
        # the energy of the band's cells and of their lower neighbours (which own the faces into the
        # band) only, plus the rest's part, a constant: the stencil's cost shrinks to the band's as the
        # vector work does
        self._held_parts = None
        self._force_runs = self._held_forces = self._near = None  # made on first use (forces)
        if previous is not None and previous.inner is problem and previous._held_forces is not None:
            self._held_forces_from(previous)
        if hasattr(problem, "runs_energy_gradient"):
            owners = band.copy()
            owners[:-1] |= band[1:]
            owners[:, :-1] |= band[:, 1:]
            owners[:, :, :-1] |= band[:, :, 1:]
            self._runs = kernels.row_runs(owners)
            whole = whole_parts
            if whole is None:
                _, whole = problem.energy_gradient(self.field, 0.0, self._grad)
                problem.evaluations -= 1  # set-up, not the solver's
            part = problem.runs_energy_gradient(self.field, self._runs, 0.0, self._grad)
            problem.evaluations -= 1
            self._held_parts = tuple(whole[key] - value for key, value in zip(PART_NAMES, part))

    @property
    def evaluations(self) -> int:
        return self.inner.evaluations

    @evaluations.setter
    def evaluations(self, value):
        self.inner.evaluations = value

    def values(self, phi) -> np.ndarray:
        """The band's unknowns of a whole field ``phi``."""
        return np.ascontiguousarray(np.asarray(phi).ravel()[self.index])

    def expand(self, values) -> np.ndarray:
        """The whole field: the held values with the band's ``values`` in place (a new array)."""
        out = self.field.copy()
        out.ravel()[self.index] = values
        return out

    def _scatter(self, values):
        if values.size != self.index.size:  # the kernel does not check its bounds
            raise ValueError(f"{values.size} values for a band of {self.index.size} cells")
        kernels.scatter(self.field.ravel(), self.index, values)
        return self.field

    def energy_gradient(self, values, dp, grad):
        """Omega_h of the whole field and its gradient at the band's cells (into ``grad``)."""
        if self._held_parts is None:
            omega, parts = self.inner.energy_gradient(self._scatter(values), dp, self._grad)
            np.take(self._grad.ravel(), self.index, out=grad)
            return omega, parts
        part = self.inner.runs_energy_gradient(self._scatter(values), self._runs, dp, self._grad)
        kernels.gather(self._grad.ravel(), self.index, grad)
        parts = {key: held + value for key, held, value in zip(PART_NAMES, self._held_parts, part)}
        return free_energy(parts) - dp * parts["volume"], parts

    def volume_gradient(self, values, out):
        """V_h of the whole field and dV_h/dphi at the band's cells (into ``out``)."""
        return self.held_volume + kernels.cell_volume_gradient(values, self.weight, out)

    def cell_volumes(self, values) -> np.ndarray:
        r"""The liquid volume :math:`h^3\psi_c h(\phi_c)` of every band cell."""
        return self.weight * liquid_fraction(values)

    def body_volumes(self, constraint):
        """The one-volume-per-body ``constraint`` of the whole box (a
        :class:`~phasefield.solvers.constraints.BodyVolumes` over its cells) as the band's: each body's
        band cells, and its target less the volume its held cells keep."""
        return type(constraint)(self.regions, constraint.targets - self.held_volumes[: constraint.count])

    def forces(self, values, dp) -> np.ndarray:
        """The virtual-work force on every sphere (:meth:`DiscreteProblem.forces`) of the whole field: the
        part of the cells whose terms depend on the band (the band and its neighbours), evaluated, plus
        the rest's, a constant affine in the pressures made on first use."""
        inner = self.inner
        if not hasattr(inner, "force_parts"):
            return inner.forces(self._scatter(values), dp)
        if np.ndim(dp) and inner.regions is None:
            raise ValueError("one pressure per body needs the bodies' regions")
        if self._force_runs is None:
            act = self._evaluated_cells()
            self._held_forces = inner.force_parts(self.field, kernels.row_runs(act & ~self._near))
        field = self._scatter(values)
        parts = self._held_forces + inner.force_parts(field, self._force_runs)
        return inner.mirrors.symmetrize_forces(combine_force_parts(parts, dp))

    def _evaluated_cells(self) -> np.ndarray:
        """Set ``_near``, the active cells whose force terms depend on the band (the band and its face
        neighbours), and ``_force_runs``, their row runs; returns the grid's active mask."""
        act = self.inner.grid.active.astype(bool)
        self._near = kernels.dilate(self.band) & act
        self._force_runs = kernels.row_runs(self._near)
        return act

    def _held_forces_from(self, previous):
        r"""The held cells' constant part of the forces from that of ``previous``, the band this one replaces
        on the same problem, at the field this band was made from: a cell whose force term is held in both
        (not next to either band) has the same term, since neither it nor its neighbours have moved, so
        only the cells that join the evaluated set (subtracted) and those that leave it (added) are
        evaluated, not the whole box."""
        inner = self.inner
        self._evaluated_cells()
        joined = kernels.row_runs(self._near & ~previous._near)
        left = kernels.row_runs(previous._near & ~self._near)
        self._held_forces = (
            previous._held_forces - inner.force_parts(self.field, joined) + inner.force_parts(self.field, left)
        )

    def diagonal_scale(self) -> np.ndarray:
        return self.inner.diagonal_scale().ravel()[self.index]

    def at_edge(self, values, depth=BAND_DEPTH) -> bool:
        """Whether the interface has reached the band's edge: a band cell next to a held cell with
        |phi| < 1 - ``depth``."""
        return bool(self.edge.size and np.min(np.abs(values[self.edge])) < 1.0 - depth)


class _BandCells:
    """The shape of a narrow band's unknowns, for a solver that sizes its buffers by ``problem.grid``."""

    def __init__(self, n):
        self.shape = (n,)

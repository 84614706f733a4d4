r"""Coaxial scenes on an axisymmetric (r, z) grid: the same energy, one dimension fewer.

When every sphere centre lies on one line (any two spheres; a chain of spheres) and nothing
breaks the rotation symmetry about it (no gravity), the equilibrium the Young-Laplace solution
describes is a surface of revolution.  Restricted to fields :math:`\phi(r, z)` the free energy of
:mod:`phasefield.model` becomes

.. math::

    E[\phi] = \int_0^\infty\!\!\int 2\pi r\,\Big\{\psi\kappa\Big[\frac{W(\phi)}{\epsilon}
              + \frac{\epsilon}{2}(\phi_r^2 + \phi_z^2)\Big] + w\,h(\phi)\Big\}\,dr\,dz ,

discretised on cell-centred annuli (:mod:`phasefield.kernels`, ``axisym_*``): the volume of cell
:math:`(i, k)` is :math:`2\pi r_i h^2` and each face carries its true area, so the discrete energy
is the 3-D one of a field that does not depend on the azimuth, evaluated on rings instead of
cubes.  The axis is a face of zero area (no boundary condition is needed there).  The solid
indicator, the wall density, the volume constraint, the virtual-work force (its axial component;
the others vanish by symmetry) and the L-BFGS relaxation are those of the 3-D solver.  A grid of
:math:`10^3`-:math:`10^4` cells replaces one of :math:`10^5`-:math:`10^7`.

A symmetry-breaking equilibrium (a bridge that slides off to one side) is not found, as with the
mirror symmetries of the 3-D grid.

The lattice correction of the gradient coefficient is measured on an axisymmetric drop on this
lattice (:func:`lattice_surface_tension`), as :mod:`phasefield.calibration` does in 3-D.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from . import calibration, geometry, kernels
from . import grid as gridmod
from .analysis import measures
from .discrete import DIAGONAL_FLOOR, free_energy, wall_forces_from_weight
from .errors import ConfigError
from .geometry import CoaxialFrame, coaxial_frame  # noqa: F401  (the frame of every (r, z) run)
from .initial import InitialLiquid
from .model import SQRT2, EnergyModel, hydrostatic_potential, liquid_fraction, liquid_fraction_prime
from .relaxation import relax_until_settled
from .scene import Scene, SolverSettings
from .solvers import lbfgs
from .solvers.constraints import offset_to_volume, wetted_area_values
from .solvers.stability import lowest_eigenvalue_sparse
from .symmetry import NO_MIRRORS

# -- the grid ----------------------------------------------------------------


@dataclass
class AxisymmetricGrid:
    """Cell-centred (r, z) grid: cell (i, k) at r = (i + 1/2) h, z = z0 + (k + 1/2) h, in the
    canonical frame of :meth:`CoaxialFrame.canonical` (the axis is z)."""

    z0: float
    spacing: float
    shape: tuple[int, int]
    interface_width: float
    psi: np.ndarray
    wall: np.ndarray
    active: np.ndarray
    wall_width: float

    @property
    def origin(self) -> np.ndarray:
        return np.array([0.0, self.z0])

    @property
    def n_cells(self) -> int:
        return int(np.prod(self.shape))

    @property
    def n_active(self) -> int:
        return int(self.active.sum())

    @property
    def cell_volume(self) -> np.ndarray:
        """2 pi r_i h^2, shape (nr, 1) (broadcasts over the grid)."""
        r = (np.arange(self.shape[0]) + 0.5) * self.spacing
        return (2.0 * np.pi * r * self.spacing**2)[:, None]

    def axes(self):
        h = self.spacing
        return (np.arange(self.shape[0]) + 0.5) * h, self.z0 + (np.arange(self.shape[1]) + 0.5) * h

    def distances(self, scene) -> np.ndarray:
        """Signed distances to every solid of the canonical ``scene``, shape (n_solids, nr, nz): the spheres,
        then the walls (normal to the axis: d = n_z (z - z_w))."""
        key = tuple((float(s.center[2]), float(s.radius)) for s in scene.spheres)
        planes = tuple((float(w.point[2]), float(w.normal[2])) for w in getattr(scene, "walls", ()))
        cached = self.__dict__.get("_distances")
        if cached is not None and cached[0] == (key, planes):
            return cached[1]
        r, z = self.axes()
        rows = [np.hypot(r[:, None], z[None, :] - c) - a for c, a in key]
        rows += [np.broadcast_to(nz * (z[None, :] - zw), (len(r), len(z))) for zw, nz in planes]
        d = np.stack(rows)
        d.setflags(write=False)  # shared by every caller of this grid
        self._distances = ((key, planes), d)
        return d

    def liquid_at_boundary(self, phi, mirrors=NO_MIRRORS, layers=2, threshold=-0.9) -> np.ndarray:
        """Which box faces (outer radius, lower z, upper z) the liquid reaches: those with an active cell
        within ``layers`` of them where phi is above ``threshold``.  The axis is no face; the (r, z) grid
        has no mirror plane (``mirrors`` is accepted for the interface of
        :meth:`phasefield.grid.Grid.liquid_at_boundary`)."""
        act = self.active.astype(bool)

        def hit(sl):
            sub = phi[sl][act[sl]]
            return bool(sub.size and np.max(sub) > threshold)

        return np.array([hit(np.s_[-layers:, :]), hit(np.s_[:, :layers]), hit(np.s_[:, -layers:])])

    def enlarged(self, canonical, phi, faces, mirrors=NO_MIRRORS) -> tuple[AxisymmetricGrid, np.ndarray]:
        """A larger box, each face reached (``faces``, as :meth:`liquid_at_boundary` gives them) pushed
        out by a third of the box's extent, and phi carried onto it by bilinear interpolation
        (:func:`sample`); returns (grid, phi).  ``canonical`` is the scene in the (r, z) frame."""
        h = self.spacing
        out_r, out_lo, out_hi = faces
        ext_r, ext_z = self.shape[0] * h, self.shape[1] * h
        new = build_grid(
            canonical,
            h,
            self.interface_width,
            ext_r * (4 / 3 if out_r else 1.0),
            self.z0 - (ext_z / 3 if out_lo else 0.0),
            self.z0 + ext_z + (ext_z / 3 if out_hi else 0.0),
        )
        r, z = new.axes()
        phi_new = sample(self, phi, r[:, None], z[None, :])
        phi_new[new.active == 0] = -1.0
        return new, phi_new

    def describe(self) -> dict:
        return {
            "geometry": "axisymmetric",
            "spacing": self.spacing,
            "interface_width": self.interface_width,
            "wall_width": self.wall_width,
            "z0": self.z0,
            "shape": [int(n) for n in self.shape],
            "cells": self.n_cells,
            "active_cells": self.n_active,
        }


def build_grid(canonical, h, eps, r_max, z_lo, z_hi, wall_width=None) -> AxisymmetricGrid:
    """The (r, z) cells over [0, r_max] x [z_lo, z_hi] with the spheres embedded as in
    :func:`phasefield.grid.build_grid`."""
    if wall_width is None:
        wall_width = canonical.grid.wall_width * eps
    shape = (int(np.ceil(r_max / h)), int(np.ceil((z_hi - z_lo) / h)))
    gridmod.check_grid_size(canonical, shape)
    g = AxisymmetricGrid(
        z0=float(z_lo),
        spacing=float(h),
        shape=shape,
        interface_width=float(eps),
        psi=None,
        wall=None,
        active=None,
        wall_width=float(wall_width),
    )
    d = g.distances(canonical)
    g.psi = geometry.fluid_indicator(d, wall_width)
    gridmod.wet(g, canonical)  # as in 3-D: nothing bounds phi where psi is clipped
    g.active = (d.min(axis=0) > -canonical.grid.solid_margin * eps).astype(np.uint8)
    return g


def _lens_sample(canonical, reach, n=160):
    """(r, z, mask of the initial lens outside the solids, sample step) on a 2-D sample of the
    region :meth:`phasefield.initial.InitialLiquid.box` bounds."""
    liquid = InitialLiquid.of_reach(canonical, reach)
    lo, hi = liquid.box(canonical)
    r_lim = float(max(hi[0], -lo[0]))
    step = max(r_lim, hi[2] - lo[2]) / n
    r = (np.arange(int(np.ceil(r_lim / step)) + 1) + 0.5) * step
    z = lo[2] + np.arange(int(np.ceil((hi[2] - lo[2]) / step)) + 1) * step
    R, Z = np.meshgrid(r, z, indexing="ij")
    rows = [np.hypot(R, Z - s.center[2]) - s.radius for s in canonical.spheres]
    rows += [w.normal[2] * (Z - w.point[2]) for w in getattr(canonical, "walls", ())]
    d = np.stack(rows)
    q = liquid.level(d)
    return R, Z, (q < 0) & (d.min(axis=0) > 0), step


def initial_reach(canonical) -> float:
    """Reach of the initial lens (:func:`phasefield.grid.choose_initial_reach`), with the lens
    volume integrated on rings (2 pi r dr dz) instead of a 3-D sample."""

    def ring_volume(t):
        # a coarse sample: the reach only shapes the initial lens, the solver then holds V exactly
        R, _, mask, step = _lens_sample(canonical, t, n=64)
        return float(np.sum(2.0 * np.pi * R[mask])) * step**2

    return gridmod.choose_initial_reach(canonical, lens_volume=ring_volume)


def initial_box(canonical, h, eps, reach):
    """(r_max, z_lo, z_hi) around the initial lens: its extent grown by the wall margin
    (``solid_margin`` widths, for the diffuse wall under the wetted caps) and padded by
    ``box_margin`` widths plus 15% of the lens extent, as :func:`phasefield.grid.initial_box`."""
    R, Z, mask, step = _lens_sample(canonical, reach)
    if not mask.any():
        raise ConfigError("liquid", "the initial liquid region is empty")
    wall = canonical.grid.solid_margin * eps
    extent = max(float(R[mask].max()), float(Z[mask].max() - Z[mask].min()))
    pad = canonical.grid.box_margin * eps + 0.15 * extent + step + 2 * h
    z_lo, z_hi = float(Z[mask].min()) - wall - pad, float(Z[mask].max()) + wall + pad
    # nothing lies deeper in a wall than its diffuse layer: the box stops there
    for w in getattr(canonical, "walls", ()):
        if w.normal[2] > 0:
            z_lo = max(z_lo, w.point[2] - wall - 2 * h)
        else:
            z_hi = min(z_hi, w.point[2] + wall + 2 * h)
    return (float(R[mask].max()) + wall + pad, z_lo, z_hi)


def initial_field(canonical, g: AxisymmetricGrid, reach) -> np.ndarray:
    """phi_0 = -tanh(q / (sqrt2 eps)) of the lens level q (:func:`phasefield.grid.initial_field`)."""
    q = InitialLiquid.of_reach(canonical, reach).level(g.distances(canonical))
    phi = -np.tanh(q / (SQRT2 * g.interface_width))
    phi[g.active == 0] = -1.0
    return phi


def sample(g: AxisymmetricGrid, phi, r, z) -> np.ndarray:
    """phi at points (r, z) (bilinear; gas outside the box; even in r about the axis)."""
    r, z = np.broadcast_arrays(np.asarray(r, float), np.asarray(z, float))
    nr, nz = g.shape
    # phi is even in r: flat between the axis and the first cell centre
    fr = np.maximum(np.abs(r) / g.spacing - 0.5, 0.0)
    fz = (z - g.z0) / g.spacing - 0.5
    i0, k0 = np.floor(fr).astype(np.intp), np.floor(fz).astype(np.intp)
    tr, tz = fr - i0, fz - k0
    out = np.zeros(r.shape)
    for di, wr in ((0, 1.0 - tr), (1, tr)):
        for dk, wz in ((0, 1.0 - tz), (1, tz)):
            i, k = i0 + di, k0 + dk
            inside = (i >= 0) & (i < nr) & (k >= 0) & (k < nz)
            vals = np.where(inside, phi[np.clip(i, 0, nr - 1), np.clip(k, 0, nz - 1)], -1.0)
            out += wr * wz * vals
    return out


@dataclass
class CarriedField:
    """A field to start a relaxation from: the ``grid`` (its z0, spacing and shape) and ``phi`` on it,
    which :func:`relax_coaxial` samples onto its own grid (as it does an earlier result)."""

    grid: AxisymmetricGrid
    phi: np.ndarray


def carry(res, canonical, tilt: float = 0.0) -> CarriedField:
    r"""The equilibrium ``res`` carried onto the spheres of ``canonical`` (the same spheres moved along
    their axis, in their own canonical frame): the field moves with each sphere,
    :math:`\phi'(r, z) = \phi(r, z - d(z))`, where :math:`d` is sphere s's axial displacement
    :math:`d_s` over its span :math:`[z_s - R_s, z_s + R_s]` and beyond the end spheres, and linear across
    each gap, so the liquid of a bridge is stretched (or compressed) with its gap.  ``tilt`` adds
    :math:`\mathrm{tilt}\,(d_b - d_a)\sin(\pi t)` across the gap between spheres a and b
    (:math:`t \in [0, 1]` across it): a perturbation of the size of the step that breaks the
    mirror symmetry of the stretch (:data:`phasefield.scene.SWEEP_TILT`).  The box moves with the end spheres."""
    g = res.grid
    h = g.spacing
    old = np.array([s.center[2] for s in res.canonical.spheres])
    new = np.array([s.center[2] for s in canonical.spheres])
    radii = np.array([s.radius for s in canonical.spheres])
    order = np.argsort(new)
    if np.any(np.argsort(old) != order):
        raise ValueError("the spheres changed their order along the axis")
    d = new - old
    spans = np.maximum.accumulate(np.ravel([[new[s] - radii[s], new[s] + radii[s]] for s in order]))
    knots, shifts = spans, np.repeat(d[order], 2)
    # a wall does not move: the liquid on it stays (a knot of no shift at its plane), and the box's end
    # beyond it stays where it was
    walls = getattr(canonical, "walls", ())
    below = [w.point[2] for w in walls if w.normal[2] > 0]
    above = [w.point[2] for w in walls if w.normal[2] < 0]
    if below:
        knots, shifts = np.concatenate([[max(below)], knots]), np.concatenate([[0.0], shifts])
    if above:
        knots, shifts = np.concatenate([knots, [min(above)]]), np.concatenate([shifts, [0.0]])
    z_lo = g.z0 + (0.0 if below else d[order[0]])
    z_hi = g.z0 + g.shape[1] * h + (0.0 if above else d[order[-1]])
    nz = int(np.ceil((z_hi - z_lo) / h - 1e-9))
    moved = dataclasses.replace(g, z0=float(z_lo), shape=(g.shape[0], max(nz, 1)), psi=None, wall=None, active=None)
    r, z = moved.axes()
    shift = np.interp(z, knots, shifts)
    if tilt:
        # the liquid of each gap (sphere a below, b above) moved on by a bump of height tilt * (d_b - d_a):
        # the asymmetry of a real pull, which seeds the mode a symmetric carry keeps out
        for k, (a, b) in enumerate(zip(order[:-1], order[1:])):
            lo, hi = spans[2 * k + 1], spans[2 * k + 2]
            if hi > lo:
                t = np.clip((z - lo) / (hi - lo), 0.0, 1.0)
                shift += tilt * (d[b] - d[a]) * np.sin(np.pi * t)
    phi = sample(g, res.phi, r[:, None], (z - shift)[None, :])
    return CarriedField(grid=moved, phi=phi)


# -- the discrete problem ------------------------------------------------------


class AxisymmetricProblem:
    """Energy, volume and axial forces of phi(r, z): the interface of
    :class:`phasefield.discrete.DiscreteProblem`, for :func:`phasefield.solvers.lbfgs.relax_lbfgs`.

    ``scene`` is the canonical scene; forces are returned in the frame of ``frame`` (scene
    coordinates), or along z when ``frame`` is None."""

    #: a grid of 10^3-10^4 cells: the solver's vector operations run serially (kernels.SERIAL)
    vector_kernels = kernels.SERIAL

    def __init__(self, scene, grid: AxisymmetricGrid, model: EnergyModel, frame: CoaxialFrame | None = None):
        self.scene, self.grid, self.model, self.frame = scene, grid, model, frame
        self.regions = None
        self._work = np.zeros(grid.shape)
        self.evaluations = 0
        self._potential = self._potential_weight = None
        if model.gravity is not None:
            # the hydrostatic energy: G_c of every cell, and its weight V_c psi_c G_c on the active cells
            self._potential = hydrostatic_potential(model.gravity, grid.axes())
            self._potential_weight = np.where(grid.active.astype(bool), grid.cell_volume * grid.psi, 0.0) * (
                self._potential
            )
            # the compiled loop evaluates the energy without the hydrostatic term: the Python loop runs
            self.lbfgs_iterations = None

    def energy_gradient(self, phi, dp, grad):
        g, m = self.grid, self.model
        e_b, e_g, e_w, vol = kernels.axisym_energy_gradient(
            phi, g.psi, g.wall, g.active, g.spacing, m.kappa, m.interface_width, float(dp), grad
        )
        self.evaluations += 1
        parts = {"bulk": e_b, "gradient": e_g, "wall": e_w, "volume": vol}
        if self._potential_weight is not None:
            # E_g = sum_c V_c psi_c G_c h(phi_c): 10^3-10^5 cells, numpy is as fast as a kernel call here
            w = self._potential_weight
            parts["potential"] = float(np.sum(w * liquid_fraction(phi)))
            grad += w * liquid_fraction_prime(phi)
        return free_energy(parts) - dp * vol, parts

    def volume_gradient(self, phi, out):
        g = self.grid
        return kernels.axisym_volume_gradient(phi, g.psi, g.active, g.spacing, out)

    def lbfgs_iterations(
        self, phis, gps, nus, cur, S, Y, rho, ring_state, state, objectives, n_iter, objective, work, memory, max_step
    ):
        """Iterations of :func:`phasefield.solvers.lbfgs.relax_lbfgs` run by one compiled loop
        (:func:`phasefield.kernels.axisym_lbfgs_iterations`); ``objective`` is the solver's
        ``_Objective`` (its metric, work buffers, volume target and pressure), ``work`` two more
        grid-shaped buffers (the direction and the step)."""
        g, m, o = self.grid, self.model, objective
        fixed = o.v0 is not None
        d, step = work
        return kernels.axisym_lbfgs_iterations(
            phis,
            gps,
            nus,
            cur,
            S,
            Y,
            rho,
            ring_state,
            state,
            objectives,
            n_iter,
            g.psi,
            g.wall,
            g.active,
            g.spacing,
            m.kappa,
            m.interface_width,
            float(o.dp),
            float(o.v0) if fixed else 0.0,
            fixed,
            o.dm,
            o.dm2,
            o.sqrt_d,
            o.g,
            o.n,
            d,
            step,
            memory,
            float(max_step),
        )

    def axial_forces(self, phi, dp) -> np.ndarray:
        """F_z,s = -d Omega_h / d z_s of every sphere (canonical frame)."""
        g, m = self.grid, self.model
        kernels.axisym_psi_derivative_weight(
            phi, g.psi, g.active, g.spacing, m.kappa, m.interface_width, float(dp), self._work
        )
        if self._potential is not None:
            # d Omega_h / d psi_c gains V_c G_c h(phi_c): the liquid is at the local pressure dp - G_c
            self._work += np.where(g.active.astype(bool), g.cell_volume * self._potential * liquid_fraction(phi), 0.0)
        return np.array(
            [
                kernels.axisym_sphere_force(
                    phi,
                    g.psi,
                    g.active,
                    self._work,
                    g.z0,
                    g.spacing,
                    float(s.center[2]),
                    float(s.radius),
                    s.cos_theta,
                    m.surface_tension,
                    g.wall_width,
                )
                for s in self.scene.spheres
            ]
        )

    def wall_forces(self, phi, dp) -> np.ndarray:
        """The force on every wall (normal to the axis), (n_walls, 3) along the axis of ``frame``: the
        virtual work of :meth:`phasefield.discrete.DiscreteProblem.wall_forces` on the rings."""
        if not getattr(self.scene, "walls", ()):
            return np.zeros((0, 3))
        g, m = self.grid, self.model
        weight = np.zeros(g.shape)
        kernels.axisym_psi_derivative_weight(
            phi, g.psi, g.active, g.spacing, m.kappa, m.interface_width, float(dp), weight
        )
        if self._potential is not None:
            weight += np.where(g.active.astype(bool), g.cell_volume * self._potential * liquid_fraction(phi), 0.0)
        axial = wall_forces_from_weight(self.scene, g, phi, weight, g.cell_volume, m.surface_tension)[:, 2]
        axis = self.frame.axis if self.frame is not None else np.array([0.0, 0.0, 1.0])
        return np.outer(axial, axis).reshape(-1, 3)

    def forces(self, phi, dp) -> np.ndarray:
        """Force vectors (n_spheres, 3): the axial force along the axis of ``frame``."""
        axis = self.frame.axis if self.frame is not None else np.array([0.0, 0.0, 1.0])
        return np.outer(self.axial_forces(phi, dp), axis).reshape(-1, 3)

    def _faces(self):
        """The two kinds of faces, as (lower cells, upper cells, weight): radial faces (i, i+1) and axial
        faces (k, k+1), the weight (face area / h) psi_f with psi_f = (psi_c + psi_b)/2, 0 where a cell of
        the face is inactive (the face coefficient of the gradient term is kappa eps times it)."""
        g = self.grid
        h, psi = g.spacing, g.psi
        act = g.active.astype(bool)
        radial = (2.0 * np.pi * np.arange(1, g.shape[0]) * h)[:, None]  # 2 pi r_face h / h
        axial = g.cell_volume / (h * h)  # 2 pi r_i h^2 / h
        for lo, hi, area in (
            ((slice(None, -1), slice(None)), (slice(1, None), slice(None)), radial),
            ((slice(None), slice(None, -1)), (slice(None), slice(1, None)), axial),
        ):
            yield lo, hi, np.where(act[lo] & act[hi], 0.5 * (psi[lo] + psi[hi]), 0.0) * area

    def hessian(self, phi, dp):
        r"""The Hessian of :math:`\Omega_h - \Delta p\,V_h` (:meth:`energy_gradient`) over the active
        cells, as a sparse CSC matrix (active cells in C order).  Each face f between cells c and b adds
        :math:`a_f (\phi_b - \phi_c)^2 / 4` with :math:`a_f = A_f \kappa\epsilon (\psi_c + \psi_b)/h`, so it
        couples them by :math:`-a_f/2` and adds :math:`a_f/2` to both diagonals; each cell adds

        .. math:: V_c\left[\frac{\kappa}{\epsilon}\psi_c (3\phi_c^2 - 1)
                  - \tfrac32 w_c \phi_c\,[|\phi_c| < 1] + \tfrac32 (\Delta p - G_c)\,\psi_c \phi_c\right],

        the bulk, wall and volume terms (the wall term h(clip(phi)) is C^1 at |phi| = 1: its curvature is
        taken on the side the cell is on, 0 past the clip)."""
        # imported on use: scipy.sparse adds to start-up; only this step needs it
        import scipy.sparse as sparse

        g, m = self.grid, self.model
        kappa, eps = m.kappa, m.interface_width
        act = g.active.astype(bool)
        psi, p = g.psi, np.asarray(phi, float)
        vc = g.cell_volume
        # the local pressure: dp less the hydrostatic energy G_c per unit volume, with gravity
        local = float(dp) - (self._potential if self._potential is not None else 0.0)
        diag = vc * (
            kappa / eps * psi * (3.0 * p * p - 1.0)
            + np.where(np.abs(p) < 1.0, -1.5 * g.wall * p, 0.0)
            + 1.5 * local * psi * p
        )
        index = np.full(g.shape, -1, np.int64)
        index[act] = np.arange(int(act.sum()))
        rows, cols, vals = [], [], []
        for lo, hi, weight in self._faces():
            both = act[lo] & act[hi]
            half = kappa * eps * weight  # a_f / 2
            diag[lo] += half
            diag[hi] += half
            a, b, c = index[lo][both], index[hi][both], half[both]
            rows += [a, b]
            cols += [b, a]
            vals += [-c, -c]
        n = int(act.sum())
        rows.append(np.arange(n))
        cols.append(np.arange(n))
        vals.append(diag[act])
        return sparse.csc_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))

    def diagonal_scale(self) -> np.ndarray:
        r"""D_c = V_c kappa W''(1) psi_c / eps + kappa eps sum_faces (area/h) psi_f (cf. DiscreteProblem)."""
        g, m = self.grid, self.model
        psi = g.psi
        act = g.active.astype(bool)
        vc = g.cell_volume
        face_sum = np.zeros(g.shape)
        for lo, hi, weight in self._faces():
            face_sum[lo] += weight
            face_sum[hi] += weight
        d = vc * m.kappa * 2.0 * psi / m.interface_width + m.kappa * m.interface_width * face_sum
        d = np.where(act, d, 1.0)
        floor = DIAGONAL_FLOOR * vc * m.kappa * 2.0 / m.interface_width
        return np.maximum(d, floor)


# -- the lattice's surface tension -----------------------------------------------

#: cells per interface width -> sigma_h / sigma on the (r, z) lattice (measured by
#: :func:`drop_surface_tension`; other ratios are measured on first use, well under a second)
TABLE = {
    1.5: 0.9944640618765268,
    2.0: 0.9969100795360297,
}


def drop_surface_tension(cells_per_width: float, drop_radius: float = 15.0) -> float:
    r"""sigma_h / sigma from the Laplace pressure of an axisymmetric drop of radius ``drop_radius``
    interface widths on this lattice, centred on the axis with its mid-plane on a no-flux face:
    sigma_h = dp R_V / 2 (:mod:`phasefield.calibration`)."""
    h = 1.0
    eps = float(cells_per_width)
    r0 = drop_radius * eps
    n = int(np.ceil((r0 + 10 * eps) / h))
    shape = (n, n)
    g = AxisymmetricGrid(
        z0=0.0,
        spacing=h,
        shape=shape,
        interface_width=eps,
        psi=np.ones(shape),
        wall=np.zeros(shape),
        active=np.ones(shape, np.uint8),
        wall_width=eps,
    )
    settings = SolverSettings(pressure_tol=1e-7, force_tol=1.0, energy_tol=1e-14, max_iterations=20000)
    r, z = g.axes()
    phi = np.tanh((r0 - np.hypot(r[:, None], z[None, :])) / (SQRT2 * eps))
    problem = AxisymmetricProblem(
        Scene(spheres=(), volume=1.0, solver=settings, config={"built_by": "phasefield.axisymmetric"}),
        g,
        calibration.drop_model(eps),
    )
    return calibration.relaxed_drop_tension(problem, phi, settings, 2.0 / 3.0 * np.pi * r0**3, fraction=0.5)


@lru_cache(maxsize=32)
def lattice_surface_tension(cells_per_width: float) -> float:
    """sigma_h / sigma of the (r, z) lattice for this eps/h: tabulated, else measured (cached)."""
    return calibration.tabulated(TABLE, cells_per_width, drop_surface_tension)


# -- measures ------------------------------------------------------------------


def neck_radius(canonical, g, phi, i, j) -> float | None:
    """Radius of the phi = 0 contour in the plane midway between the surfaces of spheres i and j
    (the definition of :func:`phasefield.analysis.measures.neck_radius`); None without liquid on the axis."""
    (zi, ri), (zj, rj) = sorted(
        [(canonical.spheres[i].center[2], canonical.radii[i]), (canonical.spheres[j].center[2], canonical.radii[j])]
    )
    zm = zi + ri + 0.5 * ((zj - zi) - ri - rj)
    return _contour_radius_at(g, phi, zm)


def _contour_radius_at(g, phi, zm) -> float | None:
    """The radius of the phi = 0 contour at height ``zm`` (None without liquid on the axis there)."""
    # phi along r at z = zm, linear in z between two columns (gas outside the box): bilinear sampling
    # (:func:`sample`) is linear in r between cell centres and flat inside the first, so the first zero of
    # this piecewise-linear profile is the contour's radius
    h, (nr, nz) = g.spacing, g.shape
    fz = (zm - g.z0) / h - 0.5
    k0 = int(np.floor(fz))
    tz = fz - k0
    col = np.zeros(nr)
    for k, w in ((k0, 1.0 - tz), (k0 + 1, tz)):
        col += w * (phi[:, k] if 0 <= k < nz else -1.0)
    if col[0] <= 0:
        return None
    neg = np.flatnonzero(col <= 0)
    if len(neg):
        i = neg[0]
        return float((i - 0.5) * h + h * col[i - 1] / (col[i - 1] - col[i]))
    # beyond the last centre phi falls towards the gas outside; the profile is searched up to r = nr h
    tail = 0.75 * col[-1] - 0.25
    if tail <= 0:
        return float((nr - 0.5) * h + 0.25 * h * col[-1] / (col[-1] - tail))
    return None


def wall_neighbours(canonical, k) -> list[int]:
    """The sphere nearest wall k along the axis (the one a bridge to the wall can reach without crossing
    another sphere), as a list."""
    w = canonical.walls[k]
    gaps = [w.normal[2] * (s.center[2] - w.point[2]) - s.radius for s in canonical.spheres]
    return [int(np.argmin(gaps))] if gaps else []


def wall_neck_radius(canonical, g, phi, i, k) -> float | None:
    """Radius of the phi = 0 contour in the plane midway between sphere i's surface and wall k (as
    :func:`neck_radius`)."""
    w, s = canonical.walls[k], canonical.spheres[i]
    surface = s.center[2] - w.normal[2] * s.radius  # the sphere's point nearest the wall
    return _contour_radius_at(g, phi, 0.5 * (surface + w.point[2]))


def _revolved_box(res):
    """(lo, hi) in scene coordinates of the box that holds the (r, z) box of ``res`` revolved."""
    g, f = res.grid, res.frame
    z_lo, z_hi, r_max = g.z0, g.z0 + g.shape[1] * g.spacing, g.shape[0] * g.spacing
    ends = np.array([f.origin + z_lo * f.axis, f.origin + z_hi * f.axis])
    half = r_max * np.sqrt(np.maximum(1.0 - f.axis**2, 0.0))  # the disk's extent along each axis
    return ends.min(axis=0) - half, ends.max(axis=0) + half


def revolve(scene, res, mirrors=None, spacing=None):
    """The field of ``res`` revolved about its axis onto a 3-D grid in scene coordinates: (grid, phi),
    the grid cut at the mirror planes of ``mirrors`` (as a 3-D run's), at ``spacing`` (default the
    (r, z) grid's)."""
    mirrors = NO_MIRRORS if mirrors is None else mirrors
    g2, f = res.grid, res.frame
    h = g2.spacing if spacing is None else float(spacing)
    lo, hi = mirrors.clip_box(*_revolved_box(res))
    g = gridmod.build_grid(scene, h, g2.interface_width, lo, hi, wall_width=g2.wall_width)
    rel = g.points() - f.origin
    z = rel @ f.axis
    r = np.linalg.norm(rel - z[..., None] * f.axis, axis=-1)
    phi = sample(g2, res.phi, r, z)
    phi[g.active == 0] = -1.0
    return g, phi


class RevolvedView:
    r"""The field of an (r, z) result seen as a field of the scene's 3-D space, without a 3-D grid.

    :math:`\phi(x) = \phi_{rz}(|x - o - z\,a|,\ z)` with :math:`z = (x - o)\cdot a` (o, a: the
    frame's origin and axis), bilinear in (r, z) (:func:`sample`).  It has what the shape measures of
    :mod:`phasefield.analysis.contact` ask of a grid: ``spacing``, ``interface_width`` and
    ``wall_width`` (those of the (r, z) grid), the full box (``origin``, ``shape``: the revolved
    grid's, at that spacing) and :meth:`sample_points`, which
    :func:`phasefield.analysis.measures.sample` calls.  Sampling the (r, z) field directly is one
    interpolation where the revolved 3-D field (:func:`revolve`) needs two, and it costs nothing to
    set up.
    """

    def __init__(self, res):
        g = res.grid
        self.grid, self.frame = g, res.frame
        self.spacing, self.interface_width, self.wall_width = g.spacing, g.interface_width, g.wall_width
        lo, hi = _revolved_box(res)
        self.origin = lo
        self.shape = tuple(int(n) for n in np.ceil((hi - lo) / g.spacing - 1e-9))

    def sample_points(self, phi, points) -> np.ndarray:
        """The (r, z) field ``phi`` at scene points (..., 3) (gas outside the (r, z) box)."""
        # imported on use: scipy's submodules add 0.1-0.3 s each to start-up; only this step needs this one
        from scipy import ndimage

        rel = np.asarray(points, float) - self.frame.origin
        z = rel @ self.frame.axis
        r = np.linalg.norm(rel - z[..., None] * self.frame.axis, axis=-1)
        g = self.grid
        # as :func:`sample` (flat between the axis and the first cell centre), in compiled code
        idx = np.stack([np.maximum(r / g.spacing - 0.5, 0.0).ravel(), ((z - g.z0) / g.spacing - 0.5).ravel()])
        return ndimage.map_coordinates(phi, idx, order=1, mode="constant", cval=-1.0).reshape(r.shape)


# -- relaxation ------------------------------------------------------------------


@dataclass
class AxisymmetricResult:
    """An equilibrium on the (r, z) grid; forces are in scene coordinates."""

    converged: bool
    reason: str
    iterations: int
    laplace_pressure: float
    volume: float
    energy: float
    forces: np.ndarray  # (n_spheres, 3)
    axial_forces: np.ndarray  # (n_spheres,), along frame.axis
    neck_radii: dict  # {(i, j): radius or None} for neighbouring spheres along the axis
    wetted_areas: np.ndarray
    wall_forces: np.ndarray  # (n_walls, 3), in scene coordinates
    wall_wetted_areas: np.ndarray  # (n_walls,)
    energy_monotone: bool
    frame: CoaxialFrame
    grid: AxisymmetricGrid
    phi: np.ndarray
    canonical: object
    model: EnergyModel
    box_enlargements: int = 0
    warnings: list = field(default_factory=list)
    history: list = field(default_factory=list)
    wall_time_s: float = 0.0
    solve_time_s: float = 0.0
    evaluations: int = 0
    pinned: object = None  # WettedAreas of the pinned lines, or None
    area_multipliers: list | None = None  # their multipliers mu_s
    apparent_cos_thetas: list | None = None  # cos theta_s + mu_s / sigma (unclipped)


#: the stability test is skipped on grids of more active cells: its sparse factorisation grows as about
#: n^1.2 (theta 30, V 0.01, gap 0.1: 0.02 s on 3,000 cells, 1.5 s on 70,000 and 6.4 s with 0.8 GB of peak
#: memory for the whole process on 250,000; 2026-12-16, 2 cores)
STABILITY_MAX_CELLS = 500_000


def stability(res, *, constrained, start=None):
    """The lowest eigenvalue of the constrained Hessian at the equilibrium ``res``
    (:func:`phasefield.solvers.stability.lowest_eigenvalue_sparse` on the sparse Hessian of its problem,
    :meth:`AxisymmetricProblem.hessian`; ``constrained``: at fixed volume; ``start``: the lowest mode of
    a nearby state), or None on a grid of more than STABILITY_MAX_CELLS active cells."""
    g = res.grid
    if g.n_active > STABILITY_MAX_CELLS:
        return None
    problem = AxisymmetricProblem(res.canonical, g, res.model, res.frame)
    act = g.active.astype(bool)
    normals = []
    if constrained:
        grad_v = np.zeros(g.shape)
        problem.volume_gradient(res.phi, grad_v)
        normals.append(grad_v[act])
    if res.pinned is not None:
        # a pinned line does not move: the state is tested on the tangent space of its wetted area too
        grads = np.zeros((res.pinned.count, *g.shape))
        wetted_area_values(res.pinned.weights(g, res.canonical), res.phi, out=grads)
        normals += [a[act] for a in grads]
    normal = np.stack(normals, axis=1) if normals else None
    return lowest_eigenvalue_sparse(
        problem.hessian(res.phi, res.laplace_pressure),
        problem.diagonal_scale()[act],
        normal,
        shape=g.shape,
        active=act,
        start=start,
    )


def neighbour_pairs(canonical):
    """Index pairs of spheres that are neighbours along the axis."""
    order = np.argsort([s.center[2] for s in canonical.spheres])
    return [tuple(sorted((int(a), int(b)))) for a, b in zip(order[:-1], order[1:])]


def relax_coaxial(
    scene, *, spacing=None, interface_width=None, initial=None, callback=None, max_step=0.2, stop=None, pinned=None
) -> AxisymmetricResult:
    """Relax a coaxial ``scene`` on the (r, z) grid (module docstring) and measure it.

    ``spacing`` and ``interface_width`` override the scene's grid settings (as
    :func:`phasefield.grid.resolve_resolution` would derive them); ``initial`` is an earlier
    :class:`AxisymmetricResult` of the same spheres to start from (its field is interpolated onto
    the new grid: coarse-to-fine, or a warm start).  Fixed volume or fixed pressure, as the scene says;
    the relaxation is :func:`phasefield.solvers.lbfgs.relax_lbfgs`, whose largest change of phi per
    step is ``max_step``.  ``stop(grid, phi)`` (if given) is asked at every convergence check whether
    to end the relaxation there (reason "stopped": a sweep that only needs to know that a bridge broke).
    ``pinned`` (a :class:`~phasefield.solvers.constraints.WettedAreas`) holds the wetted areas of some
    spheres too (pinned contact lines): the result is then the free equilibrium of the scene at the
    lines' apparent angles (``canonical`` and ``grid.wall`` at those angles), with ``pinned`` and the
    multipliers kept (``pinned``, ``area_multipliers``, ``apparent_cos_thetas``) for its stability test.
    """
    t0 = time.perf_counter()
    frame = coaxial_frame(scene)
    if frame is None:
        raise ConfigError("grid.axisymmetric", "the sphere centres do not lie on one line normal to every wall")
    canonical = frame.canonical(scene)
    h, eps = gridmod.resolve_resolution(scene)
    if spacing is not None or interface_width is not None:
        h = float(spacing) if spacing is not None else float(interface_width) / scene.grid.cells_per_width
        eps = float(interface_width) if interface_width is not None else scene.grid.cells_per_width * h
    kappa_scale = 1.0 / lattice_surface_tension(eps / h)
    model = EnergyModel.for_scene(canonical, eps, kappa_scale=kappa_scale)
    if initial is not None:
        # the earlier box, on this spacing: it holds the earlier liquid, and the box grows below if the
        # relaxed liquid reaches its boundary (the initial lens is not needed, and costs more than a
        # warm-started (r, z) solve to sample)
        g = build_grid(
            canonical,
            h,
            eps,
            initial.grid.shape[0] * initial.grid.spacing,
            initial.grid.z0,
            initial.grid.z0 + initial.grid.shape[1] * initial.grid.spacing,
        )
        if g.shape == initial.grid.shape and g.spacing == initial.grid.spacing and g.z0 == initial.grid.z0:
            phi = np.array(initial.phi)  # the same lattice: nothing to interpolate
        else:
            r, z = g.axes()
            phi = sample(initial.grid, initial.phi, r[:, None], z[None, :])
        phi[g.active == 0] = -1.0
        if scene.volume is not None:
            # a bridge carried with its gap is stretched: give it its volume back by moving its
            # interfaces, which the Newton retraction cannot do once that takes more than a width
            # (steps of 10 widths with accurate)
            work = np.empty(g.shape)
            offset_to_volume(
                lambda f: kernels.axisym_volume_gradient(f, g.psi, g.active, g.spacing, work),
                phi,
                scene.volume,
                g.active,
            )
    else:
        reach = initial_reach(canonical)
        g = build_grid(canonical, h, eps, *initial_box(canonical, h, eps, reach))
        phi = initial_field(canonical, g, reach)
    warnings: list[str] = []

    def callback_for(g):
        if callback is None and stop is None:
            return None
        return lambda it, phi_now, info: (
            bool(callback and callback(it, phi_now, info)) or bool(stop is not None and stop(g, phi_now))
        )

    settled = relax_until_settled(
        canonical,
        g,
        phi,
        lambda grid, regions: AxisymmetricProblem(canonical, grid, model, frame),
        lbfgs.relax_lbfgs,
        scene.solver,
        volume=scene.volume,
        pressure=scene.pressure,
        callback_for=callback_for,
        grow_early=True,
        warnings=warnings,
        relax_options={"max_step": max_step, **({"pinned": pinned} if pinned is not None else {})},
    )
    res, g, phi = settled.result, settled.grid, settled.phi
    apparent = None
    if pinned is not None:
        # the pinned state is the free equilibrium at the lines' apparent angles: measured as that
        apparent = pinned.apparent_cos_thetas(canonical, res.area_multipliers)
        res.energy -= float(np.dot(res.area_multipliers, pinned.targets))  # E_wall at the apparent angles
        canonical = pinned.apparent_scene(canonical, res.area_multipliers)
        gridmod.wet(g, canonical)
        model = EnergyModel.for_scene(canonical, eps, kappa_scale=kappa_scale)
    if res.reason == "non_finite":
        warnings.append(f"the energy became non-finite at iteration {res.iterations}: stopped at the last finite state")
    # "not converged" and "the energy increased" are said once, by the measured result
    # (phasefield.equilibrium), from res.converged and res.energy_monotone
    axial = np.asarray(res.forces) @ frame.axis
    necks = {p: neck_radius(canonical, g, phi, *p) for p in neighbour_pairs(canonical)}
    for k in range(len(getattr(canonical, "walls", ()))):
        for i in wall_neighbours(canonical, k):
            necks[(i, -(k + 1))] = wall_neck_radius(canonical, g, phi, i, k)
    return AxisymmetricResult(
        converged=bool(res.converged),
        reason=res.reason,
        iterations=int(res.iterations),
        laplace_pressure=float(res.laplace_pressure),
        volume=float(res.volume),
        energy=float(res.energy),
        forces=np.asarray(res.forces),
        axial_forces=axial,
        neck_radii=necks,
        wetted_areas=measures.wetted_areas(canonical, g, phi),
        wall_forces=AxisymmetricProblem(canonical, g, model, frame).wall_forces(phi, res.laplace_pressure),
        wall_wetted_areas=measures.wall_wetted_areas(canonical, g, phi),
        energy_monotone=bool(res.energy_monotone),
        frame=frame,
        grid=g,
        phi=phi,
        canonical=canonical,
        model=model,
        box_enlargements=settled.box_enlargements,
        warnings=warnings,
        history=res.history,
        wall_time_s=time.perf_counter() - t0,
        solve_time_s=settled.solve_time_s,
        evaluations=settled.evaluations,
        pinned=pinned,
        area_multipliers=None if pinned is None else list(res.area_multipliers),
        apparent_cos_thetas=None if apparent is None else [float(c) for c in apparent],
    )

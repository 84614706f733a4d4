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
from .grid import Grid
from .model import EnergyModel
from .symmetry import NO_MIRRORS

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
        self._work = np.zeros(grid.shape)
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
        omega = e_b + e_g + e_w - dp * vol
        return omega, {"bulk": e_b, "gradient": e_g, "wall": e_w, "volume": vol}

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
        weight is w(0) - dp_c (w(0) - w(1)) with dp_c the pressure of the cell's body.
        """
        g, m = self.grid, self.model
        if np.ndim(dp) == 0:
            kernels.psi_derivative_weight(
                phi, g.psi, g.active, g.spacing, m.kappa, m.interface_width, float(dp), self._work
            )
        else:
            if self.regions is None:
                raise ValueError("one pressure per body needs the bodies' regions")
            w1 = np.empty(g.shape)
            kernels.psi_derivative_weight(phi, g.psi, g.active, g.spacing, m.kappa, m.interface_width, 0.0, self._work)
            kernels.psi_derivative_weight(phi, g.psi, g.active, g.spacing, m.kappa, m.interface_width, 1.0, w1)
            self._work -= np.asarray(dp, float)[self.regions] * (self._work - w1)
        out = []
        for s in self.scene.spheres:
            out.append(
                kernels.sphere_force(
                    phi,
                    g.psi,
                    g.active,
                    self._work,
                    g.origin,
                    g.spacing,
                    np.asarray(s.center, float),
                    float(s.radius),
                    s.cos_theta,
                    m.surface_tension,
                    m.interface_width,
                    g.wall_width,
                )
            )
        return self.mirrors.symmetrize_forces(np.array(out).reshape(-1, 3))

    def diagonal_scale(self) -> np.ndarray:
        r"""A diagonal of the Hessian of Omega_h at the bulk (phi = +-1):

        D_c = h^3 kappa psi_c W''(1)/eps + h kappa eps sum_{faces} psi_f, used to precondition.
        """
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
        return np.maximum(d, floor)

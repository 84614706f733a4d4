r"""The bulk Hessian of the discrete energy as a preconditioner of L-BFGS (3-D grids).

At :math:`\phi = \pm 1` the Hessian of :math:`\Omega_h` is the screened, :math:`\psi`-weighted Laplacian

.. math:: P = \operatorname{diag}\!\big(h^3\kappa\psi_c W''(1)/\varepsilon\big)
          + h\kappa\varepsilon \sum_{f=(c,c')} \psi_f\,(e_c - e_{c'})(e_c - e_{c'})^T ,

whose diagonal is the metric :math:`D` of the solver
(:meth:`~phasefield.discrete.DiscreteProblem.diagonal_scale`).  In the solver's variables
:math:`u = D^{1/2}\phi` it reads :math:`\tilde P = D^{-1/2} P D^{-1/2} = I - B`, with the off-diagonal
couplings :math:`B_{cc'} = h\kappa\varepsilon\psi_f/\sqrt{D_c D_{c'}}`.  Faces to held cells (a narrow
band's edge) stay in the diagonal, a Dirichlet condition; faces to inactive cells, at the box boundary and at
mirror planes are absent from the energy and from D alike (the natural, no-flux condition).

L-BFGS takes :math:`\tilde P^{-1}` as its initial inverse Hessian.  It equalises the bulk's modes, whose
spread (the condition number of :math:`\tilde P`, :math:`(1+\rho)/(1-\rho)` = 14.5 at
:math:`\varepsilon = 1.5h`) the diagonal metric leaves to the iteration; what is left is the interface's
own, softer spectrum.  It is applied by :data:`DEGREE` steps of the Chebyshev iteration
(:func:`phasefield.kernels.chebyshev.chebyshev_inverse`), a fixed polynomial, hence a fixed symmetric
positive definite operator, whose cost is DEGREE - 1 stencil products per application (the degree
is chosen by measurement: docs/performance.md).
"""

from __future__ import annotations

import numpy as np

from ..discrete import DiscreteProblem
from ..kernels import chebyshev


def neighbour_table(problem):
    """The couplings B on ``problem``'s unknowns (a :class:`~phasefield.discrete.DiscreteProblem`: the whole
    grid; a :class:`~phasefield.discrete.NarrowBand`: its cells) as a neighbour table (neighbours,
    couplings), each of shape (6, n), slot 2a + k the face along axis a towards lower (k = 0) or higher
    (k = 1) index: a face to no unknown (the box boundary, an inactive or a held cell) lists the cell
    itself with coupling 0."""
    inner = getattr(problem, "inner", problem)
    g, m = inner.grid, inner.model
    act = g.active.astype(bool)
    index = getattr(problem, "index", None)
    if index is None:
        index = np.arange(act.size)
    n = len(index)
    # the position of every active grid cell among the unknowns (-1: none), in a box padded by one cell so
    # that every neighbour of a cell is an element
    pos = np.full(tuple(np.array(g.shape) + 2), -1, dtype=np.int32)
    flat_pos = np.full(act.size, -1, dtype=np.int32)
    flat_pos[index] = np.arange(n, dtype=np.int32)
    pos[1:-1, 1:-1, 1:-1] = np.where(act, flat_pos.reshape(g.shape), -1)
    psi = np.zeros(pos.shape)
    psi[1:-1, 1:-1, 1:-1] = g.psi
    pos, psi = pos.ravel(), psi.ravel()
    cell = np.ravel_multi_index(tuple(c + 1 for c in np.unravel_index(index, g.shape)), tuple(np.array(g.shape) + 2))
    strides = ((g.shape[1] + 2) * (g.shape[2] + 2), g.shape[2] + 2, 1)
    d = np.asarray(problem.diagonal_scale(), float).ravel()
    own = np.arange(n, dtype=np.int32)
    coupled = pos[cell] >= 0  # the unknown is an active cell (an inactive one is a row of the identity)
    coeff = g.spacing * m.kappa * m.interface_width
    neighbours = np.empty((6, n), dtype=np.int32)
    # single precision: a preconditioner needs no more, the table is the kernel's memory traffic, and a
    # value rounded the same way on both sides of a face keeps the operator symmetric
    couplings = np.empty((6, n), dtype=np.float32)
    for a in range(3):
        for k, sign in enumerate((-1, 1)):
            other = cell + sign * strides[a]
            j = pos[other]
            ok = coupled & (j >= 0)
            j = np.where(ok, j, own)
            neighbours[2 * a + k] = j
            couplings[2 * a + k] = np.where(ok, coeff * 0.5 * (psi[cell] + psi[other]) / np.sqrt(d * d[j]), 0.0)
    return neighbours, couplings


def bulk_coupling_bound(problem) -> float:
    r"""The Gershgorin bound :math:`\rho = \sum_j B_{cj}` of a fluid cell with six fluid neighbours,
    :math:`\rho = 6c/(a + 6c)` with :math:`a = h^3\kappa W''(1)/\varepsilon` and :math:`c = h\kappa\varepsilon`:
    the interval :math:`[1-\rho, 1+\rho]` holds the spectrum of :math:`\tilde P` on the bulk fluid
    (0.871 at :math:`\varepsilon = 1.5h`)."""
    inner = getattr(problem, "inner", problem)
    h, m = inner.grid.spacing, inner.model
    a = 2.0 * h**3 * m.kappa / m.interface_width
    c = h * m.kappa * m.interface_width
    return 6.0 * c / (a + 6.0 * c)


class BulkHessian:
    r"""The preconditioner :math:`\tilde P^{-1}` approximated by ``degree`` Chebyshev steps
    (:func:`phasefield.kernels.chebyshev.chebyshev_inverse`) on :func:`bulk_coupling_bound`'s interval."""

    def __init__(self, problem, degree):
        self.neighbours, self.couplings = neighbour_table(problem)
        self.rho = bulk_coupling_bound(problem)
        self.degree = int(degree)
        n = self.neighbours.shape[1]
        self._work = (np.empty(n), np.empty(n), np.empty(n))

    def apply(self, q):
        """q <- p(P) q in place."""
        chebyshev.chebyshev_inverse(q.ravel(), self.neighbours, self.couplings, self.rho, self.degree, *self._work)
        return q


#: Chebyshev steps of the bulk-Hessian preconditioner (degree - 1 products with B per application)
DEGREE = 3


def bulk_hessian_for(problem, settings):
    """The :class:`BulkHessian` of ``problem`` when ``settings.preconditioner`` asks for it and the problem
    is on the 3-D grid (a :class:`~phasefield.discrete.DiscreteProblem` or its
    :class:`~phasefield.discrete.NarrowBand`), else None (the solver's diagonal metric alone)."""
    if getattr(settings, "preconditioner", "bulk_hessian") != "bulk_hessian":
        return None
    if not isinstance(getattr(problem, "inner", problem), DiscreteProblem):
        return None
    return BulkHessian(problem, DEGREE)

r"""The bulk-Hessian preconditioner of the 3-D L-BFGS iteration, applied by Chebyshev steps.

The operator is :math:`\tilde P = I - B` on a flat list of n unknowns, B given by a neighbour table of
shape (6, n): ``neighbours[k, i]`` the k-th neighbour j of unknown i and ``couplings[k, i]`` the coupling
:math:`B_{ij}` (symmetric: j lists i with the same value); a missing neighbour is i itself with coupling
0, so that the inner sum has no branch (:class:`phasefield.solvers.preconditioner.BulkHessian`).
"""

from __future__ import annotations

import numba as nb

from ._options import _STENCIL_OPTS


@nb.njit(inline="always")
def _coupled(d, neighbours, couplings, i):
    """sum_k B_(i, j_k) d_(j_k)."""
    return (
        couplings[0, i] * d[neighbours[0, i]]
        + couplings[1, i] * d[neighbours[1, i]]
        + couplings[2, i] * d[neighbours[2, i]]
        + couplings[3, i] * d[neighbours[3, i]]
        + couplings[4, i] * d[neighbours[4, i]]
        + couplings[5, i] * d[neighbours[5, i]]
    )


@nb.njit(**_STENCIL_OPTS)
def chebyshev_inverse(q, neighbours, couplings, rho, degree, r, d, d_next):
    r"""q <- p(P) q in place, ``degree`` steps of the Chebyshev iteration for P x = q from x = 0 on the
    interval :math:`[1-\rho, 1+\rho]` (Saad, Iterative Methods, Alg. 12.1): p is the polynomial of
    degree ``degree`` - 1 whose residual :math:`1 - \lambda p(\lambda) = T_k((1-\lambda)/\rho)/T_k(1/\rho)`
    (k = ``degree``) is smallest on the interval.  Since the interval is centred on 1, :math:`\lambda p(\lambda) > 0` for
    every :math:`\lambda \in (0, 2)`, where the spectrum of a diagonally dominant P scaled by its
    diagonal lies: the operator is symmetric positive definite whatever :math:`\rho`.
    ``r``, ``d``, ``d_next``: work arrays of size n."""
    n = q.size
    sigma = 1.0 / rho  # theta / delta with theta = 1, delta = rho
    rho0 = 1.0 / sigma
    for i in nb.prange(n):
        r[i] = q[i]
        d[i] = q[i]
    # q now accumulates x (x_1 = d_0 = r_0 / theta = q)
    for _ in range(1, degree):
        rho1 = 1.0 / (2.0 * sigma - rho0)
        c_d = rho1 * rho0
        c_r = 2.0 * rho1 / rho
        for i in nb.prange(n):
            ri = r[i] - (d[i] - _coupled(d, neighbours, couplings, i))
            r[i] = ri
            dn = c_d * d[i] + c_r * ri
            d_next[i] = dn
            q[i] += dn
        d, d_next = d_next, d
        rho0 = rho1

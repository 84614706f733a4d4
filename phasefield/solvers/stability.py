r"""The second-order test of an equilibrium: a minimum, or a saddle the relaxation may still sit on.

A relaxed field :math:`\phi^*` with Laplace pressure :math:`\Delta p` is stationary for the
Lagrangian :math:`L = E_h - \Delta p\,V_h`.  At fixed volume it is a (local) minimum when the Hessian of
:math:`L` is positive on the tangent space of the constraint, :math:`\delta\phi\cdot\nabla V_h = 0`; at
fixed pressure (no constraint) when it is positive everywhere.  A pulled bridge past the onset of the
antisymmetric mode (:func:`phasefield.exact.unequal.antisymmetric_onset`) or at its fold loses that:
one eigenvalue crosses zero.  A relaxation started near the symmetric state can converge to the saddle
to within its tolerances before it drifts off (the drift grows only as fast as the negative
eigenvalue), so the sign of the lowest eigenvalue is the sharp test, the one Surface Evolver's
``eigenprobe`` applies to its Hessian.

:func:`lowest_eigenvalue` finds that eigenvalue by Lanczos iteration (full reorthogonalisation) on
the operator, in the solver's metric (:math:`u = D^{1/2}\phi`, D the diagonal of
:meth:`~phasefield.discrete.DiscreteProblem.diagonal_scale`), restricted to the active cells,

.. math:: A w = P\,D^{-1/2}\,\frac{g(\phi^* + \delta D^{-1/2} P w) - g(\phi^* - \delta D^{-1/2} P w)}{2\delta},
          \qquad P = I - \hat n\hat n^T,\quad \hat n \propto D^{-1/2}\nabla V_h ,

with g the exact discrete gradient of :math:`L` (``problem.energy_gradient`` at pressure
:math:`\Delta p`): a central difference, exact to :math:`O(\delta^2)` for the polynomial energy
(except at the kink of the clipped wall term, :data:`FD_STEP`).  By
Sylvester's law of inertia the signs of the eigenvalues of A on the tangent space are those of the
constrained Hessian in any metric; in this one the bulk modes sit near 1 and the spectrum is O(1).
The smallest Ritz value bounds the lowest eigenvalue from above, so a negative one proves a saddle.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: the largest change of phi in a central difference (times the rms of phi over the active cells).
#: The wall term, h(clip(phi)), is C^1 but not C^2 at phi = +-1, where the bulk near a wall sits: a
#: difference that straddles the kink averages the two one-sided curvatures.  The lowest eigenvalue of
#: a 5-cell bridge moved by 7e-4 (relative) between steps of 1e-5 and 1e-7, and by 1e-4 below 1e-7
#: (tests/test_axisymmetric.py); round-off is still 1e-9 of the Hessian at 1e-8.
FD_STEP = 1e-7


@dataclass
class Stability:
    """The lowest eigenvalue of the constrained Hessian (solver metric) and how it was found."""

    lowest: float  # the smallest Ritz value (an upper bound of the lowest eigenvalue)
    residual: float  # |A y - lowest y| of its Ritz vector y (unit norm)
    converged: bool  # lowest < 0 (a proven saddle), its residual below the tolerance, or its sign settled
    steps: int  # Lanczos steps (two gradient evaluations each; sparse: one solve each)
    largest: float  # the scale of the spectrum: the largest Ritz value (sparse: the largest diagonal entry)
    mode: np.ndarray | None = None  # the Ritz vector of ``lowest`` over the grid (u-space; 0 off the active cells)

    @property
    def stable(self) -> bool:
        """A minimum: the lowest eigenvalue is positive (a saddle otherwise)."""
        return self.lowest > 0.0


#: the Ritz values are computed every this many Lanczos steps
RITZ_EVERY = 4
#: a positive lowest Ritz value whose residual is below this fraction of it is taken as settled
SIGN_MARGIN = 0.25


def _fitted(start, shape, active):
    """A grid-shaped start vector over the ``active`` cells of a grid of ``shape``, or None (no start, of
    another dimension, or zero there).  A start of another shape (the previous state of a pull-off, whose
    box grows at its far end) is cut or padded with zeros to this one: only its overlap with the lowest
    mode matters."""
    if start is None or np.ndim(start) != len(shape):
        return None
    start = np.asarray(start, float)
    fitted = np.zeros(shape)
    common = tuple(slice(0, min(a, b)) for a, b in zip(shape, start.shape))
    fitted[common] = start[common]
    out = fitted[np.asarray(active, bool)]
    return out if np.any(out) else None


def lowest_eigenvalue(
    problem, phi, laplace_pressure, *, constrained=True, max_steps=300, tol=1e-5, start=None, seed=0
) -> Stability:
    """Lanczos estimate of the lowest eigenvalue of the constrained Hessian at ``phi`` (module docstring).

    ``problem`` is the relaxation's problem (:class:`~phasefield.discrete.DiscreteProblem` or
    :class:`~phasefield.axisymmetric.AxisymmetricProblem`), ``laplace_pressure`` the multiplier of the
    equilibrium; ``constrained`` (fixed volume) restricts the operator to the tangent space of the
    volume constraint.  ``start`` (a grid-shaped vector, e.g. the ``mode`` of a nearby state) starts
    the iteration, which then needs fewer steps; a seeded random vector otherwise.  Stops when the
    lowest Ritz value is negative (a saddle, proven), when its residual is below ``tol`` times the
    largest Ritz value or below SIGN_MARGIN times itself (the sign is settled, though the value is
    known only to that margin), or after ``max_steps``.
    """
    # imported on use: scipy.linalg adds to start-up; only the stability test needs it
    from scipy.linalg import eigh_tridiagonal

    act = problem.grid.active.astype(bool)
    phi = np.asarray(phi, float)
    shape = phi.shape
    # the iteration runs on the active cells only (the others carry no unknowns, and would add zero modes)
    dm = (1.0 / np.sqrt(problem.diagonal_scale()))[act]
    dp = float(laplace_pressure)
    n_hat = None
    if constrained:
        grad_v = np.zeros(shape)
        problem.volume_gradient(phi, grad_v)
        n_hat = dm * grad_v[act]
        n_hat /= np.linalg.norm(n_hat)
    scale = FD_STEP * max(float(np.sqrt(np.mean(phi[act] ** 2))), 1e-300)
    grad_p, grad_m, trial = np.zeros(shape), np.zeros(shape), phi.copy()
    base = phi[act]

    def project(w):
        if n_hat is not None:
            w -= (w @ n_hat) * n_hat
        return w

    def apply(w):
        dphi = dm * w
        step = scale / max(float(np.max(np.abs(dphi))), 1e-300)
        trial[act] = base + step * dphi
        problem.energy_gradient(trial, dp, grad_p)
        trial[act] = base - step * dphi
        problem.energy_gradient(trial, dp, grad_m)
        return project(dm * (grad_p[act] - grad_m[act]) / (2.0 * step))

    n = int(act.sum())
    start = _fitted(start, shape, act)
    if start is not None:
        v = project(np.array(start))
    else:
        v = project(np.random.default_rng(seed).standard_normal(n))
    v /= np.linalg.norm(v)
    steps_max = min(max_steps, n)
    basis = np.empty((steps_max + 1, n))
    basis[0] = v
    alphas, betas = np.zeros(steps_max), np.zeros(steps_max)
    lowest = largest = residual = np.nan
    ritz = None
    done = False
    k = 0
    for k in range(1, steps_max + 1):
        w = apply(basis[k - 1])
        alphas[k - 1] = w @ basis[k - 1]
        # full reorthogonalisation, repeated when it removed most of w ("twice is enough")
        before = float(np.linalg.norm(w))
        w -= basis[:k].T @ (basis[:k] @ w)
        beta = float(np.linalg.norm(w))
        if beta < 0.7 * before:
            w -= basis[:k].T @ (basis[:k] @ w)
            beta = float(np.linalg.norm(w))
        if k % RITZ_EVERY == 0 or k == steps_max or beta == 0.0:
            theta, s = eigh_tridiagonal(alphas[:k], betas[: k - 1], select="i", select_range=(0, 0))
            lowest, residual, ritz = float(theta[0]), abs(beta * float(s[-1, 0])), s[:, 0]
            largest = float(
                eigh_tridiagonal(
                    alphas[:k], betas[: k - 1], eigvals_only=True, select="i", select_range=(k - 1, k - 1)
                )[0]
            )
            # stop at a proven saddle, at a converged Ritz value, or once the sign is settled: an eigenvalue
            # lies within the residual of the Ritz value, so one residual below a quarter of it is positive
            if (
                lowest < 0.0
                or residual <= tol * abs(largest)
                or residual <= SIGN_MARGIN * lowest
                or beta <= 1e-14 * abs(largest)
            ):
                done = True
                break
        betas[k - 1] = beta
        basis[k] = w / beta
    mode = None
    if ritz is not None:
        mode = np.zeros(shape)
        mode[act] = ritz @ basis[: len(ritz)]
    return Stability(lowest=lowest, residual=residual, converged=done, steps=k, largest=largest, mode=mode)


#: eigenvalues nearest zero that the shift-invert iteration finds (the lowest is one of them, or the parity
#: of the negative ones says it lies further down)
SHIFT_INVERT_K = 3
#: the shift of the factorisation, relative to the largest diagonal entry of the operator: small enough to
#: leave the eigenvalues near zero in place, and keeps an exactly singular Hessian factorisable
SHIFT = 1e-12


_BLAS = []


def _one_blas_thread():
    """A context in which BLAS runs on one thread (threadpoolctl, its controller made once scipy's BLAS is
    loaded).  The supernodes of a 2-D factorisation and the Lanczos vectors are too small for BLAS threads:
    on 2 cores a 14-cell pull-off with its tests took 0.53 s of wall and 0.75-0.90 s of CPU with two of
    them, 0.41-0.50 s of both with one, and a test on 70,000 cells 1.24 s against 1.05 s."""
    if not _BLAS:
        # imported on use: threadpoolctl is needed only around the sparse eigen-solve
        from threadpoolctl import ThreadpoolController

        _BLAS.append(ThreadpoolController())
    return _BLAS[0].limit(limits=1, user_api="blas")


def permutation_sign(perm) -> int:
    """(-1)^(n - number of cycles) of a permutation array: each cycle's label, its smallest index, by
    pointer doubling (log2 n vectorised steps)."""
    perm = np.asarray(perm, np.int64)
    label = np.arange(len(perm))
    jump = perm.copy()
    for _ in range(max(int(np.ceil(np.log2(max(len(perm), 2)))), 1) + 1):
        label = np.minimum(label, label[jump])
        jump = jump[jump]
    cycles = int(np.count_nonzero(label == np.arange(len(perm))))
    return -1 if (len(perm) - cycles) % 2 else 1


def lowest_eigenvalue_sparse(
    hessian, scale, normal=None, *, k=SHIFT_INVERT_K, tol=1e-8, shape=None, active=None, start=None
) -> Stability:
    r"""The lowest eigenvalue of the constrained Hessian from its sparse matrix, by shift-invert Lanczos
    (ARPACK) about zero: the same operator as :func:`lowest_eigenvalue`, :math:`A = P M P` with
    :math:`M = D^{-1/2} H D^{-1/2}` on the tangent space :math:`\hat n^T w = 0`,
    :math:`\hat n \propto D^{-1/2}\nabla V_h` (``normal``; None: no constraint), but one factorisation
    :math:`M = LU` (SuperLU) and the inverse on the tangent space,

    .. math:: A^{-1} x = a - \frac{\hat n^T a}{\hat n^T b}\, b,\qquad a = M^{-1} P x,\quad b = M^{-1}\hat n,

    whose eigenvalues of largest magnitude, :math:`1/\lambda`, are those of A nearest zero: converged in
    a few tens of solves where the soft modes of a fine grid stall a Lanczos iteration on A itself.
    The lowest of the ``k`` found is the answer unless the parity of the number of negative eigenvalues
    says one lies further down: by Sylvester's law of inertia and the Schur complement of the bordered
    matrix :math:`[[M, \hat n], [\hat n^T, 0]]`,

    .. math:: (-1)^{\#\{\lambda < 0\}} = \operatorname{sign}\det M \cdot \operatorname{sign}(\hat n^T M^{-1}\hat n)

    (:math:`\operatorname{sign}\det M` alone without the constraint), read off the LU factors.  Several
    constraints (a volume and pinned wetted areas: ``normal`` of shape (n, k)) take an orthonormal basis N
    of their normals in place of :math:`\hat n`, :math:`(N^T b)^{-1}` in place of :math:`1/\hat n^T b`,
    and :math:`\operatorname{sign}\det(N^T M^{-1} N)` in the parity (Haynsworth's inertia additivity).  There the
    iteration is repeated about a shift ten times further down until it finds one.  ``hessian`` is the
    CSC matrix over the active cells, ``scale`` D over them; ``shape`` and ``active`` (the grid's) give
    ``mode`` its grid shape, and a grid-shaped ``start`` (a nearby state's mode, cut or padded to this
    grid) starts the iteration.  ``steps`` counts the solves."""
    # imported on use: scipy.sparse.linalg is loaded only for the sparse stability test
    import importlib

    importlib.import_module("scipy.sparse.linalg")  # loads scipy's BLAS before the controller looks for it

    with _one_blas_thread():
        return _lowest_eigenvalue_sparse(hessian, scale, normal, k, tol, shape, active, start)


def _lowest_eigenvalue_sparse(hessian, scale, normal, k, tol, shape, active, start) -> Stability:
    # imported on use: scipy.sparse adds to start-up; only this step needs it
    import scipy.sparse as sparse
    from scipy.sparse.linalg import LinearOperator, eigsh, splu

    dm = 1.0 / np.sqrt(np.asarray(scale, float))
    m_op = sparse.diags(dm) @ hessian @ sparse.diags(dm)
    n = m_op.shape[0]
    n_hat = None
    if normal is not None:
        # one normal, or several as the columns of an (n, k) array: an orthonormal basis of their span
        n_hat, _ = np.linalg.qr(dm[:, None] * np.asarray(normal, float).reshape(n, -1))
    top = float(np.max(np.abs(m_op.diagonal())))
    shift = -SHIFT * top
    v0 = _fitted(start, shape, active) if shape is not None and active is not None else None
    if v0 is None:
        v0 = np.random.default_rng(0).standard_normal(n)
    if n_hat is not None:
        v0 = v0 - n_hat @ (n_hat.T @ v0)
    solves = [0]
    consistent = False
    for _ in range(12):
        lu = splu((m_op - shift * sparse.identity(n, format="csc")).tocsc(), permc_spec="MMD_AT_PLUS_A")
        parity = permutation_sign(lu.perm_r) * permutation_sign(lu.perm_c) * int(np.prod(np.sign(lu.U.diagonal())))
        b = s_nb = None
        if n_hat is not None:
            b = lu.solve(n_hat)
            s_nb = n_hat.T @ b  # the Schur complement N^T M^-1 N (k x k)
            parity *= int(np.sign(np.linalg.det(s_nb)))

        def inverse(x, lu=lu, b=b, s_nb=s_nb):
            x = np.asarray(x, float).ravel()
            solves[0] += 1
            if n_hat is None:
                return lu.solve(x)
            a = lu.solve(x - n_hat @ (n_hat.T @ x))
            return a - b @ np.linalg.solve(s_nb, n_hat.T @ a)

        op = LinearOperator((n, n), matvec=inverse, dtype=float)
        kk = min(k, n - 2)
        nu, vecs = eigsh(op, k=kk, which="LM", tol=tol, v0=v0, ncv=min(n - 1, max(2 * kk + 4, 8)))
        keep = np.abs(nu) > 0
        lam = shift + 1.0 / nu[keep]
        vecs = vecs[:, keep]
        # the parity of the eigenvalues below the shift: those found account for it, or one lies further
        # down than every eigenvalue found (they are the k nearest the shift): shift down past them
        consistent = (-1) ** int(np.sum(lam < shift)) == parity
        if consistent:
            break
        shift -= 10.0 * float(np.max(np.abs(lam - shift)))
    j = int(np.argmin(lam))
    y = vecs[:, j]
    residual = float(np.linalg.norm(_tangent_apply(m_op, n_hat, y) - lam[j] * y))
    mode = None
    if shape is not None and active is not None:
        mode = np.zeros(shape)
        mode[np.asarray(active, bool)] = y
    # converged: the eigenvalues found account for the parity of those below the last shift
    return Stability(
        lowest=float(lam[j]), residual=residual, converged=consistent, steps=solves[0], largest=top, mode=mode
    )


def _tangent_apply(m_op, n_hat, y):
    """P M P y (``n_hat``: an orthonormal basis of the normals, as columns)."""
    if n_hat is None:
        return m_op @ y
    y = y - n_hat @ (n_hat.T @ y)
    w = m_op @ y
    return w - n_hat @ (n_hat.T @ w)

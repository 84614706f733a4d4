"""The L-BFGS iteration on the (r, z) grid, fused into one compiled loop.

On 10^3-10^4 cells a vector kernel's call costs more than its work (a few microseconds each, ~20 calls
per iteration); this loop runs whole blocks of iterations between two convergence checks.  It is the
iteration of phasefield.solvers.lbfgs.relax_lbfgs (single volume constraint or fixed pressure),
operation for operation; that Python loop is its reference (tests/test_axisymmetric.py).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from ._options import _OPTS_2D
from .axisymmetric import axisym_energy_gradient, axisym_volume_gradient

#: its sums may be reassociated (strictly ordered they run at one element per add latency: a dot product
#: of 2484 elements took 1.5 us against 0.22 us, the whole loop 1.5 times as long), so it agrees with the
#: Python loop to round-off, not bit for bit
_FUSED_FASTMATH = {"reassoc", "contract", "nsz"}
_FUSED_OPTS = dict(_OPTS_2D, fastmath=_FUSED_FASTMATH)
_ARMIJO = 1e-4
_ROUNDOFF = 1e-13


@nb.njit(inline="always", fastmath=_FUSED_FASTMATH)
def _sdot(a, b):
    s = 0.0
    for i in range(a.size):
        s += a[i] * b[i]
    return s


@nb.njit(inline="always", fastmath=_FUSED_FASTMATH)
def _saxpy(y, alpha, x):
    for i in range(y.size):
        y[i] += alpha * x[i]


@nb.njit(inline="always", fastmath=_FUSED_FASTMATH)
def _saxpy_dot(y, alpha, x, z):
    s = 0.0
    for i in range(y.size):
        v = y[i] + alpha * x[i]
        y[i] = v
        s += v * z[i]
    return s


@nb.njit(inline="always", fastmath=_FUSED_FASTMATH)
def _sweighted_dots(g, n, w):
    a = 0.0
    b = 0.0
    for i in range(g.size):
        nw = n[i] * w[i]
        a += g[i] * nw
        b += n[i] * nw
    return a, b


@nb.njit(**_FUSED_OPTS)
def _axisym_retract(phi, psi, active, h, n, dm2, v0, max_newton):
    """Newton steps along D^{-1} n until V_h(phi) = v0 (relative 1e-13) (``_Objective.retract``).
    Returns whether it got there, in which case ``n`` holds the volume gradient at the final ``phi``."""
    pf, nf = phi.reshape(-1), n.reshape(-1)
    wf = dm2.reshape(-1)
    for _ in range(max_newton):
        vol = axisym_volume_gradient(phi, psi, active, h, n)
        r = v0 - vol
        if abs(r) <= 1e-13 * abs(v0):
            return True
        nn = _sweighted_dots(nf, nf, wf)[1]
        if not (nn > 0 and np.isfinite(nn)):
            return False
        a = r / nn
        for i in range(pf.size):
            pf[i] += a * nf[i] * wf[i]
    return False


@nb.njit(**_FUSED_OPTS)
def _axisym_evaluate(phi, gp, nu, psi, wall, active, h, kappa, eps, dp, fixed, have_n, dm, dm2, g, n, state):
    """Objective, multiplier and parts into ``state`` = [f, lam, E_bulk, E_gradient, E_wall, V]; the
    projected u-gradient into ``gp`` and the u-normal into ``nu`` (``_Objective.evaluate``).
    ``have_n``: ``n`` already holds the volume gradient at ``phi`` (the retraction's last)."""
    e_b, e_g, e_w, vol = axisym_energy_gradient(phi, psi, wall, active, h, kappa, eps, dp, g)
    gf, nf, gpf, nuf = g.reshape(-1), n.reshape(-1), gp.reshape(-1), nu.reshape(-1)
    dmf, dm2f = dm.reshape(-1), dm2.reshape(-1)
    lam = dp
    if fixed:
        if not have_n:
            axisym_volume_gradient(phi, psi, active, h, n)
        gn, nn = _sweighted_dots(gf, nf, dm2f)
        lam = gn / max(nn, 1e-300)
        for i in range(gpf.size):
            gpf[i] = (gf[i] - lam * nf[i]) * dmf[i]
            nuf[i] = nf[i] * dmf[i]
    else:
        for i in range(gpf.size):
            gpf[i] = gf[i] * dmf[i]
    state[0] = e_b + e_g + e_w - dp * vol
    state[1] = lam
    state[2] = e_b
    state[3] = e_g
    state[4] = e_w
    state[5] = vol


@nb.njit(inline="always", fastmath=_FUSED_FASTMATH)
def _two_loop_ring(q, S, Y, rho, count, head, alpha):
    """q <- H q by the two-loop recursion over the ``count`` pairs stored oldest first from ``head`` in
    the ring buffers S, Y (``lbfgs._two_loop``)."""
    m = count
    if m == 0:
        return
    ring = S.shape[0]
    last = (head + m - 1) % ring
    a = rho[last] * _sdot(S[last], q)
    for i in range(m - 1, -1, -1):
        alpha[i] = a
        si = (head + i) % ring
        if i > 0:
            sp = (head + i - 1) % ring
            a = rho[sp] * _saxpy_dot(q, -alpha[i], Y[si], S[sp])
        else:
            _saxpy(q, -alpha[i], Y[si])
    gamma = _sdot(S[last], Y[last]) / _sdot(Y[last], Y[last])
    for i in range(q.size):
        q[i] *= gamma
    b = rho[head] * _sdot(Y[head], q)
    for i in range(m):
        si = (head + i) % ring
        if i + 1 < m:
            sn = (head + i + 1) % ring
            b = rho[sn] * _saxpy_dot(q, alpha[i] - b, S[si], Y[sn])
        else:
            _saxpy(q, alpha[i] - b, S[si])


@nb.njit(**_FUSED_OPTS)
def axisym_lbfgs_iterations(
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
    psi,
    wall,
    active,
    h,
    kappa,
    eps,
    dp,
    v0,
    fixed,
    dm,
    dm2,
    sqrt_d,
    g,
    n,
    d,
    step,
    memory,
    max_step,
):
    r"""Up to ``n_iter`` accepted L-BFGS iterations on the (r, z) grid (see the comment above).

    ``phis``, ``gps``, ``nus`` are pairs of buffers (field, projected u-gradient, u-normal); ``cur``
    says which holds the current state, the other takes the trial.  ``S``, ``Y`` (``memory + 1`` rows
    of flat cells) and ``rho`` are the ring of curvature pairs, ``ring_state`` = [count, head, fresh,
    monotone, evaluations] and ``state`` = [f, lam, E_bulk, E_gradient, E_wall, V] are updated in
    place; ``objectives[k]`` is the objective after the k-th accepted step.

    Returns (status, accepted steps, cur): status 0 when ``n_iter`` steps were taken, 1 when the
    energy became non-finite from a fresh start, 2 when the line search found no descent and the
    caller must check convergence (a flat energy, or a failure from a fresh start).
    """
    size = psi.size
    ring = S.shape[0]
    alpha = np.zeros(ring)
    trial_state = np.zeros(6)
    df, stepf = d.reshape(-1), step.reshape(-1)
    dmf, sqf = dm.reshape(-1), sqrt_d.reshape(-1)
    done = 0
    while done < n_iter:
        phi, gp, nu = phis[cur], gps[cur], nus[cur]
        trial, gp_t, nu_t = phis[1 - cur], gps[1 - cur], nus[1 - cur]
        phif, gpf, nuf, trialf = phi.reshape(-1), gp.reshape(-1), nu.reshape(-1), trial.reshape(-1)
        count, head = ring_state[0], ring_state[1]
        for i in range(size):
            df[i] = gpf[i]
        _two_loop_ring(df, S, Y, rho, count, head, alpha)
        for i in range(size):
            df[i] = -df[i]
        if fixed:
            _saxpy(df, -_sdot(df, nuf) / max(_sdot(nuf, nuf), 1e-300), nuf)
        slope = _sdot(gpf, df)
        if slope >= 0:
            ring_state[0] = 0
            count = 0
            for i in range(size):
                df[i] = -gpf[i]
            slope = _sdot(gpf, df)
        biggest = 0.0
        for i in range(size):
            stepf[i] = df[i] * dmf[i]
            biggest = max(biggest, abs(stepf[i]))
        t = 1.0
        if count == 0 or biggest > max_step:
            t = min(1.0, max_step / max(biggest, 1e-300))
        f = state[0]
        accepted = False
        flat = False
        f_t = f
        for _ in range(30):
            for i in range(size):
                trialf[i] = phif[i] + t * stepf[i]
            have_n = fixed and _axisym_retract(trial, psi, active, h, n, dm2, v0, 8)
            _axisym_evaluate(
                trial, gp_t, nu_t, psi, wall, active, h, kappa, eps, dp, fixed, have_n, dm, dm2, g, n, trial_state
            )
            ring_state[4] += 1
            f_t = trial_state[0]
            if np.isfinite(f_t) and f_t <= f + _ARMIJO * t * slope:
                accepted = True
                break
            if np.isfinite(f_t) and abs(t * slope) < _ROUNDOFF * abs(f):
                flat = True
                break
            t *= 0.5
        fresh = ring_state[2] != 0
        if not accepted:
            if not np.isfinite(f_t) and fresh:
                return 1, done, cur
            if flat or fresh:
                return 2, done, cur
            ring_state[0] = 0
            ring_state[2] = 1
            continue
        ring_state[2] = 0
        # the new pair goes into the free row of the ring (there is always one: memory + 1 rows)
        free = (head + count) % ring
        s_new, y_new = S[free], Y[free]
        gptf = gp_t.reshape(-1)
        for i in range(size):
            s_new[i] = (trialf[i] - phif[i]) * sqf[i]
            y_new[i] = gptf[i] - gpf[i]
        sy = _sdot(s_new, y_new)
        if sy > 1e-12 * np.sqrt(_sdot(s_new, s_new) * _sdot(y_new, y_new)):
            rho[free] = 1.0 / sy
            count += 1
            if count > memory:
                head = (head + 1) % ring
                count -= 1
            ring_state[0] = count
            ring_state[1] = head
        if f_t > f:
            ring_state[3] = 0
        cur = 1 - cur
        for k in range(6):
            state[k] = trial_state[k]
        objectives[done] = f_t
        done += 1
    return 0, done, cur

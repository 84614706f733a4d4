r"""The energy, volume and force stencils of the 3-D Cartesian grid.

Each kernel has a plain-numpy twin in :mod:`phasefield.kernels.reference`
with the same signature; the tests check one against the other.

The discrete energy (cell-centred grid, spacing ``h``; ``active`` marks the
cells that hold fluid unknowns; faces exist only between two active cells,
which is a no-flux condition at the box boundary and at the solid cut):

.. math::

    \Omega_h = \sum_c h^3\Big[\kappa\psi_c\frac{W(\phi_c)}{\epsilon}
               + w_c\,h(\bar\phi_c) - \Delta p\,\psi_c\,h(\phi_c)\Big]
             + \sum_{\text{faces } ab} h\,\frac{\kappa\epsilon}{2}\,
               \frac{\psi_a+\psi_b}{2}\,(\phi_b-\phi_a)^2 ,

with :math:`\bar\phi = \min(1, \max(-1, \phi))` in the wall term (the same for |phi| <= 1, and
C^1 because h'(+-1) = 0) and the volume :math:`V_h = \sum_c h^3 \psi_c h(\phi_c)`.  At fixed volume
``dp`` is 0 in the energy and the multiplier is found by the solver.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from ._options import _OPTS, _STENCIL_OPTS

#: beyond this many sqrt(2) wall widths from a sphere's surface its indicator's derivatives,
#: 1 - tanh(u)^2 < 4 exp(-2 |u|), are below 1e-17 of their peak: :func:`sphere_force` skips those cells
SKIN = 20.0

#: rows (j) per block of the 3-D stencil's threads (:func:`energy_gradient`)
STENCIL_ROWS = 8


@nb.njit(inline="always")
def _energy_cell(phi, psi, wall, active, i, j, k, h3, cg, cb, dp):
    """(bulk, gradient, wall, volume) of active cell (i, j, k) and d Omega_h / d phi there, testing
    that every neighbour exists and is active (the cells next to the box boundary or a solid)."""
    nx, ny, nz = phi.shape
    p = phi[i, j, k]
    s = psi[i, j, k]
    p2 = p * p
    # the wall sees h(clip(phi, -1, 1)) (C^1, as h'(+-1) = 0): bounded, so phi cannot run away where
    # psi ~ 0 but the wall density is not (contact points, overlaps, thin walls)
    pc = min(1.0, max(-1.0, p))
    e_bulk = cb * s * 0.25 * (1.0 - p2) * (1.0 - p2)
    e_wall = h3 * wall[i, j, k] * 0.25 * (2.0 + 3.0 * pc - pc * pc * pc)
    vol = h3 * s * 0.25 * (2.0 + 3.0 * p - p2 * p)
    g = cb * s * (p2 * p - p) + h3 * (wall[i, j, k] * 0.75 * (1.0 - pc * pc) - dp * s * 0.75 * (1.0 - p2))
    e_grad = 0.0
    # each face is visited from both sides: its energy is counted from the lower cell only, its
    # gradient on both
    if i + 1 < nx and active[i + 1, j, k]:
        d = phi[i + 1, j, k] - p
        sf = 0.5 * (s + psi[i + 1, j, k])
        e_grad += 0.5 * cg * sf * d * d
        g -= cg * sf * d
    if i > 0 and active[i - 1, j, k]:
        g -= cg * 0.5 * (s + psi[i - 1, j, k]) * (phi[i - 1, j, k] - p)
    if j + 1 < ny and active[i, j + 1, k]:
        d = phi[i, j + 1, k] - p
        sf = 0.5 * (s + psi[i, j + 1, k])
        e_grad += 0.5 * cg * sf * d * d
        g -= cg * sf * d
    if j > 0 and active[i, j - 1, k]:
        g -= cg * 0.5 * (s + psi[i, j - 1, k]) * (phi[i, j - 1, k] - p)
    if k + 1 < nz and active[i, j, k + 1]:
        d = phi[i, j, k + 1] - p
        sf = 0.5 * (s + psi[i, j, k + 1])
        e_grad += 0.5 * cg * sf * d * d
        g -= cg * sf * d
    if k > 0 and active[i, j, k - 1]:
        g -= cg * 0.5 * (s + psi[i, j, k - 1]) * (phi[i, j, k - 1] - p)
    return e_bulk, e_grad, e_wall, vol, g


@nb.njit(**_STENCIL_OPTS)
def energy_gradient(phi, psi, wall, active, h, kappa, eps, dp, grad):
    """Omega_h and its gradient d Omega_h / d phi (written into ``grad``).

    Returns (E_bulk, E_gradient, E_wall, V): the double-well part, the
    gradient part, the wall part sum h^3 w_c h(phi_c) and the volume V_h.
    Omega_h = E_bulk + E_gradient + E_wall - dp V_h.

    The cells of a row away from the box boundary (all six neighbours exist) take a branch-free
    path: the masks enter as factors (a face exists where both its cells are active), so the loop
    vectorises; the two ends of such a row and the rows on the boundary test each neighbour
    (:func:`_energy_cell`).  The flux of a face along the row, f = a_c a_b (psi_c + psi_b)(phi_b - phi_c),
    is computed once and carried to the next cell as its lower face's.  The threads take blocks of
    STENCIL_ROWS rows (j) through every plane (i), so the three planes a row reads stay in L2 for the
    block: 20% faster than whole planes per thread on a 512^3 grid (planes of 2 MB), the same on 256^3
    (benchmarks/bench_kernels.py).
    """
    nx, ny, nz = phi.shape
    h3 = h * h * h
    cg = h * kappa * eps  # face coefficient, times psi_face
    cb = h3 * kappa / eps
    rows = max(1, min(STENCIL_ROWS, ny // 4))
    blocks = (ny + rows - 1) // rows
    parts = np.zeros((blocks, 4))  # per-block partial sums: a reduction numba's prange accepts
    for b in nb.prange(blocks):
        e_bulk = 0.0
        e_grad = 0.0
        e_wall = 0.0
        vol = 0.0
        for i in range(nx):
            for j in range(b * rows, min(ny, (b + 1) * rows)):
                interior = 0 < i < nx - 1 and 0 < j < ny - 1
                f_lower = 0.0
                if interior:
                    f_lower = (
                        1.0
                        * active[i, j, 0]
                        * active[i, j, 1]
                        * (psi[i, j, 0] + psi[i, j, 1])
                        * (phi[i, j, 1] - phi[i, j, 0])
                    )
                for k in range(1, nz - 1 if interior else 1):
                    ac = 1.0 * active[i, j, k]
                    p = phi[i, j, k]
                    s = psi[i, j, k]
                    p2 = p * p
                    pc = min(1.0, max(-1.0, p))
                    w = wall[i, j, k]
                    e_bulk += ac * cb * s * 0.25 * (1.0 - p2) * (1.0 - p2)
                    e_wall += ac * h3 * w * 0.25 * (2.0 + 3.0 * pc - pc * pc * pc)
                    vol += ac * h3 * s * 0.25 * (2.0 + 3.0 * p - p2 * p)
                    g = cb * s * (p2 * p - p) + h3 * (w * 0.75 * (1.0 - pc * pc) - dp * s * 0.75 * (1.0 - p2))
                    # upper faces: energy and gradient; sf = 2 psi_face where the face exists, else 0
                    d = phi[i + 1, j, k] - p
                    sf = ac * active[i + 1, j, k] * (s + psi[i + 1, j, k])
                    e_grad += 0.25 * cg * sf * d * d
                    g -= 0.5 * cg * sf * d
                    d = phi[i, j + 1, k] - p
                    sf = ac * active[i, j + 1, k] * (s + psi[i, j + 1, k])
                    e_grad += 0.25 * cg * sf * d * d
                    g -= 0.5 * cg * sf * d
                    # the face along the row: its flux is the lower face's of the next cell
                    d = phi[i, j, k + 1] - p
                    f = ac * active[i, j, k + 1] * (s + psi[i, j, k + 1]) * d
                    e_grad += 0.25 * cg * f * d
                    g -= 0.5 * cg * (f - f_lower)
                    f_lower = f
                    # the other lower faces: gradient only (their energy is the lower cell's)
                    g -= 0.5 * cg * active[i - 1, j, k] * (s + psi[i - 1, j, k]) * (phi[i - 1, j, k] - p)
                    g -= 0.5 * cg * active[i, j - 1, k] * (s + psi[i, j - 1, k]) * (phi[i, j - 1, k] - p)
                    grad[i, j, k] = ac * g
                # the rest: the two ends of an interior row, or every cell of a boundary row
                for k in range(0, nz, max(nz - 1, 1) if interior else 1):
                    if active[i, j, k]:
                        eb, eg, ew, vv, g = _energy_cell(phi, psi, wall, active, i, j, k, h3, cg, cb, dp)
                        e_bulk += eb
                        e_grad += eg
                        e_wall += ew
                        vol += vv
                        grad[i, j, k] = g
                    else:
                        grad[i, j, k] = 0.0
        parts[b, 0] = e_bulk
        parts[b, 1] = e_grad
        parts[b, 2] = e_wall
        parts[b, 3] = vol
    return parts[:, 0].sum(), parts[:, 1].sum(), parts[:, 2].sum(), parts[:, 3].sum()


@nb.njit(**_OPTS)
def volume_gradient(phi, psi, active, h, out):
    """V_h = sum h^3 psi h(phi) and dV_h/dphi = h^3 psi h'(phi) (into ``out``)."""
    nx, ny, nz = phi.shape
    h3 = h * h * h
    vol = 0.0
    for i in nb.prange(nx):
        for j in range(ny):
            for k in range(nz):
                if active[i, j, k]:
                    p = phi[i, j, k]
                    s = psi[i, j, k]
                    vol += h3 * s * 0.25 * (2.0 + 3.0 * p - p * p * p)
                    out[i, j, k] = h3 * s * 0.75 * (1.0 - p * p)
                else:
                    out[i, j, k] = 0.0
    return vol


@nb.njit(inline="always")
def _psi_weight_cell(phi, active, i, j, k, h3, cb, cg, dp):
    """d Omega_h / d psi at active cell (i, j, k), testing each neighbour."""
    nx, ny, nz = phi.shape
    p = phi[i, j, k]
    p2 = p * p
    a = cb * 0.25 * (1.0 - p2) * (1.0 - p2) - h3 * dp * 0.25 * (2.0 + 3.0 * p - p2 * p)
    if i + 1 < nx and active[i + 1, j, k]:
        a += cg * (phi[i + 1, j, k] - p) ** 2
    if i > 0 and active[i - 1, j, k]:
        a += cg * (phi[i - 1, j, k] - p) ** 2
    if j + 1 < ny and active[i, j + 1, k]:
        a += cg * (phi[i, j + 1, k] - p) ** 2
    if j > 0 and active[i, j - 1, k]:
        a += cg * (phi[i, j - 1, k] - p) ** 2
    if k + 1 < nz and active[i, j, k + 1]:
        a += cg * (phi[i, j, k + 1] - p) ** 2
    if k > 0 and active[i, j, k - 1]:
        a += cg * (phi[i, j, k - 1] - p) ** 2
    return a


@nb.njit(**_STENCIL_OPTS)
def psi_derivative_weight(phi, psi, active, h, kappa, eps, dp, out):
    r"""d Omega_h / d psi_c (into ``out``):

    h^3 [kappa W(phi_c)/eps - dp h(phi_c)] + sum_{faces of c} h kappa eps (phi_b - phi_c)^2 / 4.

    Interior rows take the branch-free path of :func:`energy_gradient`.
    """
    nx, ny, nz = phi.shape
    h3 = h * h * h
    cb = h3 * kappa / eps
    cg = 0.25 * h * kappa * eps
    for i in nb.prange(nx):
        for j in range(ny):
            interior = 0 < i < nx - 1 and 0 < j < ny - 1
            for k in range(1, nz - 1 if interior else 1):
                p = phi[i, j, k]
                p2 = p * p
                a = cb * 0.25 * (1.0 - p2) * (1.0 - p2) - h3 * dp * 0.25 * (2.0 + 3.0 * p - p2 * p)
                a += cg * active[i + 1, j, k] * (phi[i + 1, j, k] - p) ** 2
                a += cg * active[i - 1, j, k] * (phi[i - 1, j, k] - p) ** 2
                a += cg * active[i, j + 1, k] * (phi[i, j + 1, k] - p) ** 2
                a += cg * active[i, j - 1, k] * (phi[i, j - 1, k] - p) ** 2
                a += cg * active[i, j, k + 1] * (phi[i, j, k + 1] - p) ** 2
                a += cg * active[i, j, k - 1] * (phi[i, j, k - 1] - p) ** 2
                out[i, j, k] = active[i, j, k] * a
            for k in range(0, nz, max(nz - 1, 1) if interior else 1):
                out[i, j, k] = _psi_weight_cell(phi, active, i, j, k, h3, cb, cg, dp) if active[i, j, k] else 0.0


@nb.njit(**_OPTS)
def sphere_force(phi, psi, active, dpsi_weight, origin, h, center, radius, cos_theta, sigma, eps, wall_width):
    r"""Virtual-work force on one sphere, F_s = -d Omega_h / d c_s at fixed phi.

    With n = (x - c_s)/|x - c_s| and S_s the sphere's indicator (profile width
    ``wall_width``), psi = max(0, 1 - sum_t S_t) and w = -sigma sum_t cos(theta_t) g_t give

        d psi_c / d c_s = S_s'(d_s) n        (0 where psi is clipped)
        d w_c   / d c_s = -sigma cos(theta_s) S_s''(d_s) n

    so F_s = -sum_c [A_c d psi_c/d c_s + h^3 h(phi_c) d w_c / d c_s], with
    A_c = d Omega_h / d psi_c from :func:`psi_derivative_weight`.
    """
    nx, ny, nz = phi.shape
    h3 = h * h * h
    r2 = np.sqrt(2.0)
    fx = np.zeros(nx)
    fy = np.zeros(nx)
    fz = np.zeros(nx)
    for i in nb.prange(nx):
        x = origin[0] + (i + 0.5) * h - center[0]
        ax = 0.0
        ay = 0.0
        az = 0.0
        for j in range(ny):
            y = origin[1] + (j + 0.5) * h - center[1]
            for k in range(nz):
                if not active[i, j, k]:
                    continue
                z = origin[2] + (k + 0.5) * h - center[2]
                rr = np.sqrt(x * x + y * y + z * z)
                if rr == 0.0:
                    continue
                u = (rr - radius) / (r2 * wall_width)
                if abs(u) > SKIN:
                    continue  # S' and S'' are below 1e-17 of their peak here: nothing to add
                t = np.tanh(u)
                s1 = -(1.0 - t * t) / (2.0 * r2 * wall_width)
                s2 = (1.0 - t * t) * t / (2.0 * wall_width * wall_width)
                p = min(max(phi[i, j, k], -1.0), 1.0)  # the wall's h(clip(phi)), as in energy_gradient
                hp = 0.25 * (2.0 + 3.0 * p - p * p * p)
                dpsi = s1 if psi[i, j, k] > 0.0 else 0.0
                dw = -sigma * cos_theta * s2
                c = -(dpsi_weight[i, j, k] * dpsi + h3 * hp * dw) / rr
                ax += c * x
                ay += c * y
                az += c * z
        fx[i] = ax
        fy[i] = ay
        fz[i] = az
    return np.array([fx.sum(), fy.sum(), fz.sum()])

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


@nb.njit(inline="always")
def _energy_cells(phi, psi, wall, active, i, j, k0, k1, h3, cg, cb, dp, grad):
    """:func:`_energy_cell` on the cells k0 <= k < k1 of row (i, j): their summed parts, and their
    gradient into ``grad`` (0 at inactive cells)."""
    e_bulk = 0.0
    e_grad = 0.0
    e_wall = 0.0
    vol = 0.0
    for k in range(k0, k1):
        if active[i, j, k]:
            eb, eg, ew, vv, g = _energy_cell(phi, psi, wall, active, i, j, k, h3, cg, cb, dp)
            e_bulk += eb
            e_grad += eg
            e_wall += ew
            vol += vv
            grad[i, j, k] = g
        else:
            grad[i, j, k] = 0.0
    return e_bulk, e_grad, e_wall, vol


@nb.njit(inline="always")
def _energy_row(phi, psi, wall, active, i, j, k0, k1, h3, cg, cb, dp, grad):
    """(bulk, gradient, wall, volume) of the cells k0 <= k < k1 of row (i, j) (each cell's terms and
    its upper faces' energy) and d Omega_h / d phi at them into ``grad`` (0 at inactive cells).

    Away from the box boundary (all six neighbours exist) the cells take a branch-free path: the
    masks enter as factors (a face exists where both its cells are active), so the loop vectorises;
    the cells at the ends of the row, and every cell of a row on the boundary, test each neighbour
    (:func:`_energy_cell`).  The flux of a face along the row, f = a_c a_b (psi_c + psi_b)(phi_b -
    phi_c), is computed once and carried to the next cell as its lower face's."""
    nx, ny, nz = phi.shape
    e_bulk = 0.0
    e_grad = 0.0
    e_wall = 0.0
    vol = 0.0
    interior = 0 < i < nx - 1 and 0 < j < ny - 1
    lo = max(k0, 1) if interior else k1
    hi = max(min(k1, nz - 1), lo) if interior else k1
    f_lower = 0.0
    if lo < hi:
        f_lower = (
            1.0
            * active[i, j, lo - 1]
            * active[i, j, lo]
            * (psi[i, j, lo - 1] + psi[i, j, lo])
            * (phi[i, j, lo] - phi[i, j, lo - 1])
        )
    # an unsigned index: numba wraps a signed one that it cannot prove non-negative (k0 is an argument),
    # and the test in every access keeps LLVM from vectorising the loop (2.5x slower)
    one = np.uint64(1)
    for k in range(np.uint64(lo), np.uint64(hi)):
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
        d = phi[i, j, k + one] - p
        f = ac * active[i, j, k + one] * (s + psi[i, j, k + one]) * d
        e_grad += 0.25 * cg * f * d
        g -= 0.5 * cg * (f - f_lower)
        f_lower = f
        # the other lower faces: gradient only (their energy is the lower cell's)
        g -= 0.5 * cg * active[i - 1, j, k] * (s + psi[i - 1, j, k]) * (phi[i - 1, j, k] - p)
        g -= 0.5 * cg * active[i, j - 1, k] * (s + psi[i, j - 1, k]) * (phi[i, j - 1, k] - p)
        grad[i, j, k] = ac * g
    # the rest: the cells before and after the branch-free stretch
    eb, eg, ew, vv = _energy_cells(phi, psi, wall, active, i, j, k0, lo, h3, cg, cb, dp, grad)
    e_bulk += eb
    e_grad += eg
    e_wall += ew
    vol += vv
    eb, eg, ew, vv = _energy_cells(phi, psi, wall, active, i, j, hi, k1, h3, cg, cb, dp, grad)
    e_bulk += eb
    e_grad += eg
    e_wall += ew
    vol += vv
    return e_bulk, e_grad, e_wall, vol


@nb.njit(**_STENCIL_OPTS)
def energy_gradient(phi, psi, wall, active, h, kappa, eps, dp, grad):
    """Omega_h and its gradient d Omega_h / d phi (written into ``grad``).

    Returns (E_bulk, E_gradient, E_wall, V): the double-well part, the
    gradient part, the wall part sum h^3 w_c h(phi_c) and the volume V_h.
    Omega_h = E_bulk + E_gradient + E_wall - dp V_h.

    Each row is :func:`_energy_row` (branch-free away from the box boundary).  The threads take
    blocks of STENCIL_ROWS rows (j) through every plane (i), so the three planes a row reads stay in
    L2 for the block: 20% faster than whole planes per thread on a 512^3 grid (planes of 2 MB), the
    same on 256^3 (benchmarks/bench_kernels.py).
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
                eb, eg, ew, vv = _energy_row(phi, psi, wall, active, i, j, 0, nz, h3, cg, cb, dp, grad)
                e_bulk += eb
                e_grad += eg
                e_wall += ew
                vol += vv
        parts[b, 0] = e_bulk
        parts[b, 1] = e_grad
        parts[b, 2] = e_wall
        parts[b, 3] = vol
    return parts[:, 0].sum(), parts[:, 1].sum(), parts[:, 2].sum(), parts[:, 3].sum()


#: runs per thread's block in :func:`runs_energy_gradient`
RUN_BLOCK = 64


@nb.njit(**_STENCIL_OPTS)
def runs_energy_gradient(phi, psi, wall, active, runs, h, kappa, eps, dp, grad):
    """The terms of :func:`energy_gradient` on the cells of ``runs`` only, and its gradient there.

    ``runs`` (shape (n, 4), int64) are stretches of rows, (i, j, k0, k1) for the cells k0 <= k < k1 of
    row (i, j).  Returns (E_bulk, E_gradient, E_wall, V) of those cells: each cell's terms and the
    energy of its upper faces (so the parts of two sets of runs that tile the grid add up to the
    whole), and writes d Omega_h / d phi at their cells into ``grad`` (the same values
    :func:`energy_gradient` writes there; other cells are untouched).  A narrow band relaxed with the
    rest of the field held evaluates the band and its lower neighbours this way: every term that
    depends on a band cell, for the cost of those cells.
    """
    h3 = h * h * h
    cg = h * kappa * eps
    cb = h3 * kappa / eps
    n = runs.shape[0]
    blocks = (n + RUN_BLOCK - 1) // RUN_BLOCK
    parts = np.zeros((blocks, 4))
    for b in nb.prange(blocks):
        e_bulk = 0.0
        e_grad = 0.0
        e_wall = 0.0
        vol = 0.0
        for r in range(b * RUN_BLOCK, min(n, (b + 1) * RUN_BLOCK)):
            eb, eg, ew, vv = _energy_row(
                phi, psi, wall, active, runs[r, 0], runs[r, 1], runs[r, 2], runs[r, 3], h3, cg, cb, dp, grad
            )
            e_bulk += eb
            e_grad += eg
            e_wall += ew
            vol += vv
        parts[b, 0] = e_bulk
        parts[b, 1] = e_grad
        parts[b, 2] = e_wall
        parts[b, 3] = vol
    return parts[:, 0].sum(), parts[:, 1].sum(), parts[:, 2].sum(), parts[:, 3].sum()


@nb.njit(**_STENCIL_OPTS)
def runs_potential_energy_gradient(phi, weight, runs, grad):
    r"""A potential energy of the liquid on the cells of ``runs``: returns
    :math:`E = \sum_c w_c\, h(\phi_c)` and adds :math:`w_c h'(\phi_c)` to ``grad`` at those cells.

    ``weight`` is :math:`w_c = h^3\psi_c G_c` (0 on inactive cells), with :math:`G_c` the hydrostatic
    energy per unit volume of liquid (:func:`phasefield.model.hydrostatic_potential`).  A term of the
    cells alone (no faces), so tilings of the grid add up to the whole as in :func:`runs_energy_gradient`.
    """
    n = runs.shape[0]
    blocks = (n + RUN_BLOCK - 1) // RUN_BLOCK
    parts = np.zeros(blocks)
    for b in nb.prange(blocks):
        e = 0.0
        for r in range(b * RUN_BLOCK, min(n, (b + 1) * RUN_BLOCK)):
            i, j = runs[r, 0], runs[r, 1]
            for k in range(runs[r, 2], runs[r, 3]):
                p = phi[i, j, k]
                w = weight[i, j, k]
                e += w * 0.25 * (2.0 + 3.0 * p - p * p * p)
                grad[i, j, k] += w * 0.75 * (1.0 - p * p)
        parts[b] = e
    return parts.sum()


@nb.njit(**_OPTS)
def _count_runs(mask, counts):
    """counts[i * ny + j] <- the number of runs of True cells in row (i, j)."""
    nx, ny, nz = mask.shape
    for i in nb.prange(nx):
        for j in range(ny):
            c = 0
            inside = False
            for k in range(nz):
                if mask[i, j, k] and not inside:
                    c += 1
                inside = mask[i, j, k]
            counts[i * ny + j] = c


@nb.njit(**_OPTS)
def _fill_runs(mask, starts, out):
    """out[starts[r] ...] <- the runs (i, j, k0, k1) of row r = i * ny + j."""
    nx, ny, nz = mask.shape
    for i in nb.prange(nx):
        for j in range(ny):
            n = starts[i * ny + j]
            k = 0
            while k < nz:
                if mask[i, j, k]:
                    k0 = k
                    while k < nz and mask[i, j, k]:
                        k += 1
                    out[n, 0] = i
                    out[n, 1] = j
                    out[n, 2] = k0
                    out[n, 3] = k
                    n += 1
                else:
                    k += 1


def row_runs(mask) -> np.ndarray:
    """The runs (i, j, k0, k1) of the True cells of a 3-D boolean ``mask``, row by row (int64, shape
    (n, 4), in the grid's order): the cells k0 <= k < k1 of row (i, j)."""
    mask = np.ascontiguousarray(mask, dtype=np.bool_)
    nx, ny, _ = mask.shape
    counts = np.empty(nx * ny, dtype=np.int64)
    _count_runs(mask, counts)
    starts = np.zeros(nx * ny + 1, dtype=np.int64)
    np.cumsum(counts, out=starts[1:])
    out = np.empty((int(starts[-1]), 4), dtype=np.int64)
    _fill_runs(mask, starts, out)
    return out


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
def sphere_force(
    phi,
    psi,
    active,
    runs,
    origin,
    h,
    center,
    radius,
    cos_theta,
    sigma,
    kappa,
    eps,
    wall_width,
    regions,
    n_regions,
    potential,
    with_potential,
):
    r"""Virtual-work force on one sphere, F_s = -d Omega_h / d c_s at fixed phi, summed over the cells of
    the row ``runs`` (:func:`row_runs`; all rows for the whole box), as an affine function of the
    pressures: returns ``out`` of shape (1 + n_regions, 3), with F_s = out[0] + sum_r dp_r out[1 + r]
    (dp_r the Laplace pressure of the cells with ``regions == r``).

    With n = (x - c_s)/|x - c_s| and S_s the sphere's indicator (profile width
    ``wall_width``), psi = max(0, 1 - sum_t S_t) and w = -sigma sum_t cos(theta_t) g_t give

        d psi_c / d c_s = S_s'(d_s) n        (0 where psi is clipped)
        d w_c   / d c_s = -sigma cos(theta_s) S_s''(d_s) n

    so F_s = -sum_c [A_c d psi_c/d c_s + h^3 h(phi_c) d w_c / d c_s], with
    A_c = d Omega_h / d psi_c = A_c(0) - (dp_c - G_c) h^3 h(phi_c) (:func:`psi_derivative_weight`), where
    ``potential`` holds the hydrostatic energy G_c per unit volume of liquid of every cell when
    ``with_potential`` (:func:`runs_potential_energy_gradient`; it is then a grid-shaped array, and may be
    any 3-D array otherwise): the liquid is at the local pressure dp_c - G_c, and its share joins out[0].
    """
    nx, ny, nz = phi.shape
    h3 = h * h * h
    cb = h3 * kappa / eps
    cg = 0.25 * h * kappa * eps
    r2 = np.sqrt(2.0)
    n = runs.shape[0]
    blocks = (n + RUN_BLOCK - 1) // RUN_BLOCK
    parts = np.zeros((blocks, 1 + n_regions, 3))
    for b in nb.prange(blocks):
        for r in range(b * RUN_BLOCK, min(n, (b + 1) * RUN_BLOCK)):
            i, j = runs[r, 0], runs[r, 1]
            x = origin[0] + (i + 0.5) * h - center[0]
            y = origin[1] + (j + 0.5) * h - center[1]
            for k in range(runs[r, 2], runs[r, 3]):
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
                p = phi[i, j, k]
                pc = min(max(p, -1.0), 1.0)  # the wall's h(clip(phi)), as in energy_gradient
                hp = 0.25 * (2.0 + 3.0 * pc - pc * pc * pc)
                dpsi = s1 if psi[i, j, k] > 0.0 else 0.0
                dw = -sigma * cos_theta * s2
                c = -(_psi_weight_cell(phi, active, i, j, k, h3, cb, cg, 0.0) * dpsi + h3 * hp * dw) / rr
                parts[b, 0, 0] += c * x
                parts[b, 0, 1] += c * y
                parts[b, 0, 2] += c * z
                if n_regions or with_potential:
                    # the pressure's share: d A_c / d dp_c = -h^3 h(phi_c)
                    cp = h3 * 0.25 * (2.0 + 3.0 * p - p * p * p) * dpsi / rr
                    if n_regions:
                        q = 1 + regions[i, j, k]
                        parts[b, q, 0] += cp * x
                        parts[b, q, 1] += cp * y
                        parts[b, q, 2] += cp * z
                    if with_potential:
                        # the hydrostatic share: the local pressure is dp_c - G_c
                        gp = -potential[i, j, k] * cp
                        parts[b, 0, 0] += gp * x
                        parts[b, 0, 1] += gp * y
                        parts[b, 0, 2] += gp * z
    out = np.zeros((1 + n_regions, 3))
    for b in range(blocks):
        out += parts[b]
    return out

r"""All numba-compiled stencils, in one place.

Each kernel has a plain-numpy twin in :mod:`phasefield.kernels_reference`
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

import types

import numba as nb
import numpy as np

_OPTS = dict(parallel=True, fastmath=False, cache=True, nogil=True)


#: the stencils may reassociate sums and fuse multiply-adds, which lets LLVM vectorise their inner loop
#: (twice the speed of the scalar loop, scripts/bench_kernels.py); nothing that assumes finite values
#: ('nnan', 'ninf'), so a NaN still reaches the energy and stops the solver
_STENCIL_OPTS = dict(_OPTS, fastmath={"reassoc", "contract", "nsz"})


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
    (scripts/bench_kernels.py).
    """
    nx, ny, nz = phi.shape
    h3 = h * h * h
    cg = h * kappa * eps          # face coefficient, times psi_face
    cb = h3 * kappa / eps
    rows = max(1, min(STENCIL_ROWS, ny // 4))
    blocks = (ny + rows - 1) // rows
    parts = np.zeros((blocks, 4))     # per-block partial sums: a reduction numba's prange accepts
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
                    f_lower = (1.0 * active[i, j, 0] * active[i, j, 1] * (psi[i, j, 0] + psi[i, j, 1])
                               * (phi[i, j, 1] - phi[i, j, 0]))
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
def sphere_force(phi, psi, active, dpsi_weight, origin, h, center, radius,
                 cos_theta, sigma, eps, wall_width):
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
                t = np.tanh(u)
                s1 = -(1.0 - t * t) / (2.0 * r2 * wall_width)
                s2 = (1.0 - t * t) * t / (2.0 * wall_width * wall_width)
                p = min(max(phi[i, j, k], -1.0), 1.0)      # the wall's h(clip(phi)), as in energy_gradient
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


# -- vector algebra of the L-BFGS iteration, on flat views of the grid arrays.
# numpy's ``y += a * x`` allocates a temporary and runs on one core; these
# run in place on all cores.

@nb.njit(**_OPTS)
def dot(a, b):
    """sum_i a_i b_i of two flat arrays."""
    s = 0.0
    for i in nb.prange(a.size):
        s += a[i] * b[i]
    return s


@nb.njit(**_OPTS)
def axpy(y, alpha, x):
    """y <- y + alpha x, in place, for flat arrays."""
    for i in nb.prange(y.size):
        y[i] += alpha * x[i]


@nb.njit(**_OPTS)
def axpy_dot(y, alpha, x, z):
    """y <- y + alpha x, in place, and return the updated y . z (one pass)."""
    s = 0.0
    for i in nb.prange(y.size):
        v = y[i] + alpha * x[i]
        y[i] = v
        s += v * z[i]
    return s


@nb.njit(**_OPTS)
def scaled_combination(out, a, alpha, b, c):
    """out <- (a + alpha b) * c elementwise (for u-space <-> phi-space maps)."""
    for i in nb.prange(out.size):
        out[i] = (a[i] + alpha * b[i]) * c[i]


@nb.njit(**_OPTS)
def lincomb(out, a, alpha, b):
    """out <- a + alpha b."""
    for i in nb.prange(out.size):
        out[i] = a[i] + alpha * b[i]


@nb.njit(**_OPTS)
def axpy_weighted(y, alpha, x, w):
    """y <- y + alpha x w (elementwise weight w)."""
    for i in nb.prange(y.size):
        y[i] += alpha * x[i] * w[i]


@nb.njit(**_OPTS)
def weighted_dots(g, n, w):
    """(sum g n w, sum n n w)."""
    a = 0.0
    b = 0.0
    for i in nb.prange(g.size):
        nw = n[i] * w[i]
        a += g[i] * nw
        b += n[i] * nw
    return a, b


@nb.njit(**_OPTS)
def max_abs(a):
    """max_i |a_i|."""
    m = 0.0
    for i in nb.prange(a.size):
        m = max(m, abs(a[i]))
    return m


def _serial_twin(kernel):
    """``kernel`` compiled without ``parallel`` (its ``prange`` runs as ``range``), under its own name so
    that the two versions keep separate cache entries."""
    f = kernel.py_func
    twin = types.FunctionType(f.__code__, f.__globals__, f.__name__ + "_serial", f.__defaults__, f.__closure__)
    twin.__qualname__ = f.__qualname__ + "_serial"
    twin.__doc__ = f.__doc__
    return nb.njit(parallel=False, fastmath=False, cache=True, nogil=True)(twin)


_VECTOR_KERNELS = ("dot", "axpy", "axpy_dot", "scaled_combination", "lincomb", "axpy_weighted", "weighted_dots",
                   "max_abs")

#: the solvers' vector kernels, threaded (3-D grids) ...
PARALLEL = types.SimpleNamespace(**{name: globals()[name] for name in _VECTOR_KERNELS})
#: ... and serial, for grids of 10^3-10^5 cells (the (r, z) grid): there a parallel region costs more to
#: start than its work, and threads that wait by spinning make it far worse when other processes share
#: the cores (a 0.05 s (r, z) solve took 7-20 s with 2 threads beside a busy 3-D run, 2026-12-16); a
#: process that never starts one does not launch numba's threads at all
SERIAL = types.SimpleNamespace(**{name: _serial_twin(globals()[name]) for name in _VECTOR_KERNELS})


# -- the same energy on an axisymmetric (r, z) grid (phasefield.axisymmetric).
# Cell (i, k) is the annulus r in [i h, (i + 1) h], z in [z0 + k h, z0 + (k + 1) h]: volume
# 2 pi r_i h^2 with r_i = (i + 1/2) h.  The face between rings i and i+1 has area 2 pi (i + 1) h h,
# the face between k and k+1 has area 2 pi r_i h; a face's gradient term is
# (area / h) kappa eps / 2 psi_f (phi_b - phi_a)^2.  The axis r = 0 is a face of zero area, so it
# needs no boundary condition.  These grids are small (10^3-10^5 cells): the kernels run serially.

_OPTS_2D = dict(parallel=False, fastmath=False, cache=True, nogil=True)
TWO_PI = 2.0 * np.pi


#: as _STENCIL_OPTS: sums may be reassociated, nothing assumes finite values
_STENCIL_OPTS_2D = dict(_OPTS_2D, fastmath={"reassoc", "contract", "nsz"})


@nb.njit(inline="always")
def _axisym_energy_cell(phi, psi, wall, active, i, k, vc, cr, crm, cz, cb, dp):
    """(bulk, gradient, wall, volume) of active cell (i, k) of the (r, z) grid and d Omega_h / d phi
    there, testing that every neighbour exists and is active."""
    nr, nz = phi.shape
    p = phi[i, k]
    s = psi[i, k]
    p2 = p * p
    pc = min(1.0, max(-1.0, p))      # the wall sees h(clip(phi, -1, 1)), as in 3-D
    e_bulk = cb * s * 0.25 * (1.0 - p2) * (1.0 - p2)
    e_wall = vc * wall[i, k] * 0.25 * (2.0 + 3.0 * pc - pc * pc * pc)
    vol = vc * s * 0.25 * (2.0 + 3.0 * p - p2 * p)
    g = cb * s * (p2 * p - p) + vc * (wall[i, k] * 0.75 * (1.0 - pc * pc) - dp * s * 0.75 * (1.0 - p2))
    e_grad = 0.0
    if i + 1 < nr and active[i + 1, k]:
        d = phi[i + 1, k] - p
        sf = 0.5 * (s + psi[i + 1, k])
        e_grad += 0.5 * cr * sf * d * d
        g -= cr * sf * d
    if i > 0 and active[i - 1, k]:
        g -= crm * 0.5 * (s + psi[i - 1, k]) * (phi[i - 1, k] - p)
    if k + 1 < nz and active[i, k + 1]:
        d = phi[i, k + 1] - p
        sf = 0.5 * (s + psi[i, k + 1])
        e_grad += 0.5 * cz * sf * d * d
        g -= cz * sf * d
    if k > 0 and active[i, k - 1]:
        g -= cz * 0.5 * (s + psi[i, k - 1]) * (phi[i, k - 1] - p)
    return e_bulk, e_grad, e_wall, vol, g


@nb.njit(**_STENCIL_OPTS_2D)
def axisym_energy_gradient(phi, psi, wall, active, h, kappa, eps, dp, grad):
    """Omega_h and its gradient on the (r, z) grid (into ``grad``); returns (E_bulk, E_gradient, E_wall, V)
    as :func:`energy_gradient`, with cell volumes 2 pi r_i h^2 and face areas as above.  Rows away
    from the box boundary take the branch-free path of :func:`energy_gradient` (masks as factors)."""
    nr, nz = phi.shape
    e_bulk = 0.0
    e_grad = 0.0
    e_wall = 0.0
    vol = 0.0
    for i in range(nr):
        vc = TWO_PI * (i + 0.5) * h * h * h
        cr = TWO_PI * (i + 1.0) * h * kappa * eps       # radial face (i, i+1)
        crm = TWO_PI * i * h * kappa * eps              # radial face (i-1, i)
        cz = TWO_PI * (i + 0.5) * h * kappa * eps       # axial faces
        cb = vc * kappa / eps
        interior = 0 < i < nr - 1
        for k in range(1, nz - 1 if interior else 1):
            ac = 1.0 * active[i, k]
            p = phi[i, k]
            s = psi[i, k]
            p2 = p * p
            pc = min(1.0, max(-1.0, p))
            w = wall[i, k]
            e_bulk += ac * cb * s * 0.25 * (1.0 - p2) * (1.0 - p2)
            e_wall += ac * vc * w * 0.25 * (2.0 + 3.0 * pc - pc * pc * pc)
            vol += ac * vc * s * 0.25 * (2.0 + 3.0 * p - p2 * p)
            g = cb * s * (p2 * p - p) + vc * (w * 0.75 * (1.0 - pc * pc) - dp * s * 0.75 * (1.0 - p2))
            # upper faces: energy and gradient; sf = 2 psi_face where the face exists, else 0
            d = phi[i + 1, k] - p
            sf = ac * active[i + 1, k] * (s + psi[i + 1, k])
            e_grad += 0.25 * cr * sf * d * d
            g -= 0.5 * cr * sf * d
            d = phi[i, k + 1] - p
            sf = ac * active[i, k + 1] * (s + psi[i, k + 1])
            e_grad += 0.25 * cz * sf * d * d
            g -= 0.5 * cz * sf * d
            # lower faces: gradient only
            g -= 0.5 * crm * active[i - 1, k] * (s + psi[i - 1, k]) * (phi[i - 1, k] - p)
            g -= 0.5 * cz * active[i, k - 1] * (s + psi[i, k - 1]) * (phi[i, k - 1] - p)
            grad[i, k] = ac * g
        for k in range(0, nz, max(nz - 1, 1) if interior else 1):
            if active[i, k]:
                eb, eg, ew, vv, g = _axisym_energy_cell(phi, psi, wall, active, i, k, vc, cr, crm, cz, cb, dp)
                e_bulk += eb
                e_grad += eg
                e_wall += ew
                vol += vv
                grad[i, k] = g
            else:
                grad[i, k] = 0.0
    return e_bulk, e_grad, e_wall, vol


@nb.njit(**_STENCIL_OPTS_2D)
def axisym_volume_gradient(phi, psi, active, h, out):
    """V_h = sum 2 pi r_i h^2 psi h(phi) and its gradient (into ``out``) on the (r, z) grid
    (branch-free: the mask enters as a factor)."""
    nr, nz = phi.shape
    vol = 0.0
    for i in range(nr):
        vc = TWO_PI * (i + 0.5) * h * h * h
        for k in range(nz):
            ac = vc * active[i, k]
            p = phi[i, k]
            s = psi[i, k]
            vol += ac * s * 0.25 * (2.0 + 3.0 * p - p * p * p)
            out[i, k] = ac * s * 0.75 * (1.0 - p * p)
    return vol


@nb.njit(**_OPTS_2D)
def axisym_psi_derivative_weight(phi, psi, active, h, kappa, eps, dp, out):
    r"""d Omega_h / d psi_c on the (r, z) grid (into ``out``):
    V_c [kappa W(phi_c)/eps - dp h(phi_c)] + sum_{faces of c} (area/h) kappa eps (phi_b - phi_c)^2 / 4."""
    nr, nz = phi.shape
    for i in range(nr):
        vc = TWO_PI * (i + 0.5) * h * h * h
        cr = 0.25 * TWO_PI * (i + 1.0) * h * kappa * eps
        crm = 0.25 * TWO_PI * i * h * kappa * eps
        cz = 0.25 * TWO_PI * (i + 0.5) * h * kappa * eps
        for k in range(nz):
            if not active[i, k]:
                out[i, k] = 0.0
                continue
            p = phi[i, k]
            p2 = p * p
            a = vc * (kappa / eps * 0.25 * (1.0 - p2) * (1.0 - p2) - dp * 0.25 * (2.0 + 3.0 * p - p2 * p))
            if i + 1 < nr and active[i + 1, k]:
                a += cr * (phi[i + 1, k] - p) ** 2
            if i > 0 and active[i - 1, k]:
                a += crm * (phi[i - 1, k] - p) ** 2
            if k + 1 < nz and active[i, k + 1]:
                a += cz * (phi[i, k + 1] - p) ** 2
            if k > 0 and active[i, k - 1]:
                a += cz * (phi[i, k - 1] - p) ** 2
            out[i, k] = a


@nb.njit(**_OPTS_2D)
def axisym_sphere_force(phi, psi, active, dpsi_weight, z0, h, center_z, radius, cos_theta, sigma, wall_width):
    r"""Axial virtual-work force F_z = -d Omega_h / d z_s on a sphere centred on the axis at ``center_z``:
    the z-component of :func:`sphere_force` with cell volumes 2 pi r_i h^2 (the radial components
    cancel by symmetry)."""
    nr, nz = phi.shape
    r2 = np.sqrt(2.0)
    fz = 0.0
    for i in range(nr):
        r = (i + 0.5) * h
        vc = TWO_PI * r * h * h
        for k in range(nz):
            if not active[i, k]:
                continue
            z = z0 + (k + 0.5) * h - center_z
            rr = np.sqrt(r * r + z * z)
            u = (rr - radius) / (r2 * wall_width)
            if abs(u) > 20.0:
                continue            # 1 - tanh^2 < 2e-17: nothing of this sphere's wall reaches the cell
            t = np.tanh(u)
            s1 = -(1.0 - t * t) / (2.0 * r2 * wall_width)
            s2 = (1.0 - t * t) * t / (2.0 * wall_width * wall_width)
            p = min(max(phi[i, k], -1.0), 1.0)
            hp = 0.25 * (2.0 + 3.0 * p - p * p * p)
            dpsi = s1 if psi[i, k] > 0.0 else 0.0
            dw = -sigma * cos_theta * s2
            fz += -(dpsi_weight[i, k] * dpsi + vc * hp * dw) * z / rr
    return fz


# -- the L-BFGS iteration on the (r, z) grid, fused into one compiled loop.
# On 10^3-10^4 cells a vector kernel's call costs more than its work (a few microseconds each, ~20 calls
# per iteration); this loop runs whole blocks of iterations between two convergence checks.  It is the
# iteration of phasefield.solvers.lbfgs.relax_lbfgs (single volume constraint or fixed pressure),
# operation for operation; that Python loop is its reference (tests/test_axisymmetric.py).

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
    for it in range(max_newton):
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
def axisym_lbfgs_iterations(phis, gps, nus, cur, S, Y, rho, ring_state, state, objectives, n_iter,
                            psi, wall, active, h, kappa, eps, dp, v0, fixed, dm, dm2, sqrt_d, g, n, d, step,
                            memory, max_step):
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
            _axisym_evaluate(trial, gp_t, nu_t, psi, wall, active, h, kappa, eps, dp, fixed, have_n, dm, dm2, g,
                             n, trial_state)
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


# -- the sharp meniscus of the shape measures (phasefield.analysis.contact) -------------

@nb.njit(cache=True, nogil=True)
def _meridian_rates(r, a, curvature):
    return np.cos(a), np.sin(a), curvature - np.sin(a) / max(r, 1e-12)


@nb.njit(cache=True, nogil=True)
def meridian_crossings(beta, theta, curvature, R, radii, ds, max_steps, out):
    r"""Polar angle at which each Young-Laplace meridian crosses the shells ``radii`` (into ``out``,
    (n, K), NaN where a shell is not reached).

    Meridian i starts on the sphere of radius ``R`` (centre at the origin, pole along -z) at polar
    angle :math:`\beta_i` with inclination :math:`a = \beta_i + \theta_i` and is integrated outward
    (arc-length step ``-ds``, classical RK4, at most ``max_steps``) along
    :math:`dr/ds = \cos a,\ dz/ds = \sin a,\ da/ds = \kappa - \sin a / r` (:math:`\kappa` =
    ``curvature`` = dp / sigma); a crossing is interpolated linearly in the polar angle between the
    two steps that bracket it.  A meridian stops when it reaches r <= 0 or a non-finite point, or
    once it has crossed the last shell (the shells increase outward)."""
    n, K = beta.size, radii.size
    h = -ds
    for i in range(n):
        for k in range(K):
            out[i, k] = np.nan
        r = R * np.sin(beta[i])
        z = -R * np.cos(beta[i])
        a = beta[i] + theta[i]
        rho0 = np.hypot(r, z)
        al0 = np.arctan2(r, -z)
        for _ in range(max_steps):
            k1r, k1z, k1a = _meridian_rates(r, a, curvature)
            k2r, k2z, k2a = _meridian_rates(r + 0.5 * h * k1r, a + 0.5 * h * k1a, curvature)
            k3r, k3z, k3a = _meridian_rates(r + 0.5 * h * k2r, a + 0.5 * h * k2a, curvature)
            k4r, k4z, k4a = _meridian_rates(r + h * k3r, a + h * k3a, curvature)
            r = r + h / 6 * (k1r + 2 * k2r + 2 * k3r + k4r)
            z = z + h / 6 * (k1z + 2 * k2z + 2 * k3z + k4z)
            a = a + h / 6 * (k1a + 2 * k2a + 2 * k3a + k4a)
            rho = np.hypot(r, z)
            al = np.arctan2(r, -z)
            if not (r > 0 and np.isfinite(rho)):
                break
            for k in range(K):
                if rho0 < radii[k] <= rho and np.isnan(out[i, k]):
                    t = (radii[k] - rho0) / (rho - rho0)
                    out[i, k] = al0 + t * (al - al0)
            rho0, al0 = rho, al
            if not np.isnan(out[i, K - 1]):
                break
    return out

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
    (:func:`_energy_cell`).
    """
    nx, ny, nz = phi.shape
    h3 = h * h * h
    cg = h * kappa * eps          # face coefficient, times psi_face
    cb = h3 * kappa / eps
    parts = np.zeros((nx, 4))     # per-plane partial sums: a reduction numba's prange accepts
    for i in nb.prange(nx):
        e_bulk = 0.0
        e_grad = 0.0
        e_wall = 0.0
        vol = 0.0
        for j in range(ny):
            interior = 0 < i < nx - 1 and 0 < j < ny - 1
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
                d = phi[i, j, k + 1] - p
                sf = ac * active[i, j, k + 1] * (s + psi[i, j, k + 1])
                e_grad += 0.25 * cg * sf * d * d
                g -= 0.5 * cg * sf * d
                # lower faces: gradient only (their energy is the lower cell's)
                g -= 0.5 * cg * active[i - 1, j, k] * (s + psi[i - 1, j, k]) * (phi[i - 1, j, k] - p)
                g -= 0.5 * cg * active[i, j - 1, k] * (s + psi[i, j - 1, k]) * (phi[i, j - 1, k] - p)
                g -= 0.5 * cg * active[i, j, k - 1] * (s + psi[i, j, k - 1]) * (phi[i, j, k - 1] - p)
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
        parts[i, 0] = e_bulk
        parts[i, 1] = e_grad
        parts[i, 2] = e_wall
        parts[i, 3] = vol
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


@nb.njit(**_OPTS_2D)
def axisym_energy_gradient(phi, psi, wall, active, h, kappa, eps, dp, grad):
    """Omega_h and its gradient on the (r, z) grid (into ``grad``); returns (E_bulk, E_gradient, E_wall, V)
    as :func:`energy_gradient`, with cell volumes 2 pi r_i h^2 and face areas as above."""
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
        for k in range(nz):
            if not active[i, k]:
                grad[i, k] = 0.0
                continue
            p = phi[i, k]
            s = psi[i, k]
            p2 = p * p
            hp = 0.25 * (2.0 + 3.0 * p - p2 * p)
            dhp = 0.75 * (1.0 - p2)
            if p > 1.0:
                hw, dhw = 1.0, 0.0
            elif p < -1.0:
                hw, dhw = 0.0, 0.0
            else:
                hw, dhw = hp, dhp
            e_bulk += cb * s * 0.25 * (1.0 - p2) * (1.0 - p2)
            e_wall += vc * wall[i, k] * hw
            vol += vc * s * hp
            g = cb * s * (p2 * p - p) + vc * (wall[i, k] * dhw - dp * s * dhp)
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
            grad[i, k] = g
    return e_bulk, e_grad, e_wall, vol


@nb.njit(**_OPTS_2D)
def axisym_volume_gradient(phi, psi, active, h, out):
    """V_h = sum 2 pi r_i h^2 psi h(phi) and its gradient (into ``out``) on the (r, z) grid."""
    nr, nz = phi.shape
    vol = 0.0
    for i in range(nr):
        vc = TWO_PI * (i + 0.5) * h * h * h
        for k in range(nz):
            if active[i, k]:
                p = phi[i, k]
                s = psi[i, k]
                vol += vc * s * 0.25 * (2.0 + 3.0 * p - p * p * p)
                out[i, k] = vc * s * 0.75 * (1.0 - p * p)
            else:
                out[i, k] = 0.0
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
            t = np.tanh(u)
            s1 = -(1.0 - t * t) / (2.0 * r2 * wall_width)
            s2 = (1.0 - t * t) * t / (2.0 * wall_width * wall_width)
            p = min(max(phi[i, k], -1.0), 1.0)
            hp = 0.25 * (2.0 + 3.0 * p - p * p * p)
            dpsi = s1 if psi[i, k] > 0.0 else 0.0
            dw = -sigma * cos_theta * s2
            fz += -(dpsi_weight[i, k] * dpsi + vc * hp * dw) * z / rr
    return fz

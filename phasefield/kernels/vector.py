"""Vector algebra of the L-BFGS iteration on flat views of the grid arrays.

numpy's ``y += a * x`` allocates a temporary and runs on one core; these run in place on all cores
(:data:`PARALLEL`), or serially for small grids (:data:`SERIAL`)."""

from __future__ import annotations

import types

import numba as nb
import numpy as np

from ._options import _OPTS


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


@nb.njit(**_OPTS)
def cell_volume_gradient(phi, weight, out):
    """V = sum_i w_i h(phi_i) and dV/dphi_i = w_i h'(phi_i) (into ``out``), with h(phi) = (2 + 3 phi -
    phi^3)/4 the liquid fraction, over a flat list of cells of weights ``weight`` (h^3 psi on the 3-D
    grid): the volume of the cells of a narrow band (:class:`phasefield.discrete.NarrowBand`)."""
    vol = 0.0
    for i in nb.prange(phi.size):
        p = phi[i]
        vol += weight[i] * 0.25 * (2.0 + 3.0 * p - p * p * p)
        out[i] = weight[i] * 0.75 * (1.0 - p * p)
    return vol


@nb.njit(**_OPTS)
def clipped_fraction_gradients(phi, weights, values, out):
    r"""For every row k of ``weights`` (shape (K, n)): ``values[k]`` = sum_i w_ki h(clip(phi_i)) and
    ``out[k, i]`` = w_ki h'(clip(phi_i)), h the liquid fraction, clip to [-1, 1] as in the wall term: the
    diffuse wetted areas of pinned lines and their gradients
    (:func:`phasefield.solvers.constraints.wetted_area_values`), over flat arrays."""
    for k in range(weights.shape[0]):
        s = 0.0
        for i in nb.prange(phi.size):
            p = min(1.0, max(-1.0, phi[i]))
            w = weights[k, i]
            s += w * 0.25 * (2.0 + 3.0 * p - p * p * p)
            out[k, i] = w * 0.75 * (1.0 - p * p)
        values[k] = s


@nb.njit(**_OPTS)
def gather(source, index, out):
    """out <- source[index] for flat arrays (numpy's take runs on one core)."""
    for i in nb.prange(index.size):
        out[i] = source[index[i]]


@nb.njit(**_OPTS)
def scatter(target, index, values):
    """target[index] <- values for flat arrays and distinct indices."""
    for i in nb.prange(index.size):
        target[index[i]] = values[i]


#: cells per block of :func:`region_sums` (each block's partial sums, then the blocks' in order: the same
#: result for any number of threads)
REGION_BLOCK = 32768


@nb.njit(**_OPTS)
def region_sums(regions, values, n):
    """sum_i values_i over the cells i of each region r = regions_i (0..n-1): numpy's
    ``bincount(regions, weights=values, minlength=n)`` for flat arrays (one volume per body), threaded."""
    size = regions.size
    blocks = (size + REGION_BLOCK - 1) // REGION_BLOCK
    parts = np.zeros((blocks, n))
    for b in nb.prange(blocks):
        for i in range(b * REGION_BLOCK, min(size, (b + 1) * REGION_BLOCK)):
            parts[b, regions[i]] += values[i]
    out = np.zeros(n)
    for b in range(blocks):
        for r in range(n):
            out[r] += parts[b, r]
    return out


def _serial_twin(kernel):
    """``kernel`` compiled without ``parallel`` (its ``prange`` runs as ``range``), under its own name so
    that the two versions keep separate cache entries."""
    f = kernel.py_func
    twin = types.FunctionType(f.__code__, f.__globals__, f.__name__ + "_serial", f.__defaults__, f.__closure__)
    twin.__qualname__ = f.__qualname__ + "_serial"
    twin.__doc__ = f.__doc__
    return nb.njit(parallel=False, fastmath=False, cache=True, nogil=True)(twin)


_VECTOR_KERNELS = (
    "dot",
    "axpy",
    "axpy_dot",
    "scaled_combination",
    "lincomb",
    "axpy_weighted",
    "weighted_dots",
    "max_abs",
    "clipped_fraction_gradients",
)

#: the solvers' vector kernels, threaded (3-D grids) ...
PARALLEL = types.SimpleNamespace(**{name: globals()[name] for name in _VECTOR_KERNELS})
#: ... and serial, for grids of 10^3-10^5 cells (the (r, z) grid): there a parallel region costs more to
#: start than its work, and threads that wait by spinning make it far worse when other processes share
#: the cores (a 0.05 s (r, z) solve took 7-20 s with 2 threads beside a busy 3-D run, 2026-12-16); a
#: process that never starts one does not launch numba's threads at all
SERIAL = types.SimpleNamespace(**{name: _serial_twin(globals()[name]) for name in _VECTOR_KERNELS})

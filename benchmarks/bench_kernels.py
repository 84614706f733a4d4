"""Achieved memory bandwidth of the numba kernels against a STREAM-like triad measured in the same run.

Every kernel here streams its arrays once per call, so its speed is set by memory bandwidth, not by
arithmetic.  The figure of merit is the bandwidth a kernel achieves, counting the bytes it must move
at least (each array read or written once; neighbours of a stencil come from cache), divided by the
bandwidth of the triad a = b + s c (24 bytes per element, as STREAM counts it) on arrays of the same
size, timed by the same numba threading layer in the same process.

    python benchmarks/bench_kernels.py                  # 256^3 cells (134 MB per float64 array)
    python benchmarks/bench_kernels.py --n 128          # 16.8 MB arrays: partly cache-resident

Bytes are counted as STREAM counts them: each array read or written once, no write-allocate.  A
kernel that writes a fresh array (the triad, lincomb) moves a hidden extra 8 bytes per element for
the write-allocate; one that updates in place (axpy) does not, so it can exceed 100% of the triad.
Use arrays larger than the last-level cache; the default needs about 1 GB.  A reference row times the
stencil's loads and stores without its arithmetic (``stencil_access``): the part of the triad that access
pattern reaches here.  Each timing is the best of ``--repeat`` rounds (the triad and every kernel once a round) after a warm-up
(JIT compilation excluded); the best rather than the mean because other processes only slow a call.

It prints the table of docs/performance.md, "Kernel speed".  Cost: under a minute on 2 cores at 256^3 (each timed call
is 10-50 ms; most of the run compiles the kernels and fills the arrays).
"""

from __future__ import annotations

import argparse
import sys
import time

import numba as nb
import numpy as np

from phasefield import kernels


@nb.njit(parallel=True, cache=True)
def triad(a, b, c, s):
    """a <- b + s c (STREAM triad)."""
    for i in nb.prange(a.size):
        a[i] = b[i] + s * c[i]


@nb.njit(parallel=True, cache=True, fastmath={"reassoc", "contract", "nsz"})
def stencil_access(phi, psi, wall, active, grad):
    """The loads and stores of ``kernels.energy_gradient`` (phi and psi at the cell and its five
    neighbours i +- 1, j +- 1, k + 1, wall and the mask at the cell, grad written; the same blocks of
    ``kernels.STENCIL_ROWS`` rows per thread) with one add per load instead of the physics: the speed
    that access pattern allows on this machine, a reference for the stencil's ratio to the triad."""
    nx, ny, nz = phi.shape
    rows = kernels.STENCIL_ROWS
    blocks = (ny + rows - 1) // rows
    parts = np.zeros(blocks)
    for b in nb.prange(blocks):
        acc = 0.0
        for i in range(1, nx - 1):
            for j in range(max(1, b * rows), min(ny - 1, (b + 1) * rows)):
                for k in range(1, nz - 1):
                    g = (
                        phi[i + 1, j, k]
                        + phi[i - 1, j, k]
                        + phi[i, j + 1, k]
                        + phi[i, j - 1, k]
                        + phi[i, j, k + 1]
                        + phi[i, j, k] * psi[i, j, k]
                        + psi[i + 1, j, k]
                        + psi[i - 1, j, k]
                        + psi[i, j + 1, k]
                        + psi[i, j - 1, k]
                        + psi[i, j, k + 1]
                        + wall[i, j, k] * active[i, j, k]
                    )
                    acc += g
                    grad[i, j, k] = g
        parts[b] = acc
    return parts.sum()


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=256, help="cells per axis of the cubic test grid")
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)
    n = args.n
    shape = (n, n, n)
    cells = n**3
    rng = np.random.default_rng(0)
    phi = rng.uniform(-1, 1, shape)
    psi = rng.uniform(0, 1, shape)
    wall = rng.uniform(-1, 1, shape)
    active = np.ones(shape, np.uint8)
    grad, out, w = np.empty(shape), np.empty(shape), rng.uniform(0.5, 1, shape)
    x, y, z = (rng.uniform(-1, 1, cells) for _ in range(3))
    h, kappa, eps = 0.01, 1.06, 0.015
    # float32 copies: the kernels as the L-BFGS memory uses them (axpy_dot with float32 s and y), and the
    # stencil on a float32 field (not used by the solver: the upside a float32 field would have)
    x32, y32, z32 = (v.astype(np.float32) for v in (x, y, z))
    phi32, psi32, wall32, grad32 = (v.astype(np.float32) for v in (phi, psi, wall, grad))

    triad_call = lambda: triad(x, y, z, 0.5)  # noqa: E731
    # (name, call, bytes moved at least: 8 per float64 (4 per float32) array read or written, 1 per uint8 mask)
    cases = [
        (
            "energy_gradient",
            lambda: kernels.energy_gradient(phi, psi, wall, active, h, kappa, eps, 0.0, grad),
            8 * 4 + 1,
        ),
        (
            "energy_gradient float32",
            lambda: kernels.energy_gradient(phi32, psi32, wall32, active, h, kappa, eps, 0.0, grad32),
            4 * 4 + 1,
        ),
        ("volume_gradient", lambda: kernels.volume_gradient(phi, psi, active, h, out), 8 * 3 + 1),
        (
            "psi_derivative_weight",
            lambda: kernels.psi_derivative_weight(phi, psi, active, h, kappa, eps, 0.0, out),
            8 * 3 + 1,
        ),
        ("dot", lambda: kernels.dot(x, y), 16),
        ("axpy", lambda: kernels.axpy(x, 1e-9, y), 24),
        ("axpy_dot", lambda: kernels.axpy_dot(x, 1e-9, y, z), 32),
        ("axpy_dot float32 s, y", lambda: kernels.axpy_dot(x, 1e-9, y32, z32), 24),
        ("lincomb", lambda: kernels.lincomb(x, y, 0.5, z), 24),
        ("scaled_combination", lambda: kernels.scaled_combination(x, y, 0.5, z, w.ravel()), 32),
        ("weighted_dots", lambda: kernels.weighted_dots(x, y, z), 24),
        ("max_abs", lambda: kernels.max_abs(x), 8),
    ]
    # rounds: the triad and every kernel once per round, so a slow spell of the machine (another
    # process) hits both; each keeps its best time
    access_call = lambda: stencil_access(phi, psi, wall, active, grad)  # noqa: E731
    calls = [triad_call, access_call] + [c for _, c, _ in cases]
    for call in calls:
        call()  # warm-up: compilation, page faults
    best = np.full(len(calls), np.inf)
    for _ in range(args.repeat):
        for m, call in enumerate(calls):
            t0 = time.perf_counter()
            call()
            best[m] = min(best[m], time.perf_counter() - t0)
    t_triad, t_access = best[0], best[1]
    stream = 24 * cells / t_triad
    print(f"grid {n}^3 = {cells:,} cells, numba threads {nb.get_num_threads()}, best of {args.repeat} rounds")
    print(f"STREAM-like triad: {stream / 1e9:6.2f} GB/s ({t_triad * 1e3:.2f} ms)")
    print(f"{'kernel':26s} {'time/ms':>9s} {'ns/cell':>8s} {'bytes/cell':>10s} {'GB/s':>7s} {'of triad':>8s}")
    ratios = []
    for (name, _call, nbytes), t in zip(cases, best[2:]):
        bw = nbytes * cells / t
        ratios.append(bw / stream)
        print(f"{name:26s} {t * 1e3:9.2f} {t / cells * 1e9:8.2f} {nbytes:10d} {bw / 1e9:7.2f} {bw / stream:8.0%}")
    print(f"median ratio to the triad: {np.median(ratios):.0%} (target >= 60%)")
    bw_access = 33 * cells / t_access
    print(
        f"reference: the stencil's access pattern without its arithmetic (stencil_access): {t_access * 1e3:.2f} ms, "
        f"{bw_access / 1e9:.2f} GB/s, {bw_access / stream:.0%} of the triad; energy_gradient takes "
        f"{t_access / best[2]:.0%} of its speed"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Binary dilation on the 3-D grid, the narrow band's (scipy.ndimage's is serial and walks the whole box once
per iteration through a generic structuring element), and the connected components of a mask (the liquid
bodies', the wet caps'), without scipy.ndimage's import."""

from __future__ import annotations

import numba as nb
import numpy as np

from ._options import _OPTS


@nb.njit(inline="always")
def _tested(cur, allowed, out, i, j, k):
    """:func:`_dilate_once` at one cell, testing that each neighbour exists."""
    nx, ny, nz = cur.shape
    near = 0
    if i > 0:
        near |= cur[i - 1, j, k]
    if i + 1 < nx:
        near |= cur[i + 1, j, k]
    if j > 0:
        near |= cur[i, j - 1, k]
    if j + 1 < ny:
        near |= cur[i, j + 1, k]
    if k > 0:
        near |= cur[i, j, k - 1]
    if k + 1 < nz:
        near |= cur[i, j, k + 1]
    out[i, j, k] = cur[i, j, k] | (allowed[i, j, k] & near)


@nb.njit(**_OPTS)
def _dilate_once(cur, allowed, out):
    """out = cur | (allowed & any face neighbour of cur) (6-connected; nothing beyond the box), on uint8
    arrays of 0 and 1: away from the box boundary the inner loop has no branch and vectorises."""
    nx, ny, nz = cur.shape
    for i in nb.prange(nx):
        for j in range(ny):
            if 0 < i < nx - 1 and 0 < j < ny - 1 and nz > 2:
                for k in range(1, nz - 1):
                    near = (
                        cur[i - 1, j, k]
                        | cur[i + 1, j, k]
                        | cur[i, j - 1, k]
                        | cur[i, j + 1, k]
                        | cur[i, j, k - 1]
                        | cur[i, j, k + 1]
                    )
                    out[i, j, k] = cur[i, j, k] | (allowed[i, j, k] & near)
                _tested(cur, allowed, out, i, j, 0)
                _tested(cur, allowed, out, i, j, nz - 1)
            else:
                for k in range(nz):
                    _tested(cur, allowed, out, i, j, k)


def dilate(mask, iterations=1, allowed=None) -> np.ndarray:
    """``mask`` grown ``iterations`` times by one face neighbour, each time only into the cells of ``allowed``
    (every cell when None): scipy.ndimage.binary_dilation(mask, iterations=iterations, mask=allowed) with the
    6-connected structure, or mask itself where a cell of it is outside ``allowed``.  Returns a new boolean
    array."""
    cur = np.asarray(mask, dtype=bool).astype(np.uint8)
    ok = np.ones(cur.shape, dtype=np.uint8) if allowed is None else np.asarray(allowed, dtype=bool).astype(np.uint8)
    out = np.empty_like(cur)
    for _ in range(int(iterations)):
        _dilate_once(cur, ok, out)
        cur, out = out, cur
    return cur.view(bool)


@nb.njit(cache=True, nogil=True, inline="always")
def _root(parent, a):
    """The root of cell a's tree, halving the path on the way (union-find)."""
    while parent[a] != a:
        parent[a] = parent[parent[a]]
        a = parent[a]
    return a


@nb.njit(cache=True, nogil=True)
def _label(mask, box, labels):
    """:func:`label` on a uint8 array of 0 and 1 (3-D): returns n."""
    nx, ny, nz = mask.shape
    parent = np.arange(nx * ny * nz)
    reach = 1 if box else 0
    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                if not mask[i, j, k]:
                    continue
                a = (i * ny + j) * nz + k
                # the neighbours already visited in C order: those before (i, j, k)
                for di in range(-1, 1):
                    for dj in range(-1, 2):
                        for dk in range(-1, 2):
                            if not (di < 0 or (di == 0 and (dj < 0 or (dj == 0 and dk < 0)))):
                                continue
                            if abs(di) + abs(dj) + abs(dk) > 1 and not reach:
                                continue
                            ii, jj, kk = i + di, j + dj, k + dk
                            if ii < 0 or jj < 0 or jj >= ny or kk < 0 or kk >= nz or not mask[ii, jj, kk]:
                                continue
                            ra, rb = _root(parent, a), _root(parent, (ii * ny + jj) * nz + kk)
                            if ra != rb:
                                # the earlier root stays: a component's root is its first cell
                                parent[max(ra, rb)] = min(ra, rb)
    n = 0
    number = np.zeros(nx * ny * nz, np.int32)
    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                if not mask[i, j, k]:
                    labels[i, j, k] = 0
                    continue
                r = _root(parent, (i * ny + j) * nz + k)
                if number[r] == 0:
                    n += 1
                    number[r] = n
                labels[i, j, k] = number[r]
    return n


def label(mask, box=False):
    """(labels, n): the connected components of the 2-D or 3-D ``mask`` numbered 1..n in the order of their
    first cell in C order, 0 outside: scipy.ndimage.label, connected through faces or, with ``box``, through
    every neighbour (the 3^d structure).  Union-find in one C-order pass, then a second that numbers the
    roots (each the first cell of its component, since a union keeps the earlier root)."""
    mask = np.asarray(mask, dtype=bool)
    cube = mask.reshape((1,) * (3 - mask.ndim) + mask.shape).astype(np.uint8)
    labels = np.empty(cube.shape, np.int32)
    n = _label(cube, bool(box), labels)
    return labels.reshape(mask.shape), int(n)

"""Binary dilation on the 3-D grid, the narrow band's (scipy.ndimage's is serial and walks the whole box once
per iteration through a generic structuring element)."""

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

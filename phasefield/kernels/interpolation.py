"""Trilinear interpolation of a cell-centred 3-D field at arbitrary points (the shape measures' and the
surface normals' samples; scipy.ndimage.map_coordinates at order 1 runs on one core)."""

from __future__ import annotations

import numba as nb
import numpy as np

from ._options import _OPTS


@nb.njit(cache=True, nogil=True, inline="always")
def _cell(x, n, clamp):
    """(inside?, lower index, fraction) of the fractional index x on an axis of n cells."""
    if clamp:
        x = min(max(x, 0.0), n - 1.0) if x == x else x  # NaN stays NaN
    elif not (0.0 <= x <= n - 1.0):  # NaN too: outside
        return False, 0, 0.0
    i = min(int(np.floor(x)), max(n - 2, 0)) if x == x else 0
    return True, i, x - i


@nb.njit(**_OPTS)
def trilinear(field, coords, cval, clamp, out):
    r"""``field`` (nx, ny, nz) at the fractional indices ``coords`` (m, 3) into ``out`` (m,), trilinear:

    .. math:: f(x) = \sum_{a,b,c\in\{0,1\}} w_a(t_x) w_b(t_y) w_c(t_z)\, f_{i+a,j+b,k+c},\quad
              w_0(t) = 1 - t,\ w_1(t) = t,

    with :math:`i = \min(\lfloor x\rfloor, n_x - 2)` and :math:`t_x = x - i`.  A point outside
    :math:`[0, n-1]` along an axis, or with a NaN index, is ``cval`` (scipy's ``mode="constant"``); with
    ``clamp`` it is moved onto the nearest face first (``mode="nearest"``; a NaN index then gives NaN)."""
    nx, ny, nz = field.shape
    for p in nb.prange(coords.shape[0]):
        okx, i, tx = _cell(coords[p, 0], nx, clamp)
        oky, j, ty = _cell(coords[p, 1], ny, clamp)
        okz, k, tz = _cell(coords[p, 2], nz, clamp)
        if not (okx and oky and okz):
            out[p] = cval
            continue
        i1, j1, k1 = min(i + 1, nx - 1), min(j + 1, ny - 1), min(k + 1, nz - 1)
        c00 = field[i, j, k] * (1.0 - tx) + field[i1, j, k] * tx
        c10 = field[i, j1, k] * (1.0 - tx) + field[i1, j1, k] * tx
        c01 = field[i, j, k1] * (1.0 - tx) + field[i1, j, k1] * tx
        c11 = field[i, j1, k1] * (1.0 - tx) + field[i1, j1, k1] * tx
        c0 = c00 * (1.0 - ty) + c10 * ty
        c1 = c01 * (1.0 - ty) + c11 * ty
        out[p] = c0 * (1.0 - tz) + c1 * tz
    return out

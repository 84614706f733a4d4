"""Binary masks on a lattice: dilation, erosion and opening by the face (cross) or the full (box)
neighbourhood.

The liquid bodies (:mod:`phasefield.analysis.topology`), the wet caps of the shape measures
(:mod:`phasefield.analysis.contact`) and the initial box (:mod:`phasefield.grid`) need these on masks
of up to a few million cells, once per state.  They are scipy.ndimage's operations (``binary_dilation``,
``binary_erosion``, ``binary_opening``, with cells beyond the array counted as False; the tests compare
them) in plain numpy slicing, so that a run does without scipy.ndimage's import.  The narrow band's
dilation of the whole grid, every rebuild, and the connected components are compiled
(:func:`phasefield.kernels.dilate`, :func:`phasefield.kernels.label`).
"""

from __future__ import annotations

import numpy as np


def _shifted(mask, axis, step, combine):
    """``combine`` of ``mask`` and ``mask`` moved by one cell along ``axis`` (step +1 or -1), the cells
    beyond the array False: out[i] = combine(mask[i], mask[i - step]) (a new array)."""
    out = mask.copy()
    n = mask.shape[axis]
    if n < 2:
        if combine is np.logical_and:
            out[...] = False
        return out
    src = [slice(None)] * mask.ndim
    dst = [slice(None)] * mask.ndim
    if step > 0:
        dst[axis], src[axis] = slice(1, None), slice(None, -1)
        edge = 0
    else:
        dst[axis], src[axis] = slice(None, -1), slice(1, None)
        edge = n - 1
    combine(out[tuple(dst)], mask[tuple(src)], out=out[tuple(dst)])
    if combine is np.logical_and:
        # the cell past the array's edge is False
        cut = [slice(None)] * mask.ndim
        cut[axis] = edge
        out[tuple(cut)] = False
    return out


def _step(mask, combine, box):
    """One dilation (``combine`` = or) or erosion (and) by the face neighbours, or with ``box`` by the
    full 3^d neighbourhood (separable: one pass per axis)."""
    if box:
        for axis in range(mask.ndim):
            mask = _shifted(_shifted(mask, axis, 1, combine), axis, -1, combine)
        return mask
    out = mask.copy()
    for axis in range(mask.ndim):
        for step in (1, -1):
            moved = _shifted(mask, axis, step, combine)
            combine(out, moved, out=out)
    return out


def dilate(mask, iterations=1, box=False) -> np.ndarray:
    """``mask`` dilated ``iterations`` times by its face neighbours (scipy.ndimage.binary_dilation with
    the default structure), or with ``box`` by every neighbour (the 3^d structure)."""
    out = np.asarray(mask, dtype=bool)
    for _ in range(int(iterations)):
        out = _step(out, np.logical_or, box)
    return out


def erode(mask, iterations=1, box=False) -> np.ndarray:
    """``mask`` eroded ``iterations`` times (cells beyond the array False, as binary_erosion's default
    ``border_value``), by the face neighbours or with ``box`` by every neighbour."""
    out = np.asarray(mask, dtype=bool)
    for _ in range(int(iterations)):
        out = _step(out, np.logical_and, box)
    return out


def opening(mask, box=True) -> np.ndarray:
    """The morphological opening of ``mask``: eroded, then dilated (binary_opening), by every neighbour
    by default."""
    return dilate(erode(mask, box=box), box=box)

r"""The displacement field that carries a relaxed field onto a scene whose spheres have moved
(:func:`phasefield.remap.displacement_field` states it)."""

from __future__ import annotations

import numba as nb

from ._options import _OPTS


@nb.njit(**_OPTS)
def displacement_field(distances, displacements, eps, tilt, out):
    r"""u at N points into ``out`` (N, 3), from the signed distances (n_solids, N) of the points to every
    solid and the solids' ``displacements`` (n_solids, 3):

    .. math:: u = \frac{\sum_s w_s \Delta_s}{\sum_s w_s}
              + \mathrm{tilt}\sum_{a<b} (\Delta_b - \Delta_a)\,\frac{4 w_a w_b}{(\sum_s w_s)^2},\qquad
              w_s = (\max(d_s, 0) + \epsilon)^{-2}.
    """
    n_solids, n = distances.shape
    for i in nb.prange(n):
        den = 0.0
        u0 = 0.0
        u1 = 0.0
        u2 = 0.0
        for s in range(n_solids):
            w = max(distances[s, i], 0.0) + eps
            w = 1.0 / (w * w)
            u0 += displacements[s, 0] * w
            u1 += displacements[s, 1] * w
            u2 += displacements[s, 2] * w
            den += w
        u0 /= den
        u1 /= den
        u2 /= den
        if tilt != 0.0:
            for a in range(n_solids):
                wa = max(distances[a, i], 0.0) + eps
                wa = 1.0 / (wa * wa)
                for b in range(a + 1, n_solids):
                    wb = max(distances[b, i], 0.0) + eps
                    wb = 1.0 / (wb * wb)
                    c = tilt * (4.0 * wa * wb / (den * den))
                    u0 += c * (displacements[b, 0] - displacements[a, 0])
                    u1 += c * (displacements[b, 1] - displacements[a, 1])
                    u2 += c * (displacements[b, 2] - displacements[a, 2])
        out[i, 0] = u0
        out[i, 1] = u1
        out[i, 2] = u2

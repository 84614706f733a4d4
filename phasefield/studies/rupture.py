r"""Locating where a bridge ends along a sweep: the next trial inside a bracket, and the rupture
gap extrapolated from two resolutions.

At fixed volume a pulled bridge breaks at the first of two limits: the fold of the sharp Young-Laplace
family (the largest gap with a bridge), or, before it, the onset of the antisymmetric mode that moves
liquid from one sphere to the other (:func:`phasefield.exact.unequal.antisymmetric_onset`).  Past the
onset the lowest eigenvalue of the constrained Hessian crosses zero transversally, so the secant through
the two last stable states predicts it (:func:`eigenvalue_root`, :func:`next_trial`); at the fold the
diffuse bridge breaks by topology first, at :math:`g_{fold} - g \propto \epsilon^2`, which Richardson's
extrapolation with order 2 removes (:func:`richardson_rupture`).  The sweep driver,
:func:`phasefield.studies.sweep.run_sweep`, uses these (and so the (r, z) pull-off over it,
:func:`phasefield.studies.pull_off.pull_off`).
"""

from __future__ import annotations

import dataclasses

import numpy as np

#: the refinement of the rupture probes at most this many displacements predicted by the secant of the
#: lowest eigenvalue, then bisects
MAX_GUIDED = 4
#: a predicted probe lies this fraction of the tolerance past the predicted onset
GUIDED_MARGIN = 0.45


def eigenvalue_root(lowest: dict, lo: float, hi: float) -> float | None:
    r"""Where the lowest eigenvalue of the bridge crosses zero, predicted inside the bracket (lo, hi) by
    the secant through the two last stable states tested at or below ``lo`` (None when there are not
    two, or the zero falls outside the bracket: bisect then).  Past the onset of the antisymmetric mode
    the eigenvalue crosses zero transversally, :math:`\lambda \approx \lambda'(g_c)(g - g_c)`; at a fold
    (:math:`\lambda \propto \sqrt{g_f - g}`) the diffuse bridge breaks by topology first, and the
    prediction lies beyond ``hi``.  Only stable states enter: a relaxation past the onset may have drifted
    part of the way along its unstable mode before it stopped, so the eigenvalue of an unstable state is
    not that of the symmetric branch (only its sign is)."""
    pos = [(x, v) for x, v in sorted(lowest.items()) if v > 0 and x <= lo]
    if len(pos) < 2:
        return None
    (x0, v0), (x1, v1) = pos[-2], pos[-1]
    if v1 == v0:
        return None
    root = x1 - v1 * (x1 - x0) / (v1 - v0)
    return root if lo < root < hi else None


def next_trial(lowest: dict, lo: float, hi: float, tolerance: float, guided: int) -> tuple[float, str]:
    """(displacement, kind) of the next trial in the bracket (lo, hi) of a rupture: just past the zero of
    the lowest eigenvalue predicted by :func:`eigenvalue_root` ("refinement"; at most MAX_GUIDED of
    them, ``guided`` made so far), else the midpoint ("bisection").  The refinement lands GUIDED_MARGIN
    tolerances past the prediction on the side of the larger part of the bracket: when the prediction is
    good, this trial and the next close the bracket."""
    root = eigenvalue_root(lowest, lo, hi) if guided < MAX_GUIDED else None
    if root is None:
        return 0.5 * (lo + hi), "bisection"
    a = GUIDED_MARGIN * tolerance
    return float(np.clip(root + (a if hi - root > root - lo else -a), lo + a, hi - a)), "refinement"


#: the order in the spacing of the rupture gap's error where the fold governs (module docstring)
FOLD_ORDER = 2.0


#: the coarse spacing of an extrapolated rupture, in fine spacings (8 and 14 cells per meniscus: the pair
#: whose error ratios were measured, module docstring)
EXTRAPOLATION_RATIO = 14.0 / 8.0


def richardson_rupture(fine_gap: float, coarse_gap: float, ratio: float, fold: bool) -> tuple[float, float, bool]:
    r"""(rupture gap, error estimate, extrapolated?) from the rupture gaps at two spacings h and
    ``ratio`` h.  Where the fold governs (``fold``: a change of topology ended both),

    .. math:: g = g_h + \frac{g_h - g_{rh}}{r^2 - 1}, \qquad \text{estimate } |g - g_h| ;

    otherwise (the onset of an instability, which does not converge as :math:`h^2`) :math:`g_h` as it
    is, with :math:`|g_h - g_{rh}|` as the estimate."""
    if fold:
        g = fine_gap + (fine_gap - coarse_gap) / (ratio**FOLD_ORDER - 1.0)
        return g, abs(g - fine_gap), True
    return fine_gap, abs(fine_gap - coarse_gap), False


def coarser_scene(scene, factor):
    """``scene`` with a spacing ``factor`` times larger (the same cells per interface width)."""
    g = scene.grid
    grid = dataclasses.replace(
        g,
        spacing=None if g.spacing is None else g.spacing * factor,
        interface_width=None if g.interface_width is None else g.interface_width * factor,
        cells_per_meniscus=g.cells_per_meniscus / factor,
    )
    return dataclasses.replace(scene, grid=grid)

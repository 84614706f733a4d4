r"""Volume constraints of a fixed-volume relaxation: one total volume, or one volume per liquid body.

With a single constraint :math:`V_h(\phi) = V_0` the whole liquid shares one
Lagrange multiplier (one Laplace pressure): separate bodies may exchange liquid
through the constraint, which is the equilibrium of bodies connected by a
vapour or a film, not of isolated drops.  After a bridge ruptures each piece
keeps its own liquid, so a sweep continues with one constraint per body,

.. math:: V_b(\phi) = \sum_{c \in R_b} h^3\,\psi_c\,h(\phi_c) = V_{b,0},
          \qquad b = 1 \dots m,

where the regions :math:`R_b` tile the box (each cell belongs to the nearest
body, :func:`phasefield.analysis.topology.body_regions`).  Their supports are
disjoint, so the constraint normals :math:`n_b = \nabla V_b` are orthogonal in
the solver's diagonal metric and every operation (projection of the gradient,
Newton retraction onto the constraint, multiplier :math:`\lambda_b = \Delta p_b`,
the Laplace pressure of body b) splits into independent per-region sums.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..scene import solid_ids


@dataclass
class BodyVolumes:
    """``targets[b]`` is the volume of region b; ``regions`` the region index (0..m-1) of every cell."""

    regions: np.ndarray
    targets: np.ndarray

    def __post_init__(self):
        self.regions = np.ascontiguousarray(self.regions, dtype=np.intp)
        self.targets = np.asarray(self.targets, dtype=float)
        if self.regions.size and (self.regions.min() < 0 or self.regions.max() >= len(self.targets)):
            raise ValueError("every cell must belong to one of the regions")
        self._flat = self.regions.ravel()

    @property
    def count(self) -> int:
        return len(self.targets)

    @property
    def total(self) -> float:
        return float(self.targets.sum())

    def sums(self, values: np.ndarray) -> np.ndarray:
        """sum over each region of ``values`` (grid-shaped)."""
        return np.bincount(self._flat, weights=np.ravel(values), minlength=self.count)

    def spread(self, per_region: np.ndarray) -> np.ndarray:
        """The grid-shaped field equal to ``per_region[b]`` on region b."""
        return np.asarray(per_region, float)[self.regions]


def volume_density(phi, psi, active, h) -> np.ndarray:
    r"""Per-cell liquid volume :math:`h^3\psi_c h(\phi_c)` (0 on inactive cells), as in V_h."""
    return np.where(active, h**3 * psi * 0.25 * (2.0 + 3.0 * phi - phi**3), 0.0)


def match_bodies(previous: list[dict], carried: list[dict]) -> list[float | None]:
    """Target volume of each carried body: the volume of the previous body it continues.

    Bodies are matched by the set of solids (spheres and walls) they wet (several with the same
    set: in order of volume).  ``previous`` and ``carried`` are lists of
    ``{"spheres": [...], "volume": V}``; a carried body with no counterpart
    gets None.
    """
    by_key: dict[tuple, list[int]] = {}
    for k, b in enumerate(previous):
        by_key.setdefault(tuple(solid_ids(b)), []).append(k)
    out: list[float | None] = [None] * len(carried)
    groups: dict[tuple, list[int]] = {}
    for k, b in enumerate(carried):
        groups.setdefault(tuple(solid_ids(b)), []).append(k)
    for key, ks in groups.items():
        prev = sorted(by_key.get(key, []), key=lambda k: -previous[k]["volume"])
        ks = sorted(ks, key=lambda k: -carried[k]["volume"])
        for k, p in zip(ks, prev):
            out[k] = float(previous[p]["volume"])
    return out


def components(n: int, edges) -> np.ndarray:
    """Connected-component label (0, 1, ... in order of first appearance) of each of n items joined by ``edges``."""
    parent = list(range(n))

    def root(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    for i, j in edges:
        parent[root(i)] = root(j)
    first: dict[int, int] = {}
    return np.array([first.setdefault(root(a), len(first)) for a in range(n)], dtype=np.intp)


def offset_to_volume(volume, phi: np.ndarray, v0: float, active: np.ndarray, max_offset: float = 20.0) -> float:
    r"""Move every interface of ``phi`` along its normal by one distance so that ``volume(phi)`` = ``v0``:

    .. math:: \phi \leftarrow \tanh(\operatorname{artanh}\phi + c),

    which shifts the profile :math:`\tanh(n / \sqrt{2}\epsilon)` of every interface by
    :math:`\sqrt{2}\epsilon c` along its normal n (in place on the active cells; the others stay -1;
    returns c, found by Brent's method).  A field carried onto moved spheres can hold a volume that the
    Newton retraction along :math:`\partial V/\partial\phi` cannot restore: that retraction is linear in
    :math:`\phi`, and once the interface must move by more than its width (a bridge stretched by a step
    of several widths) it overshoots past :math:`|\phi| = 1` and the first line search fails."""
    # imported on use: scipy.optimize adds about 0.2 s to start-up; only this step needs it
    from scipy.optimize import brentq

    on = active.astype(bool)
    u = np.arctanh(np.clip(phi[on], -1.0 + 1e-15, 1.0 - 1e-15))
    trial = np.array(phi)

    def excess(c):
        trial[on] = np.tanh(u + c)
        return volume(trial) - v0

    lo, hi = -1.0, 1.0
    while excess(lo) > 0 and lo > -max_offset:
        lo *= 2.0
    while excess(hi) < 0 and hi < max_offset:
        hi *= 2.0
    if excess(lo) > 0 or excess(hi) < 0:
        return 0.0  # no offset reaches v0: leave the field to the retraction
    c = brentq(excess, lo, hi, xtol=1e-14, rtol=1e-14)
    phi[on] = np.tanh(u + c)
    return c

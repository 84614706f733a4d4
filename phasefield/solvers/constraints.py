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

import copy
import dataclasses
from dataclasses import dataclass

import numpy as np

from .. import kernels
from ..geometry import solid_indicator_prime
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
        """sum over each region of ``values`` (grid-shaped; compiled and threaded,
        :func:`phasefield.kernels.region_sums`)."""
        return kernels.region_sums(self._flat, np.ascontiguousarray(values, dtype=float).ravel(), self.count)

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


def wetted_area_weight(grid, scene, solid: int) -> np.ndarray:
    r"""The weight :math:`V_c\,g_s(\mathbf x_c)` of every cell in the diffuse wetted area of ``solid``,

    .. math:: A_s(\phi) = \sum_c V_c\,g_s\,h(\bar\phi_c),\qquad g_s = -S_s'(d_s),\quad
              \bar\phi = \operatorname{clip}(\phi, -1, 1),

    the functional the wall energy multiplies: :math:`E_{wall} = -\sigma\sum_s \cos\theta_s A_s`
    (:func:`phasefield.geometry.wall_energy_density`, zero on inactive cells and where
    :math:`\psi \le 0`, as there).  :math:`V_c` is :math:`h^3`, or the ring volume of an (r, z) cell."""
    d = grid.distances(scene)[solid]
    on = grid.active.astype(bool) & (grid.psi > 0.0)
    return np.where(on, -solid_indicator_prime(d, grid.wall_width) * grid.cell_volume, 0.0)


@dataclass
class WettedAreas:
    r"""Pinned contact lines: the diffuse wetted area :math:`A_s(\phi)` of every sphere in ``solids`` held at
    ``targets`` (:func:`wetted_area_weight`; in the reduced box of the grid's mirrors).

    A contact line held by hysteresis does not move; on an axisymmetric line that is one number, the area
    it encloses.  The multiplier :math:`\mu_s` of :math:`A_s = A_{s,0}` enters the stationarity condition
    :math:`\nabla E_h - \Delta p\,\nabla V_h - \sum_s \mu_s \nabla A_s = 0` exactly where a change of the
    wall's angle would, so the pinned state is the free equilibrium at the apparent angle

    .. math:: \cos\theta_s^* = \cos\theta_s + \mu_s/\sigma

    (:meth:`apparent_cos_thetas`), with the stability of a state whose lines cannot move."""

    solids: tuple
    targets: np.ndarray

    def __post_init__(self):
        self.solids = tuple(int(s) for s in self.solids)
        self.targets = np.asarray(self.targets, dtype=float)
        if len(self.solids) != len(self.targets):
            raise ValueError("one target area per pinned solid")

    @property
    def count(self) -> int:
        return len(self.solids)

    def weights(self, grid, scene) -> np.ndarray:
        """The stacked weights (count, *grid.shape) of :func:`wetted_area_weight`."""
        return np.stack([wetted_area_weight(grid, scene, s) for s in self.solids])

    def apparent_scene(self, scene, multipliers):
        r"""``scene`` with every pinned sphere's wall at its apparent angle (degrees, clipped to [0, 180]; no
        hysteresis): the scene whose free equilibrium the pinned state is."""
        spheres = list(scene.spheres)
        for s, c in zip(self.solids, self.apparent_cos_thetas(scene, multipliers)):
            if s < len(spheres):
                angle = float(np.degrees(np.arccos(np.clip(c, -1.0, 1.0))))
                spheres[s] = dataclasses.replace(spheres[s], contact_angle=angle, receding_angle=None)
        return dataclasses.replace(scene, spheres=tuple(spheres))

    def apparent_cos_thetas(self, scene, multipliers) -> np.ndarray:
        r""":math:`\cos\theta_s + \mu_s/\sigma` of every pinned solid."""
        cos = scene.solid_cos_thetas
        return np.array([cos[s] + m / scene.surface_tension for s, m in zip(self.solids, multipliers)])


def wetted_area_values(weights, phi, out=None, vk=None):
    r""":math:`A_s(\phi)` of every stacked weight, and (into ``out``, shape of ``weights``) the gradients
    :math:`V_c g_s h'(\bar\phi_c)` (0 past the clip); ``vk`` the vector kernels to use (the solver's:
    threaded on 3-D grids, serial on (r, z) grids; None: numpy)."""
    k = len(weights)
    if vk is not None and out is not None:
        values = np.zeros(k)
        vk.clipped_fraction_gradients(phi.ravel(), weights.reshape(k, -1), values, out.reshape(k, -1))
        return values
    pc = np.clip(phi, -1.0, 1.0)
    values = weights.reshape(k, -1) @ (0.25 * (2.0 + 3.0 * pc - pc**3)).ravel()
    if out is not None:
        np.multiply(weights, 0.75 * (1.0 - pc * pc), out=out)
    return values


class PinnedProblem:
    r"""A discrete problem (:class:`~phasefield.discrete.DiscreteProblem` or
    :class:`~phasefield.axisymmetric.AxisymmetricProblem`) relaxed with pinned lines (:class:`WettedAreas`):
    its multipliers are the Laplace pressure(s), ``n_pressures`` of them, then the :math:`\mu_s`.

    Everything but :meth:`forces` is the problem's own.  The force on a pinned sphere is the virtual work of
    the Lagrangian :math:`E_h - \Delta p V_h - \sum_s \mu_s A_s`: the free force at the apparent angle
    (:meth:`WettedAreas.apparent_cos_thetas`).  The force is affine in each sphere's own
    :math:`\cos\theta_s` (only its wall term, :math:`-\sigma\cos\theta_s S_s''`, holds it), so it is the
    force with the pinned spheres at 90 degrees plus :math:`\cos\theta_s^*` times the difference the
    wall makes (the force at 0 degrees less that at 90)."""

    #: the compiled (r, z) loop holds one volume constraint only
    lbfgs_iterations = None

    def __init__(self, problem, areas: WettedAreas, n_pressures: int, bodies: bool):
        self.problem, self.areas, self.n_pressures, self.bodies = problem, areas, int(n_pressures), bool(bodies)
        scene = problem.scene
        spheres = [s for s in areas.solids if s < len(scene.spheres)]
        self._pinned_spheres = spheres

        def at(angle):
            sp = list(scene.spheres)
            for s in spheres:
                sp[s] = dataclasses.replace(sp[s], contact_angle=angle, receding_angle=None)
            view = copy.copy(problem)
            view.scene = dataclasses.replace(scene, spheres=tuple(sp))
            return view

        self._dry, self._wet = at(90.0), at(0.0)

    def __getattr__(self, name):
        return getattr(self.problem, name)

    def split(self, multipliers):
        """(pressure(s), area multipliers) of the solver's multiplier vector."""
        lam = np.atleast_1d(np.asarray(multipliers, float))
        p = lam[: self.n_pressures]
        return (p if self.bodies else float(p[0])), lam[self.n_pressures :]

    def forces(self, phi, multipliers) -> np.ndarray:
        dp, mu = self.split(multipliers)
        f = np.array(self.problem.forces(phi, dp))
        if not self._pinned_spheres:
            return f
        dry = self._dry.forces(phi, dp)
        wall = self._wet.forces(phi, dp) - dry
        cos = self.areas.apparent_cos_thetas(self.problem.scene, mu)
        for s, c in zip(self.areas.solids, cos):
            if s in self._pinned_spheres:
                f[s] = dry[s] + c * wall[s]
        return f

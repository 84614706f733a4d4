r"""Pulling two coaxial spheres apart on the (r, z) grid until their bridge breaks.

The upper sphere (the last along the axis) moves away from the lower one in steps of ``step``;
each state relaxes from the previous equilibrium (:func:`phasefield.axisymmetric.relax_coaxial`
with the previous field carried over by :func:`phasefield.axisymmetric.carry`: the liquid between
the spheres stretched, the liquid on the moving sphere moved with it, and the neck tilted by half
the step towards the moving sphere).  The bridge is broken when no liquid body wets both spheres
(the bodies of :func:`phasefield.analysis.topology.liquid_bodies` on the (r, z) plane) or no liquid
is left on the axis in the mid-gap plane; a relaxation is stopped at the first convergence check
that finds it broken (its state is not an equilibrium, only a verdict).  A bridge that is still whole
is also tested for stability (``stability=True``, the default): the lowest eigenvalue of the
constrained Hessian at the relaxed state (:func:`phasefield.solvers.stability.lowest_eigenvalue`,
started from the previous state's lowest mode); a negative one is a saddle, which the relaxation may
converge to before it drifts off, and counts as the end of the bridge, as Surface Evolver's
``eigenprobe`` does.  The rupture is then located between the last intact (bridged and stable) and
the first broken or unstable displacement, each trial starting from the last intact state, to
``tolerance``: where the secant of the lowest eigenvalue through the two last stable states predicts its
zero inside the bracket, the trials ("refinement") land just either side of that prediction and
usually close the bracket in two states (a bisection needs six for step / 64), and the rupture reported
is the predicted zero; otherwise (the fold, where a change of topology ends the bridge) the trials
bisect and the midpoint is reported.

At fixed volume a bridge breaks at the first of two limits: the fold of the sharp Young-Laplace
family (the largest gap with a bridge; a thinner neck has no equilibrium to stop at), or, before it,
the onset of the antisymmetric mode that moves liquid from one sphere to the other
(:func:`phasefield.exact.unequal.antisymmetric_onset`): past it the symmetric bridge is a saddle,
and the tilt of the carry is the perturbation that lets the relaxation leave it.  The same pull-off
runs from a scene's ``sweep:`` block with ``grid.axisymmetric: true`` (:mod:`phasefield.studies.sweep`).

Where the fold governs, the diffuse bridge breaks before it: near the fold (a saddle-node of the
bridge family) the neck radius goes as :math:`r_n \propto \sqrt{g_{fold} - g}`, and a diffuse neck
thinner than a few interface widths, :math:`r_n \approx k\epsilon`, cannot hold, so the bridge breaks at
:math:`g_{fold} - g \propto \epsilon^2`, i.e. :math:`h^2` at a fixed number of cells per width.
:func:`extrapolated_rupture` runs the pull-off at two resolutions and removes that term by Richardson's
extrapolation with order 2 (at θ = 30°, V = 0.01: -6.8%, -2.1% and -0.63% at 8, 14 and 22 cells per
meniscus, error ratios 3.2 and 3.4 against 3.1 and 2.5 for h^2); where an instability ends the bridge
first, the onset found by the stability test is reported as it is.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

import numpy as np

from .. import axisymmetric as ax
from ..analysis import topology
from ..errors import ConfigError
from ..scene import SWEEP_TILT
from .rupture import (
    EXTRAPOLATION_RATIO,
    coarser_scene,
    eigenvalue_root,
    next_trial,
    richardson_rupture,
)


@dataclass
class PullOffResult:
    """The states of a pull-off: per step displacement, gap, attractive force, Laplace pressure,
    neck radius, bridged, iterations, wall time; and the located rupture."""

    steps: list = field(default_factory=list)
    rupture_displacement: float | None = None
    rupture_gap: float | None = None
    rupture_bracket: tuple | None = None  # (last intact gap, first broken or unstable gap)
    rupture_by: str | None = None  # what ended the bridge at the bracket: "topology" or "instability"
    wall_time_s: float = 0.0

    def to_dict(self) -> dict:
        return {
            "steps": self.steps,
            "rupture_displacement": self.rupture_displacement,
            "rupture_gap": self.rupture_gap,
            "rupture_bracket": list(self.rupture_bracket) if self.rupture_bracket else None,
            "rupture_by": self.rupture_by,
            "wall_time_s": self.wall_time_s,
        }


def _joined(canonical, g, phi) -> bool:
    """Liquid on the axis in the mid-gap plane, and a liquid body that wets both spheres."""
    if ax.neck_radius(canonical, g, phi, 0, 1) is None:
        return False
    return any({0, 1} <= set(w) for w in topology.body_labels(canonical, g, phi)[1])


def is_bridged(res) -> bool:
    """Whether a relaxed (r, z) state still holds a bridge: liquid on the axis in the mid-gap plane, and a
    liquid body that wets both spheres."""
    return _joined(res.canonical, res.grid, res.phi)


def _moved(scene, frame, upper, displacement):
    spheres = list(scene.spheres)
    c = np.asarray(spheres[upper].center, float) + displacement * frame.axis
    spheres[upper] = dataclasses.replace(spheres[upper], center=tuple(float(v) for v in c))
    return dataclasses.replace(scene, spheres=tuple(spheres))


def pull_off(
    scene,
    *,
    step: float,
    max_displacement: float,
    tolerance: float | None = None,
    progress=None,
    max_step=0.05,
    tilt: float = SWEEP_TILT,
    stability: bool = True,
) -> PullOffResult:
    """Pull the upper sphere of a two-sphere coaxial ``scene`` away in steps of ``step`` up to
    ``max_displacement`` and locate the rupture to ``tolerance`` (default step / 64); see the
    module docstring.  ``progress`` (if given) is called with each step's record; ``tilt`` is that
    of the carry from state to state (:func:`phasefield.axisymmetric.carry`).  With ``stability`` the
    bridged states before the first change of topology are tested from the last one backwards until one
    is stable (and the one before it), and so is every bridged state of the refinement; without it only
    the change of topology ends the bridge.  No rupture is located when even the first state is a saddle."""
    if len(scene.spheres) != 2:
        raise ConfigError("spheres", "a pull-off moves one of two spheres")
    frame = ax.coaxial_frame(scene)
    if frame is None:
        raise ConfigError("spheres", "the two sphere centres coincide: there is no axis to pull along")
    if not step > 0 or not max_displacement > 0:
        raise ConfigError("sweep.step", "step and max_displacement must be > 0")
    tolerance = step / 64.0 if tolerance is None else float(tolerance)
    t0 = time.perf_counter()
    z = [(np.asarray(s.center) - frame.origin) @ frame.axis for s in scene.spheres]
    upper = int(np.argmax(z))
    gap0 = abs(z[1] - z[0]) - float(scene.radii.sum())
    h, eps = ax.gridmod.resolve_resolution(scene)  # kept for the whole sweep
    out = PullOffResult()
    mode = [None]  # the lowest mode of the last stability test (starts the next one)

    lowest = {}  # displacement -> lowest eigenvalue of every tested state (for the secant)

    def test(res, rec):
        """Test a bridged state's stability; updates its record; True when stable (or too large to test)."""
        st = ax.stability(res, constrained=scene.volume is not None, start=mode[0])
        if st is None:
            return True
        mode[0] = st.mode
        rec["lowest_eigenvalue"] = st.lowest
        rec["intact"] = st.stable
        lowest[rec["displacement"]] = st.lowest
        return st.stable

    def relax(displacement, start, kind, tested):
        """Relax at ``displacement`` from ``start`` = (result, its displacement); record the state (its
        stability tested when ``tested``)."""
        sc = _moved(scene, frame, upper, displacement)
        t = time.perf_counter()
        canonical = frame.canonical(sc)
        initial = ax.carry(start[0], canonical, tilt=tilt) if start is not None else None
        checked = []  # (field, joined?) at the last convergence check

        def broken(g, phi):
            joined = _joined(canonical, g, phi)
            checked[:] = [(np.array(phi), joined)]
            return not joined

        # a relaxation that has broken the bridge is stopped there: the refinement needs only the verdict
        res = ax.relax_coaxial(sc, spacing=h, interface_width=eps, initial=initial, max_step=max_step, stop=broken)
        # the last check's verdict, when it was taken on the final field (it usually is: a relaxation ends
        # at a check)
        same = checked and checked[0][0].shape == res.phi.shape and np.array_equal(checked[0][0], res.phi)
        bridged = checked[0][1] if same else is_bridged(res)
        f = 0.5 * (res.axial_forces[0] - res.axial_forces[1]) * (1.0 if upper == 1 else -1.0)
        rec = {
            "displacement": float(displacement),
            "gap": float(gap0 + displacement),
            "force": float(f),
            "laplace_pressure": float(res.laplace_pressure),
            "neck_radius": res.neck_radii.get((0, 1)),
            "bridged": bool(bridged),
            "lowest_eigenvalue": None,
            "intact": bool(bridged),
            "converged": bool(res.converged),
            "iterations": int(res.iterations),
            "kind": kind,
        }
        if tested and bridged:
            test(res, rec)
        rec["wall_time_s"] = time.perf_counter() - t
        out.steps.append(rec)
        if progress:
            progress(rec)
        return res, rec

    # the steps end at the first change of topology; the stability of the states before it is tested from
    # the last one backwards (the lowest eigenvalue falls along the pull: states before the last stable
    # one are not tested, which keeps the tests to the end of the sweep)
    res, rec = relax(0.0, None, "step", tested=False)
    if not rec["bridged"]:
        out.wall_time_s = time.perf_counter() - t0
        return out
    states = [(res, 0.0, rec)]
    lam = 0.0
    broken = None
    while lam + step <= max_displacement + 1e-12:
        lam += step
        res, rec = relax(lam, states[-1][:2], "step", tested=False)
        if rec["bridged"]:
            states.append((res, lam, rec))
        else:
            broken = lam
            break
    last = None
    ended_by = "topology"
    if stability:
        for k in range(len(states) - 1, -1, -1):
            res_k, lam_k, rec_k = states[k]
            if test(res_k, rec_k):
                last = (res_k, lam_k)
                if k > 0 and broken is not None:
                    # a second eigenvalue below the bracket, for the secant of the refinement
                    test(states[k - 1][0], states[k - 1][2])
                break
            broken, ended_by = lam_k, "instability"
    else:
        last = states[-1][:2]
    if last is not None and broken is not None:
        lo, hi = last[1], broken
        guided = 0
        while hi - lo > tolerance:
            mid, kind = next_trial(lowest, lo, hi, tolerance, guided)
            guided += kind == "refinement"
            res, rec = relax(mid, last, kind, tested=stability)
            if rec["intact"]:
                lo, last = mid, (res, mid)
            else:
                hi, ended_by = mid, ("instability" if rec["bridged"] else "topology")
        out.rupture_displacement = 0.5 * (lo + hi)
        root = eigenvalue_root(lowest, lo, hi) if ended_by == "instability" else None
        if root is not None:
            # the onset is the zero of the lowest eigenvalue (linear in the gap there), not the midpoint
            out.rupture_displacement = root
        out.rupture_gap = gap0 + out.rupture_displacement
        out.rupture_bracket = (gap0 + lo, gap0 + hi)
        out.rupture_by = ended_by
    out.wall_time_s = time.perf_counter() - t0
    return out


@dataclass
class RuptureEstimate:
    """The rupture gap of two pull-offs (:func:`extrapolated_rupture`) and its error estimate."""

    rupture_gap: float | None
    error_estimate: float | None
    extrapolated: bool
    governed_by: str | None  # "fold" (a change of topology ended both) or "instability"
    fine: PullOffResult
    coarse: PullOffResult
    ratio: float  # coarse spacing / fine spacing

    def to_dict(self) -> dict:
        return {
            "rupture_gap": self.rupture_gap,
            "error_estimate": self.error_estimate,
            "extrapolated": self.extrapolated,
            "governed_by": self.governed_by,
            "ratio": self.ratio,
            "fine": self.fine.to_dict(),
            "coarse": self.coarse.to_dict(),
        }


def extrapolated_rupture(
    scene, *, step: float, max_displacement: float, ratio: float = EXTRAPOLATION_RATIO, **kwargs
) -> RuptureEstimate:
    r"""The rupture gap of the pull-off of ``scene`` (:func:`pull_off`, with its stability test) at the
    scene's resolution and at a spacing ``ratio`` times larger, extrapolated to zero width where the fold
    governs (module docstring):

    .. math:: g = g_h + \frac{g_h - g_{rh}}{r^2 - 1}, \qquad \text{estimate } |g - g_h| ;

    where an instability ends the finer pull-off (the onset governs: the stability test finds it, and it
    does not converge as :math:`h^2`), its gap as it is, with :math:`|g_h - g_{rh}|` as the estimate.
    ``kwargs`` go to both pull-offs."""
    kwargs.setdefault("stability", True)
    fine = pull_off(scene, step=step, max_displacement=max_displacement, **kwargs)
    coarse = pull_off(coarser_scene(scene, ratio), step=step, max_displacement=max_displacement, **kwargs)
    if fine.rupture_gap is None or coarse.rupture_gap is None:
        return RuptureEstimate(fine.rupture_gap, None, False, None, fine, coarse, ratio)
    fold = kwargs["stability"] and fine.rupture_by == "topology" and coarse.rupture_by == "topology"
    g, estimate, extrapolated = richardson_rupture(fine.rupture_gap, coarse.rupture_gap, ratio, fold)
    governed = "fold" if fold else ("instability" if fine.rupture_by == "instability" else None)
    return RuptureEstimate(g, estimate, extrapolated, governed, fine, coarse, ratio)

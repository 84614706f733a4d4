"""The sharp meniscus of the shape measures (:mod:`phasefield.analysis.contact`): the meridian of a
constant-curvature surface integrated from its contact line, and where it crosses the spheres."""

from __future__ import annotations

import numba as nb
import numpy as np

from ._options import _OPTS


@nb.njit(cache=True, nogil=True)
def _meridian_rates(r, z, a, k0, kr, kz):
    return np.cos(a), np.sin(a), k0 + kr * r + kz * z - np.sin(a) / max(r, 1e-12)


@nb.njit(**_OPTS)
def meridian_crossings(beta, theta, curvature, R, radii, ds, max_steps, out):
    r"""Polar angle at which each Young-Laplace meridian crosses the shells ``radii`` (into ``out``,
    (n, K), NaN where a shell is not reached).

    Meridian i starts on the sphere of radius ``R`` (centre at the origin, pole along -z) at polar
    angle :math:`\beta_i` with inclination :math:`a = \beta_i + \theta_i` and is integrated outward
    (arc-length step ``-ds``, classical RK4, at most ``max_steps``) along
    :math:`dr/ds = \cos a,\ dz/ds = \sin a,\ da/ds = \kappa - \sin a / r`, with the curvature
    :math:`\kappa = \kappa_0 + \kappa_r r + \kappa_z z` = dp / sigma of ray i given by ``curvature[i]`` =
    (kappa_0, kappa_r, kappa_z) (uniform without gravity; linear in the position with it); a crossing is interpolated linearly in the polar angle between the
    two steps that bracket it.  A meridian stops when it reaches r <= 0 or a non-finite point, or
    once it has crossed the last shell (the shells increase outward)."""
    n, K = beta.size, radii.size
    h = -ds
    # the meridians are independent: one per thread
    for i in nb.prange(n):
        for k in range(K):
            out[i, k] = np.nan
        r = R * np.sin(beta[i])
        z = -R * np.cos(beta[i])
        a = beta[i] + theta[i]
        c0, cr, cz = curvature[i, 0], curvature[i, 1], curvature[i, 2]
        rho0 = np.hypot(r, z)
        al0 = np.arctan2(r, -z)
        for _ in range(max_steps):
            k1r, k1z, k1a = _meridian_rates(r, z, a, c0, cr, cz)
            k2r, k2z, k2a = _meridian_rates(r + 0.5 * h * k1r, z + 0.5 * h * k1z, a + 0.5 * h * k1a, c0, cr, cz)
            k3r, k3z, k3a = _meridian_rates(r + 0.5 * h * k2r, z + 0.5 * h * k2z, a + 0.5 * h * k2a, c0, cr, cz)
            k4r, k4z, k4a = _meridian_rates(r + h * k3r, z + h * k3z, a + h * k3a, c0, cr, cz)
            r = r + h / 6 * (k1r + 2 * k2r + 2 * k3r + k4r)
            z = z + h / 6 * (k1z + 2 * k2z + 2 * k3z + k4z)
            a = a + h / 6 * (k1a + 2 * k2a + 2 * k3a + k4a)
            rho = np.hypot(r, z)
            al = np.arctan2(r, -z)
            if not (r > 0 and np.isfinite(rho)):
                break
            for k in range(K):
                if rho0 < radii[k] <= rho and np.isnan(out[i, k]):
                    t = (radii[k] - rho0) / (rho - rho0)
                    out[i, k] = al0 + t * (al - al0)
            rho0, al0 = rho, al
            if not np.isnan(out[i, K - 1]):
                break
    return out

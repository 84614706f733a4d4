"""Plain-numpy twins of :mod:`phasefield.kernels` (the compiled kernels) (same signatures, same
results to rounding).  They are slow and used only in tests, to check the
compiled stencils against a transparent implementation of the same formulas.
"""

from __future__ import annotations

import numpy as np

from ..model import (
    double_well,
    double_well_prime,
    liquid_fraction,
    liquid_fraction_prime,
)


def _faces(active):
    """For each axis, the mask of faces (a, a+1) joining two active cells."""
    return [
        np.logical_and(np.take(active, range(0, n - 1), axis=ax), np.take(active, range(1, n), axis=ax))
        for ax, n in enumerate(active.shape)
    ]


def _lo_hi(a, ax):
    n = a.shape[ax]
    return np.take(a, range(0, n - 1), axis=ax), np.take(a, range(1, n), axis=ax)


def energy_gradient(phi, psi, wall, active, h, kappa, eps, dp, grad):
    act = active.astype(bool)
    h3 = h**3
    hp = liquid_fraction(phi)
    inside = np.abs(phi) <= 1.0
    # the wall term sees h(clip(phi, -1, 1)); its derivative vanishes outside [-1, 1]
    e_bulk = float(np.sum((h3 * kappa / eps * psi * double_well(phi))[act]))
    e_wall = float(np.sum((h3 * wall * liquid_fraction(np.clip(phi, -1.0, 1.0)))[act]))
    vol = float(np.sum((h3 * psi * hp)[act]))
    g = h3 * kappa / eps * psi * double_well_prime(phi) + h3 * (
        wall * np.where(inside, 1.0, 0.0) - dp * psi
    ) * liquid_fraction_prime(phi)
    e_grad = 0.0
    for ax, face in enumerate(_faces(act)):
        lo, hi = _lo_hi(phi, ax)
        slo, shi = _lo_hi(psi, ax)
        d = np.where(face, hi - lo, 0.0)
        c = h * kappa * eps * 0.5 * (slo + shi) * d
        e_grad += float(np.sum(0.5 * c * d))
        n = phi.shape[ax]
        idx_lo = [slice(None)] * 3
        idx_hi = [slice(None)] * 3
        idx_lo[ax] = slice(0, n - 1)
        idx_hi[ax] = slice(1, n)
        g[tuple(idx_lo)] -= c
        g[tuple(idx_hi)] += c
    grad[...] = np.where(act, g, 0.0)
    return e_bulk, e_grad, e_wall, vol


def runs_energy_gradient(phi, psi, wall, active, runs, h, kappa, eps, dp, grad):
    act = active.astype(bool)
    sel = np.zeros(phi.shape, dtype=bool)
    for i, j, k0, k1 in runs:
        sel[i, j, k0:k1] = True
    h3 = h**3
    full = np.zeros(phi.shape)
    energy_gradient(phi, psi, wall, active, h, kappa, eps, dp, full)
    grad[sel] = full[sel]
    cells = sel & act
    e_bulk = float(np.sum((h3 * kappa / eps * psi * double_well(phi))[cells]))
    e_wall = float(np.sum((h3 * wall * liquid_fraction(np.clip(phi, -1.0, 1.0)))[cells]))
    vol = float(np.sum((h3 * psi * liquid_fraction(phi))[cells]))
    e_grad = 0.0
    for ax, face in enumerate(_faces(act)):
        lo, hi = _lo_hi(phi, ax)
        slo, shi = _lo_hi(psi, ax)
        lower, _ = _lo_hi(sel, ax)  # a face's energy is its lower cell's
        e = h * kappa * eps * 0.25 * (slo + shi) * (hi - lo) ** 2
        e_grad += float(np.sum(e[face & lower]))
    return e_bulk, e_grad, e_wall, vol


def volume_gradient(phi, psi, active, h, out):
    act = active.astype(bool)
    out[...] = np.where(act, h**3 * psi * liquid_fraction_prime(phi), 0.0)
    return float(np.sum((h**3 * psi * liquid_fraction(phi))[act]))


def cell_volume_gradient(phi, weight, out):
    out[...] = weight * liquid_fraction_prime(phi)
    return float(np.sum(weight * liquid_fraction(phi)))


def psi_derivative_weight(phi, psi, active, h, kappa, eps, dp, out):
    act = active.astype(bool)
    a = h**3 * (kappa / eps * double_well(phi) - dp * liquid_fraction(phi))
    for ax, face in enumerate(_faces(act)):
        lo, hi = _lo_hi(phi, ax)
        q = np.where(face, 0.25 * h * kappa * eps * (hi - lo) ** 2, 0.0)
        n = phi.shape[ax]
        idx_lo = [slice(None)] * 3
        idx_hi = [slice(None)] * 3
        idx_lo[ax] = slice(0, n - 1)
        idx_hi[ax] = slice(1, n)
        a[tuple(idx_lo)] += q
        a[tuple(idx_hi)] += q
    out[...] = np.where(act, a, 0.0)


def _dense_sphere_force(phi, psi, active, dpsi_weight, origin, h, center, radius, cos_theta, sigma, wall_width):
    act = active.astype(bool)
    axes = [origin[a] + (np.arange(n) + 0.5) * h - center[a] for a, n in enumerate(phi.shape)]
    x, y, z = np.meshgrid(*axes, indexing="ij")
    rr = np.sqrt(x * x + y * y + z * z)
    t = np.tanh((rr - radius) / (np.sqrt(2.0) * wall_width))
    dpsi = np.where(psi > 0, -(1.0 - t * t) / (2.0 * np.sqrt(2.0) * wall_width), 0.0)
    dw = -sigma * cos_theta * (1.0 - t * t) * t / (2.0 * wall_width**2)
    hw = liquid_fraction(np.clip(phi, -1.0, 1.0))
    c = np.where(act & (rr > 0), -(dpsi_weight * dpsi + h**3 * hw * dw) / np.where(rr > 0, rr, 1.0), 0.0)
    return np.array([np.sum(c * x), np.sum(c * y), np.sum(c * z)])


def sphere_force(
    phi,
    psi,
    active,
    runs,
    origin,
    h,
    center,
    radius,
    cos_theta,
    sigma,
    kappa,
    eps,
    wall_width,
    regions,
    n_regions,
    potential,
    with_potential,
):
    sel = np.zeros(phi.shape, dtype=bool)
    for i, j, k0, k1 in runs:
        sel[i, j, k0:k1] = True
    a0, a1 = np.zeros(phi.shape), np.zeros(phi.shape)
    psi_derivative_weight(phi, psi, active, h, kappa, eps, 0.0, a0)
    psi_derivative_weight(phi, psi, active, h, kappa, eps, 1.0, a1)
    within = active.astype(bool) & sel
    out = np.zeros((1 + n_regions, 3))
    args = (origin, h, center, radius)
    # the liquid at the local pressure dp - G: A = A(0) - (dp - G) h^3 h(phi), and A(1) - A(0) = -h^3 h(phi)
    base = a0 - potential * (a1 - a0) if with_potential else a0
    out[0] = _dense_sphere_force(phi, psi, within, base, *args, cos_theta, sigma, wall_width)
    for r in range(n_regions):
        # the pressure's share: A(1) - A(0), without the wall's term (cos_theta 0)
        out[1 + r] = _dense_sphere_force(phi, psi, within & (regions == r), a1 - a0, *args, 0.0, sigma, wall_width)
    return out


def runs_potential_energy_gradient(phi, weight, runs, grad):
    sel = np.zeros(phi.shape, dtype=bool)
    for i, j, k0, k1 in runs:
        sel[i, j, k0:k1] = True
    grad[sel] += weight[sel] * 0.75 * (1.0 - phi[sel] ** 2)
    return float(np.sum(weight[sel] * liquid_fraction(phi[sel])))


# -- the axisymmetric (r, z) kernels

# -- the vector kernels of the solvers (flat arrays) ------------------------------------------------


def dot(a, b):
    return float(np.dot(a, b))


def axpy(y, alpha, x):
    y += alpha * x


def axpy_dot(y, alpha, x, z):
    y += alpha * x
    return float(np.dot(y, z))


def scaled_combination(out, a, alpha, b, c):
    out[:] = (a + alpha * b) * c


def lincomb(out, a, alpha, b):
    out[:] = a + alpha * b


def axpy_weighted(y, alpha, x, w):
    y += alpha * x * w


def weighted_dots(g, n, w):
    return float(np.sum(g * n * w)), float(np.sum(n * n * w))


def max_abs(a):
    return float(np.max(np.abs(a))) if a.size else 0.0


def _axisym_weights(shape, h):
    """Cell volumes 2 pi r_i h^2 and the (area / h) of the radial and axial faces, broadcast to (nr, nz)."""
    nr, nz = shape
    r = (np.arange(nr) + 0.5) * h
    vc = np.broadcast_to((2 * np.pi * r * h * h)[:, None], shape)
    radial = np.broadcast_to((2 * np.pi * np.arange(1, nr) * h)[:, None], (nr - 1, nz))
    axial = np.broadcast_to((2 * np.pi * r)[:, None], (nr, nz - 1))
    return vc, (radial, axial)


def axisym_energy_gradient(phi, psi, wall, active, h, kappa, eps, dp, grad):
    act = active.astype(bool)
    vc, face_w = _axisym_weights(phi.shape, h)
    inside = np.abs(phi) <= 1.0
    e_bulk = float(np.sum((vc * kappa / eps * psi * double_well(phi))[act]))
    e_wall = float(np.sum((vc * wall * liquid_fraction(np.clip(phi, -1.0, 1.0)))[act]))
    vol = float(np.sum((vc * psi * liquid_fraction(phi))[act]))
    g = vc * (
        kappa / eps * psi * double_well_prime(phi)
        + (wall * np.where(inside, 1.0, 0.0) - dp * psi) * liquid_fraction_prime(phi)
    )
    e_grad = 0.0
    for ax, face in enumerate(_faces(act)):
        lo, hi = _lo_hi(phi, ax)
        slo, shi = _lo_hi(psi, ax)
        d = np.where(face, hi - lo, 0.0)
        c = face_w[ax] * kappa * eps * 0.5 * (slo + shi) * d
        e_grad += float(np.sum(0.5 * c * d))
        idx_lo = [slice(None)] * 2
        idx_hi = [slice(None)] * 2
        idx_lo[ax] = slice(0, phi.shape[ax] - 1)
        idx_hi[ax] = slice(1, phi.shape[ax])
        g[tuple(idx_lo)] -= c
        g[tuple(idx_hi)] += c
    grad[...] = np.where(act, g, 0.0)
    return e_bulk, e_grad, e_wall, vol


def axisym_volume_gradient(phi, psi, active, h, out):
    act = active.astype(bool)
    vc, _ = _axisym_weights(phi.shape, h)
    out[...] = np.where(act, vc * psi * liquid_fraction_prime(phi), 0.0)
    return float(np.sum((vc * psi * liquid_fraction(phi))[act]))


def axisym_psi_derivative_weight(phi, psi, active, h, kappa, eps, dp, out):
    act = active.astype(bool)
    vc, face_w = _axisym_weights(phi.shape, h)
    a = vc * (kappa / eps * double_well(phi) - dp * liquid_fraction(phi))
    for ax, face in enumerate(_faces(act)):
        lo, hi = _lo_hi(phi, ax)
        q = np.where(face, 0.25 * face_w[ax] * kappa * eps * (hi - lo) ** 2, 0.0)
        idx_lo = [slice(None)] * 2
        idx_hi = [slice(None)] * 2
        idx_lo[ax] = slice(0, phi.shape[ax] - 1)
        idx_hi[ax] = slice(1, phi.shape[ax])
        a[tuple(idx_lo)] += q
        a[tuple(idx_hi)] += q
    out[...] = np.where(act, a, 0.0)


def axisym_sphere_force(phi, psi, active, dpsi_weight, z0, h, center_z, radius, cos_theta, sigma, wall_width):
    act = active.astype(bool)
    vc, _ = _axisym_weights(phi.shape, h)
    r = ((np.arange(phi.shape[0]) + 0.5) * h)[:, None]
    z = (z0 + (np.arange(phi.shape[1]) + 0.5) * h - center_z)[None, :]
    rr = np.sqrt(r * r + z * z)
    t = np.tanh((rr - radius) / (np.sqrt(2.0) * wall_width))
    dpsi = np.where(psi > 0, -(1.0 - t * t) / (2.0 * np.sqrt(2.0) * wall_width), 0.0)
    dw = -sigma * cos_theta * (1.0 - t * t) * t / (2.0 * wall_width**2)
    hw = liquid_fraction(np.clip(phi, -1.0, 1.0))
    return float(np.sum(np.where(act, -(dpsi_weight * dpsi + vc * hw * dw) * z / rr, 0.0)))


def meridian_crossings(beta, theta, curvature, R, radii, ds, max_steps, out):
    r"""Polar angle at which the Young-Laplace meridian started on the sphere at
    (beta, a = beta + theta) and integrated outward crosses each shell radius.

    Vectorised over rays (arrays ``beta``, ``theta``); returns (n, K), NaN
    where a shell is not reached.  ``curvature`` (n, 3): kappa = dp / sigma = k0 + kr r + kz z per ray.
    """
    n = beta.size
    r = R * np.sin(beta)
    z = -R * np.cos(beta)
    a = beta + theta
    out[:] = np.nan
    rho0 = np.hypot(r, z)
    al0 = np.arctan2(r, -z)
    h = -ds  # outward = against the meridian's arc length

    k0, kr, kz = curvature[:, 0], curvature[:, 1], curvature[:, 2]

    def f(r_, z_, a_):
        return np.cos(a_), np.sin(a_), k0 + kr * r_ + kz * z_ - np.sin(a_) / np.maximum(r_, 1e-12)

    alive = np.ones(n, bool)
    for _ in range(max_steps):
        k1 = f(r, z, a)
        k2 = f(r + 0.5 * h * k1[0], z + 0.5 * h * k1[1], a + 0.5 * h * k1[2])
        k3 = f(r + 0.5 * h * k2[0], z + 0.5 * h * k2[1], a + 0.5 * h * k2[2])
        k4 = f(r + h * k3[0], z + h * k3[1], a + h * k3[2])
        r = r + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        z = z + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        a = a + h / 6 * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2])
        rho = np.hypot(r, z)
        al = np.arctan2(r, -z)
        alive &= (r > 0) & np.isfinite(rho)
        cross = (rho0[:, None] < radii) & (rho[:, None] >= radii) & np.isnan(out) & alive[:, None]
        if cross.any():
            i, k = np.nonzero(cross)
            t = (radii[k] - rho0[i]) / (rho[i] - rho0[i])
            out[i, k] = al0[i] + t * (al[i] - al0[i])
        rho0, al0 = rho, al
        if not np.any(alive & np.isnan(out[:, -1])):
            break
    return out


# -- the narrow band's dilation, the measures' samples and the carry's displacement field -----------------------------------


def dilate(mask, iterations=1, allowed=None):
    from scipy import ndimage  # imported on use: the twins are for the tests, and only this one needs scipy

    structure = ndimage.generate_binary_structure(3, 1)
    return ndimage.binary_dilation(mask, structure=structure, iterations=iterations, mask=allowed) | mask


def region_sums(regions, values, n):
    return np.bincount(regions, weights=values, minlength=n)


def label(mask, box=False):
    from scipy import ndimage  # imported on use, as in dilate

    mask = np.asarray(mask, dtype=bool)
    labels, n = ndimage.label(mask, structure=ndimage.generate_binary_structure(mask.ndim, mask.ndim if box else 1))
    return labels.astype(np.int32), int(n)


def trilinear(field, coords, cval, clamp, out):
    from scipy import ndimage  # imported on use, as in dilate

    out[:] = ndimage.map_coordinates(field, coords.T, order=1, mode="nearest" if clamp else "constant", cval=cval)
    return out


def displacement_field(distances, displacements, eps, tilt, out):
    w = 1.0 / (np.maximum(distances, 0.0) + eps) ** 2  # (n_solids, N)
    den = w.sum(axis=0)
    u = (w.T @ displacements) / den[:, None]
    for a in range(len(w)):
        for b in range(a + 1, len(w)):
            u += tilt * (4.0 * w[a] * w[b] / den**2)[:, None] * (displacements[b] - displacements[a])
    out[:] = u


def row_runs(mask):
    nx, ny, nz = mask.shape
    rows = np.zeros((nx * ny, nz + 2), dtype=np.int8)
    rows[:, 1:-1] = mask.reshape(nx * ny, nz)
    step = np.diff(rows, axis=1)
    row, k0 = np.nonzero(step == 1)
    _, k1 = np.nonzero(step == -1)
    return np.stack([row // ny, row % ny, k0, k1], axis=1).astype(np.int64)

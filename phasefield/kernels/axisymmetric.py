r"""The energy, volume and force stencils of the axisymmetric (r, z) grid.

Cell (i, k) is the annulus r in [i h, (i + 1) h], z in [z0 + k h, z0 + (k + 1) h]: volume
2 pi r_i h^2 with r_i = (i + 1/2) h.  The face between rings i and i+1 has area 2 pi (i + 1) h h,
the face between k and k+1 has area 2 pi r_i h; a face's gradient term is
(area / h) kappa eps / 2 psi_f (phi_b - phi_a)^2.  The axis r = 0 is a face of zero area, so it
needs no boundary condition.  These grids are small (10^3-10^5 cells): the kernels run serially.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from ._options import _OPTS_2D, _STENCIL_OPTS_2D

TWO_PI = 2.0 * np.pi


@nb.njit(inline="always")
def _axisym_energy_cell(phi, psi, wall, active, i, k, vc, cr, crm, cz, cb, dp):
    """(bulk, gradient, wall, volume) of active cell (i, k) of the (r, z) grid and d Omega_h / d phi
    there, testing that every neighbour exists and is active."""
    nr, nz = phi.shape
    p = phi[i, k]
    s = psi[i, k]
    p2 = p * p
    pc = min(1.0, max(-1.0, p))  # the wall sees h(clip(phi, -1, 1)), as in 3-D
    e_bulk = cb * s * 0.25 * (1.0 - p2) * (1.0 - p2)
    e_wall = vc * wall[i, k] * 0.25 * (2.0 + 3.0 * pc - pc * pc * pc)
    vol = vc * s * 0.25 * (2.0 + 3.0 * p - p2 * p)
    g = cb * s * (p2 * p - p) + vc * (wall[i, k] * 0.75 * (1.0 - pc * pc) - dp * s * 0.75 * (1.0 - p2))
    e_grad = 0.0
    if i + 1 < nr and active[i + 1, k]:
        d = phi[i + 1, k] - p
        sf = 0.5 * (s + psi[i + 1, k])
        e_grad += 0.5 * cr * sf * d * d
        g -= cr * sf * d
    if i > 0 and active[i - 1, k]:
        g -= crm * 0.5 * (s + psi[i - 1, k]) * (phi[i - 1, k] - p)
    if k + 1 < nz and active[i, k + 1]:
        d = phi[i, k + 1] - p
        sf = 0.5 * (s + psi[i, k + 1])
        e_grad += 0.5 * cz * sf * d * d
        g -= cz * sf * d
    if k > 0 and active[i, k - 1]:
        g -= cz * 0.5 * (s + psi[i, k - 1]) * (phi[i, k - 1] - p)
    return e_bulk, e_grad, e_wall, vol, g


@nb.njit(**_STENCIL_OPTS_2D)
def axisym_energy_gradient(phi, psi, wall, active, h, kappa, eps, dp, grad):
    """Omega_h and its gradient on the (r, z) grid (into ``grad``); returns (E_bulk, E_gradient, E_wall, V)
    as :func:`energy_gradient`, with cell volumes 2 pi r_i h^2 and face areas as above.  Rows away
    from the box boundary take the branch-free path of :func:`energy_gradient` (masks as factors)."""
    nr, nz = phi.shape
    e_bulk = 0.0
    e_grad = 0.0
    e_wall = 0.0
    vol = 0.0
    for i in range(nr):
        vc = TWO_PI * (i + 0.5) * h * h * h
        cr = TWO_PI * (i + 1.0) * h * kappa * eps  # radial face (i, i+1)
        crm = TWO_PI * i * h * kappa * eps  # radial face (i-1, i)
        cz = TWO_PI * (i + 0.5) * h * kappa * eps  # axial faces
        cb = vc * kappa / eps
        interior = 0 < i < nr - 1
        for k in range(1, nz - 1 if interior else 1):
            ac = 1.0 * active[i, k]
            p = phi[i, k]
            s = psi[i, k]
            p2 = p * p
            pc = min(1.0, max(-1.0, p))
            w = wall[i, k]
            e_bulk += ac * cb * s * 0.25 * (1.0 - p2) * (1.0 - p2)
            e_wall += ac * vc * w * 0.25 * (2.0 + 3.0 * pc - pc * pc * pc)
            vol += ac * vc * s * 0.25 * (2.0 + 3.0 * p - p2 * p)
            g = cb * s * (p2 * p - p) + vc * (w * 0.75 * (1.0 - pc * pc) - dp * s * 0.75 * (1.0 - p2))
            # upper faces: energy and gradient; sf = 2 psi_face where the face exists, else 0
            d = phi[i + 1, k] - p
            sf = ac * active[i + 1, k] * (s + psi[i + 1, k])
            e_grad += 0.25 * cr * sf * d * d
            g -= 0.5 * cr * sf * d
            d = phi[i, k + 1] - p
            sf = ac * active[i, k + 1] * (s + psi[i, k + 1])
            e_grad += 0.25 * cz * sf * d * d
            g -= 0.5 * cz * sf * d
            # lower faces: gradient only
            g -= 0.5 * crm * active[i - 1, k] * (s + psi[i - 1, k]) * (phi[i - 1, k] - p)
            g -= 0.5 * cz * active[i, k - 1] * (s + psi[i, k - 1]) * (phi[i, k - 1] - p)
            grad[i, k] = ac * g
        for k in range(0, nz, max(nz - 1, 1) if interior else 1):
            if active[i, k]:
                eb, eg, ew, vv, g = _axisym_energy_cell(phi, psi, wall, active, i, k, vc, cr, crm, cz, cb, dp)
                e_bulk += eb
                e_grad += eg
                e_wall += ew
                vol += vv
                grad[i, k] = g
            else:
                grad[i, k] = 0.0
    return e_bulk, e_grad, e_wall, vol


@nb.njit(**_STENCIL_OPTS_2D)
def axisym_volume_gradient(phi, psi, active, h, out):
    """V_h = sum 2 pi r_i h^2 psi h(phi) and its gradient (into ``out``) on the (r, z) grid
    (branch-free: the mask enters as a factor)."""
    nr, nz = phi.shape
    vol = 0.0
    for i in range(nr):
        vc = TWO_PI * (i + 0.5) * h * h * h
        for k in range(nz):
            ac = vc * active[i, k]
            p = phi[i, k]
            s = psi[i, k]
            vol += ac * s * 0.25 * (2.0 + 3.0 * p - p * p * p)
            out[i, k] = ac * s * 0.75 * (1.0 - p * p)
    return vol


@nb.njit(**_OPTS_2D)
def axisym_psi_derivative_weight(phi, psi, active, h, kappa, eps, dp, out):
    r"""d Omega_h / d psi_c on the (r, z) grid (into ``out``):
    V_c [kappa W(phi_c)/eps - dp h(phi_c)] + sum_{faces of c} (area/h) kappa eps (phi_b - phi_c)^2 / 4."""
    nr, nz = phi.shape
    for i in range(nr):
        vc = TWO_PI * (i + 0.5) * h * h * h
        cr = 0.25 * TWO_PI * (i + 1.0) * h * kappa * eps
        crm = 0.25 * TWO_PI * i * h * kappa * eps
        cz = 0.25 * TWO_PI * (i + 0.5) * h * kappa * eps
        for k in range(nz):
            if not active[i, k]:
                out[i, k] = 0.0
                continue
            p = phi[i, k]
            p2 = p * p
            a = vc * (kappa / eps * 0.25 * (1.0 - p2) * (1.0 - p2) - dp * 0.25 * (2.0 + 3.0 * p - p2 * p))
            if i + 1 < nr and active[i + 1, k]:
                a += cr * (phi[i + 1, k] - p) ** 2
            if i > 0 and active[i - 1, k]:
                a += crm * (phi[i - 1, k] - p) ** 2
            if k + 1 < nz and active[i, k + 1]:
                a += cz * (phi[i, k + 1] - p) ** 2
            if k > 0 and active[i, k - 1]:
                a += cz * (phi[i, k - 1] - p) ** 2
            out[i, k] = a


@nb.njit(**_OPTS_2D)
def axisym_sphere_force(phi, psi, active, dpsi_weight, z0, h, center_z, radius, cos_theta, sigma, wall_width):
    r"""Axial virtual-work force F_z = -d Omega_h / d z_s on a sphere centred on the axis at ``center_z``:
    the z-component of :func:`sphere_force` with cell volumes 2 pi r_i h^2 (the radial components
    cancel by symmetry)."""
    nr, nz = phi.shape
    r2 = np.sqrt(2.0)
    fz = 0.0
    for i in range(nr):
        r = (i + 0.5) * h
        vc = TWO_PI * r * h * h
        for k in range(nz):
            if not active[i, k]:
                continue
            z = z0 + (k + 0.5) * h - center_z
            rr = np.sqrt(r * r + z * z)
            u = (rr - radius) / (r2 * wall_width)
            if abs(u) > 20.0:
                continue  # 1 - tanh^2 < 2e-17: nothing of this sphere's wall reaches the cell
            t = np.tanh(u)
            s1 = -(1.0 - t * t) / (2.0 * r2 * wall_width)
            s2 = (1.0 - t * t) * t / (2.0 * wall_width * wall_width)
            p = min(max(phi[i, k], -1.0), 1.0)
            hp = 0.25 * (2.0 + 3.0 * p - p * p * p)
            dpsi = s1 if psi[i, k] > 0.0 else 0.0
            dw = -sigma * cos_theta * s2
            fz += -(dpsi_weight[i, k] * dpsi + vc * hp * dw) * z / rr
    return fz

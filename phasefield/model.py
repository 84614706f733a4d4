r"""The diffuse-interface free energy of a liquid bridge between solids.

The order parameter :math:`\phi` is +1 in the liquid and -1 in the gas.  Around
the solids, a smooth fluid indicator :math:`\psi(x) \in [0, 1]` (1 in the fluid,
0 in the solid; see :mod:`phasefield.geometry`) restricts the fluid energy to
the fluid (smoothed-boundary method).  The free energy is

.. math::

    E[\phi] = \int \psi\,\kappa\Big[\frac{W(\phi)}{\epsilon}
              + \frac{\epsilon}{2}|\nabla\phi|^2\Big]\,dV
              + \sum_s \int |\nabla S_s|\, f_{w,s}(\phi)\,dV ,

with the double well :math:`W(\phi) = (1-\phi^2)^2/4` and
:math:`\kappa = 3\sigma/(2\sqrt{2})`, which makes the planar profile
:math:`\phi = \tanh(x/(\sqrt{2}\epsilon))` carry exactly the surface tension
:math:`\sigma`.  ``epsilon`` is the ``interface_width``.

Wetting.  Each sphere ``s`` has its own solid indicator :math:`S_s` and Young
angle :math:`\theta_s`; its wall carries the cubic wetting energy

.. math::  f_{w,s}(\phi) = -\sigma\cos\theta_s\, h(\phi),\qquad
           h(\phi) = \frac{2 + 3\phi - \phi^3}{4},

so that the wet wall costs :math:`\gamma_{SL}-\gamma_{SG} = -\sigma\cos\theta`
relative to the dry wall, the dry wall costs nothing (:math:`f_w(-1)=0`: a
truncated box holds no spurious wall energy), and :math:`f_w'(\pm 1) = 0` (the
bulk phases are not shifted).  In the sharp limit this gives Young's angle.

Liquid volume.  :math:`V[\phi] = \int \psi\, h(\phi)\, dV`.  Because
:math:`h'(\pm1) = 0`, a Lagrange multiplier (the Laplace pressure) on V does not
shift the bulk values of :math:`\phi`: no liquid is moved into or out of the
bridge through the bulk phases, unlike a constraint on :math:`\int\phi`.

Fixed pressure relaxes the grand potential :math:`\Omega = E - \Delta p\,V`;
fixed volume minimises E at constant V, and the multiplier is
:math:`\Delta p = dE/dV = p_{liquid} - p_{gas}`.

Gravity.  With a ``gravity`` block (:class:`~phasefield.scene.Gravity`) the liquid's hydrostatic
energy joins the model,

.. math::  E_g[\phi] = \int \psi\, G(\mathbf x)\, h(\phi)\, dV,\qquad
           G(\mathbf x) = \rho\,\mathbf g\cdot(\mathbf x_{ref} - \mathbf x),

the potential energy of the liquid relative to the reference point.  Its variation adds
:math:`G` to the chemical potential, so that at equilibrium the Laplace pressure
:math:`\Delta p(\mathbf x) = \Delta p_{ref} - G(\mathbf x)` is hydrostatic and the multiplier (or the given
pressure) is :math:`\Delta p_{ref}`, its value at the reference point.

Every term is optional and composed per scene (:class:`EnergyModel`): the
wetting term is skipped when every wall is neutral (90 deg), the pressure term
is used only in grand-canonical runs, the hydrostatic term only with gravity.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .geometry import SQRT2  # noqa: F401  (one definition: the equilibrium profile of geometry.py)


def gradient_coefficient(surface_tension: float) -> float:
    r"""kappa = 3 sigma / (2 sqrt 2): the prefactor giving surface tension sigma."""
    return 3.0 * surface_tension / (2.0 * SQRT2)


def double_well(phi):
    r"""W(phi) = (1 - phi^2)^2 / 4."""
    return 0.25 * (1.0 - phi * phi) ** 2


def double_well_prime(phi):
    r"""W'(phi) = phi^3 - phi."""
    return phi * phi * phi - phi


def liquid_fraction(phi):
    r"""h(phi) = (2 + 3 phi - phi^3) / 4: 0 in gas, 1 in liquid, h'(+-1) = 0."""
    return 0.25 * (2.0 + 3.0 * phi - phi * phi * phi)


def liquid_fraction_prime(phi):
    r"""h'(phi) = 3 (1 - phi^2) / 4."""
    return 0.75 * (1.0 - phi * phi)


def planar_profile(signed_distance, interface_width):
    r"""Equilibrium planar profile phi(x) = -tanh(x / (sqrt 2 epsilon)); x > 0 in the gas."""
    return -np.tanh(np.asarray(signed_distance) / (SQRT2 * interface_width))


def hydrostatic_potential(gravity, axes) -> np.ndarray:
    r"""G(x) = rho g . (x_ref - x) at the cell centres of a grid given by its ``axes`` (one 1-D array of
    centres per coordinate, x, y, z; on the (r, z) grid (r, z), with gravity along z), broadcast to the
    grid's shape: the hydrostatic energy per unit volume of liquid in each cell."""
    weight = gravity.vector
    ref = np.asarray(gravity.reference_point, float)
    if len(axes) == 2:  # (r, z): the canonical frame puts gravity along the axis
        r, z = axes
        return np.broadcast_to(weight[2] * (ref[2] - np.asarray(z, float))[None, :], (len(r), len(z))).copy()
    shape = tuple(len(a) for a in axes)
    out = np.zeros(shape)
    for a, centres in enumerate(axes):
        if weight[a] != 0.0:
            view = [None, None, None]
            view[a] = slice(None)
            out += weight[a] * (ref[a] - np.asarray(centres, float))[tuple(view)]
    return out


@dataclass(frozen=True)
class EnergyModel:
    """Which energy terms a scene needs, with their coefficients.

    ``kappa`` multiplies the double-well and gradient terms; ``wetting`` is
    False when every sphere is neutral; ``pressure`` is the fixed Laplace
    pressure in grand-canonical runs and None at fixed volume; ``gravity`` the scene's
    :class:`~phasefield.scene.Gravity` (the hydrostatic term) or None.
    """

    surface_tension: float
    interface_width: float
    kappa: float
    wetting: bool
    pressure: float | None
    gravity: object = None

    @classmethod
    def for_scene(cls, scene, interface_width: float, kappa_scale: float = 1.0) -> EnergyModel:
        """Compose the model for ``scene``.

        ``kappa_scale`` corrects the discrete surface tension of the lattice
        (see :func:`phasefield.grid.discrete_surface_tension`) so that a flat
        discrete interface carries exactly ``surface_tension``.
        """
        return cls(
            surface_tension=scene.surface_tension,
            interface_width=interface_width,
            kappa=gradient_coefficient(scene.surface_tension) * kappa_scale,
            wetting=bool(np.any(np.abs(scene.solid_cos_thetas) > 1e-14)),
            pressure=scene.pressure,
            gravity=getattr(scene, "gravity", None),
        )

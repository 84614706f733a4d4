r"""The exact drop on a sphere: a spherical cap of liquid wetting one sphere, without gravity.

Without gravity a drop's free surface has one mean curvature everywhere, so it is a sphere, of radius
:math:`\rho` with its centre at distance :math:`d` from the solid sphere's (radius R).  Where the two
spheres meet, their outward normals make the contact angle :math:`\theta` (Young's condition), which
fixes the distance:

.. math:: d^2 = R^2 + \rho^2 - 2R\rho\cos\theta .

The liquid is the ball of radius :math:`\rho` less its lens with the solid ball,

.. math:: V = \tfrac43\pi\rho^3 - \frac{\pi (R+\rho-d)^2\,(d^2 + 2d(R+\rho) - 3(R-\rho)^2)}{12 d},

which grows monotonically with :math:`\rho`, so :math:`\rho` is found by Brent's method.  The plane of
the contact line lies at :math:`x = (d^2 + R^2 - \rho^2)/(2d)` from the solid's centre along the axis;
the liquid–gas area is the cap :math:`2\pi\rho\,(\rho + d - x)` of the drop's sphere beyond it, the
wetted area the cap :math:`2\pi R\,(R - x)` of the solid's.  The Laplace pressure is :math:`2\sigma/\rho`
and the net force of the drop on its sphere is zero (the liquid is in equilibrium under its surface
forces alone).

At :math:`\theta = 0` no cap of finite volume meets the sphere at a contact line: the liquid spreads
into a film over the whole sphere, a shell of outer radius :math:`\rho = (R^3 + 3V/4\pi)^{1/3}`
(wetted area :math:`4\pi R^2`, half-filling angle 180 degrees).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from scipy.optimize import brentq

from ..errors import PhasefieldError


@dataclass(frozen=True)
class DropSolution:
    r"""A drop of ``volume`` on a sphere of ``radius`` at ``contact_angle`` (degrees): its surface's radius
    ``cap_radius`` and centre distance ``center_distance`` from the sphere's centre, the polar angle of its
    contact line about the sphere's centre from the drop's axis (``half_filling_angle``, degrees), the
    Laplace pressure, the liquid–gas and wetted areas and the surface energy
    :math:`\sigma (A_{lg} - \cos\theta A_{wet})`."""

    volume: float
    contact_angle: float
    radius: float
    cap_radius: float
    center_distance: float
    half_filling_angle: float
    laplace_pressure: float
    liquid_gas_area: float
    wetted_area: float
    surface_energy: float


def _geometry(rho, radius, cos_theta):
    d = math.sqrt(max(radius**2 + rho**2 - 2.0 * radius * rho * cos_theta, 0.0))
    lens = math.pi * (radius + rho - d) ** 2 * (d**2 + 2 * d * (radius + rho) - 3 * (radius - rho) ** 2) / (12 * d)
    x = (d**2 + radius**2 - rho**2) / (2 * d)
    return d, 4.0 / 3.0 * math.pi * rho**3 - lens, x


def drop_on_sphere(volume, contact_angle, radius=1.0, surface_tension=1.0) -> DropSolution:
    """The drop of ``volume`` on a sphere of ``radius`` with Young angle ``contact_angle`` (degrees, from 0
    up to, not including, 180): the module's equations solved for the cap radius (at 0 the film over the
    whole sphere)."""
    if not (math.isfinite(volume) and volume > 0):
        raise PhasefieldError(f"volume must be > 0, got {volume!r}")
    if not (0.0 <= contact_angle < 180.0):
        raise PhasefieldError(f"contact_angle must be in [0, 180) degrees, got {contact_angle!r}")
    if contact_angle == 0.0:
        rho = (radius**3 + 3.0 * volume / (4.0 * math.pi)) ** (1.0 / 3.0)
        a_lg, a_wet = 4.0 * math.pi * rho**2, 4.0 * math.pi * radius**2
        return DropSolution(
            volume=float(volume),
            contact_angle=0.0,
            radius=float(radius),
            cap_radius=float(rho),
            center_distance=0.0,
            half_filling_angle=180.0,
            laplace_pressure=2.0 * surface_tension / rho,
            liquid_gas_area=a_lg,
            wetted_area=a_wet,
            surface_energy=surface_tension * (a_lg - a_wet),
        )
    cos_t = math.cos(math.radians(contact_angle))

    def excess(rho):
        return _geometry(rho, radius, cos_t)[1] - volume

    lo, hi = 1e-9 * radius, radius
    while excess(hi) < 0:
        hi *= 2.0
    rho = brentq(excess, lo, hi, xtol=1e-15 * radius, rtol=4e-15)
    d, _, x = _geometry(rho, radius, cos_t)
    a_lg = 2.0 * math.pi * rho * (rho + d - x)
    a_wet = 2.0 * math.pi * radius * (radius - x)
    return DropSolution(
        volume=float(volume),
        contact_angle=float(contact_angle),
        radius=float(radius),
        cap_radius=float(rho),
        center_distance=float(d),
        half_filling_angle=math.degrees(math.acos(max(-1.0, min(1.0, x / radius)))),
        laplace_pressure=2.0 * surface_tension / rho,
        liquid_gas_area=a_lg,
        wetted_area=a_wet,
        surface_energy=surface_tension * (a_lg - cos_t * a_wet),
    )

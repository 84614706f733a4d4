"""The exact drop on a sphere (phasefield.exact.drop) against independent integrals of its shape."""

import math

import numpy as np
import pytest

from phasefield.errors import PhasefieldError
from phasefield.exact.drop import drop_on_sphere


def _integrals(sol, n=1500):
    """Volume of the drop and the contact angle where its surface meets the sphere, by quadrature in
    (r, z) about the drop's axis (the sphere's centre at the origin), independent of the closed forms."""
    R, rho, d = sol.radius, sol.cap_radius, sol.center_distance
    z = np.linspace(d - rho, d + rho, n + 1)
    zc = 0.5 * (z[1:] + z[:-1])
    # at height z the liquid is the annulus between the solid's section and the drop's
    outer = np.sqrt(np.clip(rho**2 - (zc - d) ** 2, 0, None))
    inner = np.sqrt(np.clip(R**2 - zc**2, 0, None))
    area = math.pi * np.clip(outer**2 - np.where(np.abs(zc) < R, inner, 0.0) ** 2, 0, None)
    volume = float(np.sum(area) * (z[1] - z[0]))
    # the contact line: z where both sections have the same radius; normals there
    zl = (R**2 - rho**2 + d**2) / (2 * d)
    rl = math.sqrt(R**2 - zl**2)
    n_solid = np.array([rl, zl]) / R
    n_drop = np.array([rl, zl - d]) / rho
    return volume, math.degrees(math.acos(float(n_solid @ n_drop)))


@pytest.mark.parametrize(("volume", "angle", "radius"), [(0.05, 20.0, 1.0), (0.01, 40.0, 1.0), (0.3, 90.0, 2.0)])
def test_the_drop_holds_its_volume_and_meets_the_sphere_at_its_angle(volume, angle, radius):
    sol = drop_on_sphere(volume, angle, radius)
    v, theta = _integrals(sol)
    assert v == pytest.approx(volume, rel=2e-4)
    assert theta == pytest.approx(angle, abs=1e-9)
    assert sol.laplace_pressure == pytest.approx(2.0 / sol.cap_radius)
    # the wetted cap's polar angle and the areas, from the contact line's height
    zl = sol.radius * math.cos(math.radians(sol.half_filling_angle))
    assert sol.wetted_area == pytest.approx(2 * math.pi * sol.radius * (sol.radius - zl))
    assert sol.surface_energy == pytest.approx(sol.liquid_gas_area - math.cos(math.radians(angle)) * sol.wetted_area)


def test_on_a_large_sphere_the_drop_is_the_cap_on_a_plane():
    sol = drop_on_sphere(1e-3, 40.0, radius=1e4)
    c = math.cos(math.radians(40.0))
    rho = (3 * 1e-3 / (math.pi * (2 - 3 * c + c**3))) ** (1 / 3)
    assert sol.cap_radius == pytest.approx(rho, rel=1e-4)


def test_a_wetting_drop_is_a_film_over_the_whole_sphere():
    sol = drop_on_sphere(0.05, 0.0)
    assert sol.half_filling_angle == 180.0
    assert 4 / 3 * math.pi * (sol.cap_radius**3 - 1.0) == pytest.approx(0.05)
    assert sol.wetted_area == pytest.approx(4 * math.pi)


@pytest.mark.parametrize(("volume", "angle"), [(0.0, 20.0), (-1.0, 20.0), (0.1, 180.0), (0.1, -5.0)])
def test_a_drop_refuses_what_has_no_meaning(volume, angle):
    with pytest.raises(PhasefieldError):
        drop_on_sphere(volume, angle)


@pytest.mark.parametrize("angle", [20.0, 60.0, 120.0])
def test_the_drops_pressure_is_the_derivative_of_its_energy_in_its_volume(angle):
    # an equilibrium of E - dp V: dE/dV = dp, with E from the areas (an identity of the equilibrium, not of
    # the formulas: a wrong area or a wrong centre distance breaks it)
    v, h = 0.05, 1e-6
    de = (drop_on_sphere(v + h, angle).surface_energy - drop_on_sphere(v - h, angle).surface_energy) / (2 * h)
    assert de == pytest.approx(drop_on_sphere(v, angle).laplace_pressure, rel=1e-6)

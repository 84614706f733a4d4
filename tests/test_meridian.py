"""The liquid-gas surface of an (r, z) field from its meridian (phasefield.analysis.meridian), and the
(r, z) field seen in 3-D (phasefield.axisymmetric.RevolvedView): against surfaces of revolution with
known area and topology, and against the revolved 3-D field and its marching-cubes isosurface."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from phasefield import axisymmetric as ax
from phasefield.analysis import meridian, surface
from phasefield.builders import two_spheres
from phasefield.scene import Sphere
from phasefield.symmetry import scene_mirrors


def _field(h, r_max, z_lo, z_hi, distance, eps=0.05):
    """A tanh profile phi = tanh(-d / (sqrt 2 eps)) of a signed distance d(r, z) (liquid where d < 0)
    on cell centres of an (r, z) lattice; (grid-like, phi)."""
    nr, nz = int(round(r_max / h)), int(round((z_hi - z_lo) / h))
    r = (np.arange(nr) + 0.5) * h
    z = z_lo + (np.arange(nz) + 0.5) * h
    phi = np.tanh(-distance(r[:, None], z[None, :]) / (math.sqrt(2) * eps))
    return SimpleNamespace(spacing=h, z0=z_lo, shape=phi.shape), phi


NO_SPHERES = SimpleNamespace(spheres=())


def test_a_droplet_on_the_axis_is_a_sphere():
    """A drop of radius 0.7 centred on the axis: one closed piece through the axis, chi 2, area 4 pi a^2
    to second order in the spacing (0.05% at 28 cells per radius)."""
    a = 0.7
    g, phi = _field(0.025, 1.2, -1.2, 1.0, lambda r, z: np.hypot(r, z + 0.1) - a)
    (piece,) = meridian.surface_topology(NO_SPHERES, g, phi)
    assert (piece["euler_characteristic"], piece["boundary_loops"], piece["genus"]) == (2, 0, 0)
    assert piece["closed"]
    assert piece["area"] == pytest.approx(4 * math.pi * a * a, rel=5e-4)


def test_a_ring_off_the_axis_is_a_torus():
    """A torus of tube radius 0.2 about a circle of radius 0.6: chi 0, genus 1, area 4 pi^2 R a, counted
    once although its meridian appears on both sides of the axis."""
    R, a = 0.6, 0.2
    g, phi = _field(0.01, 1.2, -0.5, 0.5, lambda r, z: np.hypot(r - R, z) - a, eps=0.02)
    pieces = meridian.surface_topology(NO_SPHERES, g, phi)
    assert len(pieces) == 1
    assert (pieces[0]["euler_characteristic"], pieces[0]["boundary_loops"], pieces[0]["genus"]) == (0, 0, 1)
    assert pieces[0]["area"] == pytest.approx(4 * math.pi**2 * R * a, rel=5e-4)


def test_a_cap_on_a_sphere_is_a_disk_cut_on_the_sphere():
    """Liquid inside a ball of radius 0.5 centred at z = 1.2 on a unit sphere at the origin: the part of
    the ball's surface outside the sphere is a disk (chi 1, one contact line) whose area is the
    spherical cap beyond the circle where the two spheres meet, and whose ends lie on the sphere."""
    b, zc = 0.5, 1.2
    sph = SimpleNamespace(spheres=(Sphere(center=(0.0, 0.0, 0.0), radius=1.0, contact_angle=60.0),))
    g, phi = _field(0.01, 0.9, 0.0, 2.0, lambda r, z: np.hypot(r, z - zc) - b, eps=0.02)
    (piece,) = meridian.surface_topology(sph, g, phi)
    assert (piece["euler_characteristic"], piece["boundary_loops"], piece["genus"]) == (1, 1, 0)
    # the circle of intersection: z* = (zc^2 + 1 - b^2) / (2 zc); the cap beyond it has height zc + b - z*
    z_star = (zc * zc + 1 - b * b) / (2 * zc)
    assert piece["area"] == pytest.approx(2 * math.pi * b * (zc + b - z_star), rel=1e-3)
    ((curve, closed),) = [c for c in meridian.meridian_curves(sph, g, phi) if c[0][:, 0].min() < 0 < c[0][:, 0].max()]
    assert not closed
    assert np.hypot(*curve[[0, -1]].T) == pytest.approx(1.0, abs=1e-12)


def test_a_pendular_ring_matches_the_revolved_isosurface():
    """On a relaxed (r, z) bridge: an annulus with two contact lines whose area is that of the
    marching-cubes surface of the revolved 3-D field (to 0.1%, the 3-D mesh's own error), and the
    field seen in 3-D is the revolved field at its cell centres."""
    scene = two_spheres(30.0, 0.1, volume=0.1, grid={"cells_per_meniscus": 14, "axisymmetric": True})
    res = ax.relax_coaxial(scene)
    mirrors = scene_mirrors(scene)
    (piece,) = meridian.surface_topology(res.canonical, res.grid, res.phi)
    assert (piece["euler_characteristic"], piece["boundary_loops"], piece["genus"]) == (0, 2, 0)
    g3, phi3 = ax.revolve(scene, res, mirrors)
    points, faces, _ = surface.surface_arrays(scene, g3, phi3, mirrors)
    assert piece["area"] == pytest.approx(surface.triangle_area(points, faces), rel=1e-3)
    assert surface.mesh_topology(points, faces)[0]["euler_characteristic"] == 0
    view = ax.RevolvedView(res)
    pts = g3.points()
    inner = (g3.active > 0) & (np.abs(phi3) < 0.99)
    np.testing.assert_allclose(view.sample_points(res.phi, pts[inner]), phi3[inner], atol=1e-12)


def test_a_broken_bridge_leaves_caps():
    """Liquid only on the lower sphere's cap: the bridge surface is a disk (not an annulus) there."""
    scene = two_spheres(30.0, 0.1, volume=0.1, grid={"cells_per_meniscus": 14, "axisymmetric": True})
    res = ax.relax_coaxial(scene)
    zs = [s.center[2] for s in res.canonical.spheres]
    r, z = res.grid.axes()
    phi = np.where(z[None, :] < 0.5 * (zs[0] + zs[1]), res.phi, -1.0)  # the upper half drained away
    pieces = meridian.surface_topology(res.canonical, res.grid, phi)
    assert [(p["euler_characteristic"], p["boundary_loops"]) for p in pieces] == [(1, 1)]

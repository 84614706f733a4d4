"""Clusters of more than three spheres (phasefield.builders.cluster): a tetrahedron of four and a square
pyramid of five.  With little water in pendular rings each ring is an exact two-sphere bridge, so the
force on every sphere is the vector sum of the exact forces of its rings; that checks the 3-D grid, the
rings start with one volume per ring, the mirror reduction and the bodies' bookkeeping on many spheres."""

import numpy as np
import pytest

from phasefield import simulate
from phasefield.builders import cluster, on_wall_centers, pyramid_centers, tetrahedron_centers
from phasefield.exact import young_laplace as yl
from phasefield.exact.plate import bridge_sphere_plate
from phasefield.geometry import surface_gaps

THETA, GAP = 20.0, 0.05


def _exact_ring_forces(centers, pairs, volume):
    """The force on every sphere of rings of ``volume`` on ``pairs``, each the exact two-sphere bridge
    pulling its spheres together, and that bridge's Laplace pressure."""
    bridge = yl.bridge_fixed_volume(volume, GAP, THETA)
    forces = np.zeros((len(centers), 3))
    for i, j in pairs:
        u = (centers[j] - centers[i]) / np.linalg.norm(centers[j] - centers[i])
        forces[i] += bridge.force * u
        forces[j] -= bridge.force * u
    return forces, bridge.laplace_pressure


@pytest.mark.slow
@pytest.mark.parametrize("shape", ["tetrahedron", "pyramid"])
def test_rings_of_a_cluster_are_exact_bridges(shape):
    """0.02 of water per ring (theta 20, gaps 0.05) at 12 cells per meniscus: one pendular ring on each
    close pair (6 of the tetrahedron, 8 of the pyramid; not the pyramid's base diagonals), each holding its
    0.02 and its exact pressure within 2%, and the force on every sphere the sum of its rings' exact forces
    within 2.5% of one sphere's force (the rings' discretisation error at this resolution, as for three)."""
    centers = tetrahedron_centers(GAP) if shape == "tetrahedron" else pyramid_centers(GAP)
    pairs = sorted(p for p, g in surface_gaps(centers, np.ones(len(centers))).items() if g < GAP + 1e-9)
    assert len(pairs) == (6 if shape == "tetrahedron" else 8)
    res = simulate(cluster(centers, THETA, volume=0.02 * len(pairs), initial="rings", grid={"cells_per_meniscus": 12}))
    assert res.converged, res.warnings
    assert res.settings["symmetry"]["factor"] == 4
    assert sorted(tuple(b["spheres"]) for b in res.clusters) == pairs
    assert all(b["morphology"] == "pendular ring" for b in res.clusters)
    assert [b["volume"] for b in res.clusters] == pytest.approx([0.02] * len(pairs), rel=1e-3)
    exact, pressure = _exact_ring_forces(centers, pairs, 0.02)
    forces = np.array([s["force"] for s in res.spheres])
    scale = np.linalg.norm(exact, axis=1).max()
    assert np.linalg.norm(forces - exact, axis=1).max() < 0.025 * scale
    for b in res.clusters:
        assert b["laplace_pressure"] == pytest.approx(pressure, rel=0.02)


def test_cluster_builders_put_every_neighbour_at_the_gap():
    for centers, n_close in ((tetrahedron_centers(0.1, 2.0), 6), (pyramid_centers(0.1, 2.0), 8)):
        gaps = surface_gaps(centers, np.full(len(centers), 2.0))
        close = [g for g in gaps.values() if g < 0.5]
        assert len(close) == n_close and close == pytest.approx([0.1] * n_close, abs=1e-12)
        assert np.allclose(centers.mean(axis=0)[:2], 0.0)


@pytest.mark.slow  # 13 s: 1.7 million active cells
def test_rings_of_spheres_resting_on_a_wall_are_exact_bridges():
    """A sphere resting on two spheres on a floor (gaps 0.05 between spheres, 0.1 to the floor, theta 20 on all
    solids), 0.02 of water per ring started as rings, at 12 cells per meniscus: three sphere-sphere rings and
    two sphere-floor rings, each holding its 0.02.  Every ring is an exact bridge (two spheres, or a sphere and a
    plate: phasefield.exact.plate), so the force on every sphere is the vector sum of its rings' exact forces
    and the floor's is the sum of the two plate bridges' (measured: 1.3% and 1.9%); each ring's pressure is its
    exact bridge's (measured 1.3% and 2.4%)."""
    wall_gap = 0.1
    centers = on_wall_centers(GAP, wall_gap)
    floor = [{"point": [0, 0, 0], "normal": [0, 0, 1], "contact_angle": THETA}]
    res = simulate(cluster(centers, THETA, volume=0.1, initial="rings", grid={"cells_per_meniscus": 12}, walls=floor))
    assert res.converged
    rings = sorted((tuple(b["spheres"]), tuple(b["walls"])) for b in res.clusters)
    assert rings == [((0,), (0,)), ((0, 1), ()), ((0, 2), ()), ((1,), (0,)), ((1, 2), ())]
    assert [b["volume"] for b in res.clusters] == pytest.approx([0.02] * 5, rel=1e-3)
    exact, pressure = _exact_ring_forces(centers, [(0, 1), (0, 2), (1, 2)], 0.02)
    plate = bridge_sphere_plate(0.02, wall_gap, THETA, THETA)
    exact[:2, 2] -= plate.force  # the floor pulls the lower two down
    forces = np.array([s["force"] for s in res.spheres])
    assert np.linalg.norm(forces - exact, axis=1).max() < 0.025 * np.linalg.norm(exact, axis=1).max()
    assert res.walls[0]["force"][2] == pytest.approx(2 * plate.force, rel=0.025)
    for b in res.clusters:
        want = plate.laplace_pressure if b["walls"] else pressure
        assert b["laplace_pressure"] == pytest.approx(want, rel=0.03)

"""phasefield.builders: the ready-made scenes are the placements they say."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from phasefield.builders import triangle_centers, two_spheres


@pytest.mark.parametrize("gap, radius", [(0.04, 1.0), (0.2, 1.0), (0.0, 2.5)])
def test_triangle_centers_are_gap_apart_around_the_origin(gap, radius):
    c = triangle_centers(gap, radius)
    for i, j in itertools.combinations(range(3), 2):
        assert np.linalg.norm(c[i] - c[j]) - 2 * radius == pytest.approx(gap, abs=1e-12)
    np.testing.assert_allclose(c.mean(axis=0), 0.0, atol=1e-12)
    assert c[0][0] == pytest.approx(0.0, abs=1e-12) and c[0][1] > 0 and np.all(c[:, 2] == 0)
    np.testing.assert_allclose(c[2], c[1] * [-1, 1, 1], atol=1e-12)  # mirror images in x = 0


def test_two_spheres_surfaces_are_gap_apart_along_the_axis():
    scene = two_spheres(30.0, 0.1, volume=0.05, radii=(1.0, 2.0), axis=(1.0, 1.0, 0.0))
    c0, c1 = scene.centers
    assert np.linalg.norm(c1 - c0) - 3.0 == pytest.approx(0.1)
    np.testing.assert_allclose((c1 - c0) / np.linalg.norm(c1 - c0), [2**-0.5, 2**-0.5, 0.0])

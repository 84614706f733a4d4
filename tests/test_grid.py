"""The 3-D grid: sampling one lattice's field onto another."""

from __future__ import annotations

import numpy as np
import pytest

from phasefield.grid import Grid
from phasefield.symmetry import NO_MIRRORS, Mirrors


def _grid(origin, spacing, shape):
    ones = np.ones(shape)
    return Grid(
        origin=np.asarray(origin, float),
        spacing=spacing,
        shape=shape,
        interface_width=1.5 * spacing,
        psi=ones,
        wall=0 * ones,
        active=ones.astype(np.uint8),
    )


@pytest.mark.parametrize("mirrored", [False, True])
@pytest.mark.parametrize("ratio", [0.5, 2.0, 0.37])
def test_sample_onto_a_lattice_is_sample_at_its_cell_centres(mirrored, ratio):
    """The separable trilinear interpolation onto another grid's cell centres gives what the pointwise one
    gives, gas beyond the source's first and last cell centres included, with and without mirror planes at
    the box's lower faces (a target reaching across them folds back)."""
    rng = np.random.default_rng(7)
    source = _grid((0.0, 0.0, 0.0), 0.1, (12, 9, 7))
    phi = rng.uniform(-1, 1, source.shape)
    mirrors = Mirrors(axes=(0, 2), planes=(0.0, 0.0, 0.0), permutations=((), ())) if mirrored else NO_MIRRORS
    h = 0.1 * ratio
    target = _grid((-0.23, 0.04, -0.11), h, tuple(int(np.ceil(1.5 / h)) for _ in range(3)))
    expected = source.sample(phi, target.points(), mirrors)
    got = source.sample_onto(phi, target, mirrors)
    assert got.shape == target.shape
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-14)
    assert (got == -1.0).any() and (got > -1.0).any()  # both gas beyond the box and values inside


def test_a_field_sampled_onto_its_own_lattice_is_itself():
    """The cell centres of a grid, sampled onto the grid itself, are its values, the first and last layers
    included: a centre that (x - origin) / h - 1/2 puts a rounding error past the last index is that centre,
    not gas (it is in about one lattice in ten)."""
    rng = np.random.default_rng(11)
    for _ in range(40):
        h = float(rng.uniform(0.005, 0.2))
        g = _grid(rng.uniform(-2, 2, 3), h, tuple(int(n) for n in rng.integers(2, 9, 3)))
        phi = rng.uniform(-0.9, 0.9, g.shape)
        np.testing.assert_allclose(g.sample_onto(phi, g), phi, rtol=0, atol=1e-12)

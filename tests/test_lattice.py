"""The lattice's binary morphology (phasefield.lattice) is scipy.ndimage's: dilation and erosion by the face
and the full neighbourhood, with cells beyond the array False, and the opening; the bodies' nearest-body regions
(phasefield.analysis.topology.nearest_labels) are its distance transform where they matter."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

from phasefield import lattice


@pytest.mark.parametrize("shape", [(1, 1, 1), (1, 5, 7), (2, 3, 4), (17, 12, 9), (20, 30), (1, 9)])
def test_morphology_matches_scipy(shape):
    rng = np.random.default_rng(sum(shape))
    cross = ndimage.generate_binary_structure(len(shape), 1)
    box = ndimage.generate_binary_structure(len(shape), len(shape))
    for density in (0.05, 0.4, 0.8):
        mask = rng.random(shape) < density
        for iterations in (1, 3):
            for structure, full in ((cross, False), (box, True)):
                np.testing.assert_array_equal(
                    lattice.dilate(mask, iterations, box=full),
                    ndimage.binary_dilation(mask, structure=structure, iterations=iterations),
                )
                np.testing.assert_array_equal(
                    lattice.erode(mask, iterations, box=full),
                    ndimage.binary_erosion(mask, structure=structure, iterations=iterations),
                )
        np.testing.assert_array_equal(lattice.opening(mask), ndimage.binary_opening(mask, structure=box))


@pytest.mark.slow
def test_a_run_of_the_trimer_modules_does_not_import_scipy_ndimage():
    """The single-state measures use the lattice and the compiled components: scipy.ndimage (0.2 s of
    start-up) is imported by the operations that need distance transforms only."""
    import subprocess
    import sys

    code = (
        "import sys; import phasefield.api, phasefield.analysis.contact, phasefield.analysis.surface; "
        "print('scipy.ndimage' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_nearest_labels_are_the_distance_transform_around_the_bodies():
    """The nearest-body regions of several bodies: exactly scipy's feature transform of the whole box within 16
    cells of the bodies' box, and beyond it a label of the box's nearest cell (every cell gets one body)."""
    from phasefield.analysis.topology import REGION_PAD, _padded_box, nearest_labels

    rng = np.random.default_rng(3)
    labels = np.zeros((90, 70, 60), np.int32)
    for body in range(1, 4):
        c = [int(rng.integers(25, n - 25)) for n in labels.shape]
        labels[tuple(slice(x - 3, x + 4) for x in c)] = body
    whole = labels[tuple(ndimage.distance_transform_edt(labels == 0, return_indices=True)[1])]
    got = nearest_labels(labels)
    box = _padded_box(labels > 0, REGION_PAD)
    np.testing.assert_array_equal(got[box], whole[box])
    assert got.min() >= 1 and np.mean(got == whole) > 0.9

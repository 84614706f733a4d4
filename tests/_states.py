"""Comparing two relaxed states of one scene (two ways of relaxing it that must reach the same minimum)."""

from __future__ import annotations

import numpy as np
import pytest


def assert_same_state(a, b, *, force, pressure, energy, volume):
    """Both converged, every sphere's force of ``b`` within ``force`` times the largest of ``a``'s, the Laplace
    pressure within ``pressure`` and the energy within ``energy`` (relative), and ``b`` holding ``volume`` to
    1e-9."""
    assert a.converged and b.converged
    f_a = np.array([s["force"] for s in a.spheres])
    f_b = np.array([s["force"] for s in b.spheres])
    np.testing.assert_allclose(f_b, f_a, atol=force * np.abs(f_a).max())
    assert b.laplace_pressure == pytest.approx(a.laplace_pressure, rel=pressure)
    assert b.energy == pytest.approx(a.energy, rel=energy)
    assert b.volume == pytest.approx(volume, rel=1e-9)

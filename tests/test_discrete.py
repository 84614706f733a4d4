"""The narrow band (:class:`phasefield.discrete.NarrowBand`): the same energy, volume, gradient and forces as
the whole box, and relaxed states that do not depend on it."""

import numpy as np
import pytest
from _states import assert_same_state

from phasefield import kernels
from phasefield.builders import triangle_centers
from phasefield.discrete import BAND_DEPTH, DiscreteProblem, NarrowBand, narrow_band
from phasefield.equilibrium import relax_scene
from phasefield.grid import build_grid
from phasefield.io.config import load_scene
from phasefield.kernels import reference as kernels_reference
from phasefield.model import EnergyModel
from phasefield.scene import GridSettings, Scene, Sphere


@pytest.fixture(scope="module")
def bridge():
    """A two-sphere bridge field: a tanh profile about a cylinder of radius 0.3, bulk far from it."""
    scene = Scene(
        spheres=(Sphere((0.013, -0.021, -1.04), 1.0, 30.0), Sphere((0.0, 0.017, 1.06), 0.9, 70.0)),
        volume=0.05,
        grid=GridSettings(spacing=0.05),
    )
    eps = 0.075
    g = build_grid(scene, 0.05, eps, np.array([-1.5, -1.45, -0.9]), np.array([1.45, 1.5, 0.95]))
    phi = np.tanh((0.3 - np.linalg.norm(g.points()[..., :2], axis=-1)) / (np.sqrt(2) * eps))
    phi[g.active == 0] = -1.0
    problem = DiscreteProblem(scene, g, EnergyModel.for_scene(scene, eps))
    return problem, phi


def test_the_band_holds_the_interface_and_leaves_the_bulk(bridge):
    problem, phi = bridge
    band = narrow_band(problem, phi)
    act = problem.grid.active.astype(bool)
    assert band[act & (np.abs(phi) < 1 - BAND_DEPTH)].all()
    assert not band[~act].any()
    # most of the box is bulk: the band is a small part of it
    assert 0.05 < band.sum() / act.sum() < 0.6


def test_band_energy_gradient_volume_and_forces_are_the_whole_box_s(bridge):
    """Scattered into the held field, the band's values give the whole box's energy (every part), volume and
    forces, and its gradient at the band's cells, to round-off: at the field the band was made from, and at a
    perturbed one."""
    problem, phi = bridge
    nb = NarrowBand(problem, phi, narrow_band(problem, phi))
    rng = np.random.default_rng(3)
    for values in (nb.values(phi), nb.values(phi) + 0.05 * rng.standard_normal(len(nb.index))):
        whole = nb.expand(values)
        g_band, g_whole = np.empty(len(nb.index)), np.empty(phi.shape)
        e_band, parts_band = nb.energy_gradient(values, -2.0, g_band)
        e_whole, parts_whole = problem.energy_gradient(whole, -2.0, g_whole)
        assert e_band == pytest.approx(e_whole, rel=1e-13)
        for key in parts_whole:
            assert parts_band[key] == pytest.approx(parts_whole[key], rel=1e-12)
        np.testing.assert_allclose(g_band, g_whole.ravel()[nb.index], rtol=1e-10, atol=1e-12 * np.abs(g_whole).max())
        n_band, n_whole = np.empty(len(nb.index)), np.empty(phi.shape)
        v_band = nb.volume_gradient(values, n_band)
        v_whole = problem.volume_gradient(whole, n_whole)
        assert v_band == pytest.approx(v_whole, rel=1e-12)
        np.testing.assert_allclose(n_band, n_whole.ravel()[nb.index], rtol=1e-14, atol=0)
        np.testing.assert_allclose(nb.forces(values, -2.0), problem.forces(whole, -2.0), rtol=1e-12, atol=1e-14)


def test_a_rebuilt_band_carries_the_held_forces_over(bridge):
    """A band rebuilt around a field whose interface has moved (the cylinder widened and shifted) takes the
    held cells' part of the forces from the band it replaces, evaluating only the cells that join or leave
    the band's neighbourhood: the whole box's forces, as a band made afresh gives them."""
    problem, phi = bridge
    first = NarrowBand(problem, phi, narrow_band(problem, phi))
    first.forces(first.values(phi), -2.0)  # its held part, made on first use
    g = problem.grid
    eps = g.interface_width
    radius = np.linalg.norm(g.points()[..., :2] - np.array([0.06, -0.04]), axis=-1)
    moved = np.tanh((0.36 - radius) / (np.sqrt(2) * eps))
    moved[g.active == 0] = -1.0
    # what the first band's relaxation could have reached: its cells moved, every held cell as it was
    phi2 = first.expand(first.values(moved))
    band = narrow_band(problem, phi2)
    carried, fresh = NarrowBand(problem, phi2, band, previous=first), NarrowBand(problem, phi2, band)
    assert carried._held_forces is not None and (carried._near != first._near).any()
    for values in (carried.values(phi2), carried.values(phi2) + 0.02):
        expected = problem.forces(carried.expand(values), -2.0)
        np.testing.assert_allclose(carried.forces(values, -2.0), expected, rtol=1e-11, atol=1e-13)
        np.testing.assert_allclose(fresh.forces(values, -2.0), expected, rtol=1e-11, atol=1e-13)


def test_cell_volume_gradient_matches_reference():
    rng = np.random.default_rng(7)
    phi, w = rng.uniform(-1.2, 1.2, 1001), rng.uniform(0, 1e-3, 1001)
    a, b = np.empty(1001), np.empty(1001)
    assert kernels.cell_volume_gradient(phi, w, a) == pytest.approx(
        kernels_reference.cell_volume_gradient(phi, w, b), rel=1e-13
    )
    np.testing.assert_allclose(a, b, rtol=1e-14)


def _trimer(band):
    return load_scene(
        {
            "spheres": [
                {"center": [float(v) for v in c], "radius": 1.0, "contact_angle": 20.0} for c in triangle_centers(0.05)
            ],
            "liquid": {"volume": 0.3},
            "grid": {"cells_per_meniscus": 8},
            "solver": {"narrow_band": band},
        }
    )


@pytest.mark.slow
def test_a_trimer_relaxed_in_the_band_is_the_whole_box_s():
    """The funicular trimer (theta 20, gaps 0.05, V 0.3) relaxed on its narrow band and on the whole box: the
    same forces to 1e-5, Laplace pressure to 1e-5 and energy to 1e-6 (relative).  A band that held a cell
    not at its own equilibrium (a diffuse-wall cell the liquid is about to wet) moves the energy by more;
    the tolerances are far below the discretisation error (about 1% in force here) and above the
    convergence tolerance of either run."""
    whole, banded = relax_scene(_trimer(False)), relax_scene(_trimer(True))
    assert_same_state(whole, banded, force=1e-5, pressure=1e-5, energy=1e-6, volume=0.3)

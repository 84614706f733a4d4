r"""The surface tension the lattice actually carries, measured on a spherical drop.

On a grid of spacing h the discrete interface of width eps does not carry
exactly sigma: the lattice changes the gradient energy by an amount that
depends only on eps/h (and on the interface's orientation to the grid).  It
does not vanish when h -> 0 at fixed eps/h, so it leaves a fixed bias in the
contact angle and the Laplace pressure unless it is accounted for.

We measure it the way it enters the physics, by the Young-Laplace law of a free
spherical drop on the lattice: relax a drop of radius R = 15 eps (one octant,
mirror faces) at fixed volume and take

.. math::  \sigma_h = \Delta p\, R_V / 2, \qquad R_V = (3V/4\pi)^{1/3},

which averages over all orientations.  (The result is independent of R: it
changes by 2e-5 between R = 15 eps and 30 eps.)  The gradient coefficient is
then scaled by 1/sigma_h, so that the lattice interface carries sigma and
Young's law sees the wall energy and the interface tension in the right ratio.

``TABLE`` holds values measured by ``validation/calibrate_lattice.py``; other
ratios are measured on first use (about a second) and cached.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from .discrete import DiscreteProblem
from .grid import Grid
from .model import SQRT2, EnergyModel
from .scene import Scene, SolverSettings
from .solvers.lbfgs import relax_lbfgs

# cells per interface width -> sigma_h / sigma (validation/calibrate_lattice.py)
TABLE = {
    1.5: 0.9954689000532155,
    2.0: 0.9974779192148591,
}


def drop_surface_tension(cells_per_width: float, drop_radius: float = 15.0) -> float:
    """sigma_h / sigma from the Laplace pressure of a lattice drop (module docstring).

    ``drop_radius`` is in interface widths.
    """
    h = 1.0
    eps = float(cells_per_width) * h
    r0 = drop_radius * eps
    n = int(np.ceil((r0 + 10 * eps) / h))
    shape = (n, n, n)
    ax = (np.arange(n) + 0.5) * h
    x, y, z = np.meshgrid(ax, ax, ax, indexing="ij")
    r = np.sqrt(x * x + y * y + z * z)
    grid = Grid(
        origin=np.zeros(3),
        spacing=h,
        shape=shape,
        interface_width=eps,
        psi=np.ones(shape),
        wall=np.zeros(shape),
        active=np.ones(shape, np.uint8),
    )
    settings = SolverSettings(pressure_tol=1e-6, force_tol=1.0, energy_tol=1e-13, max_iterations=5000)
    # a free drop: no spheres, so not a user's scene (the config marks it as built here, unchecked)
    scene = Scene(spheres=(), volume=1.0, solver=settings, config={"built_by": "phasefield.calibration"})
    phi = np.tanh((r0 - r) / (SQRT2 * eps))
    return relaxed_drop_tension(
        DiscreteProblem(scene, grid, drop_model(eps)),
        phi,
        settings,
        4.0 / 3.0 * np.pi * r0**3 / 8.0,
        fraction=1.0 / 8.0,
    )


def drop_model(interface_width: float):
    """The energy of a free drop (sigma = 1, no walls, no lattice correction) for the calibrations."""
    return EnergyModel(
        surface_tension=1.0, interface_width=interface_width, kappa=3.0 / (2.0 * SQRT2), wetting=False, pressure=None
    )


def relaxed_drop_tension(problem, phi, settings, volume_target, fraction) -> float:
    r"""sigma_h = dp R_V / 2 of the drop ``phi`` relaxed on ``problem`` at ``volume_target``, where the
    box holds ``fraction`` of the whole drop (mirror faces), R_V = (3 V / (4 pi fraction))^(1/3)."""
    res = relax_lbfgs(problem, phi, settings, volume_target=volume_target)
    radius = (3.0 * res.volume / fraction / (4.0 * np.pi)) ** (1.0 / 3.0)
    return float(res.laplace_pressure * radius / 2.0)


def tabulated(table, cells_per_width: float, measure) -> float:
    """table[cells_per_width] when tabulated (to 1e-9), else measure(cells_per_width)."""
    for key, value in table.items():
        if abs(key - cells_per_width) < 1e-9:
            return value
    return measure(cells_per_width)


@lru_cache(maxsize=32)
def lattice_surface_tension(cells_per_width: float) -> float:
    """sigma_h / sigma for this eps/h: tabulated, else measured (cached)."""
    return tabulated(TABLE, cells_per_width, drop_surface_tension)

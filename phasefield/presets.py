r"""The accuracy presets: what ``accuracy: fast | default | accurate`` (or a relative force error)
means in resolution and solver tolerances, and Richardson's estimate from two resolutions.

The presets are plain data, read by the scene parser (:mod:`phasefield.io.config`) and applied by the
accuracy layer (:mod:`phasefield.studies.accuracy`), which documents how they were measured.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

#: observed order of the force and pressure errors in the resolution (docs/performance.md, "What accuracy costs")
ORDER = 1.5
#: Roache's safety factor of a two-grid convergence index
SAFETY = 3.0


@dataclass(frozen=True)
class Preset:
    """``cells_per_meniscus`` at an interface width of 1.5 cells sets the interface width; on the (r, z)
    grid, where cells are cheap, the lattice under that width is ``rz_cells_per_width`` cells per width
    (the same width, a finer spacing)."""

    name: str
    force_target: float
    cells_per_meniscus: float
    extrapolate: bool
    energy_tol: float
    force_tol: float
    pressure_tol: float
    rz_cells_per_width: float = 1.5
    #: cells per meniscus on the (r, z) grid (at ``rz_cells_per_width``); by default the interface width
    #: of ``cells_per_meniscus``, on the finer lattice
    rz_cells_per_meniscus: float | None = None
    #: whether to extrapolate on the (r, z) grid (by default as on the 3-D grid)
    rz_extrapolate: bool | None = None
    #: (force, pressure): the relative lattice bias of the preset's values on the 3-D grid that the
    #: two solves cannot see, added to their error estimates there (None: none measured)
    lattice_bias_3d: tuple[float, float] | None = None

    def extrapolates(self, axisymmetric: bool) -> bool:
        """Whether the reported force and pressure are extrapolated, on the 3-D or the (r, z) grid."""
        if axisymmetric and self.rz_extrapolate is not None:
            return self.rz_extrapolate
        return self.extrapolate

    def resolution(self, axisymmetric: bool, scale: float = 1.0) -> tuple[float, float]:
        """(cells per meniscus, cells per interface width) on the 3-D or the (r, z) grid, the resolution
        times ``scale`` (1/2 for the companion solve)."""
        if not axisymmetric:
            return self.cells_per_meniscus * scale, BASE_CELLS_PER_WIDTH
        cpw = self.rz_cells_per_width
        level = self.rz_cells_per_meniscus or self.cells_per_meniscus * cpw / BASE_CELLS_PER_WIDTH
        return level * scale, cpw


#: the interface width in cells that the presets' levels refer to
BASE_CELLS_PER_WIDTH = 1.5

PRESETS = {
    "fast": Preset("fast", 0.05, 8.0, False, 1e-7, 1e-2, 3e-2),
    "default": Preset("default", 0.01, 22.0, False, 1e-9, 1e-3, 1e-2),
    # on the (r, z) grid: 160 cells per meniscus at 3 cells per width, not extrapolated.  The finer
    # lattice removes the pressure bias of a 1.5-cell interface (docs/validation.md, "The accuracy presets": at 80 cells
    # per meniscus, pressure max 1.6% -> 0.66%, force max 0.51% -> 0.12%), the thinner interface the
    # rest; at 160 cells extrapolation no longer pays (force max 0.13% -> 0.14%) and its estimate, the
    # correction's size, brackets 4 of 12 forces where the convergence index brackets 10
    # on the 3-D grid (1.5 cells per width, extrapolated) the 12 validation cases were off by up to
    # 0.19% in force and 0.99% in pressure, and the correction |delta| bracketed only 8 of the forces and
    # 5 of the pressures: a lattice bias the difference of the two solves does not see
    # (docs/accuracy_presets_3d_accurate.txt), so those worst errors are added to the estimates there
    "accurate": Preset(
        "accurate",
        0.003,
        40.0,
        True,
        1e-10,
        1e-4,
        1e-3,
        rz_cells_per_width=3.0,
        rz_cells_per_meniscus=160.0,
        rz_extrapolate=False,
        lattice_bias_3d=(0.002, 0.01),
    ),
}
NAMES = tuple(PRESETS)
#: the smallest numeric target a preset is validated for
MIN_TARGET = PRESETS["accurate"].force_target


def preset_for(accuracy) -> Preset:
    """The preset of a name, or the cheapest one whose force target is at most the number given."""
    if isinstance(accuracy, str):
        return PRESETS[accuracy]
    for p in sorted(PRESETS.values(), key=lambda p: -p.force_target):
        if p.force_target <= float(accuracy):
            return p
    return PRESETS["accurate"]


def apply_preset(scene, preset: Preset, scale: float = 1.0):
    """``scene`` with the preset's resolution (:meth:`Preset.resolution`, times ``scale``) and tolerances
    and no ``accuracy`` (so it runs once)."""
    level, cpw = preset.resolution(scene.grid.axisymmetric, scale)
    grid = dataclasses.replace(
        scene.grid, spacing=None, interface_width=None, cells_per_width=cpw, cells_per_meniscus=level
    )
    solver = dataclasses.replace(
        scene.solver, energy_tol=preset.energy_tol, force_tol=preset.force_tol, pressure_tol=preset.pressure_tol
    )
    return dataclasses.replace(scene, grid=grid, solver=solver, accuracy=None)


def richardson(fine, coarse, order: float = ORDER):
    r"""delta = (Q_L - Q_{L/2}) / (2^p - 1), elementwise."""
    return (np.asarray(fine, float) - np.asarray(coarse, float)) / (2.0**order - 1.0)

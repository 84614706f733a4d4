r"""The numba-compiled kernels, one module per grid or task, each beside its numpy twin.

* :mod:`.cartesian`: energy, volume and force stencils of the 3-D grid;
* :mod:`.axisymmetric`: the same on the (r, z) grid;
* :mod:`.vector`: the vector algebra of the L-BFGS iteration (threaded and serial);
* :mod:`.lbfgs_rz`: the (r, z) L-BFGS iteration fused into one compiled loop;
* :mod:`.chebyshev`: the bulk-Hessian preconditioner of the 3-D L-BFGS iteration;
* :mod:`.crossings`: the sharp meniscus of the shape measures;
* :mod:`.interpolation`: trilinear samples of a 3-D field (the shape measures', the surface normals');
* :mod:`.morphology`: binary dilation on the 3-D grid (the narrow band's) and connected components;
* :mod:`.displacement`: the displacement field that carries a field onto moved spheres;
* :mod:`.reference`: plain-numpy twins of the stencils (same signatures, same results to rounding),
  used by the tests only.

The discrete energy they evaluate (cell-centred grid, spacing ``h``; ``active`` marks the cells that
hold fluid unknowns; faces exist only between two active cells, a no-flux condition at the box boundary
and at the solid cut):

.. math::

    \Omega_h = \sum_c h^3\Big[\kappa\psi_c\frac{W(\phi_c)}{\epsilon}
               + w_c\,h(\bar\phi_c) - \Delta p\,\psi_c\,h(\phi_c)\Big]
             + \sum_{\text{faces } ab} h\,\frac{\kappa\epsilon}{2}\,
               \frac{\psi_a+\psi_b}{2}\,(\phi_b-\phi_a)^2 ,

with :math:`\bar\phi = \min(1, \max(-1, \phi))` in the wall term and the volume
:math:`V_h = \sum_c h^3 \psi_c h(\phi_c)`.  The callers use this package's namespace
(``kernels.energy_gradient``); the submodules only organise it.
"""

from .axisymmetric import (
    TWO_PI,
    axisym_energy_gradient,
    axisym_psi_derivative_weight,
    axisym_sphere_force,
    axisym_volume_gradient,
)
from .cartesian import (
    STENCIL_ROWS,
    energy_gradient,
    psi_derivative_weight,
    row_runs,
    runs_energy_gradient,
    runs_potential_energy_gradient,
    sphere_force,
    volume_gradient,
)
from .crossings import meridian_crossings
from .displacement import displacement_field
from .interpolation import trilinear
from .lbfgs_rz import axisym_lbfgs_iterations
from .morphology import dilate, label
from .vector import (
    PARALLEL,
    SERIAL,
    axpy,
    axpy_dot,
    axpy_weighted,
    cell_volume_gradient,
    dot,
    gather,
    lincomb,
    max_abs,
    region_sums,
    scaled_combination,
    scatter,
    weighted_dots,
)

__all__ = [
    "PARALLEL",
    "SERIAL",
    "STENCIL_ROWS",
    "TWO_PI",
    "axisym_energy_gradient",
    "axisym_lbfgs_iterations",
    "axisym_psi_derivative_weight",
    "axisym_sphere_force",
    "axisym_volume_gradient",
    "axpy",
    "axpy_dot",
    "axpy_weighted",
    "cell_volume_gradient",
    "dilate",
    "displacement_field",
    "dot",
    "gather",
    "energy_gradient",
    "lincomb",
    "max_abs",
    "meridian_crossings",
    "trilinear",
    "region_sums",
    "label",
    "psi_derivative_weight",
    "row_runs",
    "runs_energy_gradient",
    "runs_potential_energy_gradient",
    "scaled_combination",
    "scatter",
    "sphere_force",
    "volume_gradient",
    "weighted_dots",
]

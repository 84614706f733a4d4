"""Compilation options shared by the kernels (one place, so that every kernel caches alike)."""

from __future__ import annotations

_OPTS = dict(parallel=True, fastmath=False, cache=True, nogil=True)


#: the stencils may reassociate sums and fuse multiply-adds, which lets LLVM vectorise their inner loop
#: (twice the speed of the scalar loop, benchmarks/bench_kernels.py); nothing that assumes finite values
#: ('nnan', 'ninf'), so a NaN still reaches the energy and stops the solver
_STENCIL_OPTS = dict(_OPTS, fastmath={"reassoc", "contract", "nsz"})


#: serial kernels, for the (r, z) grid's 10^3-10^5 cells (a parallel region costs more than the work)
_OPTS_2D = dict(parallel=False, fastmath=False, cache=True, nogil=True)

#: as _STENCIL_OPTS: sums may be reassociated, nothing assumes finite values
_STENCIL_OPTS_2D = dict(_OPTS_2D, fastmath={"reassoc", "contract", "nsz"})

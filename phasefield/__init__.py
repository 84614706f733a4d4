"""phasefield: diffuse-interface simulation of capillary liquid bridges between spheres.

The public interface:

>>> import phasefield as pf
>>> scene = pf.load_scene("configs/pendular.yaml")          # doctest: +SKIP
>>> result = pf.simulate(scene)                             # doctest: +SKIP
>>> result.spheres[1]["force"], result.laplace_pressure     # doctest: +SKIP

:func:`load_scene` reads and checks a YAML scene (or a dict); a :class:`Scene` built in Python gets
the same checks.  :func:`simulate` relaxes one equilibrium state (a :class:`Result`), :func:`sweep`
moves the spheres step by step and locates the rupture (a :class:`SweepResult`).  Every error caused
by the input is a :class:`PhasefieldError` (a ``ValueError``); a bad key is a :class:`ConfigError`
naming it.
"""

import importlib

from ._version import __version__
from .errors import ConfigError, OutputExistsError, PhasefieldError, SnapshotError
from .io.config import load_scene
from .scene import GridSettings, Scene, SolverSettings, Sphere, SweepSettings, Wall

# The solver pulls in numba and its compiled kernels (about a second); ``import phasefield`` stays light
# and the names below load them on first use (PEP 562).
_LAZY = {
    "simulate": "api",
    "sweep": "api",
    "Result": "equilibrium",
    "SweepResult": "studies.sweep",
    "two_spheres": "builders",
}


def __getattr__(name):
    if name in _LAZY:
        value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'phasefield' has no attribute {name!r}")


__all__ = [
    "ConfigError",
    "GridSettings",
    "OutputExistsError",
    "PhasefieldError",
    "Result",
    "Scene",
    "SnapshotError",
    "SolverSettings",
    "Sphere",
    "SweepResult",
    "SweepSettings",
    "Wall",
    "__version__",
    "load_scene",
    "simulate",
    "sweep",
    "two_spheres",
]

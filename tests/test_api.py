"""The public façade, ``import phasefield as pf``: what a user's script touches.

The solver's names load on first use (``import phasefield`` stays light), stay the functions they are
whatever else is imported, and a :class:`~phasefield.Scene` built in Python meets the same checks, with
the same one-line errors, as a YAML scene.
"""

from __future__ import annotations

import subprocess
import sys

import pytest

import phasefield as pf
from phasefield.errors import ConfigError


def test_import_phasefield_does_not_load_the_solver():
    code = "import sys, phasefield; print('numba' in sys.modules, 'phasefield.equilibrium' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["False", "False"]


def test_the_facade_names_stay_functions():
    """``phasefield.simulate`` was once both a function and a module name: importing the solver's modules
    must not replace the function."""
    import phasefield.equilibrium  # noqa: F401  (the import under test)
    import phasefield.studies.sweep  # noqa: F401

    assert callable(pf.simulate) and callable(pf.sweep)
    assert pf.simulate.__module__ == "phasefield.api" and pf.sweep.__module__ == "phasefield.api"
    assert pf.Result.__name__ == "Result" and pf.SweepResult.__name__ == "SweepResult"
    assert set(pf.__all__) <= set(dir(pf)) | set(pf._LAZY)
    with pytest.raises(AttributeError):
        pf.no_such_name  # noqa: B018


def test_a_scene_built_in_python_is_checked():
    with pytest.raises(ConfigError) as info:
        pf.Scene(spheres=(pf.Sphere((0.0, 0.0, 0.0), -1.0, 30.0),), volume=0.1)
    assert info.value.field == "spheres[0].radius"
    assert isinstance(info.value, ValueError) and "\n" not in str(info.value)
    with pytest.raises(ConfigError) as info:
        pf.Scene(spheres=(pf.Sphere((0.0, 0.0, 0.0), 1.0, 200.0),), volume=0.1)
    assert info.value.field == "spheres[0].contact_angle"
    with pytest.raises(ConfigError) as info:
        pf.Scene(spheres=(pf.Sphere((0.0, 0.0, 0.0), 1.0, 30.0),), volume=0.1, pressure=-1.0)
    assert info.value.field.startswith("liquid")


def test_a_scene_built_in_python_gets_the_yaml_defaults_resolved():
    """grid.axisymmetric is "auto" by default: resolved to the (r, z) grid for two coaxial spheres, the
    3-D grid for three, as load_scene resolves it."""
    pair = (pf.Sphere((0.0, 0.0, -1.05), 1.0, 30.0), pf.Sphere((0.0, 0.0, 1.05), 1.0, 30.0))
    assert pf.Scene(spheres=pair, volume=0.05).grid.axisymmetric is True
    three = pair + (pf.Sphere((2.2, 0.0, 0.0), 1.0, 30.0),)
    assert pf.Scene(spheres=three, volume=0.05).grid.axisymmetric is False
    asked = pf.Scene(spheres=pair, volume=0.05, grid=pf.GridSettings(axisymmetric=False))
    assert asked.grid.axisymmetric is False
    yaml = pf.load_scene(
        {
            "spheres": [{"center": list(s.center), "radius": s.radius, "contact_angle": s.contact_angle} for s in pair],
            "liquid": {"volume": 0.05},
        }
    )
    assert yaml.grid == pf.Scene(spheres=pair, volume=0.05).grid


def test_simulate_takes_a_scene_a_mapping_or_a_path(tmp_path):
    with pytest.raises(ConfigError) as info:
        pf.simulate({"spheres": [], "liquid": {"volume": 0.1}})  # a mapping is read by load_scene
    assert info.value.field == "spheres"
    with pytest.raises(pf.PhasefieldError):
        pf.sweep(tmp_path / "missing.yaml")
    with pytest.raises(TypeError):
        pf.simulate(42)

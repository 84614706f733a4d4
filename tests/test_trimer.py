"""Three spheres: a funicular trimer splits into pendular rings when two spheres are pulled away.

configs/trimer_split.yaml at coarse resolution (10 cells per ring meniscus), steps of 0.1 (quasi-static: with steps of 0.15 the
rings stay joined over sphere 0 past 0.3, a metastable funicular state).  What is
checked is the topology and the bookkeeping, which do not depend on the resolution: the start is one
trimer binding all three spheres; the bridge between the two moving spheres breaks first, leaving two
pendular rings that share the liquid equally (they are mirror images); the rupture is located by
bisection and reported with the gaps; the volume is conserved to round-off at every state.  These
sweeps take a minute or more each (the slow tier); the default tier relaxes one trimer at a coarse grid.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from phasefield import evolver, simulate
from phasefield import sweep as run_sweep
from phasefield.builders import triangle_centers
from phasefield.io.config import load_scene, read_config_file

CONFIG = Path(__file__).resolve().parents[1] / "configs" / "trimer_split.yaml"


@pytest.fixture(scope="module")
def split():
    cfg = read_config_file(CONFIG)
    cfg["grid"]["cells_per_meniscus"] = 10
    # the x = 0 mirror (swapping spheres 1 and 2) halves the box: these tests check the events, which
    # it keeps (the sweep warns that an antisymmetric rupture would not be seen)
    cfg["grid"]["mirror_swaps"] = True
    cfg["sweep"].update(step=0.1, max_displacement=0.3, rupture_tolerance=0.02, stop_at_rupture=True)
    return run_sweep(load_scene(cfg))


def test_a_funicular_trimer_pulls_every_sphere_towards_the_centroid():
    """One body of 0.24 wetting three unit spheres 0.04 apart (contact angle 10 deg), relaxed on the
    3-D grid at 6 cells per meniscus.  The mirror planes the run uses (z = 0 and x = 0, which swaps
    spheres 1 and 2) do not impose the three-fold symmetry, so it tests the field and the forces: the
    body wets all three spheres, keeps its volume, and pulls each sphere towards the centroid with the
    same force, the three summing to zero (the liquid exerts no net force on the cluster)."""
    cfg = read_config_file(CONFIG.with_name("trimer_coalesce.yaml"))
    del cfg["sweep"]
    cfg["grid"].update(cells_per_meniscus=6, mirror_swaps=True)
    centers = triangle_centers(0.04)
    for sphere, c in zip(cfg["spheres"], centers):
        sphere["center"] = [float(x) for x in c]
    res = simulate(load_scene(cfg))
    assert res.converged, res.warnings
    assert res.settings["symmetry"]["factor"] == 4
    assert [(c["spheres"], c["morphology"]) for c in res.clusters] == [([0, 1, 2], "trimer")]
    assert res.volume == pytest.approx(0.24, rel=1e-9)
    forces = np.array([s["force"] for s in res.spheres])
    size = np.linalg.norm(forces, axis=1)
    assert size == pytest.approx(np.full(3, size[0]), rel=1e-3)
    assert np.linalg.norm(forces.sum(axis=0)) < 1e-3 * size[0]
    for f, c in zip(forces, centers):
        assert f @ (-c) > 0.999 * np.linalg.norm(f) * np.linalg.norm(c)


@pytest.mark.slow
def test_trimer_splits_into_two_pendular_rings(split):
    first = split.steps[0]
    assert [b["morphology"] for b in first["bodies"]] == ["trimer"]
    assert first["bodies"][0]["spheres"] == [0, 1, 2]
    lost = [e for e in split.events if e["what"] == "bridge lost"]
    assert [e["spheres"] for e in lost] == [[1, 2]]
    assert lost[0]["displacement"] > split.rupture_displacement
    # past the rupture only the bridges to sphere 0 remain; the two rings may still touch on sphere 0
    # (one body binding three spheres without a 1-2 bridge) or part (two pendular rings)
    last = split.steps[-1]
    assert {tuple(b["spheres"]) for b in last["bridges"] if b["neck_radius"] is not None} == {(0, 1), (0, 2)}
    assert sum(b["volume"] for b in last["bodies"]) == pytest.approx(0.5, rel=1e-9)
    if len(last["bodies"]) == 2:
        assert sorted(b["spheres"] for b in last["bodies"]) == [[0, 1], [0, 2]]
        assert last["bodies"][0]["volume"] == pytest.approx(last["bodies"][1]["volume"], rel=1e-9)


@pytest.mark.slow
def test_rupture_is_located_and_volume_conserved(split):
    assert split.rupture_displacement is not None
    assert split.rupture_uncertainty <= 0.01 + 1e-12
    assert 0.1 < split.rupture_displacement < 0.3
    gaps = split.rupture_gaps
    # spheres 1 and 2 move radially away from the centroid of a touching triangle
    assert gaps["1-2"] == pytest.approx(np.sqrt(3) * split.rupture_displacement, rel=1e-6)
    assert gaps["0-1"] == pytest.approx(gaps["0-2"])
    for rec in split.steps:
        assert rec["volume"] == pytest.approx(0.5, rel=1e-9)
    before = [r for r in split.steps if r["displacement"] < split.rupture_displacement]
    after = [r for r in split.steps if r["displacement"] > split.rupture_displacement]
    assert before and after
    for r in before:
        assert {tuple(b["spheres"]) for b in r["bridges"] if b["neck_radius"] is not None} == {(0, 1), (0, 2), (1, 2)}
    # after the split sphere 1 is held by its ring to sphere 0 only: the force points at sphere 0
    rec = after[-1]
    centers = np.array([[0.0, 1.1547005, 0.0], [1.0, -0.5773503, 0.0], [-1.0, -0.5773503, 0.0]])
    centers = centers + rec["displacement"] * np.array(split.settings["unit_directions"])
    f1 = np.array(rec["forces"][1])
    towards = (centers[0] - centers[1]) / np.linalg.norm(centers[0] - centers[1])
    assert f1 @ towards > 0.99 * np.linalg.norm(f1) > 0


@pytest.mark.slow
def test_pendular_rings_coalesce_into_a_trimer():
    """configs/trimer_coalesce.yaml from gap 0.08 (three rings, 0.08 of liquid each) one step closer,
    to gap 0.04: the menisci meet in the middle and the rings merge into one trimer (measured with the
    full sweep of that config at 10 cells per meniscus: rings at gaps 0.2 ... 0.08, a trimer at 0.04)."""
    cfg = read_config_file(CONFIG.with_name("trimer_coalesce.yaml"))
    cfg["grid"]["cells_per_meniscus"] = 10
    cfg["grid"]["mirror_swaps"] = True  # as in split(): the events, on half the box
    start_gap, end_gap = 0.08, 0.04
    for sphere, center in zip(cfg["spheres"], triangle_centers(start_gap)):
        sphere["center"] = [float(x) for x in center]
    step = (start_gap - end_gap) / np.sqrt(3.0)
    cfg["sweep"].update(step=step, max_displacement=step)
    res = run_sweep(load_scene(cfg))
    first, last = res.steps[0], res.steps[-1]
    assert first["gaps"]["0-1"] == pytest.approx(start_gap) and last["gaps"]["1-2"] == pytest.approx(end_gap)
    assert sorted(b["spheres"] for b in first["bodies"]) == [[0, 1], [0, 2], [1, 2]]
    assert all(b["morphology"] == "pendular ring" for b in first["bodies"])
    assert [(b["spheres"], b["morphology"]) for b in last["bodies"]] == [([0, 1, 2], "trimer")]
    events = [e for e in res.events if e["type"] == "coalescence"]
    assert events and events[0]["what"] == "bodies merged" and len(events[0]["from"]) == 3
    assert not [e for e in res.events if e["type"] == "rupture"]
    assert res.rupture_displacement is None
    assert last["volume"] == pytest.approx(0.24, rel=1e-9)
    # the trimer pulls harder than the rings did (a larger wetted area at a lower pressure)
    assert np.linalg.norm(last["forces"][0]) > np.linalg.norm(first["forces"][0])


NO_EVOLVER = "Surface Evolver is not installed (apt-get install evolver-nox)"


def _trimer_scene(liquid, cells_per_meniscus=10):
    return load_scene(
        {
            "spheres": [
                {"center": [float(v) for v in c], "radius": 1.0, "contact_angle": 20.0} for c in triangle_centers(0.05)
            ],
            "liquid": liquid,
            "grid": {"cells_per_meniscus": cells_per_meniscus},
        }
    )


@pytest.fixture(scope="module")
def evolver_trimer(tmp_path_factory):
    """Surface Evolver's funicular trimer (theta 20 deg, gaps 0.05, V 0.3; validation/compare_evolver_trimer.py:
    a 1/12 wedge, refined twice and extrapolated): its extrapolated values."""
    out = tmp_path_factory.mktemp("evolver") / "evolver.json"
    script = Path(__file__).resolve().parents[1] / "validation" / "compare_evolver_trimer.py"
    subprocess.run(
        [sys.executable, str(script), "--case", "20,0.05,0.3", "--levels", "2", "--json", str(out)],
        check=True,
        capture_output=True,
        timeout=600,
    )
    return json.loads(out.read_text())["cases"][0]["extrapolated"]


@pytest.mark.skipif(not evolver.available(), reason=NO_EVOLVER)
def test_the_funicular_trimer_agrees_with_surface_evolver(evolver_trimer):
    """The equilateral funicular trimer (theta 20 deg, gaps 0.05, V 0.3) against the independent Surface Evolver
    model (validation/compare_evolver_trimer.py: a 1/12 wedge, refined three times and extrapolated): the force on
    each sphere within 1% and the Laplace pressure within 1.5% at 10 cells per meniscus (measured -0.25% and
    -0.43%).  Both are sensitive to the physics: theta 20 -> 40 deg moves Evolver's force by 20%, V 0.3 -> 0.2
    its pressure by 39%."""
    ref = evolver_trimer
    scene = _trimer_scene({"volume": 0.3})
    res = simulate(scene)
    assert [c["spheres"] for c in res.clusters] == [[0, 1, 2]]
    for s in res.spheres:
        assert np.linalg.norm(s["force"]) == pytest.approx(ref["force"]["value"], rel=0.01)
    assert res.laplace_pressure == pytest.approx(ref["pressure"]["value"], rel=0.015)


@pytest.mark.slow
@pytest.mark.skipif(not evolver.available(), reason=NO_EVOLVER)
def test_the_funicular_trimer_at_fixed_pressure_agrees_with_surface_evolver(evolver_trimer):
    """The same trimer at the fixed Laplace pressure of Evolver's state (its extrapolated pressure, -3.90), from a
    funicular start at 10 cells per meniscus: the same equilibrium under the other condition, so it holds the
    volume 0.3 within 2% (the volume moves about 1.2 times as much as the pressure in relative terms here, and
    the pressure at fixed volume is 0.43% off at this resolution) and the force of Evolver's state within 1%.
    Both measure the fixed-pressure mode: at the pressure of V = 0.2 (-5.44) the body holds a third less."""
    ref = evolver_trimer
    res = simulate(_trimer_scene({"pressure": ref["pressure"]["value"], "initial": "funicular"}))
    assert res.converged, res.warnings
    assert [c["spheres"] for c in res.clusters] == [[0, 1, 2]]
    assert res.volume == pytest.approx(0.3, rel=0.02)
    for s in res.spheres:
        assert np.linalg.norm(s["force"]) == pytest.approx(ref["force"]["value"], rel=0.01)


EVOLVER_JSON = Path(__file__).resolve().parents[1] / "docs" / "compare_evolver_trimer.json"


def _evolver_case(theta, gap, volume):
    """Surface Evolver's extrapolated values of a case of docs/compare_evolver_trimer.json (written by
    validation/compare_evolver_trimer.py --all --levels 4: an independent model, stored)."""
    for c in json.loads(EVOLVER_JSON.read_text())["cases"]:
        if (c["case"]["theta"], c["case"]["gap"], c["case"]["volume"]) == (theta, gap, volume):
            return {k: v["value"] for k, v in c["extrapolated"].items()}
    raise KeyError((theta, gap, volume))


@pytest.mark.slow
def test_the_caps_of_a_funicular_trimer_are_measured():
    """Each cap of a funicular trimer wets its sphere towards both neighbours, a line far from circular.  Continued
    at Young's angle with a curvature correction per ray, it is resolved on every ray at 14 cells per meniscus,
    without a warning: the sharp wetted area per sphere within 3% of Surface Evolver's (measured -2.2%; the diffuse
    one is -7%) and the sharp liquid-gas area within 1.5% (measured -0.4%; the isosurface's is -16%).  The apparent
    angle is not measured on such a line (the free fit read 30 deg for 20)."""
    ref = _evolver_case(20.0, 0.05, 0.3)
    res = simulate(_trimer_scene({"volume": 0.3}, cells_per_meniscus=14))
    assert not res.warnings, res.warnings
    for s in res.spheres:
        assert s["contact_lines"] == "ok" and s["contact_fit_rays_ok"] == 1.0
        assert s["contact_angle_mean"] is None
        assert s["wetted_area_sharp"] == pytest.approx(ref["wetted_area"], rel=0.03)
    assert res.surface["liquid_gas_area_sharp"] == pytest.approx(ref["liquid_gas_area"], rel=0.015)


@pytest.mark.slow
def test_the_trimer_example_measures_its_caps():
    """configs/trimer.yaml at the defaults (22 cells per meniscus): status 0, the sharp wetted area within 2.5% of
    Surface Evolver's (measured -1.55%) and the sharp liquid-gas area within 1% (measured -0.48%), the
    contact-line force within 1.5% of the virtual-work force (measured -0.7%)."""
    ref = _evolver_case(20.0, 0.05, 0.3)
    res = simulate(load_scene(CONFIG.with_name("trimer.yaml")))
    assert res.status == 0, res.warnings
    for s in res.spheres:
        assert s["wetted_area_sharp"] == pytest.approx(ref["wetted_area"], rel=0.025)
        assert np.linalg.norm(s["force_contact_line"]) == pytest.approx(np.linalg.norm(s["force"]), rel=0.015)
    assert res.surface["liquid_gas_area_sharp"] == pytest.approx(ref["liquid_gas_area"], rel=0.01)

"""Sharp-interface shape measures (phasefield.analysis.contact) against the exact bridge.

Relaxed bridges are coarse (``cells_per_meniscus`` = 14, the resolution of
tests/test_pendular_bridge.py) and cached per module.  The tolerances are what
that resolution reaches, measured in docs/shape.md (errors at 14 cells per
meniscus: contact-line length <= 1.0 %, sharp wetted area <= 2.2 %, apparent
angle <= 0.8 deg at 30 and 60 deg and 2.0 deg at 20 deg, section force <= 1.1 %
of exact and <= 0.25 % of the virtual-work force, contact-line force <= 1.1 %
of it), with a margin of about 1.5 (a factor 2 on the forces against the
virtual-work force).  A wrong contact
angle by 5 degrees moves the apparent angle by 5 degrees (3x its tolerance);
a wrong or missing Laplace pressure moves the section force by 10-30 %.

The geometry alone is checked on synthetic fields phi = tanh(d / (sqrt2 eps))
of the exact meniscus (d its signed distance), where only interpolation error
is left.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from _tiers import sample
from scipy.spatial import cKDTree

from phasefield import grid as gridmod
from phasefield import simulate
from phasefield.analysis import contact
from phasefield.exact import young_laplace as yl
from phasefield.exact.unequal import bridge_unequal_angles
from phasefield.io.config import load_scene
from phasefield.model import SQRT2
from phasefield.symmetry import NO_MIRRORS, detect_mirrors

RESOLUTION = 14.0
VOLUME, GAP = 0.05, 0.1
LENGTH_TOL = 0.015  # relative, contact-line length vs 2 pi R sin(beta)
AREA_TOL = 0.03  # relative, sharp wetted area vs 2 pi R^2 (1 - cos beta)
ANGLE_TOL = 1.5  # degrees, mean apparent angle vs Young's angle (30 and 60 deg)
ANGLE_TOL_SMALL = 3.0  # degrees, at 20 deg (the fit is less well conditioned near tangency)
FORCE_EXACT_TOL = 0.02  # relative, section and contact-line force vs the exact force
FORCE_VW_TOL = 0.005  # relative, section force (and contact-line force at 30, 60 deg) vs the virtual-work force
# the contact-line force (pressure on the cap + tension at Young's angle) carries the line's and the pressure's
# errors, which its two terms cancel less well at small angles: -1.1% at 20 deg and 14 cells (docs/shape.md)
CONTACT_LINE_VW_TOL = 0.02


def scene_of(theta0, theta1=None, resolution=RESOLUTION, volume=VOLUME, gap=GAP):
    z = 1.0 + gap / 2.0
    return load_scene(
        {
            "spheres": [
                {"center": [0, 0, -z], "radius": 1.0, "contact_angle": theta0},
                {"center": [0, 0, z], "radius": 1.0, "contact_angle": theta0 if theta1 is None else theta1},
            ],
            "liquid": {"volume": volume},
            "grid": {"cells_per_meniscus": resolution, "axisymmetric": False},
        }
    )


def measure(result, **kw):
    st = result.state
    return contact.shape_measures(st.scene, st.grid, st.phi, st.mirrors, result.laplace_pressure, **kw)


def exact_line(theta):
    ex = yl.bridge_fixed_volume(VOLUME, GAP, theta)
    beta = math.radians(ex.half_filling_angle)
    return ex, 2 * math.pi * math.sin(beta), 2 * math.pi * (1 - math.cos(beta))


def axial(vec, s):
    """Attractive axial component (sphere 0 below, sphere 1 above)."""
    return vec[2] if s == 0 else -vec[2]


@pytest.fixture(scope="module")
def relaxed():
    """Relaxed equal-angle bridges, one per angle, computed on first use."""
    cache = {}

    def get(theta, resolution=RESOLUTION):
        key = (theta, resolution)
        if key not in cache:
            cache[key] = simulate(scene_of(theta, resolution=resolution))
            assert cache[key].converged, cache[key].warnings
        return cache[key]

    return get


@pytest.fixture(scope="module")
def unequal():
    res = simulate(scene_of(20.0, 60.0))
    assert res.converged, res.warnings
    return res


# --------------------------------------------------------------------------- #
# relaxed bridges against the exact solution                                   #
# --------------------------------------------------------------------------- #
@pytest.mark.parametrize("theta", [30.0, 60.0])
def test_contact_line_and_wetted_area_match_exact(relaxed, theta):
    res = relaxed(theta)
    ex, length, area = exact_line(theta)
    for e in res.spheres:
        assert e["contact_lines"] == "ok" and e["n_contact_lines"] == 1
        assert e["contact_line_length"] == pytest.approx(length, rel=LENGTH_TOL)
        assert e["wetted_area_sharp"] == pytest.approx(area, rel=AREA_TOL)
        # the sharp area is closer than the diffuse one (3x at 30 deg, 1.7x at 60 deg)
        assert abs(e["wetted_area_sharp"] / area - 1) < abs(e["wetted_area"] / area - 1)
        assert e["contact_fit_rays_ok"] == 1.0


@pytest.mark.parametrize("theta", [30.0, 60.0])
def test_apparent_angle_is_youngs_angle(relaxed, theta):
    res = relaxed(theta)
    for e in res.spheres:
        assert e["contact_angle_mean"] == pytest.approx(theta, abs=ANGLE_TOL)
        lo, hi = e["contact_angle_range"]
        assert lo <= e["contact_angle_mean"] <= hi
        assert e["contact_angle_std"] < 0.5  # an axisymmetric line: one angle all round
        assert hi - lo < 2.0


@pytest.mark.parametrize("theta", [30.0, 60.0])
def test_sharp_forces_match_exact_and_virtual_work(relaxed, theta):
    res = relaxed(theta)
    ex, _, _ = exact_line(theta)
    for s, e in enumerate(res.spheres):
        f_vw = axial(e["force"], s)
        for key in ("force_sharp", "force_contact_line"):
            f = np.asarray(e[key])
            assert np.hypot(f[0], f[1]) < 1e-3 * ex.force  # along the axis
            assert axial(f, s) == pytest.approx(ex.force, rel=FORCE_EXACT_TOL)
            assert axial(f, s) == pytest.approx(f_vw, rel=FORCE_VW_TOL)
    assert not [w for w in res.warnings if "sharp" in w or "apparent" in w]


@pytest.mark.slow
def test_errors_shrink_with_resolution(relaxed):
    theta = 30.0
    ex, length, area = exact_line(theta)
    errors = []
    for resolution in (RESOLUTION, 22.0):
        e = relaxed(theta, resolution).spheres[0]
        errors.append(
            (
                abs(e["contact_line_length"] / length - 1),
                abs(e["wetted_area_sharp"] / area - 1),
                abs(e["contact_angle_mean"] - theta),
                abs(axial(e["force_sharp"], 0) / ex.force - 1),
            )
        )
    for coarse, fine in zip(*errors):
        assert fine < 0.8 * coarse


@pytest.mark.slow
def test_unequal_angles_without_mirror(unequal):
    """20 / 60 degrees: no mirror plane between the spheres; each sphere's line has its own angle."""
    res = unequal
    assert 2 not in res.state.mirrors.axes
    ex = bridge_unequal_angles(VOLUME, GAP, 20.0, 60.0)
    e0, e1 = res.spheres
    assert e0["contact_angle_mean"] == pytest.approx(20.0, abs=ANGLE_TOL_SMALL)
    assert e1["contact_angle_mean"] == pytest.approx(60.0, abs=ANGLE_TOL)
    for s, e in enumerate(res.spheres):
        # continued at Young's angle, the 20-degree side is within the 30-degree tolerances (measured -1.0% in
        # length, -2.1% in area; the free fit of position and angle gave -2.0% and -4.1%)
        assert e["contact_line_length"] == pytest.approx(ex.contact_line_lengths[s], rel=LENGTH_TOL)
        assert e["wetted_area_sharp"] == pytest.approx(ex.wetted_areas[s], rel=AREA_TOL)
        assert axial(e["force_sharp"], s) == pytest.approx(ex.force, rel=FORCE_EXACT_TOL)
        assert axial(e["force_sharp"], s) == pytest.approx(axial(e["force"], s), rel=FORCE_VW_TOL)
        assert axial(e["force_contact_line"], s) == pytest.approx(axial(e["force"], s), rel=CONTACT_LINE_VW_TOL)
    # the section force is equal and opposite by construction
    np.testing.assert_allclose(e0["force_sharp"], -np.asarray(e1["force_sharp"]), atol=1e-12)


# --------------------------------------------------------------------------- #
# the checks detect wrong physics                                              #
# --------------------------------------------------------------------------- #
def _relabel(scene, theta):
    cfg = dict(scene.config)
    cfg["spheres"] = [dict(sp, contact_angle=theta) for sp in cfg["spheres"]]
    return load_scene(cfg)


def test_a_wrong_contact_angle_is_detected(relaxed):
    """The 30-degree equilibrium judged against 25 and 35 degrees: the angle check fires on
    both spheres (at the test tolerance), and not against 30 degrees."""
    res = relaxed(30.0)
    st = res.state
    shape = measure(res)
    forces = [e["force"] for e in res.spheres]
    assert contact.consistency_warnings(st.scene, shape, forces, tolerance_angle=ANGLE_TOL) == []
    for wrong in (25.0, 35.0):
        warns = contact.consistency_warnings(_relabel(st.scene, wrong), shape, forces, tolerance_angle=ANGLE_TOL)
        assert len(warns) == 2 and all("apparent contact angle" in w for w in warns)


def test_a_wrong_pressure_is_detected(relaxed):
    """Without the Laplace pressure (or with its sign flipped) the section force no longer
    balances the virtual-work force."""
    res = relaxed(30.0)
    st = res.state
    forces = [e["force"] for e in res.spheres]
    for dp in (0.0, -2 * res.laplace_pressure):
        shape = contact.shape_measures(st.scene, st.grid, st.phi, st.mirrors, dp)
        warns = contact.consistency_warnings(st.scene, shape, forces)
        assert len([w for w in warns if "section force" in w]) == 2


def test_results_are_json_and_timed(relaxed):
    res = relaxed(30.0)
    data = json.loads(json.dumps(res.to_dict()))
    for e in data["spheres"]:
        assert set(contact.SHAPE_KEYS) <= set(e)
    shape = data["settings"]["shape_measures"]
    assert shape["time_s"] < 0.5 * res.wall_time_s


# --------------------------------------------------------------------------- #
# pure geometry: synthetic fields of the exact meniscus                        #
# --------------------------------------------------------------------------- #
def _rotation(axis):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    z = np.array([0.0, 0.0, 1.0])
    v = np.cross(z, axis)
    c = float(z @ axis)
    vx = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + vx + vx @ vx / (1 + c)  # maps z onto axis


def synthetic(theta, axis=(0.0, 0.0, 1.0), resolution=RESOLUTION):
    """(scene, grid, phi, mirrors, exact) with phi = tanh(d / (sqrt2 eps)) of the exact
    meniscus between two spheres on ``axis`` through the origin."""
    ex = yl.bridge_fixed_volume(VOLUME, GAP, theta)
    rot = _rotation(axis)
    z = 1.0 + GAP / 2
    c0, c1 = rot @ [0, 0, -z], rot @ [0, 0, z]
    scene = load_scene(
        {
            "spheres": [
                {"center": list(c0), "radius": 1.0, "contact_angle": theta},
                {"center": list(c1), "radius": 1.0, "contact_angle": theta},
            ],
            "liquid": {"volume": VOLUME},
            "grid": {"cells_per_meniscus": resolution, "symmetry": tuple(axis) == (0.0, 0.0, 1.0)},
        }
    )
    h, eps = gridmod.resolve_resolution(scene)
    mirrors = detect_mirrors(scene) if scene.grid.symmetry else NO_MIRRORS
    half = np.abs(rot) @ [0.6, 0.6, 0.45]  # the bridge and the fitting shells
    lo, hi = mirrors.clip_box(-half, half)
    grid = gridmod.build_grid(scene, h, eps, lo, hi)
    r_p, z_p = ex.profile(8001)
    tree = cKDTree(np.c_[r_p, z_p])
    local = grid.points() @ rot  # coordinates in the bridge frame
    r = np.hypot(local[..., 0], local[..., 1])
    zl = local[..., 2]
    d, _ = tree.query(np.c_[r.ravel(), zl.ravel()])
    d = d.reshape(r.shape)
    up = z_p >= 0
    order = np.argsort(z_p[up])
    inside = (r < np.interp(np.abs(zl), z_p[up][order], r_p[up][order])) & (np.abs(zl) <= ex.contact_height)
    phi = np.tanh(np.where(inside, d, -d) / (SQRT2 * eps))
    return scene, grid, phi, mirrors, ex


@pytest.mark.parametrize(
    "theta,axis", sample([(30.0, (0.0, 0.0, 1.0)), (60.0, (0.0, 0.0, 1.0)), (30.0, (0.3, 0.5, 0.81))], 3)
)
def test_synthetic_meniscus_is_recovered(theta, axis):
    """Only interpolation error is left: line, area and angle to 0.3 % / 0.5 deg, forces to 0.2 %,
    also for a bridge axis oblique to the grid (no mirrors)."""
    scene, grid, phi, mirrors, ex = synthetic(theta, axis)
    beta = math.radians(ex.half_filling_angle)
    shape = contact.shape_measures(scene, grid, phi, mirrors, ex.laplace_pressure)
    unit = np.asarray(scene.centers[1] - scene.centers[0])
    unit /= np.linalg.norm(unit)
    for s, e in enumerate(shape["spheres"]):
        assert e["contact_lines"] == "ok"
        assert e["contact_line_length"] == pytest.approx(2 * math.pi * math.sin(beta), rel=3e-3)
        assert e["wetted_area_sharp"] == pytest.approx(2 * math.pi * (1 - math.cos(beta)), rel=3e-3)
        assert e["contact_angle_mean"] == pytest.approx(theta, abs=0.5)
        sign = 1 if s == 0 else -1
        for key in ("force_sharp", "force_contact_line"):
            f = np.asarray(e[key])
            assert sign * f @ unit == pytest.approx(ex.force, rel=2e-3)
            assert np.linalg.norm(f - (f @ unit) * unit) < 2e-3 * ex.force


def test_dry_and_fully_wet_spheres():
    scene = load_scene(
        {
            "spheres": [{"center": [0, 0, 0], "radius": 1.0, "contact_angle": 30.0}],
            "liquid": {"volume": 0.1},
            "grid": {"spacing": 0.04},
        }
    )
    h, eps = gridmod.resolve_resolution(scene)
    grid = gridmod.build_grid(scene, h, eps, [-1.4] * 3, [1.4] * 3)
    radius = np.linalg.norm(grid.points(), axis=-1)
    dry = contact.shape_measures(scene, grid, -np.ones(grid.shape), NO_MIRRORS, 0.0)["spheres"][0]
    assert dry["contact_lines"] == "dry" and dry["contact_line_length"] == 0.0 and dry["wetted_area_sharp"] == 0.0
    assert dry["contact_angle_mean"] is None and dry["force_sharp"] == [0.0, 0.0, 0.0]
    film = np.tanh((1.2 - radius) / (SQRT2 * eps))  # a film 0.2 thick all round
    wet = contact.shape_measures(scene, grid, film, NO_MIRRORS, 0.0)["spheres"][0]
    assert wet["contact_lines"] == "fully wet" and wet["wetted_area_sharp"] == pytest.approx(4 * math.pi)
    assert wet["contact_angle_mean"] is None and wet["force_contact_line"] is None


def test_pressure_of_each_body():
    """With several liquid bodies, a cap takes the pressure of the body reaching towards its pole."""
    scene = load_scene(
        {
            "spheres": [
                {"center": c, "radius": 1.0, "contact_angle": 30.0} for c in ([0, 0, 0], [2.1, 0, 0], [0, 2.1, 0])
            ],
            "liquid": {"volume": 0.1},
        }
    )
    bodies = [{"spheres": [0, 1], "laplace_pressure": -3.0}, {"spheres": [0, 2], "laplace_pressure": -1.0}]
    p = contact._Pressures(scene, 7.0, bodies)
    assert p.cap(0, np.array([1.0, 0, 0])) == -3.0
    assert p.cap(0, np.array([0, 1.0, 0])) == -1.0
    assert p.face(0, 2) == -1.0 and p.face(1, 2) == 7.0


def test_unequal_exact_reduces_to_the_symmetric_bridge():
    for theta in (30.0, 60.0):
        u = bridge_unequal_angles(VOLUME, GAP, theta, theta)
        e = yl.bridge_fixed_volume(VOLUME, GAP, theta)
        assert u.force == pytest.approx(e.force, rel=1e-8)
        assert u.laplace_pressure == pytest.approx(e.laplace_pressure, rel=1e-8)
        assert u.half_filling_angles[0] == pytest.approx(e.half_filling_angle, rel=1e-8)
        assert u.half_filling_angles[1] == pytest.approx(e.half_filling_angle, rel=1e-8)
        assert u.neck_radius == pytest.approx(e.neck_radius, rel=1e-6)
        assert u.liquid_gas_area == pytest.approx(e.liquid_gas_area, rel=1e-6)
    u = bridge_unequal_angles(VOLUME, GAP, 20.0, 60.0)
    assert u.force_spread < 1e-8 * u.force
    assert u.half_filling_angles[0] > u.half_filling_angles[1]  # the more wetting sphere holds more


# --------------------------------------------------------------------------- #
# the sharp liquid-gas area from the contact lines                             #
# --------------------------------------------------------------------------- #
def _exact_lines(scene, betas, thetas, n=32):
    """The exact circular lines of a two-sphere bridge (sphere 0 below, pole +z; sphere 1 above, pole -z)."""
    poles = (np.array([0.0, 0.0, 1.0]), np.array([0.0, 0.0, -1.0]))
    return [
        [contact.line_on_sphere(scene, s, poles[s], np.full(n, math.radians(betas[s])), math.radians(thetas[s]))]
        for s in range(2)
    ]


@pytest.mark.parametrize("theta0,theta1", [(5.0, 5.0), (30.0, 30.0), (20.0, 60.0), (120.0, 40.0)])
def test_the_area_identity_gives_the_exact_liquid_gas_area(theta0, theta1):
    """On the exact lines, pressure and volume of a bridge, the identity of contact.sharp_surfaces is the exact
    area (to the quadrature and the exact solver's tolerance), for equal and unequal angles; a sign error in
    any of its terms moves it by 10-200%."""
    ex = bridge_unequal_angles(VOLUME, GAP, theta0, theta1)
    scene = scene_of(theta0, theta1)
    lines = _exact_lines(scene, ex.half_filling_angles, (theta0, theta1))
    body = {"spheres": [0, 1], "volume": VOLUME, "laplace_pressure": ex.laplace_pressure}
    out = contact.sharp_surfaces(scene, lines, [np.eye(3)] * 2, [body], ex.laplace_pressure, VOLUME)
    assert out[0]["liquid_gas_area_sharp"] == pytest.approx(ex.liquid_gas_area, rel=1e-6)
    # the same with the body implied (no bodies: one of the scene's volume) and the origin moved
    moved = load_scene(
        {
            "spheres": [
                {
                    "center": list(np.asarray(sp.center) + [0.3, -2.0, 5.0]),
                    "radius": 1.0,
                    "contact_angle": sp.contact_angle,
                }
                for sp in scene.spheres
            ],
            "liquid": {"volume": VOLUME},
        }
    )
    lines = _exact_lines(moved, ex.half_filling_angles, (theta0, theta1))
    out = contact.sharp_surfaces(moved, lines, [np.eye(3)] * 2, None, ex.laplace_pressure, VOLUME)
    assert out[0]["liquid_gas_area_sharp"] == pytest.approx(ex.liquid_gas_area, rel=1e-6)


def test_no_sharp_area_where_a_line_is_missing_or_with_gravity():
    ex = yl.bridge_fixed_volume(VOLUME, GAP, 30.0)
    scene = scene_of(30.0)
    lines = _exact_lines(scene, (ex.half_filling_angle,) * 2, (30.0, 30.0))
    assert contact.sharp_surfaces(scene, [lines[0], [None]], [np.eye(3)] * 2, None, ex.laplace_pressure, VOLUME) == [
        {"liquid_gas_area_sharp": None}
    ]
    assert (
        contact.sharp_surfaces(scene, [lines[0], "fully wet"], [np.eye(3)] * 2, None, -1.0, VOLUME)[0][
            "liquid_gas_area_sharp"
        ]
        is None
    )


def test_synthetic_meniscus_gives_the_sharp_liquid_gas_area():
    """The exact meniscus as a field (only interpolation error): the sharp area within 0.3%, where the
    isosurface of a diffuse wall would not even be defined."""
    scene, grid, phi, mirrors, ex = synthetic(30.0)
    shape = contact.shape_measures(scene, grid, phi, mirrors, ex.laplace_pressure, volume=VOLUME)
    assert shape["bodies"][0]["liquid_gas_area_sharp"] == pytest.approx(ex.liquid_gas_area, rel=3e-3)


def test_a_tangent_meniscus_gets_its_wetted_area(relaxed):
    """At theta = 0 the meniscus meets the wall tangentially: continued at Young's angle its line gives the
    wetted area within 2% at 14 cells per meniscus (measured -0.97%; the free fit of position and angle gave
    -11.5%), and the sharp liquid-gas area within 1% (measured +0.03%; the isosurface's is -34%)."""
    res = relaxed(0.0)
    ex, length, area = exact_line(0.0)
    for e in res.spheres:
        assert e["contact_lines"] == "ok"
        assert e["wetted_area_sharp"] == pytest.approx(area, rel=0.02)
    assert res.surface["liquid_gas_area_sharp"] == pytest.approx(ex.liquid_gas_area, rel=0.01)
    assert res.surface["liquid_gas_area"] < 0.8 * ex.liquid_gas_area  # the diffuse one it replaces


@pytest.mark.parametrize("theta", [30.0, 60.0])
def test_the_sharp_liquid_gas_area_matches_exact(relaxed, theta):
    """At 14 cells per meniscus (measured -1.29% at 30 deg, -0.68% at 60): within 2%."""
    res = relaxed(theta)
    ex, _, _ = exact_line(theta)
    assert res.clusters[0]["liquid_gas_area_sharp"] == pytest.approx(ex.liquid_gas_area, rel=0.02)
    assert res.surface["liquid_gas_area_sharp"] == res.clusters[0]["liquid_gas_area_sharp"]

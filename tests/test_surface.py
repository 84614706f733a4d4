"""The liquid-gas surface (phasefield.analysis.surface): extraction, clipping, mirrors, topology.

Analytic fields check the geometry (area, volume, normals, topology) to the
marching-cubes discretisation error; a relaxed coarse pendular bridge checks
the clip at the spheres, the contact lines and the area against the exact
Young-Laplace bridge.  Measured numbers are in docs/rendering.md
(``validation/validate_surface.py``).
"""

from __future__ import annotations

import types
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.spatial import cKDTree

from phasefield import simulate
from phasefield.analysis import surface as S
from phasefield.exact import young_laplace as yl
from phasefield.io.config import load_scene
from phasefield.scene import Scene, Sphere
from phasefield.symmetry import NO_MIRRORS, Mirrors, detect_mirrors

SQRT2 = np.sqrt(2.0)


def box_grid(lo, n, h):
    """A stand-in for phasefield.grid.Grid: what the surface code reads (origin, spacing, shape)."""
    return types.SimpleNamespace(origin=np.asarray(lo, float), spacing=float(h), shape=tuple(n))


def cell_centres(grid):
    axes = [grid.origin[a] + (np.arange(grid.shape[a]) + 0.5) * grid.spacing for a in range(3)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)


def droplet(grid, center, radius, eps):
    """tanh profile of a spherical drop: phi = tanh((R0 - |x - c|) / (sqrt2 eps)), liquid phi > 0."""
    r = np.linalg.norm(cell_centres(grid) - np.asarray(center, float), axis=-1)
    return np.tanh((radius - r) / (SQRT2 * eps))


# the analytic fields have no spheres to clip at: only ``spheres`` is read, and a Scene must have one
NO_SPHERES = SimpleNamespace(spheres=())


# --------------------------------------------------------------------------
# (a) analytic droplet
# --------------------------------------------------------------------------

R0 = 0.5
CENTER = (0.013, -0.021, 0.007)  # off the lattice, so no grid alignment helps


@pytest.mark.parametrize("cells_per_radius,area_tol,volume_tol", [(12.5, 4e-3, 6e-3), (25.0, 1.2e-3, 1.5e-3)])
def test_droplet_area_volume_and_normals(cells_per_radius, area_tol, volume_tol):
    """Area and volume of the phi = 0 surface of a tanh drop within the marching-cubes error of
    4 pi R0^2 and 4/3 pi R0^3 (measured: -0.20 %/-0.38 % at 12.5 cells per radius, -0.05 %/-0.10 %
    at 25: second order), triangles and normals pointing out of the liquid."""
    h = R0 / cells_per_radius
    n = int(np.ceil(1.6 / h))
    grid = box_grid([-0.8] * 3, (n, n, n), h)
    phi = droplet(grid, CENTER, R0, eps=1.5 * h)
    mesh = S.liquid_surface(NO_SPHERES, grid, phi)
    assert mesh.n_cells > 100 and mesh.is_all_triangles
    area, volume = S.liquid_gas_area(mesh), S.enclosed_volume(mesh)
    assert area == pytest.approx(4 * np.pi * R0**2, rel=area_tol)
    assert volume == pytest.approx(4 / 3 * np.pi * R0**3, rel=volume_tol)
    # every vertex on the sphere to a fraction of a cell
    radial = mesh.points - np.asarray(CENTER)
    dist = np.linalg.norm(radial, axis=1)
    assert np.max(np.abs(dist - R0)) < 0.03 * h  # measured 0.01 h
    # point normals along the outward radius
    outward = np.einsum("ij,ij->i", mesh.point_data["Normals"], radial / dist[:, None])
    assert outward.min() > 0.99
    # and every triangle wound with its normal outward
    faces = np.asarray(mesh.faces).reshape(-1, 4)[:, 1:]
    t = mesh.points[faces]
    geometric = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
    assert np.all(np.einsum("ij,ij->i", geometric, t.mean(axis=1) - np.asarray(CENTER)) > 0)


def test_droplet_with_a_sphere_far_away_is_not_clipped():
    scene = load_scene(
        {"spheres": [{"center": [5.0, 0, 0], "radius": 1.0, "contact_angle": 30}], "liquid": {"volume": 0.1}}
    )
    h = R0 / 12.5
    grid = box_grid([-0.8] * 3, (40, 40, 40), h)
    phi = droplet(grid, CENTER, R0, eps=1.5 * h)
    free = S.liquid_surface(NO_SPHERES, grid, phi)
    mesh = S.liquid_surface(scene, grid, phi)
    assert mesh.n_points == free.n_points and mesh.n_cells == free.n_cells
    assert S.liquid_gas_area(mesh) == pytest.approx(S.liquid_gas_area(free), rel=1e-12)
    assert np.all(mesh.point_data["clearance"] > 3.0)


def test_droplet_touching_the_box_is_closed():
    """The field is padded with gas: a drop cut by the box boundary still gives a closed surface."""
    h = 0.04
    grid = box_grid([0.0, -0.8, -0.8], (20, 40, 40), h)  # the box starts through the drop's middle
    phi = droplet(grid, (0.0, 0.0, 0.0), R0, eps=1.5 * h)
    topo = S.surface_topology(S.liquid_surface(NO_SPHERES, grid, phi))
    assert len(topo) == 1 and topo[0]["closed"] and topo[0]["euler_characteristic"] == 2


def test_no_interface_gives_an_empty_mesh():
    grid = box_grid([0, 0, 0], (6, 6, 6), 0.1)
    assert S.liquid_surface(NO_SPHERES, grid, -np.ones((6, 6, 6))).n_points == 0
    assert S.surface_topology(S.liquid_surface(NO_SPHERES, grid, -np.ones((6, 6, 6)))) == []


# --------------------------------------------------------------------------
# (b) mirrors
# --------------------------------------------------------------------------


def symmetric_field(points, planes):
    """A field mirror-symmetric about x_a = planes[a] on every axis, and nothing more."""
    a, b, c = (np.abs(points[..., k] - planes[k]) for k in range(3))
    return np.cos(3 * a) + 2 * b**2 - 1.5 * c**3 + a * b * c + 0.3 * a * c


@pytest.mark.parametrize("axes", [(0, 1, 2), (2,), (0, 2)])
def test_full_field_reflects_the_reduced_box(axes):
    planes = (0.3, -0.2, 0.1)
    h, n_half = 0.05, (7, 8, 9)
    mirrors = Mirrors(axes=axes, planes=planes, permutations=tuple(() for _ in axes))
    full_lo = np.array([planes[k] - n_half[k] * h if k in axes else -0.4 for k in range(3)])
    full_n = [2 * n_half[k] if k in axes else 11 for k in range(3)]
    full_grid = box_grid(full_lo, full_n, h)
    red_lo = np.array([planes[k] if k in axes else full_lo[k] for k in range(3)])
    red_n = [n_half[k] if k in axes else 11 for k in range(3)]
    red_grid = box_grid(red_lo, red_n, h)
    direct = symmetric_field(cell_centres(full_grid), planes)
    field, origin = S.full_field(red_grid, symmetric_field(cell_centres(red_grid), planes), mirrors)
    np.testing.assert_allclose(origin, full_lo, rtol=0, atol=1e-12)
    assert field.shape == direct.shape
    np.testing.assert_allclose(field, direct, rtol=0, atol=1e-12)


def test_full_field_refuses_a_box_off_the_mirror_plane():
    mirrors = Mirrors(axes=(2,), planes=(0.0, 0.0, 0.0), permutations=((),))
    with pytest.raises(ValueError, match="mirror plane"):
        S.full_field(box_grid([0, 0, 0.05], (4, 4, 4), 0.1), np.zeros((4, 4, 4)), mirrors)


def test_liquid_surface_of_a_reduced_box_is_that_of_the_full_box():
    """An octant of a drop centred on the three mirror planes gives the whole drop."""
    scene = load_scene(
        {
            "spheres": [
                {"center": [0, 0, -1.05], "radius": 1.0, "contact_angle": 30},
                {"center": [0, 0, 1.05], "radius": 1.0, "contact_angle": 30},
            ],
            "liquid": {"volume": 0.05},
        }
    )
    mirrors = detect_mirrors(scene)
    assert mirrors.axes == (0, 1, 2) and mirrors.planes == (0.0, 0.0, 0.0)
    h = 0.02
    full = box_grid([-0.4] * 3, (40, 40, 40), h)
    octant = box_grid([0.0] * 3, (20, 20, 20), h)
    c = (0.0, 0.0, 0.0)
    whole = S.liquid_surface(scene, full, droplet(full, c, 0.3, 1.5 * h))
    folded = S.liquid_surface(scene, octant, droplet(octant, c, 0.3, 1.5 * h), mirrors)
    assert folded.n_points == whole.n_points
    assert S.liquid_gas_area(folded) == pytest.approx(S.liquid_gas_area(whole), rel=1e-12)
    # the drop (radius 0.3) reaches into both spheres (surfaces at z = +-0.05): clipped there
    topo = S.surface_topology(folded)
    assert len(topo) == 1 and topo[0]["boundary_loops"] == 2 and topo[0]["euler_characteristic"] == 0


def test_the_liquid_crop_gives_the_surface_of_the_whole_box():
    """The surface is extracted from the liquid's box only: the same triangles as from the whole field, for a
    drop that crosses one mirror plane and lies clear of the other (its image is a second drop)."""
    mirrors = Mirrors(axes=(0, 2), planes=(0.0, 0.0, 0.0), permutations=((),))
    h = 0.02
    grid = box_grid([0.0, -0.6, 0.0], (40, 60, 40), h)
    phi = droplet(grid, (0.1, 0.13, 0.35), 0.2, 1.5 * h)
    box, cropped = S._liquid_crop(grid, phi, mirrors)
    assert cropped.size < phi.size / 4 and np.allclose(box.origin[[0, 2]], 0.0)
    field, origin = S.full_field(grid, phi, mirrors)
    whole = S.clip_outside_spheres(NO_SPHERES, *S._isosurface_arrays(field, origin, h))
    points, faces, normals = S.surface_arrays(NO_SPHERES, grid, phi, mirrors)
    np.testing.assert_allclose(points, whole[0], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(faces, whole[1])
    np.testing.assert_allclose(normals, whole[2], rtol=0, atol=1e-12)
    assert len(S.mesh_topology(points, faces)) == 2


# --------------------------------------------------------------------------
# clipping at the spheres
# --------------------------------------------------------------------------


def test_clip_cuts_a_plane_exactly_at_a_sphere():
    """A flat sheet through a unit sphere: the hole's rim lies on the sphere, the rest is kept whole."""
    scene = Scene(spheres=(Sphere(center=(0.0, 0.0, 0.0), radius=1.0),), volume=1.0)
    n, half = 41, 2.0
    x = np.linspace(-half, half, n)
    X, Y = np.meshgrid(x, x, indexing="ij")
    pts = np.column_stack([X.ravel(), Y.ravel(), np.full(X.size, 0.1)])
    idx = np.arange(n * n).reshape(n, n)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    faces = np.concatenate([np.column_stack([a, b, c]), np.column_stack([a, c, d])])
    normals = np.tile([0.0, 0.0, 1.0], (len(pts), 1))
    p, f, nrm = S.clip_outside_spheres(scene, pts, faces, normals)
    clearance = np.linalg.norm(p, axis=1) - 1.0
    assert clearance.min() > -1e-12
    mesh = S.triangle_mesh(p, f, nrm)
    edges = mesh.extract_feature_edges(
        boundary_edges=True, feature_edges=False, manifold_edges=False, non_manifold_edges=False
    )
    rim = edges.points[np.abs(edges.points[:, 0]) < half - 1e-9]
    rim = rim[np.abs(rim[:, 1]) < half - 1e-9]
    assert len(rim) > 20
    np.testing.assert_allclose(np.linalg.norm(rim, axis=1), 1.0, rtol=0, atol=1e-12)
    hole = np.pi * (1.0 - 0.1**2)
    assert S.liquid_gas_area(mesh) == pytest.approx((2 * half) ** 2 - hole, rel=2e-3)
    # orientation kept: all triangle normals still +z
    t = p[f]
    assert np.all(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])[:, 2] > 0)
    topo = S.surface_topology(mesh)
    assert len(topo) == 1
    assert topo[0]["euler_characteristic"] == 0 and topo[0]["boundary_loops"] == 2 and topo[0]["genus"] == 0


# --------------------------------------------------------------------------
# (c) relaxed pendular bridge against the exact Young-Laplace bridge
# --------------------------------------------------------------------------

THETA, VOLUME, GAP = 30.0, 0.05, 0.1  # configs/pendular.yaml
LEVELS = (10.0, 14.0)  # cells per meniscus length (eps = 0.034, 0.024)
# The phi = 0 surface is clipped at the sharp spheres, but inside the diffuse wall (width ~eps) it
# does not follow the sharp meniscus: it reaches the sphere short of the exact contact line.  The
# area therefore has a first-order deficit, measured -4.2 eps/R (relative) at both levels for this
# case (-14.0 % and -10.0 %); the bulk of the surface is within 0.2 h of the exact meridian.
# (At 0 degrees the deficit is larger and shrinks more slowly, see docs/rendering.md.)
AREA_DEFICIT_PER_EPS = (-5.5, -3.0)  # bounds on (A/A_exact - 1) / (eps/R)
EXTRAPOLATED_TOL = 0.02  # linear extrapolation eps -> 0 (measured +0.2 %)


def pendular_scene(level):
    z = 1.0 + GAP / 2.0
    return load_scene(
        {
            "spheres": [
                {"center": [0, 0, -z], "radius": 1.0, "contact_angle": THETA},
                {"center": [0, 0, z], "radius": 1.0, "contact_angle": THETA},
            ],
            "liquid": {"volume": VOLUME},
            "grid": {"cells_per_meniscus": level, "axisymmetric": False},
        }
    )


@pytest.fixture(scope="module")
def bridges():
    """{level: (state, liquid_surface mesh)} of the relaxed bridge at each level."""
    out = {}
    for level in LEVELS:
        res = simulate(pendular_scene(level))
        assert res.converged, res.warnings
        st = res.state
        assert st.mirrors.factor == 8  # the simulator's octant
        out[level] = (st, S.liquid_surface(st.scene, st.grid, st.phi, st.mirrors))
    return out


@pytest.fixture(scope="module")
def exact():
    return yl.bridge_fixed_volume(VOLUME, GAP, THETA)


def sphere_distances(scene, points):
    return np.stack([np.linalg.norm(points - np.asarray(s.center), axis=1) - s.radius for s in scene.spheres])


def boundary_points(mesh):
    edges = mesh.extract_feature_edges(
        boundary_edges=True, feature_edges=False, manifold_edges=False, non_manifold_edges=False
    )
    return np.asarray(edges.points)


def test_bridge_surface_lies_outside_the_spheres_and_ends_on_them(bridges):
    for st, mesh in bridges.values():
        assert mesh.n_cells > 1000 and mesh.is_all_triangles
        d = sphere_distances(st.scene, np.asarray(mesh.points))
        assert d.min() >= -1e-9  # no vertex inside a sphere
        rim = boundary_points(mesh)
        assert len(rim) > 100
        # the contact lines: on the sphere surfaces to round-off (exact cut, not interpolation)
        on = sphere_distances(st.scene, rim)
        assert np.max(np.min(np.abs(on), axis=0)) < 1e-12
        # each rim vertex on the sphere of its side of the mid-plane: one contact line per sphere
        lower = rim[:, 2] < 0
        assert np.max(np.abs(on[0][lower])) < 1e-12 and np.max(np.abs(on[1][~lower])) < 1e-12
        assert 0 < lower.sum() < len(rim)


def test_bridge_surface_is_an_annulus(bridges):
    for _, mesh in bridges.values():
        assert S.boundary_loops(mesh) == 2
        assert S.euler_characteristic(mesh) == 0
        topo = S.surface_topology(mesh)
        assert len(topo) == 1, topo  # no spurious sheets from inside the diffuse walls
        t = topo[0]
        assert (t["euler_characteristic"], t["boundary_loops"], t["genus"]) == (0, 2, 0)
        assert t["manifold"] and t["oriented"] and not t["closed"]
        assert t["area"] == pytest.approx(S.liquid_gas_area(mesh), rel=1e-12)


def test_bridge_normals_point_out_of_the_liquid(bridges):
    st, mesh = bridges[LEVELS[0]]
    pts, nrm = np.asarray(mesh.points), np.asarray(mesh.point_data["Normals"])
    radial = pts[:, :2] / np.linalg.norm(pts[:, :2], axis=1, keepdims=True)
    assert np.einsum("ij,ij->i", nrm[:, :2], radial).min() > 0.8  # liquid on the axis side (measured 0.93)


def test_bridge_shape_matches_the_exact_meridian(bridges, exact):
    """Away from the walls (more than 2 eps from both spheres) the surface is the exact meniscus to a
    fraction of a cell (measured 0.15 h and 0.18 h); the neck radius of the mesh is the exact one
    within 1.5 % (measured -0.9 %, -0.6 %)."""
    r, z = exact.profile(4001)
    tree = cKDTree(np.column_stack([r, z]))
    for st, mesh in bridges.values():
        pts = np.asarray(mesh.points)
        bulk = pts[np.asarray(mesh.point_data["clearance"]) > 2 * st.grid.interface_width]
        assert len(bulk) > 200
        dist, _ = tree.query(np.column_stack([np.hypot(bulk[:, 0], bulk[:, 1]), bulk[:, 2]]))
        assert dist.max() < 0.3 * st.grid.spacing
        # the vertices in the cell-centre planes next to the neck's (z = +-h/2, to rounding) and between them
        mid = pts[np.abs(pts[:, 2]) < 0.501 * st.grid.spacing]
        assert np.hypot(mid[:, 0], mid[:, 1]).mean() == pytest.approx(exact.neck_radius, rel=0.015)


def test_bridge_area_converges_to_the_exact_area(bridges, exact):
    """The diffuse-wall deficit of the clipped area is first order in eps: within the stated band at
    each level, smaller on the finer grid, and its linear extrapolation to eps = 0 is the exact
    Young-Laplace area.  (A contact angle off by 5 degrees moves the exact area by 4 %, a volume
    off by 10 % by 7.5 %.)"""
    points = []
    for st, mesh in bridges.values():
        eps = st.grid.interface_width
        err = S.liquid_gas_area(mesh) / exact.liquid_gas_area - 1
        assert AREA_DEFICIT_PER_EPS[0] < err / eps < AREA_DEFICIT_PER_EPS[1], (eps, err)
        points.append((eps, S.liquid_gas_area(mesh)))
    (e1, a1), (e2, a2) = points
    assert e2 < e1 and abs(a2 - exact.liquid_gas_area) < abs(a1 - exact.liquid_gas_area)
    extrapolated = (a2 * e1 - a1 * e2) / (e1 - e2)
    assert extrapolated == pytest.approx(exact.liquid_gas_area, rel=EXTRAPOLATED_TOL)


def test_bridge_contact_line_radius(bridges, exact):
    """The contact line lies short of the exact one by the same wall effect: measured 0.64 eps and
    0.61 eps for the mean radius (0.29 eps and 0.12 eps with 10 % too much liquid)."""
    for st, mesh in bridges.values():
        rim = boundary_points(mesh)
        rho = np.hypot(rim[:, 0], rim[:, 1])
        assert rho.max() - rho.min() < 0.25 * st.grid.spacing  # a circle: axisymmetric
        short = exact.contact_radius - rho.mean()
        assert 0.4 < short / st.grid.interface_width < 0.9


# --------------------------------------------------------------------------
# topology
# --------------------------------------------------------------------------


def test_closed_sphere_topology():
    h = 0.05
    grid = box_grid([-0.8] * 3, (32, 32, 32), h)
    mesh = S.liquid_surface(NO_SPHERES, grid, droplet(grid, CENTER, R0, 1.5 * h))
    assert S.euler_characteristic(mesh) == 2 and S.boundary_loops(mesh) == 0
    (t,) = S.surface_topology(mesh)
    assert (t["euler_characteristic"], t["boundary_loops"], t["genus"], t["closed"]) == (2, 0, 0, True)
    assert t["vertices"] - t["edges"] + t["triangles"] == 2


def test_torus_topology():
    h = 0.04
    grid = box_grid([-1.0] * 3, (50, 50, 50), h)
    p = cell_centres(grid)
    tube = np.hypot(np.hypot(p[..., 0], p[..., 1]) - 0.6, p[..., 2])
    mesh = S.liquid_surface(NO_SPHERES, grid, np.tanh((0.22 - tube) / (SQRT2 * 1.5 * h)))
    (t,) = S.surface_topology(mesh)
    assert (t["euler_characteristic"], t["boundary_loops"], t["genus"], t["closed"]) == (0, 0, 1, True)
    assert t["area"] == pytest.approx(4 * np.pi**2 * 0.6 * 0.22, rel=5e-3)


def test_topology_merges_duplicate_points_and_splits_components():
    """Every triangle with its own three points (a 'triangle soup') has the topology of the shared mesh;
    two separate drops are two components, largest first."""
    h = 0.05
    grid = box_grid([-1.0, -0.6, -0.6], (40, 24, 24), h)
    phi = np.maximum(droplet(grid, (-0.5, 0, 0), 0.4, 1.5 * h), droplet(grid, (0.55, 0, 0), 0.3, 1.5 * h))
    mesh = S.liquid_surface(NO_SPHERES, grid, phi)
    faces = np.asarray(mesh.faces).reshape(-1, 4)[:, 1:]
    soup = S.triangle_mesh(np.asarray(mesh.points)[faces.ravel()], np.arange(faces.size).reshape(-1, 3))
    assert soup.n_points == 3 * mesh.n_cells
    for m in (mesh, soup):
        topo = S.surface_topology(m)
        assert [(t["euler_characteristic"], t["boundary_loops"], t["genus"]) for t in topo] == [(2, 0, 0)] * 2
        assert topo[0]["area"] == pytest.approx(4 * np.pi * 0.4**2, rel=1e-2)
        assert topo[1]["area"] == pytest.approx(4 * np.pi * 0.3**2, rel=1e-2)
        assert S.euler_characteristic(m) == 4
    assert S.surface_topology(mesh)[0]["vertices"] == S.surface_topology(soup)[0]["vertices"]


def test_topology_is_json_able():
    import json

    h = 0.1
    grid = box_grid([-0.8] * 3, (16, 16, 16), h)
    topo = S.surface_topology(S.liquid_surface(NO_SPHERES, grid, droplet(grid, (0, 0, 0), 0.5, 1.5 * h)))
    assert json.loads(json.dumps(topo)) == topo


def test_no_mirrors_default_is_the_identity():
    grid = box_grid([-0.2, 0.1, 0.3], (3, 4, 5), 0.1)
    phi = np.arange(60.0).reshape(3, 4, 5)
    field, origin = S.full_field(grid, phi, NO_MIRRORS)
    np.testing.assert_array_equal(field, phi)
    np.testing.assert_array_equal(origin, grid.origin)

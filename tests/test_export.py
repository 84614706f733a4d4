"""phasefield.io.export: a snapshot as VTK files, read back with pyvista.

What must hold for ParaView to show the right thing: the field's points sit where the scene's
points are (a C-ordered array written as VTK's x-fastest order would swap x and z), the unfolded field
covers the whole scene (the mirror images included), and the liquid fraction sums to the liquid
volume, V = h^3 sum psi h(phi).  The bridge of these scenes is a ring about the z axis, wider in x and y
than tall in z, so a swap of axes cannot go unseen.
"""

from __future__ import annotations

import numpy as np
import pytest

import phasefield as pf
from phasefield import cli
from phasefield.builders import two_spheres
from phasefield.errors import OutputExistsError
from phasefield.io import export
from phasefield.io.snapshot import read_snapshot

pv = pytest.importorskip("pyvista")

VOLUME = 0.05


@pytest.fixture(scope="module")
def snapshot_3d(tmp_path_factory):
    """A coarse 3-D pendular bridge (theta 30 deg, gap 0.1) with its snapshot, run on the octant."""
    path = tmp_path_factory.mktemp("export3d") / "snapshot.h5"
    scene = two_spheres(30.0, 0.1, volume=VOLUME, grid={"cells_per_meniscus": 8, "axisymmetric": False})
    result = pf.simulate(scene, snapshot_path=path)
    assert result.settings["symmetry"]["factor"] == 8  # the field is an octant: unfolding is tested
    return path, result


def test_field_points_are_the_scene_points(snapshot_3d, tmp_path):
    path, _ = snapshot_3d
    written = export.export_snapshot(path, tmp_path / "vtk")
    image = pv.read(written[export.FIELD_NAME])
    assert isinstance(image, pv.ImageData)
    snap = read_snapshot(path)
    scene = export.scene_of_snapshot(snap)
    grid, phi, mirrors = export.grid_from_snapshot(scene, snap)
    # every point of the image is a cell centre of the snapshot's grid (folded into the reduced box),
    # and carries that cell's value: no interpolation, no swapped axes
    points = np.asarray(image.points)
    index = (mirrors.fold_points(points) - grid.origin) / grid.spacing - 0.5
    np.testing.assert_allclose(index, np.round(index), atol=1e-6)
    i, j, k = np.round(index).astype(int).T
    np.testing.assert_array_equal(image.point_data["phi"], phi[i, j, k])
    # the image covers the whole scene: both mirror images of the octant
    lo, hi = np.array(image.bounds[0::2]), np.array(image.bounds[1::2])
    np.testing.assert_allclose(lo, -hi, atol=1e-9)
    liquid = np.asarray(image.points)[image.point_data["liquid_fraction"] > 0.5]
    extent = liquid.max(axis=0) - liquid.min(axis=0)
    assert extent[0] == pytest.approx(extent[1]) and extent[2] < 0.5 * extent[0]  # a ring about z


def test_liquid_fraction_sums_to_the_volume(snapshot_3d, tmp_path):
    path, result = snapshot_3d
    image = pv.read(export.export_snapshot(path, tmp_path / "vtk")[export.FIELD_NAME])
    h = image.spacing[0]
    volume = h**3 * float(np.sum(image.point_data["liquid_fraction"]))
    assert volume == pytest.approx(VOLUME, rel=1e-6)
    assert volume == pytest.approx(result.volume, rel=1e-6)
    # psi is the fluid indicator, psi = max(0, 1 - sum_s S(d_s)), S(d) = (1 - tanh(d / (sqrt2 w))) / 2,
    # evaluated here from the points' distances to the two spheres (centres z = +-1.05, radius 1)
    points = np.asarray(image.points)
    d = np.array([np.linalg.norm(points - [0.0, 0.0, zc], axis=1) - 1.0 for zc in (-1.05, 1.05)])
    width = result.settings["wall_width"]
    expected = np.maximum(0.0, 1.0 - np.sum(0.5 * (1.0 - np.tanh(d / (np.sqrt(2.0) * width))), axis=0))
    np.testing.assert_allclose(image.point_data["fluid_fraction"], expected, atol=1e-9)


def test_surface_and_spheres_read_back(snapshot_3d, tmp_path):
    path, _ = snapshot_3d
    written = export.export_snapshot(path, tmp_path / "vtk")
    surface = pv.read(written[export.SURFACE_NAME])
    assert surface.n_points > 0 and "Normals" in surface.point_data
    b = np.array(surface.bounds)
    assert (b[1] - b[0]) == pytest.approx(b[3] - b[2], rel=0.05) and (b[5] - b[4]) < 0.5 * (b[1] - b[0])
    spheres = pv.read(written[export.SPHERES_NAME])
    assert sorted(set(spheres.cell_data["sphere"])) == [0, 1]
    z = np.asarray(spheres.points)[:, 2]
    assert z.min() == pytest.approx(-2.05, abs=0.02) and z.max() == pytest.approx(2.05, abs=0.02)


def test_an_axisymmetric_run_exports_its_revolved_field(tmp_path):
    """The (r, z) run's snapshot is its field revolved into 3-D; the export is that field, whole."""
    path = tmp_path / "snapshot.h5"
    scene = two_spheres(30.0, 0.1, volume=VOLUME, grid={"cells_per_meniscus": 10})
    assert scene.grid.axisymmetric is True  # auto: coaxial spheres
    pf.simulate(scene, snapshot_path=path)
    image = pv.read(export.export_snapshot(path, tmp_path / "vtk")[export.FIELD_NAME])
    volume = image.spacing[0] ** 3 * float(np.sum(image.point_data["liquid_fraction"]))
    # revolving interpolates the (r, z) field onto 3-D cells: the sum is the volume to that error
    assert volume == pytest.approx(VOLUME, rel=0.02)
    liquid = np.asarray(image.points)[image.point_data["liquid_fraction"] > 0.5]
    extent = liquid.max(axis=0) - liquid.min(axis=0)
    assert extent[0] == pytest.approx(extent[1], rel=0.05) and extent[2] < 0.5 * extent[0]


def test_export_refuses_to_overwrite(snapshot_3d, tmp_path):
    path, _ = snapshot_3d
    export.export_snapshot(path, tmp_path / "vtk")
    before = (tmp_path / "vtk" / export.FIELD_NAME).read_bytes()
    with pytest.raises(OutputExistsError):
        export.export_snapshot(path, tmp_path / "vtk")
    assert (tmp_path / "vtk" / export.FIELD_NAME).read_bytes() == before
    export.export_snapshot(path, tmp_path / "vtk", overwrite=True)


def test_export_command(snapshot_3d, tmp_path, capsys):
    path, _ = snapshot_3d
    assert cli.main(["export", str(path), "--out", str(tmp_path / "vtk")]) == 0
    printed = capsys.readouterr().out.split()
    # walls.vtp only for a scene with walls
    names = [n for n in export.EXPORT_NAMES if n != export.WALLS_NAME]
    assert sorted(printed) == sorted(str(tmp_path / "vtk" / n) for n in names)
    assert cli.main(["export", str(path), "--out", str(tmp_path / "vtk")]) == 2  # exists: one line, exit 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--overwrite" in err[0]
    assert cli.main(["export", str(tmp_path / "missing.h5"), "--out", str(tmp_path / "x")]) == 2

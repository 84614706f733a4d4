"""A snapshot as files that ParaView (or any VTK reader) opens: the field on its image grid and the
liquid-gas surface.

``phasefield export SNAPSHOT --out DIR`` writes

* ``field.vti``: the whole scene's field, unfolded across the mirror planes the run used, on a VTK
  image grid whose points are the cell centres (origin the first cell centre, spacing the grid's).
  Point data ``phi`` (+1 liquid, -1 gas), ``fluid_fraction`` (psi: 1 in the fluid, 0 inside the
  spheres) and ``liquid_fraction`` (psi h(phi), which sums to the liquid volume: V = h^3 sum psi h(phi)).
  The HDF5 snapshot stores phi C-ordered as phi[i, j, k] at x_i, y_j, z_k; VTK runs x fastest, so the
  array is written in Fortran order.
* ``surface.vtp``: the liquid-gas surface (phi = 0 outside the spheres,
  :func:`phasefield.analysis.surface.liquid_surface`), with point normals out of the liquid.
* ``spheres.vtp``: the spheres as triangulated surfaces (cell data ``sphere``: the index);
* ``walls.vtp``: in a scene with walls, a square patch of each (cell data ``wall``: the index).

Each file is written atomically.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import grid as gridmod
from ..analysis.surface import full_field, liquid_surface, sphere_meshes, wall_meshes
from ..errors import ConfigError, OutputExistsError, PhasefieldError, SnapshotError
from ..model import liquid_fraction
from ..symmetry import scene_mirrors
from .config import load_scene
from .results import atomic_target
from .snapshot import Snapshot, read_snapshot

FIELD_NAME = "field.vti"
SURFACE_NAME = "surface.vtp"
SPHERES_NAME = "spheres.vtp"
WALLS_NAME = "walls.vtp"
EXPORT_NAMES = (FIELD_NAME, SURFACE_NAME, SPHERES_NAME, WALLS_NAME)


def grid_from_snapshot(scene, snapshot: Snapshot):
    """(grid, phi, mirrors) of a snapshot of ``scene``: the grid rebuilt from the snapshot's origin,
    spacing and interface width, the mirrors from the scene; a snapshot that does not fit the scene
    raises :class:`~phasefield.errors.SnapshotError`."""
    if snapshot.phi.ndim != 3:
        raise SnapshotError(f"{snapshot.path}: phi is not a 3-D field")
    _, eps = gridmod.resolve_resolution(scene)
    h = float(snapshot.grid_spacing)
    eps = float(snapshot.solver_state.get("interface_width") or eps)
    g, phi = gridmod.grid_of_field(scene, h, eps, snapshot.grid_origin, snapshot.phi)
    mirrors = scene_mirrors(scene)
    factor = snapshot.solver_state.get("mirror_factor")
    if isinstance(factor, (int, float)) and int(factor) != mirrors.factor:
        raise SnapshotError(
            f"{snapshot.path}: the field covers 1/{int(factor)} of the scene but the scene's "
            f"symmetry gives 1/{mirrors.factor}"
        )
    for a in mirrors.axes:
        if not np.isclose(g.origin[a], mirrors.planes[a], rtol=0, atol=1e-9 * max(1.0, h)):
            raise SnapshotError(
                f"{snapshot.path}: the grid does not start at the mirror plane "
                f"{'xyz'[a]} = {mirrors.planes[a]:g} of the scene"
            )
    return g, phi, mirrors


def scene_of_snapshot(snapshot: Snapshot):
    """The scene stored in ``snapshot`` (its config, checked)."""
    try:
        return load_scene(snapshot.config)
    except ConfigError as exc:
        raise SnapshotError(f"{snapshot.path}: the config stored in the snapshot is invalid: {exc}") from None


def field_image(scene, grid, phi, mirrors):
    """The unfolded field as a ``pyvista.ImageData`` (module docstring: points at the cell centres,
    x fastest) with point data ``phi``, ``fluid_fraction`` and ``liquid_fraction``."""
    # imported on use: pyvista pulls in VTK (about 1 s), needed only to write VTK files
    import pyvista as pv

    full, origin = full_field(grid, phi, mirrors)
    psi, _ = full_field(grid, grid.psi, mirrors)
    h = float(grid.spacing)
    image = pv.ImageData(dimensions=full.shape, spacing=(h, h, h), origin=tuple(origin + 0.5 * h))
    image.point_data["phi"] = full.ravel(order="F")
    image.point_data["fluid_fraction"] = psi.ravel(order="F")
    image.point_data["liquid_fraction"] = (psi * liquid_fraction(full)).ravel(order="F")
    return image


def _save(mesh, path: Path) -> None:
    with atomic_target(path, suffix=path.suffix) as tmp:
        mesh.save(tmp, binary=True)


def export_snapshot(snapshot, out_dir, *, overwrite: bool = False) -> dict[str, Path]:
    """Write :data:`EXPORT_NAMES` of ``snapshot`` (a path or a :class:`~phasefield.io.snapshot.Snapshot`)
    into ``out_dir`` (created if needed); returns {name: path}.  Refuses to replace files already there
    unless ``overwrite`` (:class:`~phasefield.errors.OutputExistsError`), before anything is written."""
    snap = snapshot if isinstance(snapshot, Snapshot) else read_snapshot(snapshot)
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise PhasefieldError(f"--out {out}: exists and is not a directory")
    existing = [n for n in EXPORT_NAMES if (out / n).exists()]
    if existing and not overwrite:
        raise OutputExistsError(
            f"{out} already holds {' and '.join(existing)}; pass --overwrite to replace, or choose another --out"
        )
    scene = scene_of_snapshot(snap)
    g, phi, mirrors = grid_from_snapshot(scene, snap)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise PhasefieldError(f"--out {out}: cannot create the directory ({exc.strerror or exc})") from None
    # imported on use: pyvista pulls in VTK (about 1 s), needed only to write VTK files
    import pyvista as pv

    meshes = []
    for k, mesh in enumerate(sphere_meshes(scene)):
        mesh = mesh.copy()
        mesh.cell_data["sphere"] = np.full(mesh.n_cells, k)
        meshes.append(mesh)
    spheres = meshes[0].append_polydata(*meshes[1:]) if meshes else pv.PolyData()
    patches = []
    for k, mesh in enumerate(wall_meshes(scene)):
        mesh = mesh.triangulate()
        mesh.cell_data["wall"] = np.full(mesh.n_cells, k)
        patches.append(mesh)
    files = [
        (FIELD_NAME, field_image(scene, g, phi, mirrors)),
        (SURFACE_NAME, liquid_surface(scene, g, phi, mirrors)),
        (SPHERES_NAME, spheres),
    ]
    if patches:
        files.append((WALLS_NAME, patches[0].append_polydata(*patches[1:])))
    written = {}
    for name, mesh in files:
        try:
            _save(mesh, out / name)
        except OSError as exc:
            raise PhasefieldError(f"cannot write {out / name}: {exc.strerror or exc}") from None
        written[name] = out / name
    return written

r"""Off-screen pictures of a liquid bridge: spheres, liquid surface, contact lines.

:func:`render_scene` draws an equilibrium field (e.g. ``result.state``) with
pyvista/VTK without a display and writes a PNG; :func:`render_snapshot` does
the same from an HDF5 snapshot.  What is drawn:

* the spheres, opaque grey;
* the liquid-gas surface of :func:`phasefield.analysis.surface.liquid_surface`
  (the :math:`\phi = 0` isosurface outside the sharp spheres), translucent blue;
* the contact lines, the boundary edges of that surface (where it meets the
  spheres), as dark tubes.

The camera looks at the liquid from the side, 10 degrees above its mid-plane:
perpendicular to the centre line of two spheres, else to the liquid's thinnest
direction.  It frames the whole liquid (half the picture's width or height);
the sphere parts far from the liquid are cut by the frame.

Headless use (docs/rendering.md): VTK >= 9.4 picks its OpenGL window at run
time; without a display (no ``DISPLAY``) it falls back from X to EGL and then
to OSMesa, so no X server is needed where the system has libEGL with a Mesa
driver (Debian/Ubuntu: ``libegl1``, ``libgl1-mesa-dri``; llvmpipe renders on
the CPU) or libOSMesa (``libosmesa6``).  ``VTK_DEFAULT_OPENGL_WINDOW`` (e.g.
``vtkEGLRenderWindow``, ``vtkOSOpenGLRenderWindow``) forces a choice.  Where
there is no display and neither library can be loaded, VTK would crash, so
:class:`RenderUnavailableError` is raised first.  The warning VTK logs when
its X attempt fails is silenced while a picture is made.
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import os
from pathlib import Path

import numpy as np

from .analysis.surface import liquid_gas_area, liquid_surface, sphere_meshes, wall_meshes
from .errors import OutputExistsError, PhasefieldError
from .io.export import grid_from_snapshot, scene_of_snapshot
from .io.results import atomic_target
from .io.snapshot import Snapshot, read_snapshot
from .symmetry import NO_MIRRORS

__all__ = [
    "RenderUnavailableError",
    "build_plotter",
    "check_window_size",
    "headless_backend",
    "render_image",
    "render_scene",
    "render_snapshot",
    "write_png",
]

SPHERE_COLOR = "#a9a9a9"
WALL_COLOR = "#c8c0b0"
LIQUID_COLOR = "#2a7fd4"
CONTACT_LINE_COLOR = "#0b1f3a"
BACKGROUND = ("#ffffff", "#dfe6ee")  # bottom, top


class RenderUnavailableError(PhasefieldError):
    """No OpenGL context can be made: no display, and neither libEGL nor libOSMesa on the system."""


def _has_display() -> bool:
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def _loadable(*names) -> str | None:
    """The first of the shared libraries ``names`` that can be loaded (sonames or ctypes.util names)."""
    for name in names:
        path = name if ".so" in name else ctypes.util.find_library(name)
        if not path:
            continue
        try:
            ctypes.CDLL(path)
        except OSError:
            continue
        return path
    return None


def headless_backend() -> str:
    """How VTK will draw here: ``"display"``, ``"egl"`` or ``"osmesa"``; raises
    :class:`RenderUnavailableError` where none is possible."""
    forced = os.environ.get("VTK_DEFAULT_OPENGL_WINDOW", "")
    if _has_display() and not forced.startswith(("vtkEGL", "vtkOS")):
        return "display"
    if not forced.startswith("vtkOS") and _loadable("libEGL.so.1", "EGL"):
        return "egl"
    if not forced.startswith("vtkEGL") and _loadable("libOSMesa.so.8", "libOSMesa.so.6", "libOSMesa.so", "OSMesa"):
        return "osmesa"
    raise RenderUnavailableError(
        "cannot render off-screen: no display, and neither libEGL nor libOSMesa can be loaded "
        "(Debian/Ubuntu: apt install libegl1 libgl1-mesa-dri, or libosmesa6; see docs/rendering.md)"
    )


def _pyvista():
    """pyvista, imported on first use (it pulls in VTK), after checking that VTK can draw here."""
    headless_backend()
    # imported on use: pyvista and VTK take about a second to import; only rendering and export need them
    import pyvista as pv

    return pv


@contextlib.contextmanager
def _quiet_x_fallback():
    """Without a display, hide the warning VTK logs before it falls back from X to EGL/OSMesa."""
    if _has_display():
        yield
        return
    # imported on use: pyvista and VTK take about a second to import; only rendering and export need them
    from vtkmodules.vtkCommonCore import vtkLogger

    before = vtkLogger.GetCurrentVerbosityCutoff()
    vtkLogger.SetStderrVerbosity(vtkLogger.VERBOSITY_ERROR)
    try:
        yield
    finally:
        vtkLogger.SetStderrVerbosity(before)


def _unit(v):
    v = np.asarray(v, float)
    n = np.linalg.norm(v)
    return v / n if n > 0 else v


def _view(points, fallback_center, fallback_extent, elevation_deg, axis=None):
    """(focal point, unit direction from it to the camera, view up, points to frame).

    The view up is ``axis`` where given (two spheres: their centre line), else
    the liquid's thinnest direction (a short bridge's axis, a drop's normal).
    """
    pts = np.asarray(points, float)
    if len(pts) < 4:
        c = np.asarray(fallback_center, float)
        pts = c + 0.5 * fallback_extent * np.array([[-1, -1, -1], [1, 1, 1]], float)
    if axis is not None and np.linalg.norm(axis) > 0:
        up = _unit(axis)
    elif len(np.asarray(points)) >= 4:
        _, vecs = np.linalg.eigh(np.cov((pts - pts.mean(axis=0)).T))
        up = vecs[:, 0]
    else:
        up = np.array([0.0, 0.0, 1.0])
    k = int(np.argmax(np.abs(up)))  # show the dominant axis pointing up, not down
    if up[k] < 0:
        up = -up
    w = np.array([1.0, -0.6, 0.0]) if k == 2 else np.array([0.0, 0.0, 1.0])
    side = _unit(w - np.dot(w, up) * up)
    el = np.deg2rad(elevation_deg)
    direction = _unit(np.cos(el) * side + np.sin(el) * up)
    up = _unit(up - np.dot(up, direction) * direction)
    center = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
    return center, direction, up, pts


def _place_camera(camera, focal, direction, up, pts, aspect, fill):
    """Put the camera on ``focal + t direction`` with t such that ``pts`` fill the
    fraction ``fill`` of the picture's width or height, whichever is tighter."""
    right = np.cross(direction, up)
    rel = pts - focal
    half_w = max(float(np.max(np.abs(rel @ right))), 1e-12)
    half_h = max(float(np.max(np.abs(rel @ up))), 1e-12)
    depth = float(np.max(rel @ direction))  # the part of the liquid nearest to the camera
    tan_half = np.tan(np.deg2rad(camera.view_angle) / 2)
    dist = max(half_w / (fill * tan_half * aspect), half_h / (fill * tan_half)) + max(depth, 0.0)
    camera.focal_point = tuple(focal)
    camera.position = tuple(focal + dist * direction)
    camera.up = tuple(up)


def _default_title(scene, area):
    n = len(scene.spheres)
    angles = sorted({float(s.contact_angle) for s in scene.spheres})
    th = ", ".join(f"{a:g}" for a in angles)
    liquid = f"V = {scene.volume:.4g}" if scene.volume is not None else f"dp = {scene.pressure:.4g}"
    walls = getattr(scene, "walls", ())
    on = ""
    if walls:
        wall_angles = ", ".join(f"{a:g}" for a in sorted({float(w.contact_angle) for w in walls}))
        on = f" on {len(walls)} wall{'s' if len(walls) != 1 else ''} ({wall_angles}\u00b0)"
    return f"{n} sphere{'s' if n != 1 else ''}{on}, contact angle {th}\u00b0, {liquid}\nliquid\u2013gas area {area:.4g}"


def build_plotter(
    scene,
    grid,
    phi,
    mirrors=NO_MIRRORS,
    *,
    window_size=(1200, 900),
    title=None,
    opacity=0.5,
    elevation=10.0,
    fill=0.5,
    surface=None,
):
    """The off-screen :class:`pyvista.Plotter` with the scene set up (not yet rendered).

    ``surface`` is a precomputed :func:`liquid_surface` (computed when None);
    ``title`` replaces the default caption (empty string: none).
    """
    pv = _pyvista()
    mesh = liquid_surface(scene, grid, phi, mirrors) if surface is None else surface
    p = pv.Plotter(off_screen=True, window_size=[int(window_size[0]), int(window_size[1])], lighting="three lights")
    p.set_background(BACKGROUND[0], top=BACKGROUND[1])
    for sph in sphere_meshes(scene):
        p.add_mesh(sph, color=SPHERE_COLOR, smooth_shading=True, specular=0.25, specular_power=20)
    for wall in wall_meshes(scene):
        p.add_mesh(wall, color=WALL_COLOR, specular=0.1)
    if mesh.n_points:
        p.add_mesh(
            mesh,
            color=LIQUID_COLOR,
            opacity=opacity,
            smooth_shading=True,
            specular=0.6,
            specular_power=40,
            show_scalar_bar=False,
            scalars=None,
        )
        edges = mesh.extract_feature_edges(
            boundary_edges=True, feature_edges=False, manifold_edges=False, non_manifold_edges=False
        )
        if edges.n_cells:
            size = float(np.max(np.ptp(mesh.points, axis=0)))
            tubes = edges.strip().tube(radius=max(0.006 * size, 0.25 * grid.spacing), n_sides=12)
            p.add_mesh(tubes, color=CONTACT_LINE_COLOR, smooth_shading=True)
    centers = scene.centers
    extent = float(np.ptp(np.vstack([centers - scene.radii[:, None], centers + scene.radii[:, None]]), axis=0).max())
    axis = centers[1] - centers[0] if len(centers) == 2 else None
    walls = getattr(scene, "walls", ())
    if walls:
        axis = np.asarray(walls[0].normal, float)  # a wall lies flat, seen from the side
    focal, direction, up, pts = _view(
        mesh.points if mesh.n_points else [], centers.mean(axis=0), extent, elevation, axis=axis
    )
    _place_camera(p.camera, focal, direction, up, pts, window_size[0] / window_size[1], fill)
    p.renderer.ResetCameraClippingRange()
    if title is None:
        title = _default_title(scene, liquid_gas_area(mesh))
    if title:
        font = max(8, int(round(window_size[1] / 70)))
        lines = title.count("\n") + 1
        y = 1.0 - (0.02 + 1.75 * font * lines / window_size[1])
        text = p.add_text(title, position=(0.02, y), viewport=True, font_size=font, color="#1a1a1a")
        prop = text.GetTextProperty()
        prop.SetBackgroundColor(1.0, 1.0, 1.0)
        prop.SetBackgroundOpacity(0.7)
        prop.SetFrame(False)
    p.enable_depth_peeling(number_of_peels=6)
    p.enable_anti_aliasing("ssaa")
    return p


def render_image(scene, grid, phi, mirrors=NO_MIRRORS, **kwargs) -> np.ndarray:
    """The picture as an (height, width, 3) uint8 array (keywords as :func:`build_plotter`)."""
    _pyvista()  # fails cleanly where VTK cannot draw
    with _quiet_x_fallback():
        p = build_plotter(scene, grid, phi, mirrors, **kwargs)
        try:
            img = p.screenshot(return_img=True)
        finally:
            p.close()
    return np.asarray(img)[..., :3]


MAX_WINDOW = 8192


def check_window_size(size) -> tuple[int, int]:
    """(width, height) as positive integers of at most MAX_WINDOW pixels, else PhasefieldError."""
    try:
        w, h = (int(v) for v in size)
        ok = all(float(v) == int(v) for v in size)
    except (TypeError, ValueError):
        ok = False
    if not ok or not (16 <= w <= MAX_WINDOW and 16 <= h <= MAX_WINDOW):
        raise PhasefieldError(f"picture size {size!r}: give width and height in pixels, 16 to {MAX_WINDOW}")
    return w, h


def _check_target(path: Path, overwrite: bool) -> Path:
    path = Path(path)
    if path.is_dir():
        raise PhasefieldError(f"{path}: is a directory, not a PNG file name")
    if path.exists() and not overwrite:
        raise OutputExistsError(f"{path} already exists; pass --overwrite (overwrite=True) to replace it")
    if not (path.parent if str(path.parent) else Path(".")).is_dir():
        raise PhasefieldError(f"{path}: the directory {path.parent} does not exist")
    return path


def write_png(image: np.ndarray, path, *, overwrite: bool = False) -> Path:
    """Write an RGB array as a PNG atomically (temporary file beside it, then os.replace)."""
    # imported on use: Pillow is needed only to write images
    from PIL import Image

    path = _check_target(path, overwrite)
    try:
        with atomic_target(path) as tmp:
            Image.fromarray(np.ascontiguousarray(image, dtype=np.uint8)).save(tmp, format="PNG")
    except OSError as exc:
        raise PhasefieldError(f"cannot write {path}: {exc.strerror or exc}") from None
    return path


def render_scene(
    scene, grid, phi, mirrors, path, *, window_size=(1200, 900), overwrite: bool = False, **kwargs
) -> Path:
    """Render the scene with its liquid (see the module docstring) into the PNG ``path``.

    ``grid``, ``phi``, ``mirrors`` as in ``result.state``; ``window_size`` is
    (width, height) in pixels; further keywords go to :func:`build_plotter`
    (``title``, ``opacity``, ``elevation``, ``surface``).  The file is written
    atomically; an existing one is replaced only with ``overwrite``
    (else :class:`~phasefield.errors.OutputExistsError`).
    """
    window_size = check_window_size(window_size)
    _check_target(path, overwrite)
    image = render_image(scene, grid, phi, mirrors, window_size=window_size, **kwargs)
    return write_png(image, path, overwrite=overwrite)


def render_snapshot(snapshot, png_path=None, *, overwrite: bool = False, **kwargs) -> Path:
    """Render a snapshot into ``png_path`` (default: beside it, ``<stem>.png``); returns the path.

    ``snapshot`` is a snapshot file or a :class:`~phasefield.io.snapshot.Snapshot`
    already read.  The scene comes from the snapshot's stored config, the grid
    is rebuilt from its origin and spacing, the mirrors from the scene
    (``grid.symmetry``).  A missing, truncated or foreign snapshot raises
    :class:`~phasefield.errors.SnapshotError`; further keywords as :func:`render_scene`.
    """
    snap = snapshot if isinstance(snapshot, Snapshot) else read_snapshot(snapshot)
    source = Path(snap.path) if snap.path is not None else Path("snapshot.h5")
    png = Path(png_path) if png_path is not None else source.with_suffix(".png")
    _check_target(png, overwrite)
    scene = scene_of_snapshot(snap)
    g, phi, mirrors = grid_from_snapshot(scene, snap)
    return render_scene(scene, g, phi, mirrors, png, overwrite=overwrite, **kwargs)

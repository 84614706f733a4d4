"""Off-screen pictures (phasefield.render) and the ``render`` / ``run --render`` commands.

Needs no display: VTK falls back to EGL or OSMesa (docs/rendering.md).  One
coarse run (8 cells per meniscus) is shared by the module; pictures are small.
"""

from __future__ import annotations

import shutil

import h5py
import numpy as np
import pytest
import yaml
from matplotlib import image as mpimg

from phasefield import render
from phasefield.cli import main

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
SCENE = {
    "spheres": [
        {"center": [0, 0, -1.05], "radius": 1.0, "contact_angle": 30},
        {"center": [0, 0, 1.05], "radius": 1.0, "contact_angle": 30},
    ],
    "liquid": {"volume": 0.05},
    "grid": {"cells_per_meniscus": 8, "axisymmetric": False},
}
SIZE = (320, 240)


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """A finished coarse ``phasefield run --render``."""
    base = tmp_path_factory.mktemp("render")
    cfg = base / "scene.yaml"
    cfg.write_text(yaml.safe_dump(SCENE))
    out = base / "run"
    assert main(["run", str(cfg), "--out", str(out), "--quiet", "--render"]) == 0
    return out


def read_png(path):
    """(height, width, 3) uint8 pixels of a PNG written by phasefield."""
    data = path.read_bytes()
    assert data[:8] == PNG_SIGNATURE
    img = mpimg.imread(path)  # floats in [0, 1] for PNG
    assert img.dtype == np.float32
    return np.round(img[..., :3] * 255).astype(np.int16)


def colour_fractions(img):
    """Fractions of the picture that are liquid blue, sphere grey and dark contact line."""
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    blue = (b - r > 40) & (b > 90)
    grey = (np.abs(r - g) < 8) & (np.abs(g - b) < 8) & (r > 40) & (r < 215)  # the background is >= 223
    dark = (r < 60) & (g < 70) & (b < 100) & (b > r)
    return blue.mean(), grey.mean(), dark.mean()


def check_picture(img, size):
    assert img.shape == (size[1], size[0], 3)
    assert img.std() > 20  # not blank
    blue, grey, dark = colour_fractions(img)
    assert blue > 0.03, blue  # the liquid, translucent blue
    assert grey > 0.3, grey  # the spheres
    assert dark > 0.001, dark  # the contact lines
    # the bridge is framed: its blue pixels centred in the picture, wider than tall (axis upright)
    rows, cols = np.nonzero((img[..., 2] - img[..., 0] > 40) & (img[..., 2] > 90))
    assert abs(cols.mean() / size[0] - 0.5) < 0.1 and abs(rows.mean() / size[1] - 0.5) < 0.15
    assert np.ptp(cols) > np.ptp(rows)


def test_run_render_writes_bridge_png(run_dir):
    png = run_dir / "bridge.png"
    assert png.is_file()
    check_picture(read_png(png), (1200, 900))


def test_render_command_writes_a_picture(run_dir, tmp_path, capsys):
    png = tmp_path / "pic.png"
    assert main(["render", str(run_dir / "snapshot.h5"), "--out", str(png), "--size", f"{SIZE[0]}x{SIZE[1]}"]) == 0
    assert capsys.readouterr().out.strip() == str(png)
    check_picture(read_png(png), SIZE)
    assert not list(tmp_path.glob(".pic.png.*"))  # no temporary file left behind


def test_render_default_output_is_beside_the_snapshot(run_dir, tmp_path):
    snap = tmp_path / "state.h5"
    shutil.copy(run_dir / "snapshot.h5", snap)
    assert main(["render", str(snap), "--size", "160x120"]) == 0
    assert read_png(tmp_path / "state.png").shape == (120, 160, 3)


def test_render_refuses_to_overwrite(run_dir, tmp_path, capsys):
    png = tmp_path / "pic.png"
    png.write_bytes(b"keep me")
    assert main(["render", str(run_dir / "snapshot.h5"), "--out", str(png), "--size", "64x48"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("phasefield: error: ") and str(png) in err
    assert "--overwrite" in err and "Traceback" not in err
    assert png.read_bytes() == b"keep me"
    assert main(["render", str(run_dir / "snapshot.h5"), "--out", str(png), "--size", "64x48", "--overwrite"]) == 0
    assert read_png(png).shape == (48, 64, 3)


def bad_snapshots(tmp_path, run_dir):
    good = (run_dir / "snapshot.h5").read_bytes()
    truncated = tmp_path / "truncated.h5"
    truncated.write_bytes(good[: len(good) // 3])
    foreign = tmp_path / "foreign.h5"
    with h5py.File(foreign, "w") as f:
        f["data"] = np.zeros(3)
        f.attrs["format"] = "somebody-else"
    text = tmp_path / "notes.h5"
    text.write_text("not a snapshot\n")
    return [truncated, foreign, text, tmp_path / "missing.h5"]


def test_render_reports_a_bad_snapshot_on_one_line(run_dir, tmp_path, capsys):
    for bad in bad_snapshots(tmp_path, run_dir):
        png = tmp_path / (bad.stem + ".png")
        assert main(["render", str(bad), "--out", str(png)]) == 2, bad
        err = capsys.readouterr().err
        assert err.count("\n") == 1, err
        assert err.startswith("phasefield: error: ") and str(bad) in err and "Traceback" not in err
        assert not png.exists()


def test_render_size_is_checked(run_dir, tmp_path, capsys):
    for size in ("0x10", "800", "axb", "100000x10"):
        assert main(["render", str(run_dir / "snapshot.h5"), "--out", str(tmp_path / "p.png"), "--size", size]) == 2
        assert "WIDTHxHEIGHT" in capsys.readouterr().err
    with pytest.raises(render.PhasefieldError):
        render.check_window_size((10, 0))


def test_render_without_any_opengl_backend_fails_cleanly(run_dir, tmp_path, capsys, monkeypatch):
    """No display and neither libEGL nor libOSMesa: one line, exit 2, instead of a crash inside VTK."""
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr(render, "_loadable", lambda *names: None)
    png = tmp_path / "p.png"
    assert main(["render", str(run_dir / "snapshot.h5"), "--out", str(png)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "libEGL" in err and "libOSMesa" in err
    assert not png.exists()


def test_headless_backend_is_available_here():
    """This machine (and CI's) renders without a display: EGL or OSMesa loads, or there is a display."""
    assert render.headless_backend() in ("display", "egl", "osmesa")


def test_render_scene_from_the_state(tmp_path):
    """The Python API: render a relaxed state directly, with no title."""
    from phasefield import simulate
    from phasefield.io.config import load_scene

    res = simulate(load_scene(SCENE))
    st = res.state
    png = render.render_scene(st.scene, st.grid, st.phi, st.mirrors, tmp_path / "s.png", window_size=SIZE, title="")
    check_picture(read_png(png), SIZE)
    with pytest.raises(render.OutputExistsError):
        render.render_scene(st.scene, st.grid, st.phi, st.mirrors, png, window_size=SIZE)

"""Pictures and movies of a run (pulph/view.py, pulph/post.py): the vorticity against
exact linear fields, the PNGs and the GIF of a real run checked as images, and the one
clear error without an MP4 encoder."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


def _lattice(n=20, dx=0.1, jitter=0.2, seed=3):
    """A square lattice with random offsets of up to ``jitter`` dx."""
    rng = np.random.default_rng(seed)
    g = np.arange(n) * dx
    x, y = np.meshgrid(g, g, indexing="ij")
    pos = np.column_stack([x.ravel(), y.ravel()])
    return pos + rng.uniform(-jitter, jitter, pos.shape) * dx


@pytest.mark.parametrize("field,omega", [
    (lambda p: np.column_stack([-1.5 * p[:, 1], 1.5 * p[:, 0]]), 3.0),   # rotation, 2 Omega
    (lambda p: np.column_stack([0.7 * p[:, 1] + 2.0, -0.2 + 0 * p[:, 0]]), -0.7),  # shear
    (lambda p: np.column_stack([p[:, 0], -p[:, 1]]), 0.0),               # strain, no vorticity
])
def test_vorticity_is_exact_for_a_linear_velocity(field, omega):
    from pulph.post import vorticity

    pos = _lattice()
    w = vorticity(pos, field(pos), spacing=0.1)
    assert np.all(np.isfinite(w))
    assert np.max(np.abs(w - omega)) < 1e-9 * max(1.0, abs(omega))


def test_vorticity_leaves_a_lone_particle_out():
    from pulph.post import vorticity

    pos = np.vstack([_lattice(), [[10.0, 10.0]]])  # one droplet far away
    w = vorticity(pos, np.zeros_like(pos), spacing=0.1)
    assert np.isnan(w[-1]) and np.all(w[:-1] == 0.0)


def _pulph(*args, timeout=120):
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    return subprocess.run([sys.executable, "-m", "pulph", *args], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def dam_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("view") / "dam"
    res = _pulph("dam_break", "--set", "dx=0.05", "--set", "t_end=0.3", "--set",
                 "snapshots=0.1", "--out", str(out))
    assert res.returncode == 0, res.stderr
    return out


def _image(path):
    from PIL import Image

    with Image.open(path) as im:
        return np.asarray(im.convert("RGB"))


def test_three_pictures_of_a_dam_break(dam_run):
    res = _pulph("view", str(dam_run), "--time", "0", "--time", "0.15", "--time", "0.3")
    assert res.returncode == 0, res.stderr
    paths = [Path(line.split(" ", 1)[1]) for line in res.stdout.splitlines()]
    assert len(paths) == 3 and len(set(paths)) == 3
    for p in paths:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size < 300_000
        img = _image(p)
        assert img.shape[0] > 200 and img.shape[1] > 400
        # non-trivial: many colours (the colour map), not a blank or one-colour figure
        assert len(np.unique(img.reshape(-1, 3), axis=0)) > 200
    first, last = _image(paths[0]), _image(paths[-1])
    assert first.shape == last.shape and np.mean(first != last) > 0.01  # the flow moved


@pytest.mark.parametrize("field,unit", [("pressure", "[Pa]"), ("speed", "[m/s]"),
                                        ("u", "u [m/s]"), ("v", "v [m/s]"),
                                        ("vorticity", "[1/s]"), ("density", "[kg/m³]"),
                                        ("class", "[-]")])
def test_the_colour_bar_names_the_unit(dam_run, field, unit):
    from pulph.io.snapshot import load_snapshot
    from pulph.view import Picture, field_values, limits, snapshot_list, spacing_of

    path = snapshot_list(dam_run)[-1][0]
    snap = load_snapshot(path)
    cfg = json.loads(snap["attrs"]["config"])
    spacing = spacing_of(cfg, snap["position"])
    values = field_values(snap, field, spacing)
    pic = Picture(cfg, field, limits(field, [values]), spacing)
    try:
        pic.frame(snap, values)
        assert unit in pic.colorbar.ax.get_ylabel()
        assert "t = 0.3" in pic.title.get_text() and "dam_break" in pic.title.get_text()
    finally:
        pic.close()


def test_a_gif_of_the_dam_break(dam_run, tmp_path):
    from PIL import Image

    out = tmp_path / "dam.gif"
    res = _pulph("view", str(dam_run), "--movie", str(out), "--field", "speed")
    assert res.returncode == 0, res.stderr
    with Image.open(out) as im:
        assert im.n_frames == 4  # t = 0, 0.1, 0.2, 0.3
    assert not list(tmp_path.glob("*.part*"))


def test_an_mp4_without_ffmpeg_is_one_clear_line(dam_run, tmp_path, monkeypatch, capsys):
    import shutil

    from pulph import cli

    monkeypatch.setattr(shutil, "which", lambda name, *a, **k: None)
    out = tmp_path / "dam.mp4"
    assert cli.main(["view", str(dam_run), "--movie", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "needs ffmpeg, which is not on PATH" in err[0]
    assert "write a .gif" in err[0]
    assert not list(tmp_path.iterdir())  # nothing written


def test_bad_view_input_is_one_line(dam_run, tmp_path):
    for args, needle in [([str(tmp_path)], "no snapshot_*.h5 in"),
                         ([str(dam_run), "--field", "heat"], "invalid choice: 'heat'"),
                         ([str(dam_run), "--step", "7"], "no snapshot at step 7"),
                         ([str(dam_run), "--movie", str(tmp_path / "a.avi")],
                          "must end in .gif or .mp4")]:
        res = _pulph("view", *args)
        assert res.returncode == 2 and needle in res.stderr, (args, res.stderr)
        assert len(res.stderr.strip().splitlines()) == 1

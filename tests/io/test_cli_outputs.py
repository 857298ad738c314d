"""The command line's pictures, end to end: overlaps stay filled, open curves are lines, MP4's limits are said."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from shapemorph.cli import main

Image = pytest.importorskip("PIL.Image")


def circle(n: int, r: float, cx: float = 0.0) -> list:
    a = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    return np.c_[cx + r * np.cos(a), r * np.sin(a)].tolist()


def cli(*args: str) -> subprocess.CompletedProcess:
    """The command line in a subprocess, as a user runs it: for what it prints."""
    return subprocess.run([sys.executable, "-m", "shapemorph.cli", *args], capture_output=True, text=True)


def frames_of(path) -> list[np.ndarray]:
    with Image.open(path) as im:
        out = []
        for k in range(im.n_frames):
            im.seek(k)
            out.append(np.asarray(im.convert("RGB"), dtype=float) / 255.0)
        return out


def test_two_overlapping_parts_never_show_their_overlap_as_a_hole(tmp_path):
    # Two discs overlapping in the middle, the second wound clockwise, into one disc.
    (tmp_path / "two.json").write_text(json.dumps({"contours": [circle(64, 1.0, -0.6), circle(64, 1.0, 0.6)[::-1]]}))
    (tmp_path / "one.json").write_text(json.dumps({"contours": [circle(64, 1.3)]}))
    for name in ("m.gif", "m.apng"):
        assert main(["morph", str(tmp_path / "two.json"), str(tmp_path / "one.json"), "-o", str(tmp_path / name),
                     "--frames", "5", "--size", "120x80", "--fill", "black"]) == 0
        first = frames_of(tmp_path / name)[0]
        assert first[40, 60].max() < 0.1  # the overlap, at the centre: filled
        assert first[40, 10].min() > 0.9 and first[40, 110].min() > 0.9  # outside both: background


def test_open_curves_are_drawn_as_lines_not_filled(tmp_path):
    x = np.linspace(-1.0, 1.0, 40)
    arc = np.c_[x, 1.0 - x**2].tolist()  # an open arch: filling it would close a big region
    (tmp_path / "a.json").write_text(json.dumps({"contours": [arc], "closed": False}))
    (tmp_path / "b.json").write_text(json.dumps({"contours": [np.c_[x, x**2 - 1.0].tolist()], "closed": False}))
    assert main(["morph", str(tmp_path / "a.json"), str(tmp_path / "b.json"), "-o", str(tmp_path / "c.gif"),
                 "--frames", "3", "--size", "200x200", "--fill", "black"]) == 0
    first = frames_of(tmp_path / "c.gif")[0]
    ink = first.mean(axis=2) < 0.5
    assert 0.005 < ink.mean() < 0.05  # a line about 0.8 % of the picture wide, not the region under the arch
    assert not ink[120, 100]  # under the arch's top, inside the region a fill would cover


def test_mp4_says_what_it_does_with_an_odd_size_and_a_transparent_background(tmp_path):
    pytest.importorskip("imageio_ffmpeg")
    (tmp_path / "a.json").write_text(json.dumps({"contours": [circle(32, 1.0)]}))
    (tmp_path / "b.json").write_text(json.dumps({"contours": [circle(32, 2.0)]}))
    proc = cli("morph", str(tmp_path / "a.json"), str(tmp_path / "b.json"), "-o", str(tmp_path / "m.mp4"),
               "--frames", "4", "--size", "101x75", "--background", "transparent")
    assert proc.returncode == 0, proc.stderr
    warnings = [line for line in proc.stderr.splitlines() if line.startswith("shapemorph: warning:")]
    assert any("101x75 is written as 102x76" in w for w in warnings)
    assert any("MP4 has no alpha channel: the transparent background is drawn white" in w for w in warnings)
    import imageio.v3 as iio

    video = iio.imread(tmp_path / "m.mp4", plugin="FFMPEG")
    assert video.shape[1:3] == (76, 102) and video[0, 2, 2].min() > 240
    quiet = cli("morph", str(tmp_path / "a.json"), str(tmp_path / "b.json"), "-o", str(tmp_path / "e.mp4"),
                "--frames", "4", "--size", "100x76")
    assert "warning" not in quiet.stderr  # even and opaque: nothing to say

"""Atomic outputs: every writer goes through a temporary file and a rename.

The per-writer tests interrupt rendering through the progress callback; here
every writer is interrupted at the very last step (the rename), which only
passes if the writer really writes beside the target and renames; and a real
Ctrl-C is sent to a running ``shapemorph morph``.
"""

from __future__ import annotations

import os
import select
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from shapemorph.errors import InputFileError, MissingDependencyError
from shapemorph.examples import example_path
from shapemorph.io.atomic import atomic_path
from shapemorph.io.render import RenderOptions, frame_times
from shapemorph.shape import as_shape


def leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.rglob("*") if ".part" in p.name)


def square_frames(n: int = 4):
    ts = frame_times(n)
    sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    return [as_shape(sq * (1 + t)) for t in ts], ts


def test_success_renames_with_the_usual_permissions(tmp_path):
    umask = os.umask(0o022)
    os.umask(umask)
    target = tmp_path / "out.txt"
    with atomic_path(target) as tmp:
        assert tmp.parent == tmp_path and tmp != target
        tmp.write_text("new")
        assert not target.exists()
    assert target.read_text() == "new"
    assert (target.stat().st_mode & 0o777) == (0o666 & ~umask)
    assert leftovers(tmp_path) == []


@pytest.mark.parametrize("error", [KeyboardInterrupt, OSError, ValueError])
def test_any_error_leaves_the_existing_file_and_no_temporary(tmp_path, error):
    target = tmp_path / "out.txt"
    target.write_text("precious")
    # An OSError while writing becomes the one-line error naming the output.
    with pytest.raises(InputFileError if error is OSError else error,
                       match="out.txt: cannot be written" if error is OSError else None):
        with atomic_path(target) as tmp:
            tmp.write_text("half a fi")
            raise error("stop")
    assert target.read_text() == "precious"
    assert leftovers(tmp_path) == []


def test_a_folder_that_refuses_files_is_named(tmp_path):
    if not Path("/proc/self").is_dir():
        pytest.skip("needs /proc")
    with pytest.raises(InputFileError, match="/proc/x.json: cannot be written"):
        with atomic_path("/proc/x.json"):
            pass


def _writers():
    """(name, write(path)) for every writer of the package."""
    from shapemorph.io.html_writer import write_html
    from shapemorph.io.json_writer import write_json
    from shapemorph.io.lottie_writer import write_dotlottie, write_lottie
    from shapemorph.io.raster_writer import write_apng, write_gif
    from shapemorph.io.svg_writer import write_animated_svg, write_svg_filmstrip
    from shapemorph.io.video_writer import write_mp4
    from shapemorph.viz.figures import features_figure

    frames, ts = square_frames()
    small = RenderOptions(size=(16, 16))
    sq = frames[0].contours[0]

    def frames_writer(fn):
        return lambda path: fn(path, frames, ts, options=small)

    return {
        "out.json": lambda path: write_json(path, {"a": [1, 2]}),
        "film.svg": frames_writer(write_svg_filmstrip),
        "anim.svg": frames_writer(write_animated_svg),
        "m.gif": frames_writer(write_gif),
        "m.apng": frames_writer(write_apng),
        "m.mp4": frames_writer(write_mp4),
        "m.html": frames_writer(write_html),
        "m.lottie.json": frames_writer(write_lottie),
        "m.lottie": frames_writer(write_dotlottie),
        "fig.png": lambda path: features_figure(path, sq, np.array([0, 2])),
    }


@pytest.mark.parametrize("name", sorted(_writers()))
def test_every_writer_commits_by_renaming(tmp_path, monkeypatch, name):
    write = _writers()[name]
    target = tmp_path / name
    target.write_bytes(b"precious")
    real_replace = os.replace

    def interrupted_replace(src, dst):
        assert Path(src).parent == tmp_path and Path(src).stat().st_size > 0  # fully written beside it
        raise KeyboardInterrupt

    monkeypatch.setattr(os, "replace", interrupted_replace)
    try:
        with pytest.raises(KeyboardInterrupt):
            write(target)
    except MissingDependencyError as exc:  # pragma: no cover - optional extra missing
        pytest.skip(str(exc))
    assert target.read_bytes() == b"precious"
    assert leftovers(tmp_path) == []
    monkeypatch.setattr(os, "replace", real_replace)
    write(target)
    assert target.read_bytes() != b"precious" and leftovers(tmp_path) == []



def _interrupt_cli(tmp_path: Path, output: Path, extra: list[str]) -> tuple[int, str]:
    """Start a morph, press Ctrl-C (SIGINT to the process group) while it renders."""
    env = dict(os.environ, SHAPEMORPH_PROGRESS="1")
    proc = subprocess.Popen(
        [sys.executable, "-m", "shapemorph.cli", "morph", example_path("star"), example_path("heart"),
         "-o", str(output), *extra],
        stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, env=env, start_new_session=True,
    )
    seen = b""
    deadline = time.monotonic() + 60
    while b"rendering [" not in seen and time.monotonic() < deadline and proc.poll() is None:
        ready, _, _ = select.select([proc.stderr], [], [], 0.5)
        if ready:
            seen += os.read(proc.stderr.fileno(), 4096)
    assert b"rendering [" in seen, seen
    time.sleep(0.2)  # well inside the rendering loop
    os.killpg(proc.pid, signal.SIGINT)
    rest = proc.stderr.read()
    proc.wait(30)
    return proc.returncode, (seen + rest).decode(errors="replace")


@pytest.mark.parametrize("kind", ["mp4", "frames"])
def test_ctrl_c_while_rendering_leaves_nothing_half_written(tmp_path, kind):
    if kind == "mp4":
        pytest.importorskip("imageio_ffmpeg")
        output = tmp_path / "m.mp4"
        output.write_bytes(b"precious")
    else:
        output = tmp_path / "frames"
        output.mkdir()
        (output / "frame_0000.png").write_bytes(b"precious")
    code, stderr = _interrupt_cli(tmp_path, output, ["--frames", "400", "--size", "256x256"])
    assert code == 130, stderr
    assert "shapemorph: interrupted" in stderr and "Traceback" not in stderr
    if kind == "mp4":
        assert output.read_bytes() == b"precious"
    else:
        assert sorted(p.name for p in output.iterdir()) == ["frame_0000.png"]
        assert (output / "frame_0000.png").read_bytes() == b"precious"
    assert leftovers(tmp_path) == []


def test_leftovers_names_exactly_what_a_killed_writer_leaves(tmp_path):
    from shapemorph.io.atomic import _temp_name, leftovers

    target = tmp_path / "out.gif"
    left = [_temp_name(target), _temp_name(tmp_path / "frames")]
    left[0].write_bytes(b"half")
    left[1].mkdir()
    for other in (".out.gif.part", ".out.gif.12345678.part", ".out.gif.zzzzzzzzzzzz.part", "out.gif", ".other.gif.aaaaaaaaaaaa.part"):
        (tmp_path / other).write_bytes(b"x")
    assert leftovers(target) == [left[0]]
    assert leftovers(f"{tmp_path}/frames/") == [left[1]]
    assert leftovers(tmp_path / "missing" / "x.json") == []

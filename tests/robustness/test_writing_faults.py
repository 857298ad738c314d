"""Faults while writing (issue 18, item 5): every output is whole or untouched, whatever happens.

Each case runs the real command line in a subprocess: interrupted by SIGINT
or SIGTERM at seeded random moments, under a file size limit
(``RLIMIT_FSIZE``), into a folder nobody may write, twice at once into the
same output, and asked for millions of frames.  After each, the output is
either the file that was there before or a complete new one, and no
temporary file is left behind.
"""

from __future__ import annotations

import errno
import json
import zipfile
import os
import random
import resource
import shutil
import signal
import stat
import subprocess
import sys
import time
import tracemalloc
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import shapemorph
from shapemorph.examples import example_path

PIL = pytest.importorskip("PIL.Image")

PRECIOUS = b"precious bytes of an earlier run"
SRC_ROOT = str(Path(shapemorph.__file__).resolve().parents[1])


def command(output: Path, *extra: str) -> list[str]:
    target = f"{output}/" if output.name.endswith("frames") else str(output)  # a folder of PNG frames
    return [sys.executable, "-m", "shapemorph.cli", "morph", example_path("star"), example_path("heart"),
            "-o", target, *extra]


def environment() -> dict:
    return dict(os.environ, PYTHONPATH=os.pathsep.join([SRC_ROOT, os.environ.get("PYTHONPATH", "")]))


def leftovers(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*") if ".part" in p.name)


def make_old(output: Path) -> None:
    """An earlier run's output: a file, or a folder holding one old frame."""
    if output.name.endswith("frames"):
        output.mkdir()
        (output / "frame_0000.png").write_bytes(PRECIOUS)
    else:
        output.write_bytes(PRECIOUS)


def is_old(output: Path) -> bool:
    if output.is_dir():
        return [p.name for p in output.iterdir()] == ["frame_0000.png"] and \
            (output / "frame_0000.png").read_bytes() == PRECIOUS
    return output.read_bytes() == PRECIOUS


def check_complete(output: Path, n_frames: int, context: object = None) -> None:
    """Fail unless ``output`` is a whole file (or folder) of ``n_frames`` frames in its format."""
    name = output.name
    if name.endswith("frames"):
        names = sorted(p.name for p in output.iterdir())
        sizes = {p.name: p.stat().st_size for p in output.iterdir()}
        assert names == [f"frame_{i:04d}.png" for i in range(n_frames)], (context, sizes)
        for p in output.iterdir():
            with PIL.open(p) as im:
                im.load()
    elif name.endswith(".lottie.json"):
        assert json.loads(output.read_text())["op"] == n_frames
    elif name.endswith(".lottie"):
        with zipfile.ZipFile(output) as zf:
            assert json.loads(zf.read("animations/shapemorph.json"))["op"] == n_frames
    elif name.endswith(".json"):
        assert len(json.loads(output.read_text())["frames"]) == n_frames
    elif name.endswith(".svg"):
        root = ET.parse(output).getroot()
        assert len(root.findall(".//{http://www.w3.org/2000/svg}g[@class='frame']")) == n_frames
    elif name.endswith(".html"):
        text = output.read_text()
        assert text.startswith("<!DOCTYPE html>") and text.rstrip().endswith("</html>")
    elif name.endswith(".mp4"):
        import imageio_ffmpeg

        assert imageio_ffmpeg.count_frames_and_secs(str(output))[0] == n_frames
    else:  # GIF, APNG
        try:
            im = PIL.open(output)
        except PIL.UnidentifiedImageError as exc:  # say how the run ended, and whether it is the old output
            raise AssertionError((context, "the old output" if is_old(output) else "not an image")) from exc
        with im:
            assert im.n_frames <= n_frames  # identical neighbours may merge
            for k in range(im.n_frames):
                im.seek(k)
                im.load()


# ---------------------------------------------------------------- signals at random moments

# (output name, frames, extra options): each run works for a second or two once started.
SIGNAL_CASES = [
    ("m.gif", 60, ["--size", "160x160"]),
    ("m.mp4", 100, ["--size", "160x160"]),
    ("m.html", 300, []),
    ("m.svg", 200, []),
    ("m.json", 800, []),
    ("m.lottie.json", 200, []),
    ("m.lottie", 200, []),
    ("frames", 40, ["--size", "96x96"]),
    ("m.apng", 60, ["--size", "160x160"]),
]


def _catches_sigterm(pid: int) -> bool:
    """Whether process ``pid`` has its own SIGTERM handler yet (Linux: SigCgt in /proc/PID/status)."""
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return False
    mask = int(next(line.split()[1] for line in status.splitlines() if line.startswith("SigCgt:")), 16)
    return bool(mask >> (signal.SIGTERM - 1) & 1)


def _start(output: Path, n_frames: int, extra: list[str]) -> tuple[subprocess.Popen, float]:
    """Start a run; return it once shapemorph handles signals (so start-up is over), and when that was."""
    proc = subprocess.Popen(command(output, "--frames", str(n_frames), "-q", *extra), env=environment(),
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 120
    while not _catches_sigterm(proc.pid) and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.005)
    return proc, time.monotonic()


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="needs Linux /proc to see when start-up ends")
@pytest.mark.parametrize("case", range(len(SIGNAL_CASES)), ids=[c[0] for c in SIGNAL_CASES])
def test_a_signal_at_a_random_moment_never_leaves_a_part(tmp_path, case):
    name, n_frames, extra = SIGNAL_CASES[case]
    if name.endswith(".mp4"):
        pytest.importorskip("imageio_ffmpeg")
    # How long the work takes here, once started: the span the signals are spread over.
    calibration = tmp_path / "calibration"
    calibration.mkdir()
    proc, started = _start(calibration / name, n_frames, extra)
    while not (calibration / name).exists() and proc.poll() is None:  # until the output is committed
        time.sleep(0.005)
    work = time.monotonic() - started
    assert proc.wait(timeout=300) == 0, proc.stderr.read()
    check_complete(calibration / name, n_frames)
    rng = random.Random(1800 + case)  # seeded: every run tries the same moments
    for trial, sig in enumerate((signal.SIGINT, signal.SIGTERM, signal.SIGINT, signal.SIGTERM)):
        folder = tmp_path / f"trial{trial}"
        folder.mkdir()
        output = folder / name
        make_old(output)
        proc, started = _start(output, n_frames, extra)
        time.sleep(max(0.0, started + rng.uniform(0.0, work) - time.monotonic()))
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=120)
        stderr = err.decode(errors="replace")
        if proc.returncode in (130, 143):  # caught while working: unwound, cleaned up, one line
            assert stderr.strip().splitlines()[-1] == ("shapemorph: interrupted" if sig == signal.SIGINT
                                                       else "shapemorph: terminated")
            assert "Traceback" not in stderr
            if not is_old(output):  # the signal came after the output was committed
                check_complete(output, n_frames, (proc.returncode, stderr))
        else:  # the work was done: the signal came at the very end, or after it
            assert proc.returncode in (0, -sig), (proc.returncode, stderr)
            check_complete(output, n_frames, (proc.returncode, stderr))
        assert leftovers(folder) == [], (proc.returncode, stderr)


# A Ctrl-C that lands inside a string exec (dataclasses build their methods so, and a lazy import
# runs them mid-work) made CPython note it as unhandled although main caught it: under python -m
# the process then died by SIGINT (-2) instead of exiting 130.
_INTERRUPT_IN_EXEC = """
import sys
import shapemorph.cli as cli

def interrupted(args, reporter):
    exec("raise KeyboardInterrupt", {})

cli._COMMANDS["morph"] = interrupted
sys.exit(cli.main(sys.argv[1:]))
"""


def test_an_interrupt_inside_a_string_exec_still_exits_130(tmp_path):
    (tmp_path / "interrupted_cli.py").write_text(_INTERRUPT_IN_EXEC)
    env = dict(environment(), PYTHONPATH=os.pathsep.join([str(tmp_path), environment()["PYTHONPATH"]]))
    proc = subprocess.run([sys.executable, "-m", "interrupted_cli", "morph", example_path("star"),
                           example_path("heart"), "-o", str(tmp_path / "out.json")],
                          env=env, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 130, (proc.returncode, proc.stderr)
    assert proc.stderr.strip().splitlines()[-1] == "shapemorph: interrupted"


# An interrupt where the writer's own clean-up cannot run: CPython checks for signals on entering
# any function, so a Ctrl-C can be raised at the first line of the with statement's __exit__ (the
# block done, nothing committed), or as __enter__ returns.  The writer's generator is then left
# suspended, its temporary file on disk; here its traceback is kept (as a debugger or an error
# report would) where no collection reaches it, so only the writers' own bookkeeping can remove it.
_UNCOLLECTED_INTERRUPT = r"""
import gc, sys
from pathlib import Path
from shapemorph.io.atomic import atomic_folder, atomic_path

kind, where, out = sys.argv[1], sys.argv[2], Path(sys.argv[3])
writer = atomic_path(out) if kind == "file" else atomic_folder(out, lambda name: name == "frame_0000.png")

def interrupt(frame, event, arg):
    if frame.f_code.co_name == where and frame.f_locals.get("self") is writer:
        if (event, where) in (("call", "__exit__"), ("return", "__enter__")):
            sys.settrace(None)
            raise KeyboardInterrupt
        return interrupt
    return None

sys.settrace(interrupt)
try:
    with writer as tmp:
        sys.settrace(None)
        if kind == "file":
            tmp.write_bytes(b"new")
        else:
            (tmp / "frame_0000.png").write_bytes(b"new")
        sys.settrace(interrupt)
except KeyboardInterrupt as exc:
    kept = [exc]
    kept.append(kept)  # a cycle
    del exc
    gc.freeze()  # never collected, not even as the interpreter ends
    print("interrupted")
"""


@pytest.mark.parametrize("where", ["__exit__", "__enter__"])
@pytest.mark.parametrize("kind", ["file", "folder"])
def test_an_interrupt_that_skips_the_writers_clean_up_still_leaves_no_part(tmp_path, kind, where):
    output = tmp_path / ("m.apng" if kind == "file" else "frames")
    make_old(output)
    proc = subprocess.run([sys.executable, "-c", _UNCOLLECTED_INTERRUPT, kind, where, str(output)],
                          env=environment(), capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0 and proc.stdout.strip() == "interrupted", proc.stderr
    assert is_old(output)
    assert leftovers(tmp_path) == []


# ---------------------------------------------------------------- a file size limit


def limited(max_bytes: int):
    def preexec() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (max_bytes, max_bytes))

    return preexec


@pytest.mark.parametrize(("name", "extra"), [
    ("m.json", []), ("m.svg", []), ("m.html", []), ("m.lottie.json", []), ("m.gif", ["--size", "200x200"]),
    ("m.apng", ["--size", "200x200"]), ("m.mp4", ["--size", "200x200"]), ("frames", ["--size", "400x400"]),
])
def test_a_file_size_limit_is_one_line_and_the_old_output_stays(tmp_path, name, extra):
    if name.endswith(".mp4"):
        pytest.importorskip("imageio_ffmpeg")
    output = tmp_path / name
    make_old(output)
    proc = subprocess.run(command(output, "--frames", "12", *extra), env=environment(), capture_output=True,
                          text=True, preexec_fn=limited(4096), timeout=300)
    assert proc.returncode == 1, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr
    assert lines[0].startswith(f"shapemorph: error: {output}: cannot be written")
    if not name.endswith(".mp4"):  # ffmpeg's own words for it vary
        assert "the file size limit was reached" in lines[0]
    assert is_old(output) and leftovers(tmp_path) == []


# ---------------------------------------------------------------- a folder nobody may write


def _lock(folder: Path) -> callable:
    """Make ``folder`` unwritable, even for root (immutable flag); returns the undo."""
    if os.geteuid() != 0:
        folder.chmod(stat.S_IRUSR | stat.S_IXUSR)
        return lambda: folder.chmod(stat.S_IRWXU)
    chattr = shutil.which("chattr")
    if chattr is None or subprocess.run([chattr, "+i", str(folder)], capture_output=True).returncode != 0:
        pytest.skip("running as root without chattr +i: no folder is read-only for root here")
    return lambda: subprocess.run([chattr, "-i", str(folder)], check=True)


@pytest.mark.parametrize("name", ["m.json", "m.gif", "m.lottie.json", "frames", "m.mp4"])
def test_a_read_only_folder_is_one_line_and_nothing_changes(tmp_path, name):
    locked = tmp_path / "locked"
    locked.mkdir()
    output = locked / name
    make_old(output)
    undo = _lock(locked)
    try:
        probe = locked / "probe"
        with pytest.raises(OSError) as err:
            probe.write_bytes(b"")
        assert err.value.errno in (errno.EACCES, errno.EPERM, errno.EROFS)
        proc = subprocess.run(command(output, "--frames", "5", "--size", "64x64"), env=environment(),
                              capture_output=True, text=True, timeout=300)
    finally:
        undo()
    assert proc.returncode == 1, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr
    assert str(locked) in lines[0] and ("not writable" in lines[0] or "cannot be written" in lines[0])
    assert is_old(output) and leftovers(tmp_path) == []


# ---------------------------------------------------------------- two runs at once


@pytest.mark.parametrize("name", ["m.gif", "m.json", "frames", "m.html"])
def test_two_runs_into_the_same_output_leave_one_complete_result(tmp_path, name):
    output = tmp_path / name
    frame_counts = (13, 17)
    runs = [subprocess.Popen(command(output, "--frames", str(n), "--size", "96x96", "-q"), env=environment(),
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE) for n in frame_counts]
    outcomes = [(p.wait(timeout=300), p.stderr.read().decode()) for p in runs]
    for code, err in outcomes:
        assert code == 0, err
    if name == "m.html":
        data = json.loads(output.read_text().split('id="data">', 1)[1].split("</script>", 1)[0])
        assert len(data["frames"]) in frame_counts
    else:
        errors = []
        for n in frame_counts:
            try:
                check_complete(output, n)
                break
            except AssertionError as exc:
                errors.append(exc)
        else:
            raise AssertionError(f"neither run's output is complete: {errors}")
    assert leftovers(tmp_path) == []
    assert sorted(p.name for p in tmp_path.iterdir()) == [name]


# ---------------------------------------------------------------- millions of frames


def test_millions_of_frames_are_refused_with_the_limit_and_the_option_to_raise_it(tmp_path):
    output = tmp_path / "m.gif"
    proc = subprocess.run(command(output, "--frames", "5000000"), env=environment(), capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 2
    assert "5000000 frames is more than --max-frames 10000" in proc.stderr and "raise --max-frames" in proc.stderr
    # raised, the formats that keep every frame still refuse in one line, before any work
    for name in ("m.svg", "m.html", "m.lottie.json"):
        proc = subprocess.run(command(tmp_path / name, "--frames", "5000000", "--max-frames", "6000000"),
                              env=environment(), capture_output=True, text=True, timeout=300)
        assert proc.returncode == 1, proc.stderr
        assert proc.stderr.count("\n") == 1 and "holds at once" in proc.stderr and "streamed" in proc.stderr
    proc = subprocess.run(command(output, "--frames", "5000000", "--max-frames", "6000000"), env=environment(),
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2 and "pixels a GIF or APNG is built from in memory" in proc.stderr
    assert list(tmp_path.iterdir()) == []


def _peak_bytes(path: Path, n_frames: int, morph) -> int:
    tracemalloc.start()
    try:
        morph.save(path, frames=n_frames, max_frames=n_frames)
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def test_streamed_formats_hold_a_chunk_not_every_frame(tmp_path):
    """JSON is written chunk by chunk: ten times the frames, less extra memory than their bare coordinates."""
    a = np.linspace(0.0, 2.0 * np.pi, 200, endpoint=False)
    m = shapemorph.morph(np.c_[np.cos(a), np.sin(a)], np.c_[2 * np.cos(a), np.sin(a)], method="linear")
    small = _peak_bytes(tmp_path / "small.json", 60, m)
    large = _peak_bytes(tmp_path / "large.json", 600, m)
    coordinates = 600 * m.n_vertices * 2 * 8  # every frame's vertices as packed float64, the least a copy takes
    assert large - small < coordinates, (small, large, coordinates)
    assert len(json.loads((tmp_path / "large.json").read_text())["frames"]) == 600


# ---------------------------------------------------------------- a signal inside a C call


@pytest.mark.parametrize(("raised", "code", "said"), [("KeyboardInterrupt", 130, "interrupted"),
                                                       ("Terminated", 143, "terminated")])
def test_a_signal_that_ctypes_wraps_is_still_an_interruption(tmp_path, monkeypatch, capsys, raised, code, said):
    """A handler that fires while ctypes converts arguments surfaces as ArgumentError: still one line, 130/143."""
    import ctypes

    import shapemorph.cli as cli
    from shapemorph.interrupts import Terminated

    exc_type = KeyboardInterrupt if raised == "KeyboardInterrupt" else Terminated

    class Interrupting:
        @classmethod
        def from_param(cls, obj):
            raise exc_type

    abs_ = ctypes.CDLL(None).abs
    abs_.argtypes = [Interrupting]

    def interrupted_c_call(args, reporter):
        return abs_(1)  # ctypes.ArgumentError("argument 1: <raised>: ")

    monkeypatch.setitem(cli._COMMANDS, "morph", interrupted_c_call)
    assert cli.main(["morph", example_path("star"), example_path("heart"), "-o", str(tmp_path / "m.json")]) == code
    assert capsys.readouterr().err == f"shapemorph: {said}\n"


def test_a_signal_while_the_encoder_starts_waits_until_it_has_started():
    # The kernel hands a process-wide signal to any thread that does not block it (here a waiting
    # worker, as a numerical library keeps them); its C handler makes the main thread's Python
    # handler run at once, wherever that thread is.  While ffmpeg starts, it must not: ffmpeg would
    # be left running, unknown to the clean-up.
    import threading

    from shapemorph.io.video_writer import _interrupts_held

    stop = threading.Event()
    worker = threading.Thread(target=stop.wait, daemon=True)
    worker.start()
    inside = []
    try:
        with pytest.raises(KeyboardInterrupt):
            with _interrupts_held():
                os.kill(os.getpid(), signal.SIGINT)
                for _ in range(1000):  # function calls, where CPython runs pending handlers
                    inside.append(len(inside))
                time.sleep(0.05)
                inside.append("done")
    finally:
        stop.set()
        worker.join()
    assert inside[-1] == "done"  # the whole block ran; the interrupt came after it
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler

"""Inputs that are not regular files: pipes, FIFOs, devices and standard input, read within bounds."""

import json
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from shapemorph.errors import InputFileError, InputLimitError
from shapemorph.examples import example_path, example_shape
from shapemorph.io import streams
from shapemorph.io.readers import read, sniff_format

STAR = np.asarray(example_shape("star"))
needs_fifo = pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs on this platform")


@needs_fifo
def test_a_fifo_nobody_writes_to_times_out(tmp_path, monkeypatch):
    fifo = tmp_path / "in.json"
    os.mkfifo(fifo)
    monkeypatch.setattr(streams, "STREAM_TIMEOUT_S", 0.3)
    started = time.monotonic()
    with pytest.raises(InputFileError, match=r"in.json: no data arrived for 0.3 s"):
        read(fifo)
    assert time.monotonic() - started < 3.0


@needs_fifo
def test_a_fifo_is_read_whole_even_when_its_writer_is_slow(tmp_path):
    fifo = tmp_path / "in.json"
    os.mkfifo(fifo)
    text = json.dumps(STAR.tolist()).encode()

    def writer():
        time.sleep(0.2)  # the reader is already waiting
        with open(fifo, "wb") as f:
            for k in range(0, len(text), 100):
                f.write(text[k : k + 100])
                f.flush()
                time.sleep(0.001)

    thread = threading.Thread(target=writer)
    thread.start()
    shape = read(fifo)
    thread.join()
    np.testing.assert_array_equal(np.sort(shape.contours[0], axis=0), np.sort(STAR, axis=0))


def test_an_endless_device_stops_at_the_byte_limit():
    if not os.path.exists("/dev/zero"):
        pytest.skip("no /dev/zero")
    started = time.monotonic()
    with pytest.raises(InputLimitError, match="/dev/zero: sends more than 1000000 bytes") as info:
        read("/dev/zero", fmt="json", max_bytes=1_000_000)
    assert info.value.option == "max_bytes" and time.monotonic() - started < 5.0


def test_a_pipe_of_unknown_format_asks_for_it(tmp_path):
    r, w = os.pipe()
    os.write(w, b"\x00\x01garbage")
    os.close(w)
    try:
        with pytest.raises(InputFileError, match="format cannot be told from the data; choose it"):
            read(f"/dev/fd/{r}")
    finally:
        os.close(r)


@pytest.mark.parametrize("data,kind", [
    (b'{"contours": []}', "json"), (b"  [[0, 0]]", "json"), (b"\xef\xbb\xbf[[0,0]]", "json"),
    (b"0,0\n1,0\n", "csv"), (b"x;y\n", "csv"), (b"<?xml version='1.0'?><svg/>", "svg"), (b"\x1f\x8b\x08", "svg"),
    (b"\x89PNG\r\n\x1a\n", "image"), (b"\xff\xd8\xff\xe0", "image"), (b"GIF89a", "image"), (b"P5\n1 1\n255\n", "image"),
    (b"\x93NUMPY\x01\x00", "npy"), (b"\x00\x01\x00\x00\x00\x10", "font"), (b"OTTO", "font"), (b"wOF2", "font"),
    ("[[0, 0]]".encode("utf-16"), "json"), (b"\x00\x00\x00", None),
])
def test_sniffing_the_format_of_a_stream(data, kind):
    assert sniff_format(data) == kind


def _cli(*args, stdin: bytes, cwd) -> subprocess.CompletedProcess:
    import shapemorph

    env = {**os.environ, "PYTHONPATH": str(Path(shapemorph.__file__).parents[1])}  # this checkout's package
    return subprocess.run([sys.executable, "-m", "shapemorph.cli", *map(str, args)], input=stdin,
                          capture_output=True, timeout=120, cwd=cwd, env=env)


@pytest.mark.parametrize("fmt,data", [
    ("json", json.dumps(STAR.tolist()).encode()),
    ("csv", "\n".join(f"{x},{y}" for x, y in STAR).encode()),
    ("svg", ('<svg xmlns="http://www.w3.org/2000/svg" width="4" height="4"><polygon points="'
             + " ".join(f"{x + 2},{y + 2}" for x, y in STAR) + '"/></svg>').encode()),
])
def test_standard_input_as_the_source(tmp_path, fmt, data):
    out = tmp_path / "m.json"
    r = _cli("morph", "-", example_path("heart"), "-o", out, "--frames", "3", stdin=data, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    doc = json.loads(out.read_text())
    assert len(doc["frames"]) == 3
    assert all(np.isfinite(np.asarray(f["contours"][0])).all() for f in doc["frames"])


def test_standard_input_errors_are_one_line_naming_it(tmp_path):
    r = _cli("morph", "-", example_path("heart"), "-o", tmp_path / "m.json", stdin=b"[[0, 0], [1, 1]", cwd=tmp_path)
    assert r.returncode == 1 and r.stderr.decode().count("\n") == 1
    assert r.stderr.decode().startswith("shapemorph: error: <stdin>: is not valid JSON")
    r = _cli("features", "-", "--max-input-mb", "1", stdin=b"0,0\n" * 400_000, cwd=tmp_path)
    assert r.returncode == 1 and "<stdin>: sends more than 1048576 bytes, more than --max-input-mb 1" in r.stderr.decode()
    r = _cli("features", "-", stdin=b"", cwd=tmp_path)
    assert r.returncode == 1 and "<stdin>: is empty" in r.stderr.decode()

"""Reading an input's bytes within bounds: regular files, pipes, FIFOs, devices and standard input.

A regular file is size-checked before it is read.  A pipe, FIFO, socket or
character device (``/dev/stdin``, ``<(command)``, ``/dev/zero``) and
standard input (``-``) are read in chunks up to the size limit, waiting at
most :data:`STREAM_TIMEOUT_S` seconds for each chunk, so that nothing blocks
forever (a FIFO nobody writes to) or fills the memory (``/dev/zero``).
"""

from __future__ import annotations

import os
import select
import stat
import sys
import time
from pathlib import Path

from shapemorph.errors import InputFileError, InputLimitError
from shapemorph.io.base import MAX_INPUT_BYTES, check_input_file, stat_input

__all__ = ["STDIN", "STREAM_TIMEOUT_S", "input_name", "is_stream", "load_input", "read_stream"]

#: The name that stands for standard input.
STDIN = "-"
#: Seconds a stream may stay silent before it is given up (a FIFO nobody writes to).
STREAM_TIMEOUT_S = 10.0
_CHUNK = 1 << 20


def input_name(path: str | os.PathLike[str]) -> str:
    """How an input is named in messages (``<stdin>`` for ``-``)."""
    return "<stdin>" if os.fspath(path) == STDIN else os.fspath(path)


def is_stream(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` is standard input, a pipe, a FIFO, a socket or a character device."""
    if os.fspath(path) == STDIN:
        return True
    try:
        mode = os.stat(path).st_mode
    except (OSError, ValueError):
        return False
    return stat.S_ISFIFO(mode) or stat.S_ISCHR(mode) or stat.S_ISSOCK(mode)


def load_input(
    path: str | os.PathLike[str], *, data: bytes | None = None, max_bytes: int = MAX_INPUT_BYTES
) -> bytes:
    """The bytes of an input: ``data`` if given, else the file or stream ``path``.

    Raises
    ------
    InputFileError
        As :func:`~shapemorph.io.base.check_input_file` for files; for
        streams, if nothing can be read or the stream stays silent too long.
    InputLimitError
        If the input holds more than ``max_bytes``.
    """
    if data is not None:
        if len(data) == 0:
            raise InputFileError(f"{input_name(path)}: is empty")
        if len(data) > max_bytes:
            raise InputLimitError(input_name(path), f"holds {len(data)} bytes", "max_bytes", max_bytes)
        return bytes(data)
    if is_stream(path):
        return read_stream(path, max_bytes=max_bytes)
    check_input_file(path, max_bytes=max_bytes)
    try:
        return Path(path).read_bytes()
    except OSError as exc:
        raise InputFileError(f"{path}: cannot be read ({exc.strerror or exc})") from None


def read_stream(
    path: str | os.PathLike[str],
    *,
    max_bytes: int = MAX_INPUT_BYTES,
    timeout_s: float | None = None,
) -> bytes:
    """Read a pipe, FIFO, character device or standard input (``"-"``) to its end, bounded.

    The stream is opened without blocking (a FIFO with no writer would
    otherwise block the open itself) and read in chunks, waiting at most
    ``timeout_s`` (default :data:`STREAM_TIMEOUT_S`) for each.

    Raises
    ------
    InputFileError
        If the stream is a terminal, is empty or stays silent for ``timeout_s``.
    InputLimitError
        If it sends more than ``max_bytes``.
    """
    timeout = STREAM_TIMEOUT_S if timeout_s is None else float(timeout_s)
    name = input_name(path)
    if os.fspath(path) == STDIN:
        try:
            fd = sys.stdin.fileno()
        except (OSError, ValueError, AttributeError):
            raise InputFileError(f"{name}: there is no standard input") from None
        owned = False
    else:
        stat_input(Path(path))
        try:
            fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
        except OSError as exc:
            raise InputFileError(f"{name}: cannot be read ({exc.strerror or exc})") from None
        owned = True
    try:
        if os.isatty(fd):
            raise InputFileError(f"{name}: is a terminal; give a file, or pipe the data in")
        # A named FIFO opened before its writer reads as empty: wait for the writer.  An end of
        # standard input or of an inherited pipe (/dev/fd/N) is the real end.
        named = owned and not os.fspath(path).startswith(("/dev/fd/", "/proc/self/fd/", "/dev/stdin"))
        return _read_fd(fd, name, max_bytes, timeout, named and _is_fifo(fd))
    finally:
        if owned:
            os.close(fd)


def _read_fd(fd: int, name: str, max_bytes: int, timeout: float, fifo: bool) -> bytes:
    buf = bytearray()
    deadline = time.monotonic() + timeout
    while True:
        try:
            ready, _, _ = select.select([fd], [], [], max(0.0, deadline - time.monotonic()))
        except (OSError, ValueError):  # not selectable (Windows files): plain reads
            ready = [fd]
        if not ready:
            raise InputFileError(f"{name}: no data arrived for {timeout:g} s (a pipe or FIFO nobody writes to?)")
        try:
            chunk = os.read(fd, min(_CHUNK, max_bytes + 1 - len(buf)))
        except BlockingIOError:
            time.sleep(0.01)
            continue
        except OSError as exc:
            raise InputFileError(f"{name}: cannot be read ({exc.strerror or exc})") from None
        if not chunk:
            # A FIFO whose writer has not opened it yet also reads as its end: wait for one.
            if not buf and fifo and time.monotonic() < deadline:
                time.sleep(0.02)
                continue
            if not buf and fifo:
                raise InputFileError(f"{name}: no data arrived for {timeout:g} s (a FIFO nobody writes to?)")
            break
        buf += chunk
        deadline = time.monotonic() + timeout
        if len(buf) > max_bytes:
            raise InputLimitError(name, f"sends more than {max_bytes} bytes", "max_bytes", max_bytes)
    if not buf:
        raise InputFileError(f"{name}: is empty")
    return bytes(buf)


def _is_fifo(fd: int) -> bool:
    try:
        return stat.S_ISFIFO(os.fstat(fd).st_mode)
    except OSError:
        return False

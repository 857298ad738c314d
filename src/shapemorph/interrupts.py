"""How a command-line run is stopped: SIGTERM unwinds like Ctrl-C, a file size limit fails a write, a closed pipe.

While :func:`signals_as_interrupts` is active, SIGTERM raises
:class:`Terminated` (a ``KeyboardInterrupt``), so the same clean-up runs as
for Ctrl-C: every output being written removes its temporary file and the
earlier output stays as it was.  SIGXFSZ (``ulimit -f``) is ignored, so
that a write past the limit fails with EFBIG and is reported in one line,
instead of the process being killed with its temporary file left behind.
When the reader of standard output goes away (``shapemorph ... | head``),
the run ends quietly with :data:`EXIT_BROKEN_PIPE`, as a command that
SIGPIPE stopped (:func:`stdout_closed`, :func:`leave_stdout`).
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import select
import signal
import sys
from collections.abc import Iterator

__all__ = ["EXIT_BROKEN_PIPE", "EXIT_TERMINATED", "Terminated", "forget_caught_interrupt", "interruption_in_c_call",
           "leave_stdout", "signals_as_interrupts", "stdout_closed"]

#: Exit status of a run stopped by SIGTERM (the shells' 128 + signal number).
EXIT_TERMINATED = 128 + signal.SIGTERM
#: Exit status of a run whose standard output was closed by its reader (128 + SIGPIPE, as the shells report it).
EXIT_BROKEN_PIPE = 128 + getattr(signal, "SIGPIPE", 13)


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised like Ctrl-C."""


def _terminate(signum, frame) -> None:  # noqa: ANN001 - signal handler
    raise Terminated


@contextlib.contextmanager
def signals_as_interrupts() -> Iterator[None]:
    """SIGTERM raises :class:`Terminated` and SIGXFSZ is ignored, for the duration of the block.

    Outside the main thread (where handlers cannot be set) nothing changes.
    """
    try:
        previous = signal.signal(signal.SIGTERM, _terminate)
    except ValueError:  # not the main thread: leave signals alone
        yield
        return
    xfsz = getattr(signal, "SIGXFSZ", None)
    previous_xfsz = signal.signal(xfsz, signal.SIG_IGN) if xfsz is not None else None
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)
        if xfsz is not None:
            signal.signal(xfsz, previous_xfsz)


def forget_caught_interrupt() -> None:
    """Clear CPython's note of a Ctrl-C that left a string ``exec``, once it has been caught.

    A ``KeyboardInterrupt`` raised inside ``exec`` of a string (the
    ``dataclasses`` and ``namedtuple`` factories build methods that way, so a
    Ctrl-C during a lazy import lands there) sets the interpreter's
    "unhandled interrupt" flag even when a caller catches it; under
    ``python -m`` the process then ends by SIGINT (exit -2) instead of with
    the code it returned.  Every string ``exec`` clears the flag as it
    starts, so an empty one does; where no such flag exists it does nothing.
    """
    exec("pass", {})  # noqa: S102 - a constant string, run for its side effect on the flag


def interruption_in_c_call(exc: BaseException) -> str | None:
    """``"interrupted"`` or ``"terminated"`` if ``exc`` is a Ctrl-C or SIGTERM that ctypes wrapped, else None.

    ctypes turns an exception raised while it converts the arguments of a C
    call (where a signal handler may run) into ``ArgumentError("argument N:
    KeyboardInterrupt: ...")``; the signal is still what stopped the run.
    """
    if isinstance(exc, ctypes.ArgumentError):
        text = str(exc)
        if f"{Terminated.__name__}:" in text:
            return "terminated"
        if "KeyboardInterrupt:" in text:
            return "interrupted"
    return None


def stdout_closed() -> bool:
    """Whether standard output is a pipe whose reader has gone (so that a ``BrokenPipeError`` came from it).

    Where this cannot be told (no ``poll``), a broken pipe is taken to be standard output's.
    """
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):
        return False
    if not hasattr(select, "poll"):
        return True
    poller = select.poll()
    poller.register(fd, select.POLLOUT)
    return any(events & select.POLLERR for _, events in poller.poll(0))


def leave_stdout() -> int:
    """Point standard output at the null device, so that nothing more fails on it; returns :data:`EXIT_BROKEN_PIPE`.

    Python flushes standard output when it exits: into a closed pipe, that
    would print a second error.
    """
    with contextlib.suppress(AttributeError, OSError, ValueError):
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    return EXIT_BROKEN_PIPE

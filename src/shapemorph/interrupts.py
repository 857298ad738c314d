"""How a command-line run is stopped: SIGTERM unwinds like Ctrl-C, a file size limit fails a write.

While :func:`signals_as_interrupts` is active, SIGTERM raises
:class:`Terminated` (a ``KeyboardInterrupt``), so the same clean-up runs as
for Ctrl-C: every output being written removes its temporary file and the
earlier output stays as it was.  SIGXFSZ (``ulimit -f``) is ignored, so
that a write past the limit fails with EFBIG and is reported in one line,
instead of the process being killed with its temporary file left behind.
"""

from __future__ import annotations

import contextlib
import ctypes
import signal
from collections.abc import Iterator

__all__ = ["EXIT_TERMINATED", "Terminated", "interruption_in_c_call", "signals_as_interrupts"]

#: Exit status of a run stopped by SIGTERM (the shells' 128 + signal number).
EXIT_TERMINATED = 128 + signal.SIGTERM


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

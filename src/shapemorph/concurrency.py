"""Work on the source and on the target at once, on a second core when there is one.

The two shapes of a pair are prepared independently (feature detection,
normalisation), and most of that time is spent in compiled code that
releases the GIL.  :func:`both` runs one of the two in a single background
thread while the calling thread runs the other.  If the worker has not
started its half by the time the caller's half is done (the other core is
busy), the caller cancels it and runs it itself, so a busy machine costs no
more than running them one after the other.

``SHAPEMORPH_THREADS=1`` keeps everything on the calling thread.  The worker
is created on first use and not inherited by a forked child (which makes its
own when it needs one).
"""

from __future__ import annotations

import os
import threading
from concurrent.futures import ThreadPoolExecutor
from typing import Callable, TypeVar

__all__ = ["both", "enabled"]

T = TypeVar("T")
A = TypeVar("A")

_lock = threading.Lock()
_pool: ThreadPoolExecutor | None = None


def enabled() -> bool:
    """Whether :func:`both` may use the background thread (not with ``SHAPEMORPH_THREADS=1``)."""
    return os.environ.get("SHAPEMORPH_THREADS", "").strip() != "1" and (os.cpu_count() or 1) > 1


def _worker() -> ThreadPoolExecutor:
    global _pool
    with _lock:
        if _pool is None:
            _pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="shapemorph")
        return _pool


def _forget_worker() -> None:
    # A forked child has the executor object but not its thread: start afresh.
    global _pool, _lock
    _pool = None
    _lock = threading.Lock()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_forget_worker)


def both(fn: Callable[[A], T], first: A, second: A, parallel: bool = True) -> tuple[T, T]:
    """``(fn(first), fn(second))``, the second in the background thread if ``parallel``.

    The results, and the exception raised if any, are those of calling
    ``fn(first)`` then ``fn(second)``: an error of ``first`` is raised
    before ``second``'s is looked at.
    """
    if not (parallel and enabled()):
        return fn(first), fn(second)
    future = _worker().submit(fn, second)
    try:
        a = fn(first)
    except BaseException:
        future.cancel()
        raise
    if future.cancel():  # not started: the other core is busy
        return a, fn(second)
    return a, future.result()

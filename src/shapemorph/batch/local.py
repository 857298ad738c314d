"""Worker processes on this machine, each running one job at a time.

Unlike a standard process pool, which breaks as a whole when one of its
processes dies, this pool knows which job each process holds: a process
that dies (killed, crashed, out of memory) costs only its own job, which
is started again on a fresh process, at most ``retries`` times.  Processes
are started on first need (a batch with nothing to do starts none).  They
are fresh interpreters (``python -c``) that import only the job function, not
the calling program, so a batch runs alike from the command line, a script
without an ``if __name__ == "__main__":`` guard, standard input or a
notebook (on Windows, where the ``spawn`` method of :mod:`multiprocessing`
is used instead, scripts need the guard).  Each worker uses one BLAS thread
(:data:`ONE_THREAD`) unless the environment says otherwise.
"""

from __future__ import annotations

import importlib
import json
import multiprocessing
import os
import signal
import subprocess
import sys
import time
from collections import deque
from collections.abc import Callable
from multiprocessing.connection import Connection, wait

__all__ = ["LocalPool"]

# One BLAS thread per worker, as Dask gives its workers: N workers on N cores do not fight over them, and
# a morph comes out the same, to the last digit, on this machine's workers and on a cluster's.
# Variables the user set are kept.
ONE_THREAD = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
_JOIN_SECONDS = 10.0  # after an interruption, how long workers get to clean up before they are killed
_BOOT = ("import sys, json; sys.path[:0] = json.loads(sys.argv[1]); "
         "from shapemorph.batch.local import serve_fds; serve_fds(int(sys.argv[2]), int(sys.argv[3]), sys.argv[4])")


def _interrupt(signum, frame):
    raise KeyboardInterrupt


def _serve(conn, fn: Callable) -> None:
    """A worker's loop: run ``fn`` on each payload received, send back ``("value", result)`` or ``("error", text)``."""
    signal.signal(signal.SIGTERM, _interrupt)  # terminate() lets the job clean up as Ctrl-C does
    try:
        while True:
            try:
                payload = conn.recv()
            except EOFError:
                return
            try:
                answer = ("value", fn(payload))
            except Exception as exc:
                answer = ("error", f"{type(exc).__name__}: {' '.join(str(exc).split())}")
            conn.send(answer)
    except (KeyboardInterrupt, BrokenPipeError, EOFError):
        return


def serve_fds(read_fd: int, write_fd: int, name: str) -> None:
    """Entry point of a worker interpreter: serve ``module:function`` ``name`` over two pipe ends."""
    module, _, function = name.partition(":")
    fn = getattr(importlib.import_module(module), function)
    _serve(_Duplex(Connection(read_fd, writable=False), Connection(write_fd, readable=False)), fn)


class _Duplex:
    """Two one-way connections used as one."""

    def __init__(self, incoming: Connection, outgoing: Connection) -> None:
        self.incoming, self.outgoing = incoming, outgoing

    def recv(self):
        return self.incoming.recv()

    def send(self, obj) -> None:
        self.outgoing.send(obj)


class _Worker:
    """One worker process and the parent's ends of its pipes."""

    def __init__(self, fn: Callable) -> None:
        name = f"{fn.__module__}:{fn.__qualname__}"
        self.job = None  # (token, payload, attempts) while busy
        if os.name == "nt":
            ctx = multiprocessing.get_context("spawn")
            self.conn, child = ctx.Pipe()
            self._process = ctx.Process(target=_serve, args=(child, fn), daemon=True)
            self._process.start()
            child.close()
            self._out = self.conn
            return
        child_in, to_child = os.pipe()  # (read end, write end)
        from_child, child_out = os.pipe()
        try:
            self._process = subprocess.Popen(
                [sys.executable, "-c", _BOOT, json.dumps(sys.path), str(child_in), str(child_out), name],
                pass_fds=(child_in, child_out), stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                env={**ONE_THREAD, **os.environ},
            )
        except BaseException:
            os.close(to_child)
            os.close(from_child)
            raise
        finally:
            os.close(child_in)
            os.close(child_out)
        self._out = Connection(to_child, readable=False)
        self.conn = Connection(from_child, writable=False)

    @property
    def pid(self) -> int:
        return self._process.pid

    def alive(self) -> bool:
        if isinstance(self._process, subprocess.Popen):
            return self._process.poll() is None
        return self._process.is_alive()

    def send(self, payload) -> None:
        self._out.send(payload)

    def interrupt(self) -> None:
        with _suppressed():
            self._process.terminate()

    def close(self) -> None:
        for c in {id(self._out): self._out, id(self.conn): self.conn}.values():
            with _suppressed():
                c.close()

    def join(self, timeout: float | None) -> int | None:
        """Wait up to ``timeout`` seconds for the process to end; its exit code (negative: the signal), or None."""
        if isinstance(self._process, subprocess.Popen):
            try:
                return self._process.wait(timeout)
            except subprocess.TimeoutExpired:
                return None
        self._process.join(timeout)
        return self._process.exitcode

    def kill(self) -> None:
        with _suppressed():
            self._process.kill()
        self.join(None)


class _suppressed:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return exc[0] is not None and issubclass(exc[0], OSError)


class LocalPool:
    """``workers`` processes running ``fn(payload)``; results come back as they finish.

    Parameters
    ----------
    fn : callable
        A module-level function (the workers import it by name).
    workers : int
        Processes at most (and so jobs in flight).
    retries : int
        Times a job is started again after its process died.
    """

    stops_all = True  # once closed, none of its jobs runs on

    def __init__(self, fn: Callable, workers: int, *, retries: int = 1) -> None:
        self._fn = fn
        self.capacity = max(1, int(workers))
        self._retries = retries
        self._idle: list[_Worker] = []
        self._busy: list[_Worker] = []
        self._waiting: deque = deque()
        self._done: deque = deque()

    @property
    def pids(self) -> list[int]:
        """Process ids of the workers."""
        return [w.pid for w in self._idle + self._busy]

    def submit(self, token, payload) -> None:
        """Start ``payload`` on a free worker (or as soon as one is free); ``token`` comes back with its result."""
        self._waiting.append((token, payload, 1))
        self._dispatch()

    def _dispatch(self) -> None:
        while self._waiting and len(self._busy) < self.capacity:
            worker = self._idle.pop() if self._idle else _Worker(self._fn)
            job = self._waiting.popleft()
            try:
                worker.send(job[1])
            except OSError:  # it died while idle: not the job's fault
                self._waiting.appendleft(job)
                self._bury(worker)
                continue
            worker.job = job
            self._busy.append(worker)

    def _bury(self, worker: _Worker) -> int | None:
        worker.close()
        code = worker.join(_JOIN_SECONDS)
        if code is None:
            worker.kill()
        return code

    def next_done(self):
        """``(token, answer, attempts)`` of the next job to finish.

        ``answer`` is ``("value", result)``, ``("error", text)`` if ``fn``
        raised, or ``("died", text)`` if the job's process died more often than
        ``retries`` allows.
        """
        while not self._done:
            if not self._busy:
                raise RuntimeError("no job in flight")
            ready = wait([w.conn for w in self._busy])
            for worker in [w for w in self._busy if w.conn in ready]:
                self._busy.remove(worker)
                token, payload, attempts = worker.job
                worker.job = None
                try:
                    answer = worker.conn.recv()
                except (EOFError, OSError):  # the process died with the job
                    code = self._bury(worker)
                    if attempts <= self._retries:
                        self._waiting.appendleft((token, payload, attempts + 1))
                    else:
                        how = f"signal {-code}" if code is not None and code < 0 else f"exit code {code}"
                        self._done.append((token, ("died", f"its worker process died {attempts} times "
                                                           f"(killed or crashed; last: {how})"), attempts))
                    continue
                self._idle.append(worker)
                self._done.append((token, answer, attempts))
            self._dispatch()
        return self._done.popleft()

    def close(self, *, cancel: bool = False) -> None:
        """Stop the workers; with ``cancel``, interrupt the jobs they run (they clean up as on Ctrl-C)."""
        workers = self._idle + self._busy
        for w in workers:
            if cancel and w.job is not None:
                w.interrupt()
            w.close()
        deadline = time.monotonic() + _JOIN_SECONDS
        for w in workers:
            if w.join(max(0.0, deadline - time.monotonic())) is None:
                w.kill()
        self._idle, self._busy = [], []
        self._waiting.clear()
        self._done.clear()

"""Jobs on a Dask distributed cluster, through an existing ``distributed.Client``.

Dask does the scheduling: each job is one task.  When a worker dies, the
scheduler starts its tasks again elsewhere and gives up on a task only after
it was running on ``distributed.scheduler.allowed-failures`` (default 3)
workers that died; such a job is reported as failed and the others go on.
Every worker needs the same shapemorph version (with the extras its
formats need) and must see the inputs and the output folder at the same
paths as the client.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable

from shapemorph.errors import MissingDependencyError, ShapemorphError

__all__ = ["DaskPool", "connect"]

_RECOUNT_SECONDS = 5.0


def _distributed():
    try:
        import distributed
    except ImportError:
        raise MissingDependencyError("distributed", "dask", "running a batch on a Dask cluster") from None
    return distributed


def connect(address: str):
    """A ``distributed.Client`` of the scheduler at ``address``.

    ``address`` is a scheduler address (``tcp://10.0.0.5:8786``) or the path
    of a scheduler file (``dask scheduler --scheduler-file FILE``).

    Raises
    ------
    MissingDependencyError
        Without the ``dask`` extra.
    ShapemorphError
        If the scheduler cannot be reached.
    """
    distributed = _distributed()
    where = {"scheduler_file": address} if os.path.isfile(address) else {"address": address}
    try:
        return distributed.Client(**where, timeout="10s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise ShapemorphError(f"cannot reach the Dask scheduler at {address}: {' '.join(str(exc).split())}") from None


class DaskPool:
    """Jobs as tasks of ``client``; at most about two per worker thread in flight.

    Raises
    ------
    ShapemorphError
        If a worker cannot import shapemorph or runs another version than this process.
    """

    stops_all = False  # tasks already running on the cluster go on after the client leaves

    def __init__(self, fn: Callable, client, *, version: Callable[[], str]) -> None:
        distributed = _distributed()
        self._fn = fn
        self._client = client
        self._ac = distributed.as_completed()
        self._tokens: dict = {}
        self._killed = distributed.KilledWorker
        self._threads, self._counted_at = 0, -float("inf")
        try:
            versions = client.run(version)
        except Exception as exc:
            raise ShapemorphError(f"a Dask worker cannot run shapemorph ({type(exc).__name__}: "
                                  f"{' '.join(str(exc).split())}); install the same shapemorph on every worker") from None
        mine = version()
        other = {v for v in versions.values() if v != mine}
        if other:
            raise ShapemorphError(f"Dask workers run shapemorph {', '.join(sorted(other))}, this process {mine}; "
                                  "install the same version everywhere")

    @property
    def capacity(self) -> int:
        now = time.monotonic()
        if now - self._counted_at > _RECOUNT_SECONDS:  # the cluster may grow or shrink while the batch runs
            self._threads = sum(self._client.nthreads().values())
            self._counted_at = now
        return max(2, 2 * self._threads)

    def submit(self, token, payload) -> None:
        future = self._client.submit(self._fn, payload, pure=False)
        self._tokens[future.key] = (token, future)
        self._ac.add(future)

    def next_done(self):
        """``(token, answer, attempts)`` as :meth:`LocalPool.next_done <shapemorph.batch.local.LocalPool.next_done>`."""
        future = next(self._ac)
        token, _ = self._tokens.pop(future.key)
        try:
            answer = ("value", future.result())
        except self._killed as exc:
            answer = ("died", f"each Dask worker that ran it died ({' '.join(str(exc).split())})")
        except Exception as exc:
            answer = ("error", f"{type(exc).__name__}: {' '.join(str(exc).split())}")
        finally:
            future.release()
        return token, answer, 1

    def close(self, *, cancel: bool = False) -> None:
        """Forget the tasks in flight; with ``cancel``, ask the scheduler to drop them.

        A task already running on a worker runs to its end (its output is still
        written whole, or not at all).
        """
        futures = [f for _, f in self._tokens.values()]
        if cancel and futures:
            try:
                self._client.cancel(futures)
            except Exception:
                pass
        self._tokens.clear()

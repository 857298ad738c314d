"""Running a batch: jobs in, results out, a bounded number in flight.

Jobs are taken from their iterable only when a worker is about to be free,
and each result is recorded (report row, record of a done job) as it comes
back, so the memory a batch takes does not grow with its length; only the
outputs already claimed by a job are remembered (a few dozen bytes each), so
that two jobs never write the same file.
"""

from __future__ import annotations

import hashlib
import os
import time
from collections import deque
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, replace
from typing import Any

from shapemorph.batch.jobs import REPORT_NAME, Job, JobError, JobResult, RowError, as_job
from shapemorph.batch.ledger import input_stats, is_up_to_date
from shapemorph.batch.manifest import count_jobs, read_manifest
from shapemorph.batch.report import ReportWriter
from shapemorph.batch.tasks import Task, execute, package_version, plan, sweep
from shapemorph.errors import InputFileError
from shapemorph.io import check_output_path

__all__ = ["Tally", "format_progress", "iter_run", "run"]


@dataclass(frozen=True)
class Tally:
    """Counts of a batch so far, given to the ``progress`` callback after each job.

    Attributes
    ----------
    total : int or None
        Jobs in the batch, when known.
    done, failed, skipped : int
        Jobs finished so far, by outcome.
    running : int
        Jobs in flight.
    elapsed_s : float
        Seconds since the batch started.
    rate : float
        Jobs finished (done or failed, not skipped) per second since the first one started.
    """

    total: int | None
    done: int
    failed: int
    skipped: int
    running: int
    elapsed_s: float
    rate: float

    @property
    def finished(self) -> int:
        return self.done + self.failed + self.skipped

    @property
    def eta_s(self) -> float | None:
        """Seconds left at the current rate (None when not known yet)."""
        if self.total is None or self.rate <= 0:
            return None
        return max(self.total - self.finished, 0) / self.rate


def _duration(seconds: float) -> str:
    seconds = int(round(seconds))
    if seconds >= 3600:
        return f"{seconds // 3600}h{seconds % 3600 // 60:02d}m"
    if seconds >= 60:
        return f"{seconds // 60}m{seconds % 60:02d}s"
    return f"{seconds}s"


def format_progress(tally: Tally, width: int = 24) -> str:
    """One line for a progress bar: ``[####....] 120/1000 done 110 failed 3 skipped 7 8.3/s 1m46s left``."""
    total = tally.total
    if total:
        filled = int(width * min(tally.finished, total) / total)
        bar = f"[{'#' * filled}{'.' * (width - filled)}] {tally.finished}/{total}"
    else:
        bar = f"{tally.finished} jobs"
    eta = tally.eta_s
    left = f"  {_duration(eta)} left" if eta is not None and tally.finished < (total or 0) else ""
    rate = f"  {tally.rate:.1f} jobs/s" if tally.rate > 0 else ""
    return (f"{bar}  done {tally.done}  failed {tally.failed}  skipped {tally.skipped}"
            f"{rate}{left}  ({_duration(tally.elapsed_s)})")


class _InProcess:
    """Jobs run one after another in the calling process (``workers=0``)."""

    capacity = 1
    stops_all = True

    def __init__(self) -> None:
        self._done: deque = deque()

    def submit(self, token, task) -> None:
        self._done.append((token, ("value", execute(task)), 1))

    def next_done(self):
        return self._done.popleft()

    def close(self, *, cancel: bool = False) -> None:
        self._done.clear()


def _default_workers() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def _engine(workers: int | None, client):
    if client is not None:
        from shapemorph.batch.cluster import DaskPool

        return DaskPool(execute, client, version=package_version)
    n = _default_workers() if workers is None else int(workers)
    if n == 0:
        return _InProcess()
    from shapemorph.batch.local import LocalPool

    return LocalPool(execute, n)


def _claim_key(path: str) -> int:
    return int.from_bytes(hashlib.blake2b(os.path.normcase(os.path.normpath(path)).encode(), digest_size=8).digest(),
                          "little")


def iter_run(
    jobs: Iterable[Job | RowError | Mapping] | str | os.PathLike[str],
    outdir: str | os.PathLike[str],
    *,
    workers: int | None = None,
    client=None,
    force: bool = False,
    progress: Callable[[Tally], None] | None = None,
    total: int | None = None,
    report: str | os.PathLike[str] | None = None,
) -> Iterator[JobResult]:
    """Run a batch of morphs; yield each job's :class:`JobResult` as it finishes.

    Each job does what ``shapemorph morph SOURCE TARGET -o OUTDIR/OUTPUT
    --option value ...`` does, through the public API (read, morph, save;
    see :mod:`shapemorph.batch.tasks`).  A job whose output is complete
    and up to date (see :mod:`shapemorph.batch.ledger`) is skipped unless
    ``force``; a job that fails is reported with its reason and the others
    go on.  Results also go to the report (:mod:`shapemorph.batch.report`).  Stopping the
    iteration early (or Ctrl-C) stops the batch: jobs in flight are
    interrupted, and only complete outputs remain.

    Parameters
    ----------
    jobs : iterable of Job, RowError or dict, or a manifest path
        Dicts as manifest rows (``source``, ``target`` or ``inputs``,
        ``output``, options), relative inputs taken from the current folder.
        A path is read with :func:`~shapemorph.batch.manifest.read_manifest`.
    outdir : str or path-like
        Output folder (created if missing).
    workers : int, optional
        Worker processes on this machine (default: one per core); 0 runs the
        jobs in this process, one after another.
    client : distributed.Client, optional
        Run the jobs on this Dask cluster instead (not with ``workers``).
    force : bool, optional
        Run every job, up to date or not.
    progress : callable, optional
        Called with a :class:`Tally` after each job.
    total : int, optional
        The number of jobs, for the tally (default: counted from a manifest
        path, or ``len(jobs)``).
    report : str or path-like, optional
        Where the report goes (``.csv``, or ``.jsonl`` for JSON Lines;
        default ``OUTDIR/batch-report.csv``).

    Raises
    ------
    ValueError
        On both ``workers`` and ``client``, or ``workers < 0``.
    InputFileError
        If ``outdir`` cannot be created, or a manifest or the report's folder cannot be read or written.
    MissingDependencyError
        With a ``client`` but without the ``dask`` extra.
    """
    if workers is not None and client is not None:
        raise ValueError("give either workers (this machine) or client (a Dask cluster), not both")
    if workers is not None and int(workers) < 0:
        raise ValueError(f"workers must be 0 (this process) or more, got {workers}")
    outdir = os.path.abspath(os.fspath(outdir))
    try:
        os.makedirs(outdir, exist_ok=True)
    except OSError as exc:
        raise InputFileError(f"{outdir}: cannot be created ({exc.strerror or exc})") from None
    if isinstance(jobs, (str, os.PathLike)):
        path, jobs = jobs, read_manifest(jobs)
        total = count_jobs(path) if total is None else total
    elif total is None and hasattr(jobs, "__len__"):
        total = len(jobs)
    report = os.path.join(outdir, REPORT_NAME) if report is None else os.path.abspath(os.fspath(report))
    check_output_path(report)
    return _run(iter(jobs), outdir, workers, client, force, progress, total, report)


def _run(jobs, outdir, workers, client, force, progress, total, report_path: str) -> Iterator[JobResult]:
    version = package_version()
    engine = _engine(workers, client)
    try:
        report = ReportWriter(report_path)
    except BaseException:
        engine.close()
        raise
    pending: dict[int, Task] = {}
    claimed: dict[int, tuple[int, int]] = {}
    counts = {"done": 0, "failed": 0, "skipped": 0}
    start = time.monotonic()
    first_submit: list[float] = []

    def finish(result: JobResult) -> JobResult:
        counts[result.status] += 1
        report.write(result)
        if progress is not None:
            now = time.monotonic()
            ran = counts["done"] + counts["failed"]
            rate = ran / (now - first_submit[0]) if first_submit and now > first_submit[0] else 0.0
            progress(Tally(total, counts["done"], counts["failed"], counts["skipped"], len(pending),
                           now - start, rate))
        return result

    def prepare(item, position: int) -> JobResult | None:
        if isinstance(item, Mapping):
            item = as_job(item, line=position)
        if isinstance(item, RowError):
            return JobResult(item.line, item.output, "failed", error=item.message)
        if not isinstance(item, Job):
            raise TypeError(f"a batch job must be a Job or a dict, got {type(item).__name__}")
        if item.line == 0:
            item = replace(item, line=position)
        try:
            task = plan(item, outdir, version)
        except JobError as exc:
            return JobResult(item.line, item.output, "failed", error=str(exc))
        for path in task.outputs:
            earlier = claimed.setdefault(_claim_key(path), (position, item.line))
            if earlier[0] != position:
                return JobResult(item.line, item.output, "failed",
                                 error=f"{os.path.relpath(path, outdir)} is also written by the job of line {earlier[1]}")
        stats = input_stats(task)
        if not force and is_up_to_date(task, stats):
            return JobResult(item.line, item.output, "skipped")
        task = replace(task, input_stats=tuple(stats))
        token = position
        pending[token] = task
        if not first_submit:
            first_submit.append(time.monotonic())
        engine.submit(token, task)
        return None

    def collect() -> JobResult:
        token, (kind, value), attempts = engine.next_done()
        task = pending.pop(token)
        if kind == "value" and value.get("ok"):
            return JobResult(task.line, task.output, "done", value["seconds"],
                             warnings=(*task.notes, *value["warnings"]), attempts=attempts)
        if kind == "value":
            return JobResult(task.line, task.output, "failed", value["seconds"], error=value["error"],
                             warnings=task.notes, attempts=attempts)
        if kind == "died":
            sweep(task)
        return JobResult(task.line, task.output, "failed", error=value, attempts=attempts)

    finished = False
    try:
        position = 0
        for item in jobs:
            position += 1
            while len(pending) >= engine.capacity:
                yield finish(collect())
            result = prepare(item, position)
            if result is not None:
                yield finish(result)
        while pending:
            yield finish(collect())
        finished = True
    finally:
        engine.close(cancel=not finished)
        if engine.stops_all:
            for task in pending.values():
                sweep(task)
        report.close()


def run(
    jobs: Iterable[Job | RowError | Mapping] | str | os.PathLike[str], outdir: str | os.PathLike[str], **options: Any
) -> list[JobResult]:
    """Run a batch of morphs and return every job's :class:`JobResult` (in the order they finished).

    The same as ``list(iter_run(jobs, outdir, **options))``, with the
    options of :func:`iter_run`.  For very long batches prefer
    :func:`iter_run`, which holds no list of results.
    """
    return list(iter_run(jobs, outdir, **options))

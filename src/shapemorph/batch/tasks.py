"""Planned jobs, and running one in a worker through the public API.

:func:`plan` turns a :class:`~shapemorph.batch.jobs.Job` into a
:class:`Task`: the keyword arguments of each API call (checked before any
work), the absolute paths it writes and a key that changes whenever anything
that shapes the output changes.  :func:`execute` runs a task wherever it is
sent (a local worker process, a Dask worker): :func:`shapemorph.read` for
each input, :func:`shapemorph.morph` (or ``shapemorph.sequence`` for a chain
of keyframes) and :meth:`Morph.save <shapemorph.morph.Morph.save>`, which
writes each file whole or not at all.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import shapemorph
from shapemorph.batch.jobs import REPORT_NAME, STATE_DIR, Job
from shapemorph.batch.ledger import record_done, record_start
from shapemorph.batch.options import JobError, Settings, settings
from shapemorph.errors import ShapemorphError
from shapemorph.io.atomic import leftovers as atomic_leftovers

__all__ = ["Task", "execute", "leftovers", "package_version", "plan", "reason", "sweep"]


@dataclass(frozen=True)
class Task:
    """A planned job: what a worker needs to run it, and the runner to keep track of it."""

    line: int
    output: str
    inputs: tuple[str, ...]
    settings: Settings
    outputs: tuple[str, ...]
    key: str
    marker: str
    input_stats: tuple = ()  # of each input as it was when the job was sent (shapemorph.batch.ledger)
    notes: tuple[str, ...] = ()  # the job's warnings from reading its row (Job.notes)


def package_version() -> str:
    """The installed shapemorph version (``"unknown"`` when running from a source tree)."""
    try:
        from importlib.metadata import version

        return version("shapemorph")
    except Exception:
        return "unknown"


def _inside(outdir: str, relative: str) -> str:
    """The absolute path of ``relative`` in ``outdir``, refusing anything outside it or in its records."""
    if os.path.isabs(relative) or relative.startswith(("/", "\\")):
        raise JobError(f"output {relative}: must be a path relative to the output folder")
    folder = relative.endswith(("/", "\\"))
    norm = os.path.normpath(relative)
    first = norm.split(os.sep)[0]
    if norm in (".", "") or first == ".." or first == STATE_DIR or norm == REPORT_NAME:
        raise JobError(f"output {relative}: must name a file or folder inside the output folder")
    return os.path.join(outdir, norm) + (os.sep if folder else "")


def plan(job: Job, outdir: str, version: str | None = None) -> Task:
    """The :class:`Task` of ``job`` writing into the absolute folder ``outdir``.

    Raises
    ------
    JobError
        On an option that is not one (the message names the column), a value
        of the wrong kind, or an output outside ``outdir``.
    """
    output = _inside(outdir, job.output)
    chosen = settings(job.options, keys=len(job.inputs))
    # What shapes the output: not the output folder's own place (it may be moved).
    identity = {"inputs": list(job.inputs), "output": job.output, "settings": chosen.identity(),
                "version": version if version is not None else package_version()}
    key = hashlib.sha256(json.dumps(identity, sort_keys=True).encode()).hexdigest()
    name = hashlib.sha256(os.path.normpath(job.output).encode()).hexdigest()[:32]
    marker = os.path.join(outdir, STATE_DIR, "running", name)
    return Task(job.line, job.output, tuple(job.inputs), chosen, (output,), key, marker, notes=tuple(job.notes))


def leftovers(path: str) -> list[Path]:
    """The temporary files and folders an interrupted writer of ``path`` may have left beside it
    (:func:`shapemorph.io.atomic.leftovers`, where the writers' temporary names are made)."""
    return atomic_leftovers(path)


def sweep(task: Task) -> None:
    """Remove what an earlier attempt of ``task`` left: half-written temporary files and its start marker."""
    for path in task.outputs:
        for p in leftovers(path):
            if p.is_dir():
                shutil.rmtree(p, ignore_errors=True)
            else:
                p.unlink(missing_ok=True)
    Path(task.marker).unlink(missing_ok=True)


def reason(exc: BaseException) -> str:
    """A failure in one line, as ``shapemorph morph`` would report it."""
    text = " ".join(str(exc).split())
    if isinstance(exc, OSError) and not isinstance(exc, ShapemorphError):
        where = f"{exc.filename}: " if getattr(exc, "filename", None) else ""
        return f"{where}{exc.strerror or text or type(exc).__name__}"
    if isinstance(exc, (ShapemorphError, ValueError, TypeError, MemoryError, RecursionError)):
        return text or type(exc).__name__
    return f"internal error: {type(exc).__name__}: {text}"


def _read(spec: str, chosen: Settings) -> shapemorph.Shape:
    shape = shapemorph.read(spec, **chosen.read)
    if chosen.open and shape.n_contours == 1 and shape.closed[0]:
        shape = shapemorph.as_shape(shape.contours[0], closed=False, name=shape.name)
    return shape


def _morph(task: Task) -> None:
    chosen = task.settings
    shapes = [_read(spec, chosen) for spec in task.inputs]
    if len(shapes) == 2:
        result = shapemorph.morph(shapes[0], shapes[1], **chosen.morph)
    else:
        result = shapemorph.sequence(shapes, **chosen.morph)
    result.save(task.outputs[0], **chosen.save)


def execute(task: Task) -> dict:
    """Run ``task`` in this process; a plain dict (picklable everywhere) says how it went.

    The job is recorded as started, and as done once its output is in
    place (:mod:`shapemorph.batch.ledger`).  A start marker (holding this process's id) is kept in the output folder's
    records while the job runs: finding it at the start means an earlier
    attempt died (its worker was killed), and what that attempt left
    half-written is removed first.
    """
    start = time.perf_counter()
    marker = Path(task.marker)
    try:
        if marker.exists():
            sweep(task)
        marker.parent.mkdir(parents=True, exist_ok=True)
        marker.write_text(f"{os.getpid()} {task.output}\n", encoding="utf-8")
        for path in task.outputs:
            Path(path.rstrip("/\\")).parent.mkdir(parents=True, exist_ok=True)
        record_start(task, list(task.input_stats))
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            _morph(task)
        if not record_done(task, list(task.input_stats)):
            raise ShapemorphError(f"{task.outputs[0]}: the job ended but its output is not there")
        said = list(dict.fromkeys(" ".join(str(w.message).split()) for w in caught))
        return {"ok": True, "seconds": time.perf_counter() - start, "warnings": said}
    except Exception as exc:
        return {"ok": False, "seconds": time.perf_counter() - start, "error": reason(exc)}
    finally:
        marker.unlink(missing_ok=True)

"""Records of jobs, so that a rerun does only what is missing or out of date.

Each job gets a small JSON record in the output folder,
``.shapemorph-batch/done/HH/HASH.json``, named by a hash of its output path
(one record per output, so the folder holds one file per job and no file
grows).  The record holds the job's key (a hash of its inputs, output,
options and the shapemorph version) and the size and modification time of
each input as it was when the job was sent.  The worker writes it when the
job starts (:func:`record_start`) and again, with the size and time of each
file the job wrote, as soon as they are in place (:func:`record_done`).

A job is up to date when its record exists, its key is the same and every
input still has the recorded size and time, and either the record lists
its outputs as they still are, or -- a job interrupted between putting its
output in place and recording it -- the record is a start record and every
output file was put in place after it was written.  The writers rename a
finished temporary file into place, so an output that is there is whole;
one from an earlier run is older than the start record.  (A folder of PNG
frames, updated file by file, needs the full record.)
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from shapemorph.batch.tasks import Task

__all__ = ["input_stats", "is_up_to_date", "output_stats", "record_done", "record_start"]


def _record_path(task: Task) -> Path:
    name = Path(task.marker).name
    return Path(task.marker).parents[1] / "done" / name[:2] / f"{name}.json"


def _stat(path: str) -> list | None:
    try:
        st = os.stat(path.rstrip("/\\") or path)
    except OSError:
        return None
    return [st.st_size if not os.path.isdir(path) else 0, st.st_mtime_ns]


def _input_file(spec: str) -> str:
    """The file behind an input spec: the spec itself, the font file of ``FONT.ttf:A``, the SVG of
    ``FILE.svg#ID``, or a bundled example's."""
    from shapemorph.examples import example_path, names_example

    if names_example(spec):
        return example_path(spec)
    if not os.path.exists(spec):
        for mark in ("#", ":"):
            head, sep, _ = spec.rpartition(mark)
            if sep and head and os.path.isfile(head):
                return head
    return spec


def input_stats(task: Task) -> list:
    """``[size, mtime_ns]`` of each input file (None for one that is missing or not a file, e.g. a system font)."""
    return [_stat(_input_file(spec)) for spec in task.inputs]


def output_stats(task: Task) -> list:
    """``[size, mtime_ns]`` of each file the task writes (None for one that is missing)."""
    return [_stat(path) for path in task.outputs]


def is_up_to_date(task: Task, inputs: list) -> bool:
    """Whether ``task``'s outputs are complete and were made from these very inputs with these options."""
    path = _record_path(task)
    try:
        record = json.loads(path.read_text(encoding="utf-8"))
        written = path.stat().st_mtime_ns
    except (OSError, ValueError):
        return False
    if not isinstance(record, dict) or record.get("key") != task.key or record.get("inputs") != inputs:
        return False
    outputs = output_stats(task)
    if None in outputs or not all(i is None or i[1] <= o[1] for i in inputs for o in outputs):
        return False
    if record.get("outputs") is None:  # a start record: were the outputs put in place after it?
        return not any(p.endswith(("/", "\\")) for p in task.outputs) and all(o[1] >= written for o in outputs)
    return record["outputs"] == outputs


def _write(task: Task, doc: dict) -> None:
    path = _record_path(task)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=".record.", suffix=".part", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            json.dump(doc, f)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def record_start(task: Task, inputs: list) -> None:
    """Record that ``task`` starts from ``inputs`` (replacing the record of an earlier run)."""
    _write(task, {"key": task.key, "output": task.output, "inputs": inputs, "outputs": None})


def record_done(task: Task, inputs: list) -> bool:
    """Record ``task`` as done from ``inputs`` (as they were when it was sent); False if an output is missing."""
    outputs = output_stats(task)
    if None in outputs:
        return False
    _write(task, {"key": task.key, "output": task.output, "inputs": inputs, "outputs": outputs})
    return True

"""Records of finished jobs, so that a rerun does only what is missing or out of date.

Each job that succeeds gets a small JSON record in the output folder,
``.shapemorph-batch/done/HH/HASH.json``, named by a hash of its output path
(one record per output, so the folder holds one file per job and no file
grows).  The record holds the job's key (a hash of its inputs, output,
options and the shapemorph version), the size and modification time of
each input as it was when the job started, and those of each file the job
wrote as they were when it finished.  A job is up to date when its record
exists, its key is the same, every input still has the recorded size and
time, and every output too.  The record is written after the output is
complete (the writers rename a finished temporary file into place), so an
interrupted job has either no record or the record of an earlier, complete
output.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from shapemorph.batch.tasks import Task

__all__ = ["input_stats", "is_up_to_date", "output_stats", "record_done"]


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
    """The file behind an input spec: the spec itself, or the font file of ``FONT.ttf:A``."""
    if not os.path.exists(spec):
        head, sep, _ = spec.rpartition(":")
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
    try:
        record = json.loads(_record_path(task).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return False
    if not isinstance(record, dict) or record.get("key") != task.key:
        return False
    outputs = output_stats(task)
    return (record.get("inputs") == inputs and record.get("outputs") == outputs
            and None not in outputs and all(i is None or i[1] <= o[1] for i in inputs for o in outputs))


def record_done(task: Task, inputs: list) -> bool:
    """Record ``task`` as done from ``inputs`` (as they were when it started); False if an output is missing."""
    outputs = output_stats(task)
    if None in outputs:
        return False
    path = _record_path(task)
    path.parent.mkdir(parents=True, exist_ok=True)
    doc = {"key": task.key, "output": task.output, "inputs": inputs, "outputs": outputs}
    fd, tmp = tempfile.mkstemp(prefix=".record.", suffix=".part", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            json.dump(doc, f)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return True


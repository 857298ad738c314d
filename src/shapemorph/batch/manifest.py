"""Batch manifests, read one row at a time.

A manifest is CSV (a header row naming at least ``source``, ``target`` and
``output``) or JSON Lines (one object per line with ``source`` and ``target``,
or ``inputs``, a list of keyframes, and ``output``).  Every further column or
key is a ``morph`` option by its long name.  Relative input paths are taken
relative to the manifest's folder.  Rows are yielded as they are read, so a
manifest of any length is never held in memory.
"""

from __future__ import annotations

import csv
import json
import os
from collections.abc import Iterator
from pathlib import Path

from shapemorph.batch.jobs import Job, RowError, as_job
from shapemorph.errors import InputFileError
from shapemorph.io.base import open_error

__all__ = ["count_jobs", "manifest_format", "read_manifest"]

_REQUIRED = ("source", "target", "output")
_JSONL = (".jsonl", ".ndjson", ".json")


def manifest_format(path: str | os.PathLike[str]) -> str:
    """``"csv"`` or ``"jsonl"``: from the extension, else from the first character (``{`` for JSON Lines)."""
    suffix = Path(path).suffix.lower()
    if suffix == ".csv":
        return "csv"
    if suffix in _JSONL:
        return "jsonl"
    with _open(path) as f:
        for line in f:
            if line.strip():
                return "jsonl" if line.lstrip().startswith("{") else "csv"
    return "csv"


def _open(path):
    try:
        return open(path, encoding="utf-8-sig", newline="")
    except OSError as exc:
        raise open_error(path, exc) from None


def read_manifest(path: str | os.PathLike[str]) -> Iterator[Job | RowError]:
    """The jobs of the manifest at ``path``, one at a time, in file order.

    A row that does not describe a job (a missing field, a line that is not
    JSON...) comes as a :class:`RowError`, and the rows after it still come.
    The file is opened and a CSV header checked at once, before the first row.

    Raises
    ------
    InputFileError
        If the file cannot be read, or a CSV header lacks ``source``,
        ``target`` or ``output``.
    """
    base = os.path.dirname(os.path.abspath(path))
    if manifest_format(path) == "jsonl":
        try:
            f = open(path, "rb")
        except OSError as exc:
            raise open_error(path, exc) from None
        return _jsonl(f, base)
    f = _open(path)
    reader = csv.DictReader(f)
    try:
        header = reader.fieldnames or []
    except (csv.Error, UnicodeDecodeError) as exc:
        f.close()
        raise InputFileError(f"{path}: not a readable CSV header ({exc})") from None
    missing = [name for name in _REQUIRED if name not in header]
    if missing:
        f.close()
        raise InputFileError(f"{path}: the header row lacks {', '.join(missing)} "
                             f"(it needs at least {','.join(_REQUIRED)})")
    return _csv(f, reader, base)


def _csv(f, reader: csv.DictReader, base: str) -> Iterator[Job | RowError]:
    with f:
        while True:
            try:
                row = next(reader)
            except StopIteration:
                return
            except (csv.Error, UnicodeDecodeError) as exc:
                yield RowError(reader.line_num, f"unreadable row ({exc})")
                continue
            yield as_job({k: (v.strip() if isinstance(v, str) else v) for k, v in row.items()},
                         line=reader.line_num, base=base)


def _jsonl(f, base: str) -> Iterator[Job | RowError]:
    with f:
        for number, raw in enumerate(f, start=1):
            try:
                text = raw.decode("utf-8-sig" if number == 1 else "utf-8")
            except UnicodeDecodeError as exc:
                yield RowError(number, f"not UTF-8 text ({exc.reason})")
                continue
            if not text.strip():
                continue
            try:
                row = json.loads(text)
            except json.JSONDecodeError as exc:
                yield RowError(number, f"not a JSON object ({exc.msg})")
                continue
            if not isinstance(row, dict):
                yield RowError(number, "not a JSON object")
                continue
            yield as_job(row, line=number, base=base)


def count_jobs(path: str | os.PathLike[str]) -> int:
    """How many rows :func:`read_manifest` yields for ``path`` (one pass, in constant memory)."""
    if manifest_format(path) == "jsonl":
        with open(path, "rb") as f:
            return sum(1 for line in f if line.strip())
    with _open(path) as f:
        try:
            reader = csv.reader(f)
            rows = sum(1 for row in reader if row)
        except (csv.Error, UnicodeDecodeError):
            return 0
        return max(rows - 1, 0)

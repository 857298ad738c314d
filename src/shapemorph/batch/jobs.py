"""Batch jobs and their results: what one row of a manifest asks for, and what became of it.

A :class:`Job` holds its inputs, its output (relative to the batch's output
folder) and its options by column name; :func:`as_job` makes one from a
manifest row or a dict.  A row that describes no job becomes a
:class:`RowError`, reported as a failed job like any other.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass

from shapemorph.batch.options import JobError

__all__ = ["FIELDS", "REPORT_NAME", "STATE_DIR", "Job", "JobError", "JobResult", "RowError", "as_job", "resolve_input"]

#: Keys of a row that are not options.
FIELDS = ("source", "target", "inputs", "output")
#: Folder inside the output folder that holds the batch's own records.
STATE_DIR = ".shapemorph-batch"
#: The report of the last run, in the output folder.
REPORT_NAME = "batch-report.csv"


@dataclass(frozen=True)
class Job:
    """One morph of a batch.

    Attributes
    ----------
    inputs : tuple of str
        Source and target, or three or more keyframes morphed in turn (a chain).
        Paths as :func:`shapemorph.read` takes them (files, ``FONT.ttf:A``...).
    output : str
        Path relative to the batch's output folder; its extension picks the
        format as ``morph -o`` does (a trailing ``/``: a folder of PNG frames).
    options : tuple of (str, object)
        Options by the long name of the ``shapemorph morph`` option without
        dashes (``frames``, ``size-correction`` or ``size_correction``...), with
        their values as text or JSON values (see :mod:`shapemorph.batch.options`).
    line : int
        Where the job came from (manifest line, or position), for reports.
    notes : tuple of str
        Warnings about the inputs found when the row was read (a file beside
        the manifest named like a bundled shape), reported with the job's own.
    """

    inputs: tuple[str, ...]
    output: str
    options: tuple[tuple[str, object], ...] = ()
    line: int = 0
    notes: tuple[str, ...] = ()


@dataclass(frozen=True)
class RowError:
    """A manifest row that does not describe a job; it is reported as a failed job."""

    line: int
    message: str
    output: str = ""


@dataclass(frozen=True)
class JobResult:
    """What became of one job.

    Attributes
    ----------
    line : int
        The job's :attr:`Job.line`.
    output : str
        Its output, relative to the output folder.
    status : {"done", "skipped", "failed"}
        ``"skipped"``: the output was complete and up to date.
    seconds : float
        Time the job took in its worker (0 when skipped).
    error : str or None
        The one-line reason of a failure.
    warnings : tuple of str
        The warnings the job raised, one line each.
    attempts : int
        Times the job was started (more than one after its worker died).
    """

    line: int
    output: str
    status: str
    seconds: float = 0.0
    error: str | None = None
    warnings: tuple[str, ...] = ()
    attempts: int = 0


def resolve_input(spec: str, base: str) -> str:
    """``spec`` made absolute against the folder ``base``.

    A font glyph ``FONT.ttf:A`` and an SVG's elements ``FILE.svg#ID`` are
    resolved by their file part when that file exists beside ``base``; a spec that is neither (a system font such as
    ``DejaVu Sans:B``) is left as it is, and so is the name of a bundled
    example (``star``) when ``base`` holds no file of that name (a folder
    of that name does not hide it: :func:`~shapemorph.examples.names_example`).
    """
    from shapemorph.examples import names_example

    if os.path.isabs(spec):
        return spec
    if names_example(spec, base):
        return spec
    candidate = os.path.join(base, spec)
    if os.path.exists(candidate):
        return candidate
    head, sep, picked = spec.rpartition("#")  # FILE.svg#ID: the elements of an SVG beside base
    if sep and head and os.path.isfile(os.path.join(base, head)):
        return os.path.join(base, head) + "#" + picked
    head, sep, glyph = spec.rpartition(":")
    if sep:
        if head and os.path.isfile(os.path.join(base, head)):
            return os.path.join(base, head) + ":" + glyph
        return spec
    return candidate


def _given(value) -> bool:
    return value is not None and not (isinstance(value, str) and not value.strip())


def as_job(row: Mapping, *, line: int, base: str | None = None) -> Job | RowError:
    """The job a manifest row (or a dict) describes, or the reason it describes none.

    Relative input paths are taken relative to ``base`` (default: the
    current folder).  ``inputs`` is a list, or text with the keyframes
    separated by ``;`` (CSV).  Empty values are options not given.
    """
    base = os.path.abspath(base or os.getcwd())
    output = row.get("output")
    out_text = output if isinstance(output, str) else ""
    if None in row:  # csv.DictReader puts extra fields under None
        return RowError(line, "more fields than the header names", out_text)
    if not isinstance(output, str) or not output.strip():
        return RowError(line, "no output given", out_text)
    output = output.strip()
    if _given(row.get("inputs")):
        inputs = row["inputs"]
        if isinstance(inputs, str):  # a CSV column: keyframes separated by ";"
            inputs = [s for s in inputs.split(";") if s.strip()]
        if _given(row.get("source")) or _given(row.get("target")):
            return RowError(line, "give either inputs or source and target, not both", output)
        if not isinstance(inputs, (list, tuple)) or len(inputs) < 2 or not all(isinstance(s, str) and s for s in inputs):
            return RowError(line, "inputs must be a list of two or more shape files", output)
    else:
        inputs = [row.get("source"), row.get("target")]
        for name, value in zip(("source", "target"), inputs):
            if not isinstance(value, str) or not value.strip():
                return RowError(line, f"no {name} given", output)
    options = tuple((str(name), value) for name, value in row.items() if name not in FIELDS and _given(value))
    from shapemorph.examples import hidden_by_a_file

    specs = [s.strip() for s in inputs]
    notes = tuple(_hidden_note(s, base) for s in specs if hidden_by_a_file(s, base))
    return Job(tuple(resolve_input(s, base) for s in specs), output, options, line, notes)


def _hidden_note(spec: str, base: str) -> str:
    """The warning for an input ``spec`` that names a bundled shape but a file of that name beside the manifest."""
    return (f"{spec}: read the file {os.path.join(base, spec)}, not the bundled shape of that name; "
            f"give ./{spec} to read the file without this warning")

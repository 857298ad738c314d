"""The report of a batch run: one row per job, written as each job finishes.

By default ``OUTDIR/batch-report.csv``, with the columns ``line, status,
output, seconds, attempts, error, warnings`` (warnings joined by `` | ``),
rows in the order the jobs finished; a report path ending in ``.jsonl`` or
``.json`` gets one JSON object per line with the same keys instead
(``warnings`` a list).  It is written to a temporary file beside it and
renamed into place when the run ends, also when it is interrupted, so the
report of the previous run stays until the new one is whole.
"""

from __future__ import annotations

import csv
import json
import os
import tempfile
from pathlib import Path

from shapemorph.batch.jobs import REPORT_NAME, JobResult
from shapemorph.errors import InputFileError

__all__ = ["COLUMNS", "ReportWriter", "read_report"]

COLUMNS = ("line", "status", "output", "seconds", "attempts", "error", "warnings")


def _is_jsonl(path: Path) -> bool:
    return path.suffix.lower() in (".jsonl", ".json", ".ndjson")


class ReportWriter:
    """Appends :class:`JobResult` rows to the report at ``path``.

    Raises
    ------
    InputFileError
        If the report's folder does not exist or cannot be written.
    """

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        try:
            fd, tmp = tempfile.mkstemp(prefix=f".{self.path.name}.", suffix=".part", dir=self.path.parent)
        except OSError as exc:
            raise InputFileError(f"{self.path}: the report cannot be written ({exc.strerror or exc})") from None
        self._tmp = Path(tmp)
        umask = os.umask(0)  # mkstemp makes 0600: give the report the permissions a plain open() would
        os.umask(umask)
        os.chmod(self._tmp, 0o666 & ~umask)
        self._file = os.fdopen(fd, "w", encoding="utf-8", newline="")
        self._jsonl = _is_jsonl(self.path)
        self._writer = csv.writer(self._file)
        if not self._jsonl:
            self._writer.writerow(COLUMNS)

    def write(self, result: JobResult) -> None:
        row = {"line": result.line, "status": result.status, "output": result.output,
               "seconds": round(result.seconds, 3), "attempts": result.attempts, "error": result.error,
               "warnings": list(result.warnings)}
        if self._jsonl:
            self._file.write(json.dumps(row) + "\n")
        else:
            self._writer.writerow([row["line"], row["status"], row["output"], f"{result.seconds:.3f}",
                                   row["attempts"], row["error"] or "", " | ".join(result.warnings)])
        self._file.flush()

    def close(self) -> None:
        """Put the report in place."""
        if self._file.closed:
            return
        self._file.close()
        os.replace(self._tmp, self.path)


def read_report(path: str | os.PathLike[str]) -> list[dict]:
    """The rows of a report (an output folder: its ``batch-report.csv``), for scripts and tests.

    CSV rows come as text; JSON Lines rows as written.
    """
    path = Path(path)
    if path.is_dir():
        path = path / REPORT_NAME
    with open(path, encoding="utf-8", newline="") as f:
        if _is_jsonl(path):
            return [json.loads(line) for line in f if line.strip()]
        return list(csv.DictReader(f))

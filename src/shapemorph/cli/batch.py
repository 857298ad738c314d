"""``shapemorph batch``: every job of a manifest, with a progress line, on local cores or a Dask cluster."""

from __future__ import annotations

import argparse
import os
import sys
import time

from shapemorph.cli import arguments as arg
from shapemorph.cli import options as opt
from shapemorph.cli.session import EXIT_FAILURE, EXIT_OK, Reporter

__all__ = ["DESCRIPTION", "HELP", "NAME", "add_options", "run"]

NAME = "batch"
HELP = "morph every job of a manifest, on all local cores or a Dask cluster"
DESCRIPTION = """\
Run one morph per row of MANIFEST, each writing its output under OUTDIR. A rerun skips the jobs
whose output is complete and up to date; a job that fails is reported in one line and the others go
on. Exit code 1 if any job failed.
"""


def add_options(p: argparse.ArgumentParser) -> None:
    """The options of the command."""
    p.add_argument("manifest", metavar="MANIFEST",
                   help="CSV with a header row naming at least source,target,output, or JSON Lines (.jsonl) of "
                        "objects with source and target (or inputs, a list of keyframes) and output; every further "
                        "column or key is a morph option by its long name without dashes (frames, method, size, ...); "
                        "relative input paths are relative to the manifest's folder")
    p.add_argument("-o", "--output", metavar="OUTDIR", required=True,
                   help="output folder (created if missing); each job's output is a path inside it whose "
                        "extension picks the format as morph -o does")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=arg.count, metavar="N",
                       help="worker processes on this machine (default: one per core; 0: one job after another "
                            "in this process)")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="run the jobs on the Dask cluster of this scheduler (tcp://HOST:8786, or a scheduler "
                            "file); needs shapemorph[dask] here and the same shapemorph on every worker, which must "
                            "see the inputs and OUTDIR at the same paths")
    p.add_argument("--force", action="store_true", help="redo every job, also those whose output is up to date")
    p.add_argument("--report", metavar="FILE",
                   help="where the report of the run goes: .csv, or .jsonl for JSON Lines "
                        "(default: OUTDIR/batch-report.csv)")
    opt.common_options(p)


class BatchScreen:
    """The batch's progress line on standard error (a terminal, or ``SHAPEMORPH_PROGRESS`` set)."""

    def __init__(self, reporter: Reporter) -> None:
        self.on = not reporter.quiet and (sys.stderr.isatty() or bool(os.environ.get("SHAPEMORPH_PROGRESS")))
        self._line, self._shown_at = "", 0.0

    def show(self, tally) -> None:
        from shapemorph.batch import format_progress

        if self.on and (time.monotonic() - self._shown_at > 0.2 or tally.finished == tally.total):
            self._line = format_progress(tally)
            self._shown_at = time.monotonic()
            print(f"\r{self._line}\033[K", end="", file=sys.stderr, flush=True)

    def say(self, message: str) -> None:
        """A line above the progress line."""
        print(f"\r\033[K{message}" if self._line else message, file=sys.stderr)
        if self._line:
            print(self._line, end="", file=sys.stderr, flush=True)

    def end(self) -> None:
        if self._line:
            print(file=sys.stderr)
            self._line = ""


def run(args: argparse.Namespace, reporter: Reporter) -> int:
    """Run every job of the manifest; exit code 1 if any failed."""
    from shapemorph import batch

    screen = BatchScreen(reporter)
    counts = {"done": 0, "failed": 0, "skipped": 0}
    start = time.monotonic()
    client = batch.connect(args.scheduler) if args.scheduler else None
    try:
        for r in batch.iter_run(args.manifest, args.output, workers=args.workers, client=client, force=args.force,
                                report=args.report, progress=screen.show):
            counts[r.status] += 1
            where = f"{args.manifest} line {r.line}" + (f" ({r.output})" if r.output else "")
            if not reporter.quiet:
                for message in r.warnings:
                    screen.say(f"shapemorph: warning: {where}: {message}")
            if r.status == "failed":
                screen.say(f"shapemorph: error: {where}: {r.error}")
    except KeyboardInterrupt:
        screen.end()
        print(f"shapemorph batch: interrupted after {counts['done']} done, {counts['failed']} failed; "
              "a rerun does what is missing", file=sys.stderr)
        raise
    finally:
        screen.end()
        if client is not None:
            client.close()
    report = args.report or os.path.join(args.output, batch.REPORT_NAME)
    print(f"shapemorph batch: {counts['done']} done, {counts['failed']} failed, {counts['skipped']} skipped "
          f"in {time.monotonic() - start:.1f} s; report: {report}", file=sys.stderr)
    return EXIT_FAILURE if counts["failed"] else EXIT_OK

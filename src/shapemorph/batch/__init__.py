"""Many morphs at once: on the cores of this machine or on a Dask cluster.

>>> from shapemorph import batch
>>> results = batch.run("manifest.csv", "out/")                      # doctest: +SKIP
>>> results = batch.run(jobs, "out/", client=distributed.Client(...))  # doctest: +SKIP

Each job reads its inputs with :func:`shapemorph.read`, morphs them with
:func:`shapemorph.morph` and writes the result with
:meth:`Morph.save <shapemorph.morph.Morph.save>`, with the options of its
manifest row (named as the ``shapemorph morph`` options).  Outputs are
written whole or not at all; a rerun skips the jobs whose outputs are
complete and up to date; a failed job is reported and the others go on; a
worker that dies costs only its own job, which is started again.
"""

from shapemorph.batch.cluster import connect
from shapemorph.batch.jobs import FIELDS, REPORT_NAME, STATE_DIR, Job, JobError, JobResult, RowError, as_job
from shapemorph.batch.manifest import count_jobs, read_manifest
from shapemorph.batch.report import read_report
from shapemorph.batch.runner import Tally, format_progress, iter_run, run

__all__ = [
    "FIELDS",
    "REPORT_NAME",
    "STATE_DIR",
    "Job",
    "JobError",
    "JobResult",
    "RowError",
    "Tally",
    "as_job",
    "connect",
    "count_jobs",
    "format_progress",
    "iter_run",
    "read_manifest",
    "read_report",
    "run",
]

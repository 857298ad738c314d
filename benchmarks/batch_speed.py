"""Throughput of ``shapemorph batch``: jobs per second at one and two workers, against a loop in one process.

The jobs are the real pairs of ``benchmarks/data/real`` taken in turn (1,000
jobs; ``--quick``: 8), each written as JSON with the default 11 frames.
Measured in the same run, on the same jobs:

- **serial loop**: one process calling the public API for each job,
  ``shapemorph.read`` twice, ``shapemorph.morph`` and ``Morph.save`` -- what a
  script would do without the batch;
- **batch, 1 worker** and **batch, 2 workers**: ``shapemorph.batch.run``
  with ``workers=1`` and ``2`` (``force=True``, so every job runs), wall-clock
  time including the start of the worker processes;
- with ``--dask``, **Dask, 2 workers**: the same batch on a
  ``distributed.LocalCluster`` of two single-threaded worker processes
  (cluster start-up not counted).

The per-job overhead of the batch is ``time(1 worker) / time(serial loop) - 1``
(the issue's target: at most 10 %), and the same in CPU seconds (this process
and its workers), which other work on a shared machine does not change; the
speed-up of two workers is ``time(1 worker) / time(2 workers)`` (close to 2
on two free cores: equal CPU per job at one and two workers says it is).  Every
batch output is checked to be byte-identical to the serial loop's.
This process, and so the serial loop, uses one BLAS thread, as each
worker does (``shapemorph.batch.local.ONE_THREAD``; Dask's workers too): the
same computation on every side, to the last digit.  ``--rounds R`` repeats the measurements, the modes in turn within each round,
and reports medians, so that a slow spell of the shared machine falls on
every mode alike.

Writes ``OUT/batch_speed.json`` and ``OUT/batch_speed.md``.

Usage::

    python benchmarks/batch_speed.py [--out benchmarks/results] [--jobs 1000] [--rounds 1] [--dask] [--quick]
"""

from __future__ import annotations

import os

# Before NumPy is imported: the same one BLAS thread as each batch worker.
for _name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_name, "1")

import argparse  # noqa: E402
import csv  # noqa: E402
import json  # noqa: E402
import logging  # noqa: E402
import resource  # noqa: E402
import shutil  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import shapemorph  # noqa: E402
from machine import machine_info  # noqa: E402
from shapemorph import batch  # noqa: E402

HERE = Path(__file__).resolve().parent
REAL = HERE / "data" / "real"


def write_manifest(path: Path, n: int) -> list[tuple[Path, Path, str]]:
    """A CSV manifest of ``n`` jobs over the real pairs in turn; the jobs as (source, target, output)."""
    pairs = sorted(p for p in REAL.iterdir() if (p / "source.json").is_file())
    jobs = [(pairs[i % len(pairs)] / "source.json", pairs[i % len(pairs)] / "target.json", f"{i:04d}.json")
            for i in range(n)]
    with open(path, "w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(["source", "target", "output"])
        writer.writerows([str(s), str(t), o] for s, t, o in jobs)
    return jobs


def cpu_seconds() -> float:
    """CPU time of this process and of its ended child processes (the batch's local workers, once closed)."""
    me, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + children.ru_utime + children.ru_stime


def worker_cpu_seconds() -> float:
    """CPU time of the calling process (run on each Dask worker)."""
    me = resource.getrusage(resource.RUSAGE_SELF)
    return me.ru_utime + me.ru_stime


def measured(fn, client=None) -> tuple[float, float]:
    """Wall-clock and CPU seconds of ``fn()``: this process and its workers (with ``client``, the Dask workers')."""
    cpu = cpu_seconds() + (sum(client.run(worker_cpu_seconds).values()) if client is not None else 0.0)
    start = time.perf_counter()
    fn()
    wall = time.perf_counter() - start
    cpu = cpu_seconds() + (sum(client.run(worker_cpu_seconds).values()) if client is not None else 0.0) - cpu
    return wall, cpu


def serial_loop(jobs, out: Path) -> None:
    """The jobs done one after another in this process through the public API."""
    out.mkdir(parents=True, exist_ok=True)
    for source, target, output in jobs:
        shapemorph.morph(shapemorph.read(source), shapemorph.read(target)).save(out / output)


def batch_run(manifest: Path, out: Path, **where) -> None:
    """The whole batch; every job must succeed."""
    results = batch.run(manifest, out, force=True, **where)
    failed = [r for r in results if r.status != "done"]
    if failed:
        raise SystemExit(f"batch_speed: {len(failed)} jobs failed, e.g. line {failed[0].line}: {failed[0].error}")


def identical(jobs, a: Path, b: Path) -> bool:
    return all((a / o).read_bytes() == (b / o).read_bytes() for _, _, o in jobs)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=HERE / "results", help="results folder")
    ap.add_argument("--jobs", type=int, default=None, help="jobs in the batch (default 1000; --quick: 8)")
    ap.add_argument("--rounds", type=int, default=1, help="times each mode is measured (medians reported)")
    ap.add_argument("--dask", action="store_true", help="also run the batch on a two-worker Dask LocalCluster")
    ap.add_argument("--quick", action="store_true", help="a few jobs, for a smoke run")
    args = ap.parse_args(argv)
    n = args.jobs or (8 if args.quick else 1000)
    work = Path(tempfile.mkdtemp(prefix="batch_speed."))
    cluster = client = None
    try:
        manifest = work / "manifest.csv"
        jobs = write_manifest(manifest, n)
        modes = {
            "serial loop": lambda: serial_loop(jobs, work / "serial"),
            "batch, 1 worker": lambda: batch_run(manifest, work / "w1", workers=1),
            "batch, 2 workers": lambda: batch_run(manifest, work / "w2", workers=2),
        }
        if args.dask:
            import distributed

            cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                               dashboard_address=None, silence_logs=logging.ERROR)
            client = distributed.Client(cluster)
            modes["Dask, 2 workers"] = lambda: batch_run(manifest, work / "dask", client=client)
        load = [os.getloadavg()[0]]
        times: dict[str, list[float]] = {name: [] for name in modes}
        cpus: dict[str, list[float]] = {name: [] for name in modes}
        for _ in range(args.rounds):
            for name, fn in modes.items():
                wall, cpu = measured(fn, client if name.startswith("Dask") else None)
                times[name].append(wall)
                cpus[name].append(cpu)
                print(f"{name}: {wall:.2f} s, {cpu:.2f} CPU s", file=sys.stderr)
        load.append(os.getloadavg()[0])
        same = all(identical(jobs, work / "serial", work / d) for d in ("w1", "w2") + (("dask",) if args.dask else ()))
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
        shutil.rmtree(work, ignore_errors=True)

    median = {name: statistics.median(ts) for name, ts in times.items()}
    cpu = {name: statistics.median(ts) for name, ts in cpus.items()}
    serial, one, two = median["serial loop"], median["batch, 1 worker"], median["batch, 2 workers"]
    doc = {
        "jobs": n,
        "pairs": len({s for s, _, _ in jobs}),
        "rounds": args.rounds,
        "load_average_1min": {"start": load[0], "end": load[1]},
        "modes": {name: {"seconds": median[name], "jobs_per_s": n / median[name], "cpu_s": cpu[name],
                         "cpu_ms_per_job": 1e3 * cpu[name] / n, "runs_s": times[name], "runs_cpu_s": cpus[name]}
                  for name in modes},
        "overhead_1_worker": one / serial - 1.0,
        "cpu_overhead_1_worker": cpu["batch, 1 worker"] / cpu["serial loop"] - 1.0,
        "cpu_overhead_2_workers": cpu["batch, 2 workers"] / cpu["serial loop"] - 1.0,
        "speedup_2_workers": one / two,
        "speedup_2_workers_vs_serial": serial / two,
        "outputs_identical": same,
        "targets": {"overhead_1_worker_max": 0.10, "speedup_2_workers_near": 2.0},
        "machine": machine_info(),
    }
    if "Dask, 2 workers" in median:
        doc["speedup_dask_2_workers"] = one / median["Dask, 2 workers"]
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "batch_speed.json").write_text(json.dumps(doc, indent=1) + "\n")
    lines = [
        f"# Batch throughput: {n} jobs ({doc['pairs']} real pairs in turn, JSON of 11 frames each)",
        "",
        f"Machine: {doc['machine'].get('summary', '')}. Medians of {args.rounds} round(s); "
        "worker start-up included, Dask cluster start-up not. CPU: this process and its workers "
        f"(user + system). Load average (1 min) {load[0]:.1f} at the start, {load[1]:.1f} at the end: "
        "with other work on the machine, wall-clock ratios understate what free cores give; CPU per job much less "
        "so.",
        "",
        "| mode | seconds | jobs/s | vs serial loop | CPU ms per job |",
        "|---|---|---|---|---|",
        *(f"| {name} | {median[name]:.2f} | {n / median[name]:.1f} | {serial / median[name]:.2f}× | "
          f"{1e3 * cpu[name] / n:.1f} |" for name in modes),
        "",
        f"- per-job overhead of the batch at 1 worker: {100 * doc['overhead_1_worker']:+.1f} % in time, "
        f"{100 * doc['cpu_overhead_1_worker']:+.1f} % in CPU; at 2 workers {100 * doc['cpu_overhead_2_workers']:+.1f} "
        "% in CPU (target: ≤ 10 %)",
        f"- speed-up of 2 workers over 1: {doc['speedup_2_workers']:.2f}× (target: close to 2× on two free cores)",
        f"- outputs byte-identical to the serial loop: {'yes' if same else 'NO'}",
    ]
    (args.out / "batch_speed.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0 if same else 1


if __name__ == "__main__":
    raise SystemExit(main())

"""Batches on a real Dask cluster (``distributed.LocalCluster``, two worker processes)."""

import logging
import os
import subprocess
import sys
import time

import distributed
import pytest

from shapemorph.batch import STATE_DIR, iter_run, run

from .conftest import FAST, SEVERAL, SLOW, debris, pair, reference, rows, write_csv


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  silence_logs=logging.ERROR) as c:
        yield c


@pytest.fixture
def client(cluster):
    with distributed.Client(cluster) as c:
        c.wait_for_workers(2, timeout=60)
        yield c


def _outputs(folder):
    return {str(p.relative_to(folder)): p.read_bytes() for p in folder.rglob("*")
            if p.is_file() and STATE_DIR not in p.parts and p.name != "batch-report.csv"}


def test_the_cluster_writes_what_the_local_batch_writes_from_the_cli_and_the_api(tmp_path, cluster, client):
    src, tgt = pair(FAST[1])
    jobs = rows(FAST[:3] + [SEVERAL], frames=5) + [{"source": str(src), "target": str(tgt), "output": "s/star.svg",
                                                    "size": "48x48", "animate": "true"}]
    manifest = write_csv(tmp_path / "m.csv", jobs)
    assert [r.status for r in run(manifest, tmp_path / "local", workers=2)] == ["done"] * 5
    results = run(manifest, tmp_path / "dask", client=client)
    assert sorted(r.status for r in results) == ["done"] * 5
    # To the last digit, also for shapes of several contours (one BLAS thread per worker on both sides).
    assert _outputs(tmp_path / "dask") == _outputs(tmp_path / "local") and len(_outputs(tmp_path / "local")) == 5
    assert [r.status for r in run(manifest, tmp_path / "dask", client=client)] == ["skipped"] * 5

    r = subprocess.run([sys.executable, "-m", "shapemorph.cli", "batch", str(manifest), "-o", str(tmp_path / "cli"),
                        "--scheduler", cluster.scheduler_address], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert "5 done, 0 failed, 0 skipped" in r.stderr
    assert _outputs(tmp_path / "cli") == _outputs(tmp_path / "local")


def test_a_dask_worker_killed_mid_batch_loses_nothing(tmp_path, client, killer):
    manifest, out = write_csv(tmp_path / "m.csv", rows(SLOW, frames=120)), tmp_path / "out"
    bad = write_csv(tmp_path / "bad.csv", [{"source": "nope.json", "target": "nope.json", "output": "x.json"}])
    with killer(out, delay=0.1) as k:
        results = run(manifest, out, client=client)
    assert k.killed is not None
    assert sorted(r.status for r in results) == ["done"] * 3
    for name in SLOW:
        assert (out / f"{name}.json").read_bytes() == reference(tmp_path, name, "r.json", frames=120)
    assert not debris(out)
    client.wait_for_workers(2, timeout=60)  # the nanny starts a new worker
    failed = run(bad, tmp_path / "bad", client=client)
    assert failed[0].status == "failed" and str(tmp_path / "nope.json") in failed[0].error


def test_a_rerun_after_an_interruption_does_only_what_is_missing(tmp_path, client):
    jobs = [{**job, "output": f"{i}.json"} for i, job in enumerate(rows(FAST + FAST[:2], frames=40))]
    manifest, out = write_csv(tmp_path / "m.csv", jobs), tmp_path / "out"
    results = iter_run(manifest, out, client=client)
    first = [next(results), next(results)]
    results.close()
    running = out / STATE_DIR / "running"
    deadline = time.monotonic() + 60
    while running.is_dir() and any(running.iterdir()) and time.monotonic() < deadline:
        time.sleep(0.05)  # a task already running on a worker runs to its end
    assert not debris(out) and all(r.status == "done" for r in first)
    there = {p.name for p in out.glob("*.json")}
    assert {r.output for r in first} <= there and len(there) < len(jobs)
    again = run(manifest, out, client=client)
    assert {r.output for r in again if r.status == "skipped"} == there
    assert sum(r.status == "done" for r in again) == len(jobs) - len(there)
    for i, job in enumerate(jobs):
        name = os.path.basename(os.path.dirname(job["source"]))
        assert (out / f"{i}.json").read_bytes() == reference(tmp_path, name, f"{i}.json", frames=40)

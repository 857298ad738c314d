"""Batches on this machine: the API's outputs, failures reported and the rest done, reruns, interruptions, kills."""

import json
import os
import shutil

import pytest

import shapemorph
from shapemorph.batch import iter_run, read_report, run
from shapemorph.batch.local import LocalPool
from shapemorph.io import RenderOptions

from .conftest import FAST, SLOW, debris, pair, reference, rows, write_csv, write_jsonl


@pytest.mark.parametrize("workers", [0, 2])
def test_each_output_is_what_the_api_writes(tmp_path, workers):
    src, tgt = pair(FAST[1])
    jobs = rows(FAST[:3], frames=5) + [
        {"source": str(src), "target": str(tgt), "output": "sub/star.svg", "size": "64x64", "method": "linear"},
        {"source": str(src), "target": str(tgt), "output": "frames/", "frames": "3", "size": "16x16"},
    ]
    out = tmp_path / "out"
    results = run(write_csv(tmp_path / "m.csv", jobs), out, workers=workers)
    assert sorted(r.status for r in results) == ["done"] * 5
    assert {r.line for r in results} == {2, 3, 4, 5, 6} and all(r.attempts == 1 for r in results)
    for name in FAST[:3]:
        assert (out / f"{name}.json").read_bytes() == reference(tmp_path, name, f"{name}.json", frames=5)
    assert (out / "sub" / "star.svg").read_bytes() == reference(
        tmp_path, FAST[1], "star.svg", morph={"method": "linear"}, options=RenderOptions(size=(64, 64)))
    reference(tmp_path, FAST[1], "frames/", frames=3, options=RenderOptions(size=(16, 16)))
    assert sorted(p.name for p in (out / "frames").iterdir()) == ["frame_0000.png", "frame_0001.png", "frame_0002.png"]
    for p in (out / "frames").iterdir():
        assert p.read_bytes() == (tmp_path / "reference" / "frames" / p.name).read_bytes()
    report = read_report(out)
    assert [row["status"] for row in report] == ["done"] * 5 and not debris(out)


def test_chains_and_pins_are_what_the_api_writes(tmp_path):
    (a, b), (c, _) = pair(FAST[0]), pair(FAST[1])
    x0, y0 = json.loads(a.read_text())["contours"][0][0]
    x1, y1 = json.loads(b.read_text())["contours"][0][2]
    jobs = [{"inputs": [str(a), str(b), str(c)], "output": "chain.json", "frames": 9, "key-times": "0,0.4,1",
             "timing": "hold"},
            {"source": str(a), "target": str(b), "output": "pinned.json", "pin": f"{x0},{y0}:{x1},{y1}"}]
    out = tmp_path / "out"
    assert [r.status for r in run(write_jsonl(tmp_path / "m.jsonl", jobs), out, workers=0)] == ["done"] * 2
    keys = [shapemorph.read(p) for p in (a, b, c)]
    shapemorph.sequence(keys, key_times=(0, 0.4, 1), timing="hold").save(tmp_path / "chain.json", frames=9)
    assert (out / "chain.json").read_bytes() == (tmp_path / "chain.json").read_bytes()
    m = shapemorph.morph(keys[0], keys[1], pins=[((x0, y0), (x1, y1))])
    assert (out / "pinned.json").read_bytes() == m.save(tmp_path / "pinned.json").read_bytes()
    assert json.loads((out / "pinned.json").read_text())["pins"]


def test_batch_json_times_are_the_fractions_i_over_n_minus_1(tmp_path):
    out = tmp_path / "out"
    assert [r.status for r in run(write_csv(tmp_path / "m.csv", rows(FAST[:1], frames=11)), out, workers=0)] == ["done"]
    doc = json.loads((out / f"{FAST[0]}.json").read_text())
    assert [f["t"] for f in doc["frames"]] == [i / 10 for i in range(11)]  # 0.3, not 0.30000000000000004


def test_failed_jobs_are_reported_in_one_line_and_the_others_go_on(tmp_path):
    (tmp_path / "broken.json").write_text("{not json")
    src, tgt = pair(FAST[0])
    jobs = [
        {"source": str(src), "target": str(tgt), "output": "ok1.json"},
        {"source": "missing.json", "target": str(tgt), "output": "missing.json"},
        {"source": "broken.json", "target": str(tgt), "output": "broken.json"},
        {"source": str(src), "target": str(tgt), "output": "cubic.json", "method": "cubic"},
        {"source": str(src), "target": str(tgt), "output": "bad.xyz"},
        {"source": str(src), "target": str(tgt), "output": "ok1.json"},
        {"source": str(src), "target": str(tgt), "output": "ok2.json", "frames": 3},
    ]
    out = tmp_path / "out"
    results = {r.line: r for r in run(write_jsonl(tmp_path / "m.jsonl", jobs), out, workers=2,
                                      report=tmp_path / "report.jsonl")}
    assert {n: r.status for n, r in results.items()} == {1: "done", 2: "failed", 3: "failed", 4: "failed",
                                                          5: "failed", 6: "failed", 7: "done"}
    errors = {n: r.error for n, r in results.items() if r.error}
    assert errors[2].startswith(str(tmp_path / "missing.json")) and "no such file" in errors[2].lower()
    assert str(tmp_path / "broken.json") in errors[3]
    assert "method must be one of" in errors[4] and "cubic" in errors[4]
    assert "bad.xyz" in errors[5]
    assert errors[6] == "ok1.json is also written by the job of line 1"
    assert all("\n" not in e for e in errors.values())
    assert sorted(p.name for p in out.iterdir() if not p.name.startswith(".")) == ["ok1.json", "ok2.json"]
    report = read_report(tmp_path / "report.jsonl")
    assert {row["line"]: row["error"] for row in report} == {n: r.error for n, r in results.items()}
    assert not (out / "batch-report.csv").exists() and not debris(out)


def test_a_rerun_does_only_what_is_missing_or_out_of_date(tmp_path):
    shapes = tmp_path / "shapes"
    for name in FAST[:4]:
        shutil.copytree(pair(name)[0].parent, shapes / name)
    jobs = [{"source": f"shapes/{n}/source.json", "target": f"shapes/{n}/target.json", "output": f"{n}.json",
             "frames": "4"} for n in FAST[:4]]
    manifest, out = write_csv(tmp_path / "m.csv", jobs), tmp_path / "out"
    assert [r.status for r in run(manifest, out, workers=0)] == ["done"] * 4
    stamps = {p.name: p.stat().st_mtime_ns for p in out.glob("*.json")}
    assert [r.status for r in run(manifest, out, workers=0)] == ["skipped"] * 4
    assert {p.name: p.stat().st_mtime_ns for p in out.glob("*.json")} == stamps

    jobs[0]["frames"] = "6"                                         # an option changed
    target = shapes / FAST[1] / "target.json"                         # an input changed
    doc = json.loads(target.read_text())
    doc["contours"][0] = doc["contours"][0][::-1]
    target.write_text(json.dumps(doc))
    (out / f"{FAST[2]}.json").unlink()                                # an output gone
    write_csv(manifest, jobs)
    results = {r.output: r.status for r in run(manifest, out, workers=0)}
    assert results == {f"{FAST[0]}.json": "done", f"{FAST[1]}.json": "done", f"{FAST[2]}.json": "done",
                       f"{FAST[3]}.json": "skipped"}
    assert len(json.loads((out / f"{FAST[0]}.json").read_text())["frames"]) == 6
    assert [r.status for r in run(manifest, out, workers=0, force=True)] == ["done"] * 4


def test_an_interrupted_batch_leaves_only_complete_outputs_and_a_rerun_finishes_it(tmp_path):
    names = FAST + FAST[:2]
    jobs = [{**job, "output": f"{i}.json", "frames": "40"} for i, job in enumerate(rows(names))]
    manifest, out = write_csv(tmp_path / "m.csv", jobs), tmp_path / "out"
    results = iter_run(manifest, out, workers=2)
    first = [next(results) for _ in range(3)]
    results.close()  # as Ctrl-C does: jobs in flight are stopped
    assert [r.status for r in first] == ["done"] * 3 and not debris(out)
    for p in out.glob("*.json"):
        json.loads(p.read_text())  # each output there is complete
    # A job in flight may still have finished as the batch stopped: what is there is kept.
    present = sorted(p.name for p in out.glob("*.json"))
    assert {r.output for r in first} <= set(present)
    again = run(manifest, out, workers=2)
    assert sorted(r.output for r in again if r.status == "skipped") == present
    assert sum(r.status == "done" for r in again) == len(jobs) - len(present)
    for i, name in enumerate(names):
        assert (out / f"{i}.json").read_bytes() == reference(tmp_path, name, f"{i}.json", frames=40)


def test_a_worker_killed_mid_job_costs_that_job_one_retry_and_nothing_else(tmp_path, killer):
    names = SLOW
    manifest, out = write_csv(tmp_path / "m.csv", rows(names, frames=120)), tmp_path / "out"
    with killer(out, delay=0.1) as k:
        results = {r.output: r for r in run(manifest, out, workers=2)}
    assert k.killed is not None
    pid, output = k.killed
    with pytest.raises(ProcessLookupError):
        os.kill(pid, 0)
    assert {o: r.status for o, r in results.items()} == {f"{n}.json": "done" for n in names}
    assert results[output].attempts == 2 and sum(r.attempts for r in results.values()) == 4
    for name in names:
        assert (out / f"{name}.json").read_bytes() == reference(tmp_path, name, "ref.json", frames=120)
    assert not debris(out)


def test_the_pool_reports_a_job_whose_process_always_dies_and_keeps_the_others():
    pool = LocalPool(os._exit, 1, retries=1)
    try:
        pool.submit("dies", 3)
        assert pool.next_done() == ("dies", ("died", "its worker process died 2 times (killed or crashed; "
                                                     "last: exit code 3)"), 2)
    finally:
        pool.close()
    import math

    pool = LocalPool(math.sqrt, 1)
    try:
        for token, value in (("a", 4.0), ("b", -1.0), ("c", 9.0)):
            pool.submit(token, value)
        done = {token: answer for token, answer, _ in (pool.next_done() for _ in range(3))}
    finally:
        pool.close()
    assert done == {"a": ("value", 2.0), "b": ("error", "ValueError: math domain error"), "c": ("value", 3.0)}

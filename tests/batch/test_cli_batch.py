"""``shapemorph batch``: exit codes, one line per failed job, progress, summary, Ctrl-C."""

import json
import os
import signal
import subprocess
import sys
import time

import pytest

from shapemorph.cli import main

from .conftest import FAST, SLOW, debris, pair, reference, rows, write_csv

CLI = [sys.executable, "-m", "shapemorph.cli", "batch"]


def batch(*args, env=None, cwd=None):
    r = subprocess.run([*CLI, *map(str, args)], capture_output=True, text=True, timeout=300, cwd=cwd,
                       env={**os.environ, **(env or {})})
    return r.returncode, r.stderr


def test_a_batch_that_succeeds_exits_0_with_a_summary_and_a_rerun_skips_it(tmp_path):
    manifest = write_csv(tmp_path / "m.csv", rows(FAST[:2], frames=3))
    code, err = batch(manifest, "-o", tmp_path / "out", "--workers", 0)
    assert code == 0, err
    assert err.strip().splitlines()[-1].startswith("shapemorph batch: 2 done, 0 failed, 0 skipped in ")
    assert f"report: {tmp_path / 'out' / 'batch-report.csv'}" in err
    for name in FAST[:2]:
        assert (tmp_path / "out" / f"{name}.json").read_bytes() == reference(tmp_path, name, "r.json", frames=3)
    code, err = batch(manifest, "-o", tmp_path / "out", "--workers", 0, "-q")
    assert code == 0 and "0 done, 0 failed, 2 skipped" in err


def test_failed_jobs_get_one_line_each_exit_1_and_the_others_are_done(tmp_path):
    src, tgt = pair(FAST[0])
    manifest = write_csv(tmp_path / "m.csv", [
        {"source": "nope.json", "target": str(tgt), "output": "a.json"},
        {"source": str(src), "target": str(tgt), "output": "b.json", "frames": "x"},
        {"source": str(src), "target": str(tgt), "output": "c.json"},
    ])
    code, err = batch("m.csv", "-o", "out", "--workers", 1, cwd=tmp_path)
    assert code == 1
    lines = err.strip().splitlines()
    assert f"shapemorph: error: m.csv line 2 (a.json): {tmp_path / 'nope.json'}: " in err
    assert "shapemorph: error: m.csv line 3 (b.json): column 'frames': expected a number, got 'x'" in lines
    assert lines[-1].startswith("shapemorph batch: 1 done, 2 failed, 0 skipped")
    assert len(lines) == 3 and "Traceback" not in err
    assert (tmp_path / "out" / "c.json").is_file()


def test_bad_input_and_bad_usage_exit_1_and_2_with_one_line(tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    bad.write_text("src,dst\na,b\n")
    assert main(["batch", str(bad), "-o", str(tmp_path / "out")]) == 1
    assert capsys.readouterr().err.strip() == (f"shapemorph: error: {bad}: the header row lacks source, target, "
                                               "output (it needs at least source,target,output)")
    for missing in ("none.csv", "none.jsonl"):  # in the words every other missing input gets
        assert main(["batch", str(tmp_path / missing), "-o", str(tmp_path / "out")]) == 1
        assert capsys.readouterr().err == f"shapemorph: error: {tmp_path / missing}: no such file\n"
    assert main(["batch", str(tmp_path), "-o", str(tmp_path / "out")]) == 1
    assert capsys.readouterr().err == f"shapemorph: error: {tmp_path}: is a folder, expected a file\n"
    for args in (["--workers", "-1"], ["--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], []):
        with pytest.raises(SystemExit) as info:
            main(["batch", str(bad), *args, *(["-o", str(tmp_path / "out")] if args else [])])
        assert info.value.code == 2 and "usage: shapemorph batch" in capsys.readouterr().err


def test_help_explains_every_option():
    out = subprocess.run([*CLI, "--help"], capture_output=True, text=True).stdout
    for option in ("MANIFEST", "--output", "--workers", "--scheduler", "--force", "--report", "--quiet"):
        assert option in out
    assert "shapemorph[dask]" in out and "JSON Lines" in out


def test_without_the_dask_extra_a_cluster_run_names_it(tmp_path):
    manifest = write_csv(tmp_path / "m.csv", rows(FAST[:1]))
    code = ("import sys; sys.modules['distributed'] = None; from shapemorph.cli import main; "
            f"sys.exit(main(['batch', {str(manifest)!r}, '-o', {str(tmp_path / 'out')!r}, "
            "'--scheduler', 'tcp://127.0.0.1:1']))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 1
    assert r.stderr.strip() == ("shapemorph: error: running a batch on a Dask cluster needs the package "
                                "'distributed': install it with pip install 'shapemorph[dask]'")


def test_progress_shows_jobs_done_failed_rate_and_time_left(tmp_path):
    manifest = write_csv(tmp_path / "m.csv", rows(FAST[:3]) + [{"source": "x", "target": "y", "output": "z.json"}])
    code, err = batch(manifest, "-o", tmp_path / "out", "--workers", 0, env={"SHAPEMORPH_PROGRESS": "1"})
    assert code == 1
    screens = [s for s in err.replace("\r", "\n").splitlines() if s.startswith("[")]
    assert screens[-1].startswith("[########################] 4/4  done 3  failed 1  skipped 0  ")
    assert "jobs/s" in screens[-1] and any("left" in s for s in screens[:-1])


def test_ctrl_c_leaves_only_complete_outputs_and_a_rerun_does_the_rest(tmp_path):
    jobs = [{**job, "output": f"{i}.json"} for i, job in enumerate(rows(SLOW + SLOW[:1], frames=80))]
    manifest, out = write_csv(tmp_path / "m.csv", jobs), tmp_path / "out"
    proc = subprocess.Popen([*CLI, str(manifest), "-o", str(out), "--workers", "2"], stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while not list(out.glob("*.json")) and time.monotonic() < deadline:
        time.sleep(0.02)
    proc.send_signal(signal.SIGINT)
    err = proc.communicate(timeout=60)[1]
    assert proc.returncode == 130, err
    assert "shapemorph: interrupted" in err and "Traceback" not in err
    assert not debris(out)
    done = sorted(p.name for p in out.glob("*.json"))
    assert 1 <= len(done) < len(jobs)
    for name in done:
        json.loads((out / name).read_text())
    code, err = batch(manifest, "-o", out, "--workers", 2)
    assert code == 0 and f"{len(jobs) - len(done)} done, 0 failed, {len(done)} skipped" in err

"""Smoke runs of every benchmark script's ``--quick`` mode, so that they do not rot.

The scripts run on the sets shipped in ``benchmarks/data`` (nothing outside
the repository), from a working directory outside it.  The JavaScript peers
run where ``benchmarks/peers/node_modules`` exists (``npm ci`` there) and
``node`` is on PATH; otherwise the scripts that use them get ``--no-peers``.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
BENCHMARKS = ROOT / "benchmarks"
PEERS_INSTALLED = (BENCHMARKS / "peers" / "node_modules").is_dir() and shutil.which("node") is not None
PEER_FLAGS = [] if PEERS_INSTALLED else ["--no-peers"]
# Every script with a command line, and the test below that runs it.
SCRIPTS = {
    "batch_speed.py": "test_batch_speed_quick",
    "compare_speed.py": "test_compare_speed_quick",
    "inbetween.py": "test_inbetween_quick",
    "kernel_speed.py": "test_kernel_speed_quick",
    "match_quality.py": "test_match_quality_quick",
    "quality.py": "test_quality_quick",
    "read_limits.py": "test_read_limits_quick",
    "rotation_margin.py": "test_rotation_margin_quick",
    "speed.py": "test_speed_quick",
    "synthetic_pairs.py": "test_synthetic_pairs_quick",
    "true_correspondence.py": "test_true_correspondence_quick",
    "turn_sources.py": "test_turn_sources_quick",
}


def _run(script: str, *args: str, cwd: Path, peers: bool = False) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, str(BENCHMARKS / script), "--quick", *(PEER_FLAGS if peers else []), *args],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=cwd,
    )


def test_every_script_has_a_smoke_run_and_reads_only_the_repository():
    scripts = {p.name for p in BENCHMARKS.glob("*.py") if 'if __name__ == "__main__"' in p.read_text()}
    assert scripts == set(SCRIPTS)
    assert all(name in globals() for name in SCRIPTS.values())
    for p in BENCHMARKS.glob("*.py"):
        assert not re.search(r"shared[/\"' ,)]+[\"']?bench", p.read_text()), p.name


def test_quality_quick(tmp_path):
    pytest.importorskip("shapely")
    proc = _run("quality.py", "--out", str(tmp_path), cwd=tmp_path, peers=True)
    assert proc.returncode == 0, proc.stderr
    doc = json.loads((tmp_path / "quality.json").read_text())
    sm = doc["correspondence"]["shapemorph (default matcher)"]
    assert len(sm) == 2 and all(0 <= v["mean"] < 1 for v in sm.values())
    interp = doc["interpolation"]["shapemorph hierarchical"]
    assert interp and all(v["in_between_frames"] == 99 for v in interp.values())
    assert "| shapemorph hierarchical |" in (tmp_path / "quality.md").read_text()
    if PEERS_INSTALLED:
        assert "flubber" in doc["correspondence"] and "GSAP MorphSVG" in doc["interpolation"]
        assert all("error" not in v for v in doc["interpolation"]["flubber"].values())


def test_inbetween_quick(tmp_path):
    pytest.importorskip("shapely")
    frames_dir = tmp_path / "frames"
    proc = _run("inbetween.py", "--out", str(tmp_path), "--frames-json", str(frames_dir), cwd=tmp_path, peers=True)
    assert proc.returncode == 0, proc.stderr
    doc = json.loads((tmp_path / "inbetween.json").read_text())
    methods = {"shapemorph default", "shapemorph hierarchical", "shapemorph linear"} | ({"flubber", "GSAP MorphSVG"} if PEERS_INSTALLED else set())
    assert set(doc["summary"]) == methods
    for m in methods:
        s = doc["summary"][m]
        assert s["real_pairs"] == 2 and s["artic_pairs"] == 2 and s["real_failed"] == s["artic_failed"] == 0
        assert s["inbetween_frames"] == 78 and 0 <= s["iou_err_mean"] < 1 and s["curve_err_mean"] >= 0
        assert f"| {m} |" in (tmp_path / "inbetween.md").read_text()
    assert (tmp_path / "inbetween_worst.png").stat().st_size > 0 and set(doc["worst_pairs"]) == methods
    frames = json.loads((frames_dir / "shapemorph-default.json").read_text())
    assert len(frames) == 2 and all(len(f) == 41 and len(f[0][0]) == 2 for f in frames.values())


def test_match_quality_quick(tmp_path):
    out = tmp_path / "match.json"
    proc = _run("match_quality.py", "--json", str(out), cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    res = json.loads(out.read_text())
    assert set(res) == {"default", "paper", "uniform"}
    assert all(len(v) == 2 and all(0 <= s["mean"] < 1 for s in v.values()) for v in res.values())


def test_synthetic_pairs_quick(tmp_path):
    proc = _run("synthetic_pairs.py", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    rows = [line for line in proc.stdout.splitlines() if line.startswith("| default") or line.startswith("| uniform")]
    assert len(rows) == 2


def test_read_limits_quick(tmp_path):
    pytest.importorskip("fontTools")
    pytest.importorskip("PIL")
    proc = _run("read_limits.py", "--out", str(tmp_path), cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    rows = json.loads((tmp_path / "read_limits.json").read_text())["rows"]
    assert len(rows) >= 9 and "| input | result |" in (tmp_path / "read_limits.md").read_text()
    for label, row in rows.items():
        assert row["seconds"] is not None and row["seconds"] < 60, (label, row)
        refused = "refused" in label or "declaring" in label or "expanding" in label
        assert row["result"].startswith("refused: ") is refused, (label, row)


def test_rotation_margin_quick(tmp_path):
    proc = _run("rotation_margin.py", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    rows = [line for line in proc.stdout.splitlines() if line.startswith("| posed") or line.startswith("| upright")]
    assert len(rows) >= 3
    # On the shipped sets the rule is on the right side of every pair it weighs: no posed
    # pair loses its turn, no upright real pair is turned.
    shipped = [r for r in rows if "| bench pairs |" in r or "| artic pairs |" in r or "| real upright pairs |" in r]
    assert len(shipped) == 3
    assert all(r.rstrip(" |").split("|")[-1].strip() == "0" for r in shipped), proc.stdout


def test_true_correspondence_quick(tmp_path):
    pytest.importorskip("shapely")
    out = tmp_path / "errors.json"
    proc = _run("true_correspondence.py", "--json", str(out), cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    per = json.loads(out.read_text())
    assert len(per) == 3 and all(e["straight"] < e["linear"] for e in per.values())
    assert "| straight |" in proc.stdout


def test_turn_sources_quick(tmp_path):
    proc = _run("turn_sources.py", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    rows = [line.strip(" |").split(" | ") for line in proc.stdout.splitlines() if line.startswith("| glyph")]
    assert len(rows) == 3, proc.stdout
    got = {name: (reading, float(by_length), float(by_vertex), float(spin)) for name, reading, by_length, by_vertex, spin in rows}
    # B into 8: read upright, and neither the matching nor the straight paths turn it.
    reading, by_length, by_vertex, spin = got["glyph_B_dejavusans__glyph_eight_dejavusans"]
    assert reading.endswith("(upright)") and max(abs(by_length), abs(by_vertex), spin) < 3.0, got
    for reading, by_length, by_vertex, spin in got.values():
        # Straight paths turn steadily: the spin is the turn the correspondence fixes, and no more.
        assert abs(spin - abs(by_vertex)) < 0.05, got


def test_speed_quick(tmp_path):
    out = tmp_path / "speed.json"
    proc = _run("speed.py", "--json", str(out), cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert out.stat().st_size > 0 and "| vertices |" in proc.stdout
    doc = json.loads(out.read_text())
    assert {r["noise"] for r in doc["stages"]} == {0.0, 0.01}
    sn = doc["setup_smooth_noisy"]
    assert sn["smooth_ms"] > 0 and abs(sn["noisy_over_smooth"] - sn["noisy_ms"] / sn["smooth_ms"]) < 1e-12


def test_kernel_speed_quick(tmp_path):
    from shapemorph import native

    proc = _run("kernel_speed.py", "--out", str(tmp_path), cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    doc = json.loads((tmp_path / "kernel_speed.json").read_text())
    configs = {"all on", "all off", *(f"without {k}" for k in native.KERNELS)}
    assert set(doc["ratios"]) == configs
    keys = set(doc["all_on_ms"])
    assert {"set-up 200 smooth", "set-up 200 noisy", "100 frames 200 intrinsic"} <= keys
    assert all(set(r) == keys and all(v > 0 for v in r.values()) for r in doc["ratios"].values())
    assert all(v == 1.0 for v in doc["ratios"]["all on"].values())


def test_batch_speed_quick(tmp_path):
    proc = _run("batch_speed.py", "--out", str(tmp_path), "--dask", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    doc = json.loads((tmp_path / "batch_speed.json").read_text())
    assert doc["jobs"] == 8 and doc["outputs_identical"] is True
    assert set(doc["modes"]) == {"serial loop", "batch, 1 worker", "batch, 2 workers", "Dask, 2 workers"}
    assert all(m["jobs_per_s"] > 0 and len(m["runs_s"]) == 1 for m in doc["modes"].values())
    one, serial = doc["modes"]["batch, 1 worker"]["seconds"], doc["modes"]["serial loop"]["seconds"]
    assert abs(doc["overhead_1_worker"] - (one / serial - 1)) < 1e-12 and doc["speedup_2_workers"] > 0
    assert "| batch, 2 workers |" in (tmp_path / "batch_speed.md").read_text()


def test_compare_speed_quick(tmp_path):
    proc = _run("compare_speed.py", "--out", str(tmp_path), cwd=tmp_path, peers=True)
    assert proc.returncode == 0, proc.stderr
    doc = json.loads((tmp_path / "compare_speed.json").read_text())
    sm = doc["rows"]["shapemorph (hierarchical)"]
    assert set(sm) == {"50", "200"} and all(r["setup_ms"] > 0 and r["frames_per_s"] > 0 for r in sm.values())
    noisy = doc["rows"]["shapemorph (hierarchical), noisy"]
    assert set(noisy) == {"50", "200"} and all(r["setup_ms"] > 0 for r in noisy.values())
    # Smooth and noisy set-up side by side in one cell per size.
    md = (tmp_path / "compare_speed.md").read_text()
    row = next(r for r in md.splitlines() if r.startswith("| shapemorph (hierarchical) |"))
    assert row.count(" / ") == 2, row
    assert all("error" not in r and r["peak_rss_mb"] > 0 for r in doc["large"].values())
    if PEERS_INSTALLED:
        assert all("error" not in r for r in doc["rows"]["flubber"].values())
        # Taking turns run by run: as many runs of each peer as of shapemorph.
        assert all(r["runs"] == sm[n]["runs"] for n, r in doc["rows"]["flubber"].items())


@pytest.mark.skipif(not PEERS_INSTALLED, reason="the JavaScript peers are not installed")
def test_peer_server_answers_jobs_in_turn():
    sys.path.insert(0, str(BENCHMARKS))
    try:
        from peer_runner import PeerServer
    finally:
        sys.path.remove(str(BENCHMARKS))
    square, triangle = [[0, 0], [1, 0], [1, 1], [0, 1]], [[0, 0], [2, 0], [1, 1]]
    job = {"peer": "flubber", "source": square, "target": triangle, "ts": [0, 0.5, 1]}
    with PeerServer() as server:
        first = server.run({**job, "repeat": 2, "warmup": 0, "collect": False})
        bad = server.run({"peer": "no such peer", "source": square, "target": triangle})
        again = server.run({**job, "repeat": 1})
    assert len(first["setup_runs_ms"]) == 2 and first["warmup_runs"] == 0 and "vertices" not in first
    assert "no such peer" in bad["error"]
    assert again["setup_ms"] > 0 and again["vertices"] >= 4  # the process survives an error

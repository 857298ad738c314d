"""Smoke runs of the benchmark scripts (tiny sizes), so that they do not rot.

The JavaScript peers run only where ``benchmarks/peers/node_modules`` exists
(``npm ci`` there) and ``node`` is on PATH; otherwise the scripts get
``--no-peers`` and CI stays fast and offline.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
BENCHMARKS = ROOT / "benchmarks"
BENCH = ROOT.parent / "shared" / "bench"
PEERS_INSTALLED = (BENCHMARKS / "peers" / "node_modules").is_dir() and shutil.which("node") is not None
PEER_FLAGS = [] if PEERS_INSTALLED else ["--no-peers"]


def _run(script: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, str(BENCHMARKS / script), "--quick", *PEER_FLAGS, *args],
        capture_output=True,
        text=True,
        timeout=300,
    )


@pytest.mark.skipif(not (BENCH / "pairs").is_dir(), reason="no shared bench beside the repository")
def test_quality_quick(tmp_path):
    pytest.importorskip("shapely")
    proc = _run("quality.py", "--bench", str(BENCH), "--out", str(tmp_path))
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


def test_compare_speed_quick(tmp_path):
    proc = _run("compare_speed.py", "--out", str(tmp_path))
    assert proc.returncode == 0, proc.stderr
    doc = json.loads((tmp_path / "compare_speed.json").read_text())
    sm = doc["rows"]["shapemorph (hierarchical)"]
    assert set(sm) == {"50", "200"} and all(r["setup_ms"] > 0 and r["frames_per_s"] > 0 for r in sm.values())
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

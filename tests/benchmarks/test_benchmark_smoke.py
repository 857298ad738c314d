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

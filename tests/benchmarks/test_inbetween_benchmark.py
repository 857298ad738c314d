"""The articulated-pair measures and the bookkeeping of ``benchmarks/inbetween.py``."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("shapely")

ROOT = Path(__file__).resolve().parents[2]
BENCHMARKS = ROOT / "benchmarks"
ARTIC = BENCHMARKS / "data" / "artic"


def _load(name: str, path: Path):
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    sys.path.insert(0, str(path.parent))  # the script imports its neighbours
    try:
        spec.loader.exec_module(mod)
    finally:
        sys.path.remove(str(path.parent))
    return mod


ib = _load("inbetween_benchmark", BENCHMARKS / "inbetween.py")
SQUARE = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)


def _circle(r: float, n: int = 400) -> np.ndarray:
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return r * np.column_stack([np.cos(t), np.sin(t)])


def test_iou_err_known_values():
    assert ib.iou_err(SQUARE, SQUARE) == pytest.approx(0, abs=1e-12)
    assert ib.iou_err(SQUARE + [0.5, 0], SQUARE) == pytest.approx(1 - 0.5 / 1.5)
    bowtie = np.array([[0, 0], [1, 1], [1, 0], [0, 1]], float)  # repaired: two triangles, half the square
    assert ib.iou_err(bowtie, SQUARE) == pytest.approx(0.5)
    assert ib.iou_err(SQUARE + 5, SQUARE) == pytest.approx(1)


def test_curve_err_known_values():
    assert ib.curve_err(_circle(1), _circle(1)) == pytest.approx(0, abs=1e-12)
    # Two concentric circles 0.1 apart, over the diagonal of the truth's box (2 sqrt 2).
    assert ib.curve_err(_circle(1.1), _circle(1)) == pytest.approx(0.1 / (2 * np.sqrt(2)), rel=2e-3)
    # Symmetric, and blind to where either outline starts.
    a, b = _circle(1.1) + [0.05, 0], _circle(1)
    assert ib.curve_err(np.roll(a, 37, axis=0), b) == pytest.approx(ib.curve_err(a, b), rel=1e-3)


def test_real_figures_leave_spin_undefined_when_the_vertex_count_changes():
    ts = np.linspace(0, 1, 5)
    frames = [_circle(1 + t, 40 if 0 < t < 1 else 50) for t in ts]
    fig = ib.real_figures(frames, ts, 0.0)
    assert fig["spin_deg"] is None and fig["jerk_ratio"] is None and fig["self_crossing"] == 0
    fig = ib.real_figures([_circle(1 + t, 40) for t in ts], ts, 0.0)
    assert fig["spin_deg"] == pytest.approx(0, abs=1e-9) and fig["jerk_ratio"] == pytest.approx(1, abs=1e-9)


def test_worst_pair_is_the_most_crossing_then_the_most_overshooting():
    per = {"a": {"self_crossing": 3, "overshoot": 0.1}, "b": {"self_crossing": 3, "overshoot": 0.5},
           "c": {"self_crossing": 1, "overshoot": 9.0}, "d": {"error": "failed"}}
    assert ib.worst_pair(per) == "b"
    assert ib.worst_pair({"d": {"error": "failed"}}) is None


_SHARED = next((a / "shared" / "bench" for a in ROOT.parents if (a / "shared" / "bench" / "inbetween.py").exists()), None)


@pytest.mark.skipif(_SHARED is None, reason="the reference in-between scorer is not beside the repository")
def test_articulated_measures_agree_with_the_reference():
    ref = _load("reference_inbetween", _SHARED / "inbetween.py")
    for p in sorted(d for d in ARTIC.iterdir() if d.is_dir())[::8]:
        truth = json.loads((p / "truth.json").read_text())
        S, T = ib.outer(p / "source.json"), ib.outer(p / "target.json")
        n = min(len(S), len(T))
        for t, G in zip(truth["t"], truth["polygons"]):
            F = (1 - t) * S[:n] + t * T[:n]  # any outline will do, crossing or not
            G = np.asarray(G, float)
            assert ib.iou_err(F, G) == pytest.approx(ref.iou_err(F, G), abs=1e-12)
            # The reference takes the edges at the nearest vertex only, this the edges at the four nearest.
            assert ib.curve_err(F, G) == pytest.approx(ref.curve_err(F, G), rel=1e-3)
            assert ib.curve_err(F, G) <= ref.curve_err(F, G) + 1e-15

"""``benchmarks/true_correspondence.py``: the interpolation alone, from the articulated pairs' true correspondence."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("shapely")

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"


def _load():
    path = BENCHMARKS / "true_correspondence.py"
    spec = importlib.util.spec_from_file_location("true_correspondence", path)
    mod = importlib.util.module_from_spec(spec)
    sys.path.insert(0, str(path.parent))
    try:
        spec.loader.exec_module(mod)
    finally:
        sys.path.remove(str(path.parent))
    return mod


tc = _load()


def test_exact_ends_from_the_true_correspondence():
    P = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]])
    Q = P @ np.array([[0.0, 1.0], [-1.0, 0.0]]) * 3.0 + 5.0
    for m in tc.METHODS:
        F = tc.frames(m, P, Q, np.array([0.0, 1.0]))
        assert np.allclose(F[0], P) and np.allclose(F[1], Q)


def test_straight_paths_beat_the_rigid_aware_reference_on_the_shipped_pairs():
    """Fed the true correspondence, the default's interpolation is closer to the true in-betweens than
    the true similarity removed and the rest blended linearly (0.043 in the benchmark sets' README)."""
    per = [tc.pair_errors(p) for p in tc.pair_dirs(BENCHMARKS / "data" / "artic")]
    assert len(per) == 40
    straight = np.array([e["straight"] for e in per])
    linear = np.array([e["linear"] for e in per])
    assert straight.mean() < 0.043
    assert np.quantile(straight, 0.9) < 0.072
    assert abs(linear.mean() - 0.098) < 0.002  # the README's figure for the plain blend: the measure agrees
    assert np.sum(straight < linear) >= 36


def test_cli_prints_the_table(capsys, tmp_path):
    assert tc.main(["--artic", str(tmp_path)]) == 1
    assert "no articulated pairs" in capsys.readouterr().err

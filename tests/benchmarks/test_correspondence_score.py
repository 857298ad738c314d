"""The correspondence scorer of ``benchmarks/correspondence_score.py``: known values, invariances, and
agreement with the reference scorer of the public sets where that is present beside the repository."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
PAIRS = ROOT / "benchmarks" / "data" / "pairs"
# The reference scorer of the public sets, in a shared/bench folder beside the repository (or higher up).
REFERENCE = next((a / "shared" / "bench" / "score.py" for a in ROOT.parents if (a / "shared" / "bench" / "score.py").exists()),
                 ROOT.parent / "shared" / "bench" / "score.py")


def _load(name: str, path: Path):
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


cs = _load("correspondence_score", ROOT / "benchmarks" / "correspondence_score.py")
PAIR_DIRS = sorted(p for p in PAIRS.iterdir() if (p / "truth.json").exists())
SQUARE = np.array([[0, 0], [4, 0], [4, 4], [0, 4]], float)
IDENTITY = np.array([[0.0, 0.0], [0.5, 0.5]])  # truth of a pair whose target is its source


def _on_truth(pair_dir: Path, step: int = 7):
    """Aligned sequences that are exactly true: the truth rows' points on source and target."""
    P, T, truth = cs.load_pair(pair_dir)
    rows = truth[::step]
    return P, T, truth, cs._points_at(P, rows[:, 0]), cs._points_at(T, rows[:, 1])


@pytest.mark.parametrize("pair_dir", PAIR_DIRS[::5], ids=lambda p: p.name)
def test_true_correspondence_scores_zero(pair_dir):
    P, T, truth, p, q = _on_truth(pair_dir)
    s = cs.score(P, T, truth, p, q)
    assert s["mean"] < 1e-9 and s["p90"] < 1e-9 and s["off_source"] < 1e-12


def test_a_shift_costs_its_length_over_the_diagonal():
    P, T, truth, p, q = _on_truth(PAIR_DIRS[0])
    shift = np.array([3.0, -4.0]) * 1e-3 * np.linalg.norm(np.ptp(T, axis=0))
    s = cs.score(P, T, truth, p, q + shift)
    assert s["mean"] == pytest.approx(5e-3, rel=1e-6) and s["p90"] == pytest.approx(5e-3, rel=1e-6)


def test_errors_are_weighted_by_the_source_length_each_vertex_stands_for():
    # Source = target = a 4 x 4 square; aligned vertices at three corners and the edge midpoint
    # (0, 2) -> half-edge weights 3, 2, 4, 3 of 12 (perimeter of p).
    p = np.array([[0, 0], [4, 0], [4, 4], [0, 2]], float)
    q = p.copy()
    q[1] += [0.0, np.sqrt(32) * 0.1]  # error 0.1 of the diagonal at the vertex of weight 4/16
    s = cs.score(SQUARE, SQUARE, IDENTITY, p, q)
    lengths = np.array([4, 4, np.hypot(4, 2), 2])
    w = 0.5 * (lengths + np.roll(lengths, 1))
    assert s["mean"] == pytest.approx(0.1 * w[1] / w.sum(), rel=1e-12)
    assert s["p90"] == pytest.approx(0.1) and s["off_source"] == 0


def test_invariant_to_the_start_of_the_aligned_sequences():
    P, T, truth, p, q = _on_truth(PAIR_DIRS[3])
    q = q + np.random.default_rng(1).normal(0, 0.02, q.shape) * np.ptp(T, axis=0)
    a, b = cs.score(P, T, truth, p, q), cs.score(P, T, truth, np.roll(p, 11, axis=0), np.roll(q, 11, axis=0))
    assert all(a[k] == pytest.approx(b[k], rel=1e-12, abs=1e-15) for k in a)


def test_off_source_sees_points_off_the_source():
    p = np.array([[0, 0], [4, 0], [5, 4], [0, 4]], float)  # (5, 4) is 1 off the square
    s = cs.score(SQUARE, SQUARE, IDENTITY, p, p)
    assert s["off_source"] == pytest.approx(1 / np.sqrt(32))


def test_aligned_sequences_must_match():
    with pytest.raises(ValueError, match="one shape"):
        cs.score(SQUARE, SQUARE, IDENTITY, SQUARE, SQUARE[:3])


@pytest.mark.skipif(not REFERENCE.exists(), reason="the reference scorer is not beside the repository")
def test_agrees_with_the_reference_scorer_on_every_pair():
    from shapemorph.correspond.match import match_features

    ref = _load("reference_score", REFERENCE)
    rng = np.random.default_rng(0)
    for d in PAIR_DIRS:
        P, T, truth = cs.load_pair(d)
        c = match_features(P, T)
        p, q = c.alignment.source, c.alignment.target
        noisy = q + rng.normal(0, 0.03, q.shape) * np.ptp(T, axis=0)
        for pp, qq in ((p, q), (p, noisy), (p[::-1], q), _on_truth(d, 3)[3:]):
            mine, theirs = cs.score(P, T, truth, pp, qq), ref.score(P, T, truth, pp, qq)
            assert set(mine) == set(theirs)
            for k in mine:
                assert abs(mine[k] - theirs[k]) <= 1e-9, (d.name, k)

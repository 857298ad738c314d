"""Correspondence cost (Eq. 6) and feature bounds."""

from __future__ import annotations

import numpy as np
import pytest

from shapemorph.correspond.cost import correspondence_cost, feature_bounds
from shapemorph.correspond.similarity import feature_similarity
from shapemorph.geometry import normalise_for_matching


def test_feature_bounds_closed():
    b = feature_bounds(np.array([2, 5, 9]), closed=True)
    assert b["lt"].tolist() == [[9, 2], [2, 5], [5, 9]]
    assert b["rt"].tolist() == [[2, 5], [5, 9], [9, 2]]
    assert b["lrt"].tolist() == [[9, 5], [2, 9], [5, 2]]
    # rt of point i is lt of point i + 1.
    assert np.array_equal(np.roll(b["lt"], -1, axis=0), b["rt"])


def test_feature_bounds_open():
    b = feature_bounds(np.array([0, 4, 7, 12]), closed=False)
    assert b["lt"].tolist() == [[0, 0], [0, 4], [4, 7], [7, 12]]
    assert b["rt"].tolist() == [[0, 4], [4, 7], [7, 12], [12, 12]]
    assert b["lrt"].tolist() == [[0, 4], [0, 7], [4, 12], [7, 12]]


def test_feature_bounds_rejects_unsorted():
    with pytest.raises(ValueError):
        feature_bounds(np.array([3, 1, 5]), closed=True)
    with pytest.raises(ValueError):
        feature_bounds(np.array([], dtype=int), closed=True)


def _blob(rng: np.random.Generator, n: int) -> np.ndarray:
    th = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False) + rng.uniform(0, 0.5 / n, n)
    r = 1.0 + 0.3 * np.sin(3 * th) + 0.15 * np.cos(5 * th + 1.0) + 0.05 * rng.standard_normal(n)
    return normalise_for_matching(np.column_stack([r * np.cos(th), r * np.sin(th)]))


def _similar_copy(points, angle, scale, shift, start):
    c, s = np.cos(angle), np.sin(angle)
    q = scale * points @ np.array([[c, s], [-s, c]]) + np.asarray(shift)
    return np.roll(q, -start, axis=0)  # vertex i of points is vertex i - start of q


@pytest.mark.parametrize("seed", range(4))
def test_true_pairs_cost_nothing_on_a_similar_copy(seed):
    rng = np.random.default_rng(seed)
    n = 240
    p1 = _blob(rng, n)
    angle, scale, start = rng.uniform(0.3, 2.5), rng.uniform(1.2, 2.0), int(rng.integers(1, n))
    p2 = _similar_copy(p1, angle, scale, rng.normal(size=2), start)
    idx1 = np.sort(rng.choice(n, 9, replace=False))
    mapped = (idx1 - start) % n
    idx2 = np.sort(mapped)
    truth = np.searchsorted(idx2, mapped)  # feature i of shape 1 is feature truth[i] of shape 2
    rows = np.arange(idx1.size)

    cost_v = correspondence_cost(p1, idx1, p2, idx2, (1.0, 0.0, 0.0))
    assert cost_v.shape == (9, 9)
    assert cost_v[rows, truth].max() < 1e-7
    off = np.ones_like(cost_v, dtype=bool)
    off[rows, truth] = False
    assert cost_v[off].min() > 1e-4

    # Orientation: the whole copy is rotated by `angle`.
    cost_r = correspondence_cost(p1, idx1, p2, idx2, (0.0, 1.0, 0.0))
    assert cost_r[rows, truth] == pytest.approx(3.0 * angle / np.pi, abs=1e-7)
    cost_r_ref = correspondence_cost(p1, idx1, p2, idx2, (0.0, 1.0, 0.0), theta_ref_rad=angle)
    assert cost_r_ref[rows, truth].max() < 1e-7
    cost_r_wrapped = correspondence_cost(p1, idx1, p2, idx2, (0.0, 1.0, 0.0), theta_ref_rad=angle - 2 * np.pi)
    assert np.allclose(cost_r_wrapped, cost_r_ref, atol=1e-12)

    # Size: every feature is scaled by `scale`.
    cost_s = correspondence_cost(p1, idx1, p2, idx2, (0.0, 0.0, 1.0))
    assert cost_s[rows, truth] == pytest.approx(3.0 * (1.0 - 1.0 / scale), abs=1e-7)


def _extract(points, start, end, closed):
    n = len(points)
    if closed and end <= start:
        end += n
    return points[np.arange(start, end + 1) % n]


def _reference_cost(p1, idx1, p2, idx2, weights, closed, theta_ref):
    """Eq. 6 term by term with feature_similarity and the documented open-curve rule."""
    n1, n2 = len(idx1), len(idx2)

    def features(points, idx, i):
        prev = idx[i - 1] if (closed or i > 0) else None
        nxt = idx[(i + 1) % len(idx)] if (closed or i < len(idx) - 1) else None
        lt = _extract(points, prev, idx[i], closed) if prev is not None else None
        rt = _extract(points, idx[i], nxt, closed) if nxt is not None else None
        if closed:
            lrt = _extract(points, prev, nxt, closed)
        else:
            lo = idx[i] if prev is None else prev
            hi = idx[i] if nxt is None else nxt
            lrt = _extract(points, lo, hi, closed) if hi > lo else None
        return [lt, rt, lrt]

    out = np.zeros((n1, n2))
    for i in range(n1):
        fi = features(p1, idx1, i)
        for j in range(n2):
            fj = features(p2, idx2, j)
            for a, b in zip(fi, fj):
                if a is None or b is None:
                    continue
                sim = feature_similarity(a, b)
                r = abs(np.angle(np.exp(1j * (sim.theta_rad - theta_ref)))) / np.pi
                if sim.r == 1.0 and sim.theta_rad == 0.0:  # degeneracy guard
                    r = 1.0
                out[i, j] += weights[0] * sim.v + weights[1] * r + weights[2] * sim.s
    return out


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("closed", [True, False])
def test_cost_matches_term_by_term_reference(seed, closed):
    rng = np.random.default_rng(50 + seed)
    p1, p2 = _blob(rng, int(rng.integers(20, 60))), _blob(rng, int(rng.integers(20, 60)))
    idx1 = np.sort(rng.choice(len(p1), int(rng.integers(1, 7)), replace=False))
    idx2 = np.sort(rng.choice(len(p2), int(rng.integers(1, 7)), replace=False))
    weights = tuple(rng.uniform(0.0, 1.0, 3))
    theta_ref = float(rng.uniform(-3.0, 3.0))
    got = correspondence_cost(p1, idx1, p2, idx2, weights, closed, theta_ref_rad=theta_ref)
    want = _reference_cost(p1, idx1, p2, idx2, weights, closed, theta_ref)
    assert np.allclose(got, want, atol=1e-9, rtol=0.0)


def test_cost_is_linear_in_weights():
    rng = np.random.default_rng(3)
    p1, p2 = _blob(rng, 50), _blob(rng, 45)
    idx1, idx2 = np.array([3, 15, 30, 41]), np.array([0, 9, 22, 33, 40])
    parts = [correspondence_cost(p1, idx1, p2, idx2, w) for w in np.eye(3)]
    w = (0.5, 2.0, 0.25)
    assert np.allclose(correspondence_cost(p1, idx1, p2, idx2, w), sum(wi * c for wi, c in zip(w, parts)))


def test_cost_rejects_bad_arguments():
    rng = np.random.default_rng(4)
    p = _blob(rng, 30)
    idx = np.array([1, 10, 20])
    with pytest.raises(ValueError):
        correspondence_cost(p, idx, p, idx, (1.0, -1.0, 0.0))
    with pytest.raises(ValueError):
        correspondence_cost(p, idx, p, np.array([1, 40]))
    with pytest.raises(ValueError):
        correspondence_cost(p, np.array([10, 1]), p, idx)

"""Tests for shapemorph.geometry.intersect against shapely's is_simple."""

import numpy as np
import pytest
import shapely

from shapemorph.geometry.intersect import crosses_itself


@pytest.mark.parametrize(
    "points, closed, expected",
    [
        ([[0, 0], [1, 0], [1, 1], [0, 1]], True, False),
        ([[0, 0], [1, 1], [1, 0], [0, 1]], True, True),  # bow tie
        ([[0, 1], [2, 3], [3, 0], [1, 2], [0, 0]], True, True),  # a vertex on another edge
        ([[0, 0], [2, 0], [1, 0], [1, 1]], True, True),  # a spike folding back on itself
        ([[0, 0], [1, 0], [1, 1], [0, 0]], False, False),  # an open loop ending where it starts
        ([[0, 0], [2, 0], [2, 1], [1, -1]], False, True),
        ([[0, 0], [1, 0], [0, 1]], True, False),
    ],
)
def test_known_cases(points, closed, expected):
    assert crosses_itself(np.array(points, float), closed) is expected


def test_agrees_with_shapely_on_random_polylines():
    rng = np.random.default_rng(7)
    for trial in range(1500):
        n = int(rng.integers(3, 25))
        # Grid points make touching and collinear overlaps common; floats, proper crossings.
        p = rng.integers(0, 4, (n, 2)).astype(float) if trial % 2 else rng.random((n, 2))
        p = p[np.r_[True, np.any(np.diff(p, axis=0) != 0, axis=1)]]
        closed = trial % 3 != 0
        while closed and len(p) > 1 and np.all(p[-1] == p[0]):
            p = p[:-1]
        if len(p) < 3:
            continue
        simple = (shapely.LinearRing(p) if closed else shapely.LineString(p)).is_simple
        assert crosses_itself(p, closed, chunk_pairs=5) is (not simple), (closed, p.tolist())


def test_scale_does_not_matter():
    bow = np.array([[0, 0], [1, 1], [1, 0], [0, 1]], float)
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    for s in (1e-300, 1e300):
        assert crosses_itself(bow * s) and not crosses_itself(square * s)


def test_large_simple_outline_is_fast():
    import time

    t = np.linspace(0, 2 * np.pi, 200_000, endpoint=False)
    r = 1 + 0.3 * np.sin(7 * t)
    started = time.perf_counter()
    assert not crosses_itself(np.column_stack([r * np.cos(t), r * np.sin(t)]))
    assert time.perf_counter() - started < 5.0

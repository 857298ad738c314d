"""Tests for shapemorph.correspond.segments: prediction along pins, segments, and the per-segment DP."""

import itertools

import numpy as np
import pytest

from shapemorph.correspond.segments import PIN_REACH, pin_prediction, segment_of, segment_pairs
from shapemorph.correspond.skip_dp import open_skip_dp


def test_prediction_runs_through_the_pins():
    f = pin_prediction(np.array([0.1, 0.6]), np.array([0.9, 0.2]), True)
    np.testing.assert_allclose(f(np.array([0.1, 0.6, 0.35, 0.85])), [0.9, 0.2, 0.05, 0.55])
    one = pin_prediction(np.array([0.2]), np.array([0.5]), True)
    np.testing.assert_allclose(one(np.array([0.0, 0.9])), [0.3, 0.2])
    line = pin_prediction(np.array([0.0, 0.5, 1.0]), np.array([0.0, 0.8, 1.0]), False)
    np.testing.assert_allclose(line(np.array([0.25, 0.75])), [0.4, 0.9])


def _cyclic_gap(x, y):
    return np.abs(np.mod(np.asarray(x) - np.asarray(y) + 0.5, 1.0) - 0.5)


@pytest.mark.parametrize("pin_a, pin_b, reading", [(0.2, 0.5, 0.27), (0.95, 0.1, 0.2), (0.05, 0.93, 0.9), (0.7, 0.669, 0.0)])
def test_a_single_pin_bends_the_reading_near_itself_and_leaves_the_far_side_to_it(pin_a, pin_b, reading):
    f = pin_prediction(np.array([pin_a]), np.array([pin_b]), True, reading)
    np.testing.assert_allclose(_cyclic_gap(f(np.array([pin_a])), pin_b), 0.0, atol=1e-12)
    u = np.mod(pin_a + np.linspace(PIN_REACH, 1.0 - PIN_REACH, 41), 1.0)  # farther than the reach from the pin
    np.testing.assert_allclose(_cyclic_gap(f(u), np.mod(u + reading, 1.0)), 0.0, atol=1e-12)
    # Order-preserving: the prediction advances by one whole turn, never backwards.
    v = np.mod(pin_a + np.linspace(0.0, 1.0, 2001), 1.0)
    steps = np.mod(np.diff(f(v)) + 0.5, 1.0) - 0.5
    assert (steps >= -1e-12).all() and abs(steps.sum() - 1.0) < 1e-9
    # Between the pin and the reach, the offset moves linearly from the pin's to the reading's.
    half = np.mod(pin_a + 0.5 * PIN_REACH, 1.0)
    pin_off, read_off = np.mod(pin_b - pin_a + 0.5, 1.0) - 0.5, np.mod(reading + 0.5, 1.0) - 0.5
    want = np.mod(half + 0.5 * (pin_off + read_off), 1.0)
    np.testing.assert_allclose(_cyclic_gap(f(np.array([half])), want), 0.0, atol=1e-12)


@pytest.mark.parametrize("a, b", [([0.1, 0.4, 0.7], [0.3, 0.55, 0.95]), ([0.1, 0.2], [0.32, 0.41])])
def test_two_or_more_pins_are_interpolated_between_themselves_reading_or_not(a, b):
    a, b = np.array(a), np.array(b)
    u = np.linspace(0, 1, 33)
    np.testing.assert_array_equal(pin_prediction(a, b, True, 0.2)(u), pin_prediction(a, b, True)(u))


def test_a_reading_that_would_break_the_pins_order_is_not_used():
    # The reading puts the far side before the pin's own target: left out, the pin's shift stays.
    f = pin_prediction(np.array([0.2]), np.array([0.5]), True, 0.8)
    g = pin_prediction(np.array([0.2]), np.array([0.5]), True)
    u = np.linspace(0, 1, 29)
    np.testing.assert_allclose(_cyclic_gap(f(u), g(u)), 0.0, atol=1e-12)


def test_segments_of_a_closed_and_an_open_sequence():
    np.testing.assert_array_equal(segment_of(7, np.array([5, 2]), True), [0, 0, -1, 1, 1, -1, 0])
    np.testing.assert_array_equal(segment_of(5, np.array([0, 2, 4]), False), [-1, 0, -1, 1, -1])


def _brute(cost, rows, cols, skip):
    """Best matching with the pins as fixed pairs, by enumeration over each segment."""
    n1, n2 = cost.shape
    best = None
    free_r = [r for r in range(n1) if r not in rows]
    free_c = [c for c in range(n2) if c not in cols]
    seg_r = segment_of(n1, rows, True)
    seg_c = segment_of(n2, cols, True)
    candidates = [(r, c) for r in free_r for c in free_c if seg_r[r] == seg_c[c]]
    for k in range(len(candidates) + 1):
        for combo in itertools.combinations(candidates, k):
            rs, cs = [r for r, _ in combo], [c for _, c in combo]
            if len(set(rs)) < k or len(set(cs)) < k:
                continue
            ok = True
            for s in range(len(rows)):  # order within each segment, from its first pin
                inside = sorted(((r - rows[s]) % n1, (c - cols[s]) % n2) for r, c in combo if seg_r[r] == s)
                if any(b[1] <= a[1] for a, b in zip(inside, inside[1:])):
                    ok = False
            if not ok:
                continue
            total = sum(cost[r, c] for r, c in combo) + skip * (len(free_r) - k + len(free_c) - k)
            if best is None or total < best[0] - 1e-12:
                best = (total, sorted(combo))
    return best


def test_segment_pairs_equal_the_exhaustive_constrained_optimum():
    rng = np.random.default_rng(3)
    for _ in range(6):
        cost = rng.uniform(0, 1, (7, 6))
        rows, cols = np.array([1, 4]), np.array([5, 2])
        got = segment_pairs(cost, rows, cols, True, lambda sub: open_skip_dp(sub, 0.45, 0.45)[1])
        pins = {(1, 5), (4, 2)}
        inner = sorted(tuple(map(int, p)) for p in got if tuple(p) not in pins)
        total = sum(cost[r, c] for r, c in inner) + 0.45 * (5 - len(inner) + 4 - len(inner))
        best = _brute(cost, rows, cols, 0.45)
        assert abs(total - best[0]) < 1e-9
        assert pins <= {tuple(map(int, p)) for p in got}

"""Normalisation for matching: the bounding-box rule and the rotation-invariant variant."""

import numpy as np
import pytest

from shapemorph.geometry.normalise import normalise_for_matching, normalise_invariant


def rot(a):
    return np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])


def blob(n=200, seed=7):
    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(0, 2 * np.pi, n))
    r = 1 + 0.3 * np.cos(3 * t + 1) + 0.1 * rng.random(n)
    return np.c_[r * np.cos(t) * 2, r * np.sin(t)] + [5, -3]


@pytest.mark.parametrize("closed", [True, False])
def test_invariant_to_rotation_scale_translation_and_start(closed):
    p = blob()
    base = normalise_invariant(p, closed)
    for a in np.random.default_rng(1).uniform(0, 2 * np.pi, 8):
        moved = p @ rot(a).T * 7.5 + [3, 1e3]
        np.testing.assert_allclose(normalise_invariant(moved, closed) @ rot(a), base, atol=1e-12)
    if closed:
        np.testing.assert_allclose(normalise_invariant(np.roll(p, 37, axis=0)), np.roll(base, 37, axis=0), atol=1e-12)


def test_invariant_to_vertices_added_on_edges():
    p = blob(60)
    s = np.linspace(0, 1, 5)[:-1]
    dense = np.vstack([a + np.outer(s, b - a) for a, b in zip(p, np.roll(p, -1, axis=0))])
    np.testing.assert_allclose(normalise_invariant(dense)[::4], normalise_invariant(p), atol=1e-12)


def test_fits_a_unit_box_and_keeps_the_diameter_in_range():
    for seed in range(10):
        q = normalise_invariant(blob(seed=seed))
        d = np.sqrt(((q[:, None] - q[None]) ** 2).sum(-1)).max()
        assert 0.5 - 1e-12 <= d <= 1 + 1e-12
        assert np.linalg.norm(q, axis=1).max() == pytest.approx(0.5)


def test_the_bounding_box_rule_changes_with_rotation():
    p = blob()
    a = np.pi / 4
    turned = normalise_for_matching(p @ rot(a).T) @ rot(a)
    assert np.abs(turned - normalise_for_matching(p)).max() > 1e-3


@pytest.mark.parametrize("scale", [1e300, 1e-300])
def test_invariant_normalisation_at_extreme_scales(scale):
    p = blob()
    np.testing.assert_allclose(normalise_invariant(p * scale), normalise_invariant(p), atol=1e-12)

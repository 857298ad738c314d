"""Behaviour of both matchers on shapes whose true correspondence is known."""

import numpy as np
import pytest

from shapemorph.correspond.match import match_features
from shapemorph.params import MatchParams


def rot(deg):
    a = np.deg2rad(deg)
    return np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])


def densify(poly, per_edge):
    out = []
    for a, b in zip(poly, np.roll(poly, -1, axis=0)):
        for s in np.linspace(0, 1, per_edge, endpoint=False):
            out.append(a + s * (b - a))
    return np.array(out)


def star(n=5, inner=0.45, per_edge=6):
    t = np.linspace(0, 2 * np.pi, 2 * n, endpoint=False) + np.pi / 2
    r = np.where(np.arange(2 * n) % 2 == 0, 1.0, inner)
    return densify(np.c_[r * np.cos(t), r * np.sin(t)], per_edge)


def arrow():
    """An asymmetric polygon with 7 clear corners."""
    poly = np.array([[0, 0], [3, 0], [3, -1], [5, 1], [3, 3], [3, 2], [0, 2]], float)
    return densify(poly, 8), np.arange(7) * 8


def transformed(points, deg, scale, shift, start):
    q = points @ rot(deg).T * scale + shift
    return np.roll(q, -start, axis=0)


def image_index(i, start, n):
    return (i - start) % n


@pytest.mark.parametrize("matcher", ["default", "paper"])
@pytest.mark.parametrize("deg, scale, start", [(35, 1.7, 5), (-60, 0.5, 23), (170, 3.0, 40)])
def test_corners_pair_with_their_images_on_a_similar_copy(matcher, deg, scale, start):
    P, corners = arrow()
    Q = transformed(P, deg, scale, [4, -7], start)
    c = match_features(P, Q, matcher=matcher, weights=(1, 0, 0))
    expected = {(int(i), image_index(int(i), start, len(P))) for i in corners}
    got = {tuple(map(int, p)) for p in c.input_pairs()}
    assert expected <= got, (sorted(expected - got), sorted(got))
    # Alignment: vertex k of one corresponds to vertex k of the other.
    np.testing.assert_allclose(c.alignment.target, c.alignment.source @ rot(deg).T * scale + [4, -7], atol=1e-9)


def test_default_matcher_reads_a_rotated_star_as_the_least_motion():
    P = star()
    Q = transformed(P, 10, 1.0, [0, 0], 7)
    c = match_features(P, Q)
    tips = np.arange(0, len(P), 12)  # outer tips
    got = dict(map(tuple, c.input_pairs().tolist()))
    for i in tips:
        assert got.get(int(i)) == image_index(int(i), 7, len(P))
    np.testing.assert_allclose(c.alignment.target, c.alignment.source @ rot(10).T, atol=1e-9)


def test_default_matcher_on_a_rotated_ellipse_follows_the_rotation():
    t = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    P = np.c_[2 * np.cos(t), np.sin(t)]
    Q = np.roll(P @ rot(20).T, 31, axis=0)
    c = match_features(P, Q)
    assert c.pairs.shape[0] >= 3
    err = np.linalg.norm(c.alignment.target - c.alignment.source @ rot(20).T, axis=1).max()
    assert err < 0.05


@pytest.mark.parametrize("matcher", ["default", "paper"])
@pytest.mark.parametrize("n", [64, 500])
def test_featureless_shapes_still_get_three_pairs(matcher, n):
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    for P in (np.c_[np.cos(t), np.sin(t)], np.c_[1.3 * np.cos(t), np.sin(t)]):
        c = match_features(P, 2 * P[::-1], matcher=matcher)
        assert c.pairs.shape[0] >= 3
        assert c.alignment.source.shape == c.alignment.target.shape


def test_default_matcher_survives_a_spurious_bump():
    P, corners = arrow()
    Q = P.copy()
    # One extra bump in the middle of the long bottom edge of the copy.
    bump_at = 4
    Q = np.insert(Q, bump_at + 1, [[1.5 + 0.0625, -0.25]], axis=0)
    Q = transformed(Q, 25, 1.3, [1, 1], 0)
    c = match_features(P, Q)
    got = dict(map(tuple, c.input_pairs().tolist()))
    for i in corners:
        j = int(i) if i <= bump_at else int(i) + 1
        assert got.get(int(i)) == j


def test_open_curves_pair_their_endpoints():
    x = np.linspace(0, 4, 41)
    P = np.c_[x, np.where(x < 2, 0, x - 2)]  # an L-ish bend at x=2
    Q = P @ rot(30).T * 2
    for matcher in ("default", "paper"):
        c = match_features(P, Q, closed=False, matcher=matcher)
        pairs = c.input_pairs().tolist()
        assert pairs[0] == [0, 0] and pairs[-1] == [40, 40]
        assert [20, 20] in pairs


def test_match_does_not_mutate_inputs_and_reports_input_indices():
    P, _ = arrow()
    Q = transformed(P, 20, 1.0, [0, 0], 3)[::-1].copy()  # clockwise copy
    P0, Q0 = P.copy(), Q.copy()
    c = match_features(P, Q)
    np.testing.assert_array_equal(P, P0)
    np.testing.assert_array_equal(Q, Q0)
    for i, j in c.input_pairs():
        # each pair's points really are in the caller's arrays at those indices
        assert np.allclose(Q[j], P[i] @ rot(20).T, atol=1e-9)


def test_parameters_are_validated():
    from shapemorph.errors import InvalidShapeError

    with pytest.raises(InvalidShapeError):
        MatchParams(weights=(0, 0, 0))
    with pytest.raises(InvalidShapeError):
        MatchParams(matcher="magic")
    P, _ = arrow()
    with pytest.raises(InvalidShapeError):
        match_features(P, P, alpha_max_deg=200)


@pytest.mark.parametrize("closed", [True, False])
@pytest.mark.parametrize("seed", range(8))
def test_uncomputed_far_pairs_change_no_match(monkeypatch, seed, closed):
    """The default matcher skips the similarity of pairs its prior rules out: the same pairs result."""
    import shapemorph.correspond.match as match_module

    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(0, 2 * np.pi, int(rng.integers(80, 400))))
    r = 1 + 0.3 * np.cos(int(rng.integers(3, 8)) * t) + 0.05 * rng.standard_normal(t.size)
    P = np.column_stack([r * np.cos(t), r * np.sin(t)])
    Q = densify(star(int(rng.integers(4, 9))), 3) @ rot(rng.uniform(0, 360)).T * rng.uniform(0.5, 2)
    params = MatchParams(skip_cost=float(rng.uniform(0.05, 0.5)))
    seen = []
    real = match_module._worth_computing

    def spy(*args):
        seen.append(real(*args))
        return seen[-1]

    monkeypatch.setattr(match_module, "_worth_computing", spy)
    got = match_features(P, Q, closed=closed, params=params)
    monkeypatch.setattr(match_module, "_worth_computing", lambda penalty, *a: np.ones(penalty.shape, bool))
    want = match_features(P, Q, closed=closed, params=params)
    np.testing.assert_array_equal(got.pairs, want.pairs)
    np.testing.assert_array_equal(got.alignment.source, want.alignment.source)
    assert len(seen) == 1 and seen[0].shape == (got.source_features.size, got.target_features.size)


def _shipped_pair(name):
    import json
    from pathlib import Path

    d = Path(__file__).resolve().parents[2] / "benchmarks" / "data" / "real" / name
    return [np.asarray(json.loads((d / f"{end}.json").read_text())["contours"][0], float) for end in ("source", "target")]


def test_the_prior_widens_with_the_misfit_of_its_reading():
    from dataclasses import replace

    from shapemorph.correspond.match import MAX_MISFIT_SIGMA, prior_width
    from shapemorph.correspond.prior import global_alignment

    P, Q = _shipped_pair("glyph_L_dejavusans__glyph_one_dejavusans")
    g = global_alignment(P, Q)
    params = MatchParams()
    assert prior_width(params, g) == pytest.approx(params.misfit_sigma * np.sqrt(g.residual))
    assert prior_width(params, g) > params.prior_sigma
    # A close copy keeps prior_sigma; a wider prior_sigma asked for wins.
    assert prior_width(params, replace(g, residual=0.0)) == params.prior_sigma
    assert prior_width(params, replace(g, residual=(params.prior_sigma / params.misfit_sigma) ** 2 * 0.99)) == params.prior_sigma
    assert prior_width(replace(params, misfit_sigma=0.0), g) == params.prior_sigma
    assert prior_width(replace(params, prior_sigma=0.5), g) == 0.5
    widths = [prior_width(params, replace(g, residual=r)) for r in np.linspace(0.0, 1.0, 21)]
    assert np.all(np.diff(widths) >= 0.0)
    # At most MAX_MISFIT_SIGMA; rotation="none" holds the prediction at prior_sigma.
    assert max(widths) == prior_width(params, replace(g, residual=1.0)) == MAX_MISFIT_SIGMA
    assert prior_width(replace(params, rotation="none"), g) == params.prior_sigma


def test_two_different_glyphs_pair_the_corners_they_share():
    # The L's foot and the 1's base end in the same square bar end; their outlines differ too
    # much for the arc-length prediction to place it within prior_sigma, and the prior widens.
    L, one = _shipped_pair("glyph_L_dejavusans__glyph_one_dejavusans")
    c = match_features(L, one)
    P, Q = c.source.points, c.target.points

    def bar_end(points):  # the two corners at the right end of the bottom bar (y = 0 is the baseline)
        right = np.flatnonzero(points[:, 0] > points[:, 0].max() - 1.0)
        low = right[np.argmin(points[right, 1])]
        high = right[np.argmax(points[right, 1])]
        return int(low), int(high)

    pairs = {tuple(p) for p in c.pairs.tolist()}
    for s, t in zip(bar_end(P), bar_end(Q)):
        assert (s, t) in pairs

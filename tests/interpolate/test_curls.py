"""Small loops cut out of in-between outlines; the default morph cuts them instead of untangling."""

from __future__ import annotations

import numpy as np
import pytest

import shapemorph
from shapemorph.geometry.intersect import crosses_itself, find_crossings
from shapemorph.interpolate.curls import CURL_SHARE, cut_curls, cut_frame_curls

SQUARE = np.array([(0.0, 0.0), (100.0, 0.0), (100.0, 100.0), (0.0, 100.0)])


def _curled(size=0.3, at=50.0):
    """A square whose bottom edge curls over into a small loop of the given size at x = at."""
    bottom = [(0.0, 0.0), (at - 2 * size, 0.0), (at + 2 * size, 0.0), (at + 3 * size, 2 * size),
              (at, 3 * size), (at - size, -size), (at + 5 * size, -0.5 * size), (at + 10 * size, 0.0)]
    return np.array(bottom + [(100.0, 0.0), (100.0, 100.0), (0.0, 100.0)])


def _keyhole(width=1.0, neck=5.0, radius=6.0, tilt=2.0, n=40):
    """A square with a round bay on its bottom edge, reached through a narrow neck."""
    half = width / 2
    d = np.arcsin(half / radius)
    centre = np.array([50.0 + tilt, neck + radius * np.cos(d)])
    a = np.linspace(1.5 * np.pi - d, -0.5 * np.pi + d, n)[1:-1]
    pts = [(0.0, 0.0)] + [(x, 0.0) for x in np.linspace(5, 50 - half, 8)]
    pts += [(50 - half, y) for y in np.linspace(1, neck, 4)]
    pts += [tuple(centre + radius * np.array([np.cos(t), np.sin(t)])) for t in a]
    pts += [(50 + half, y) for y in np.linspace(neck, 1, 4)]
    pts += [(x, 0.0) for x in np.linspace(50 + half, 95, 8)] + [(100.0, 0.0), (100.0, 100.0), (0.0, 100.0)]
    return np.array(pts)


def test_an_outline_that_does_not_cross_itself_is_left_alone():
    assert cut_curls(SQUARE) is None
    assert cut_curls(_keyhole()) is None


def test_a_small_loop_is_cut_at_its_crossing_and_nothing_else_moves():
    P = _curled()
    assert crosses_itself(P)
    C = cut_curls(P)
    assert C is not None and C.shape == P.shape
    assert not crosses_itself(C)
    moved = np.flatnonzero(np.any(C != P, axis=1))
    x = find_crossings(P)
    np.testing.assert_array_equal(moved, np.arange(x.first[0] + 1, x.second[0] + 1))  # the loop's vertices only
    # ... laid on a chord across the crossing, no wider than the loop
    assert np.abs(C[moved] - x.points[0]).max() <= 0.5 * np.ptp(P[moved], axis=0).max() + 1e-12


def _loop_share(P):
    """Length of the first crossing's loop (from the crossing along the edges and back) over the outline's."""
    x = find_crossings(P)
    i, j, X = x.first[0], x.second[0], x.points[0]
    length = np.hypot(*np.diff(P, axis=0, append=P[:1]).T)
    s = np.concatenate([[0.0], np.cumsum(length)])
    return (np.hypot(*(P[i + 1] - X)) + s[j] - s[i + 1] + np.hypot(*(P[j] - X))) / s[-1]


def test_a_long_loop_is_a_fold_and_is_left_alone():
    # A bow tie: the loop holds half the outline; a thin one too, though its crossing edges are close.
    assert cut_curls(np.array([(0.0, 0.0), (10.0, 10.0), (10.0, 0.0), (0.0, 10.0)])) is None
    assert cut_curls(np.array([(0.0, 0.0), (100.0, 1.0), (100.0, 0.0), (0.0, 1.0)])) is None
    # A curl over the share is moved less the longer it is, and not at all from twice the share.
    moves = []
    for size in (0.3, 0.45, 0.55, 0.65, 0.9):
        P = _curled(size)
        C = cut_curls(P)
        moves.append(0.0 if C is None else float(np.abs(C - P).max()) / size)
        if _loop_share(P) >= 2 * CURL_SHARE:
            assert C is None
    shares = [_loop_share(_curled(size)) for size in (0.3, 0.45, 0.55, 0.65, 0.9)]
    assert shares[0] < CURL_SHARE < shares[2] < 2 * CURL_SHARE < shares[-1]
    assert moves[0] > 0.0 and moves[-1] == 0.0
    assert all(a >= b for a, b in zip(moves[1:], moves[2:]))  # fading out with the length
    assert cut_curls(_curled(0.9), share=shares[-1] + 1e-9) is not None


def test_a_loop_just_forming_moves_the_outline_by_no_more_than_its_size():
    """Frames stay continuous in time: the cut of a loop of size e moves vertices by O(e)."""
    for size in (1e-1, 1e-3, 1e-6):
        P = _curled(size)
        C = cut_curls(P)
        assert C is not None and not crosses_itself(C)
        assert np.abs(C - P).max() <= 6 * size


def test_the_cut_does_not_depend_on_where_the_outline_starts():
    P = _curled()
    C = cut_curls(P)
    for k in range(1, P.shape[0]):  # some starts put the loop across the end of the array
        np.testing.assert_allclose(cut_curls(np.roll(P, -k, axis=0)), np.roll(C, -k, axis=0), atol=1e-12)


def test_open_curves_and_repeated_vertices():
    P = _curled()
    open_cut = cut_curls(P[:8], closed=False, share=0.1)  # the loop is a larger share of this short curve
    assert open_cut is not None and not crosses_itself(open_cut, closed=False)
    R = np.insert(P, 4, P[3], axis=0)  # a vertex repeated inside the loop
    C = cut_curls(R)
    assert C is not None and C.shape == R.shape
    np.testing.assert_array_equal(C[4], C[3])
    np.testing.assert_allclose(np.delete(C, 4, axis=0), cut_curls(P), atol=1e-12)


def test_frames_are_cut_contour_by_contour():
    a, b = _curled(), SQUARE + [40.0, 40.0]  # the square overlaps the curled one: that is not a curl
    frame = np.vstack([a, b])
    splits = (0, a.shape[0], a.shape[0] + b.shape[0])
    out = cut_frame_curls(np.stack([frame, frame]), splits, (True, True))
    for f in out:
        assert not crosses_itself(f[: splits[1]])
        np.testing.assert_array_equal(f[splits[1]:], b)
    only_second = cut_frame_curls(frame[None].copy(), splits, (True, True), contours=[1])
    np.testing.assert_array_equal(only_second[0], frame)


@pytest.mark.parametrize("tilt, radius", [(1.0, 5.0), (1.0, 6.0), (0.5, 6.0)])
def test_the_default_morph_cuts_small_curls_instead_of_blending_towards_the_frames(tilt, radius):
    """A bay pinching shut curls the straight paths; the default keeps them, with the curls cut."""
    S, T = SQUARE, _keyhole(tilt=tilt, radius=radius)
    ts = np.linspace(0.0, 1.0, 41)
    m = shapemorph.morph(S, T, tangent_warp=False)  # the tangent warp pairs the bay so that it does not curl
    straight = m._straight(ts)
    assert sum(crosses_itself(f) for f in straight[1:-1]) >= 5  # they curl ...
    assert m.untangle_weight == 0.0  # ... and stay straight paths ...
    F = m.frames(ts)
    assert sum(crosses_itself(f) for f in F[1:-1]) <= 1  # ... with the curls cut
    np.testing.assert_array_equal(F[0], m.source)
    np.testing.assert_array_equal(F[-1], m.target)
    # The cuts are small (a vertex moves no further than the loop's stretch of outline), and only
    # where the straight paths curl.
    curled = np.array([crosses_itself(f) for f in straight])
    np.testing.assert_array_equal(F[~curled], straight[~curled])
    length = np.hypot(*np.diff(straight, axis=1, append=straight[:, :1]).transpose(2, 0, 1)).sum(axis=1)
    assert np.all(np.abs(F - straight).max(axis=(1, 2)) <= CURL_SHARE * length)


def test_a_loop_moves_only_as_far_as_parts_its_crossing_edges():
    """Edge (0, 0) -> (1 + e, 0) just reaches past the edge x = 1: a small share of the way parts them."""
    from shapemorph.interpolate.curls import _least_parting

    last, after, last_to = np.array([1.0, 1.0]), np.array([1.0, -1.0]), np.array([1.0, -0.1])
    before, first_to = np.array([0.0, 0.0]), np.array([0.9, 0.0])
    shares = []
    for poke in (1e-3, 1e-2, 5e-2):
        first = np.array([1.0 + poke, 0.0])
        share = _least_parting(before, first, first_to, last, last_to, after)
        moved = first + share * (first_to - first)
        assert moved[0] < 1.0  # parted ...
        assert share <= 2 * poke / 0.1 + 1e-12  # ... within twice the least share that does
        shares.append(share)
    assert shares == sorted(shares)


@pytest.mark.parametrize("scale", [2.0**-1000, 1e-300, 3e5, 1e300])
def test_the_cut_scales_with_the_outline(scale):
    P = _curled()
    np.testing.assert_allclose(cut_curls(P * scale) / scale, cut_curls(P), rtol=0, atol=1e-12)


def test_a_loop_drawn_into_the_inputs_is_kept_all_the_way():
    """Only loops that neither end has are cut: a shape morphing into itself stands still."""
    A = _curled()
    m = shapemorph.morph(A, A.copy())
    F = m.frames(np.linspace(0.0, 1.0, 11))
    np.testing.assert_allclose(F, np.broadcast_to(A, F.shape), rtol=0, atol=1e-9 * 100)
    # An open stroke with a loop in it, moved and stretched: the loop travels with it.
    stroke = np.array([(0, 0), (25, 0), (50.5, 0), (50.5, 0.5), (50.2, 0.5), (50.2, -0.3), (75, -0.3), (100, -0.3)],
                      dtype=float)
    target = stroke * [1.1, 1.0] + [3.0, 2.0]
    m = shapemorph.morph(stroke, target)
    F = m.frames(np.linspace(0.0, 1.0, 11))
    assert all(crosses_itself(f, closed=False) for f in F)


def test_a_loop_crossing_on_a_vertex_is_cut_too():
    P = _curled()
    x = find_crossings(P)
    on_vertex = np.insert(P, x.first[0] + 1, x.points[0], axis=0)  # a vertex exactly where the edges cross
    assert crosses_itself(on_vertex)
    C = cut_curls(on_vertex)
    assert C is not None and not crosses_itself(C)


def test_a_cut_that_would_make_a_long_crossing_is_not_made():
    """A thin spit of the outline passes close by the crossing of a small loop: cutting the loop
    would fold the spit across the cut, so the outline is left as it is."""
    side = 300.0
    P = np.array([(-5, 0), (1, 0), (1, 2), (-1, 2), (-1, 0.2), (0, -1), (side / 2, -1), (side / 2, -0.03),
                  (-0.79, -0.025), (side / 2, -0.02), (side / 2, side), (-side / 2, side), (-side / 2, 0)], dtype=float)
    before = find_crossings(P)
    assert len(before) == 1
    C = cut_curls(P)
    after = find_crossings(P if C is None else C)
    assert set(zip(after.first.tolist(), after.second.tolist())) <= set(zip(before.first.tolist(), before.second.tolist()))


@pytest.mark.parametrize("pair", ["state_idaho__state_kentucky", "state_california__state_colorado"])
def test_a_coast_with_many_overlapping_curls_is_cut_without_blending(pair):
    """Two shipped state pairs whose coasts curl in loops that overlap one another: the cut takes
    them in turn (more rounds than four), so the straight paths need no blend towards the frames."""
    import json
    from pathlib import Path

    from shapemorph.measures import crossing_frames

    folder = Path(__file__).resolve().parents[2] / "benchmarks" / "data" / "real" / pair
    S, T = (np.asarray(json.loads((folder / f"{side}.json").read_text())["contours"][0], float)
            for side in ("source", "target"))
    m = shapemorph.morph(S, T)
    assert m.untangle_weight == 0.0
    frames = m.frames(np.linspace(0.0, 1.0, 41))
    assert not np.asarray(crossing_frames(list(frames))).any()

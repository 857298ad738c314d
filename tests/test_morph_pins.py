"""Pins through the whole morph: exact at the ends, one vertex in every frame, contours paired, re-runnable."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

import shapemorph
from shapemorph.errors import InvalidShapeError

DATA = Path(__file__).resolve().parents[1] / "benchmarks" / "data"
TS = np.linspace(0.0, 1.0, 17)


def real(name):
    d = DATA / "real" / name
    return shapemorph.read(d / "source.json"), shapemorph.read(d / "target.json")


def assert_pins_hold(m, pins_given=None):
    F = m.frames(TS)
    assert F.shape[1] == m.n_vertices
    for pin in m.pins:
        np.testing.assert_array_equal(F[0, pin.row], pin.source)
        np.testing.assert_array_equal(F[-1, pin.row], pin.target)
        assert pin.row in set(m.frame_anchors.tolist())  # a frame vertex, moved as one
        steps = np.hypot(*np.diff(F[:, pin.row], axis=0).T)
        assert steps.max() < 0.2 * max(m.source_shape.diagonal, m.target_shape.diagonal)  # a path, no jump


def star_and_heart():
    return shapemorph.example_shape("star"), shapemorph.example_shape("heart")


@pytest.mark.parametrize("method", shapemorph.METHODS)
@pytest.mark.parametrize("matcher", ["default", "paper"])
def test_pins_are_exact_in_every_frame_single_contour(method, matcher):
    a, b = star_and_heart()
    pins = [((0.0, 1.0), (0.99, 0.34)), ((0.45, -0.6), (0.0, 0.33))]
    m = shapemorph.morph(a, b, pins=pins, method=method, matcher=matcher)
    assert [p.name for p in m.pins] == ["pin 1", "pin 2"]
    assert_pins_hold(m)
    rows = [p.row for p in m.pins]
    assert len(set(rows)) == 2
    # The pinned points are matched pairs of the correspondence.
    corr = m.correspondence
    pairs = {(tuple(corr.source.points[i]), tuple(corr.target.points[j])) for i, j in corr.pairs}
    assert {(p.source, p.target) for p in m.pins} <= pairs


def test_a_pin_changes_the_reading_and_nothing_else_moves_the_pinned_point():
    a, b = star_and_heart()
    auto = shapemorph.morph(a, b)
    m = shapemorph.morph(a, b, pins=[((0.0, 1.0), (0.0, -0.9))])  # the star's top tip onto the heart's bottom
    assert not np.array_equal(auto.target, m.target)
    assert_pins_hold(m)


def test_pins_on_shapes_of_several_contours_pair_the_contours():
    src, tgt = real("glyph_B_dejavusans__glyph_eight_dejavusans")
    auto = shapemorph.morph(src, tgt)
    assert auto.contour_pairs == [(0, 0), (1, 1), (2, 2)]
    # A point of the source's upper counter onto the target's lower one: the counters swap.
    p = tuple(src.contours[1][3])
    q = tuple(tgt.contours[2][10])
    m = shapemorph.morph(src, tgt, pins=[(p, q), (tuple(src.contours[0][0]), tuple(tgt.contours[0][40]))])
    assert sorted(m.contour_pairs) == [(0, 0), (1, 2), (2, 1)]
    assert_pins_hold(m)
    assert {p.source_contour for p in m.pins} == {0, 1}


def test_hole_pins_hold_in_every_frame():
    def ring(n, r, c=(0.0, 0.0), cw=False):
        t = np.linspace(0, 2 * np.pi, n, endpoint=False)
        p = r * np.c_[np.cos(t), np.sin(t)] + c
        return p[::-1] if cw else p

    src = [ring(60, 3), ring(24, 1, cw=True)]
    tgt = [ring(50, 3.5), ring(30, 1.2, (0.3, 0), cw=True)]
    m = shapemorph.morph(src, tgt, pins=[((1.0, 0.0), (0.3, 1.2)), ((0.0, -3.0), (3.5, 0.0))])
    assert_pins_hold(m)
    k = m.layout.splits
    hole_rows = [p.row for p in m.pins if p.source_contour == 1]
    assert all(k[1] <= r < k[2] for r in hole_rows)


def test_pins_on_open_curves():
    x = np.linspace(0, 1, 30)
    src = np.c_[x, 0.2 * np.sin(3 * x)]
    tgt = np.c_[x * 2, 0.5 * x * x]
    m = shapemorph.morph(src, tgt, closed=False, pins=[((0.3, 0.2), (1.6, 0.3))])
    assert_pins_hold(m)


def test_contradicting_pins_give_a_clear_error():
    a, b = star_and_heart()
    with pytest.raises(InvalidShapeError, match="pin 1 and pin 3 fall on one point of the source"):
        shapemorph.morph(a, b, pins=[((0, 1), (0.99, 0.34)), ((0.45, -0.6), (0, 0.33)), ((0, 1), (0, -0.9))])


def test_pins_written_to_json_rerun_the_same_morph(tmp_path):
    a, b = star_and_heart()
    m = shapemorph.morph(a, b, pins=[((0.01, 0.9), (0.9, 0.3))])
    doc_path = m.save(tmp_path / "m.json", frames=5)
    doc = json.loads(Path(doc_path).read_text())
    (pin,) = doc["pins"]
    assert pin["source"] == list(m.pins[0].source) and pin["row"] == m.pins[0].row
    again = shapemorph.morph(a, b, pins=[(pin["source"], pin["target"])])
    np.testing.assert_array_equal(again.frames(TS), m.frames(TS))


# ---------------------------------------------------------------- one or two pins fix a reading

sys.path.insert(0, str(DATA.parent))
from correspondence_score import _points_at, _project, _true_params, load_pair, score  # noqa: E402


def _pin_worst(P, T, truth, m):
    """The pin a user would place: where the morph is furthest from the truth, onto the true image."""
    up = _project(P, m.source)
    ut = _true_params(truth, up)
    err = np.hypot(*(m.target - _points_at(T, ut)).T)
    w = int(np.argmax(err))
    return tuple(_points_at(P, up[w : w + 1])[0]), tuple(_points_at(T, ut[w : w + 1])[0])


@pytest.mark.parametrize("pair, n_pins, factor", [
    ("aligned_icon_airplane_tabler", 1, 4.0),
    ("posed_icon_tree_pine_mdi", 2, 3.0),
    ("posed_icon_tree_ph", 2, 2.5),
    ("posed_icon_snail_mdi", 1, 2.5),  # one pin alone does not shift the rest of the outline off its reading
])
def test_one_or_two_pins_fix_the_worst_part_of_a_reading(pair, n_pins, factor):
    P, T, truth = load_pair(DATA / "pairs" / pair)
    m = shapemorph.morph(P, T)
    errors = [score(P, T, truth, m.source, m.target)["mean"]]
    pins = []
    for _ in range(n_pins):
        pins.append(_pin_worst(P, T, truth, m))
        m = shapemorph.morph(P, T, pins=pins)
        errors.append(score(P, T, truth, m.source, m.target)["mean"])
    assert errors[-1] * factor < errors[0], errors


@pytest.mark.parametrize("tip", range(5))
def test_a_pin_that_asks_for_another_reading_is_followed_all_round(tip):
    # The heart's cleft pinned onto each tip of the star in turn: the star turns by whole tips.
    from shapemorph.measures import end_turn_deg

    heart, star = shapemorph.example_shape("heart"), shapemorph.example_shape("star")
    H, S = np.asarray(heart), np.asarray(star)
    tips = S[np.argsort(-np.hypot(*(S - S.mean(axis=0)).T))[:5]]
    m = shapemorph.morph(heart, star, pins=[(tuple(H[0]), tuple(tips[tip]))])
    F = m.frames(np.array([0.0, 1.0]))
    turn = end_turn_deg(F[0], F[1])
    assert min(abs(turn - 72.0 * k) for k in range(-2, 3)) < 2.0, turn
    assert len(m.pairs) >= 5


def test_a_pin_where_the_matcher_was_right_leaves_the_other_pairs_alone():
    # The README's pin: the raised figure's hand onto its hand, which the matcher already pairs.
    src, tgt = shapemorph.example_shape("person_arms_down"), shapemorph.example_shape("person_arms_up")
    free = shapemorph.morph(src, tgt)
    pinned = shapemorph.morph(src, tgt, pins=[((-2.8, 5.9), (-3, 13.6))])

    def pair_points(m):
        c = m.correspondence
        P, Q = np.asarray(c.source.points), np.asarray(c.target.points)
        return {(tuple(P[i]), tuple(Q[j])) for i, j in c.pairs}

    kept = pair_points(free) & pair_points(pinned)
    assert len(kept) >= len(pair_points(free)) - 1, (pair_points(free) - kept)


def test_one_pin_turns_a_symmetric_star_by_one_tip():
    from shapemorph.measures import rotation_deg

    sys.path.insert(0, str(DATA.parents[1] / "examples"))
    from pins import star_pin

    a, b, pin = star_pin()
    auto = shapemorph.morph(a, b)
    m = shapemorph.morph(a, b, pins=[pin])
    assert abs(rotation_deg(auto.frames(TS))[-1]) < 10.0
    assert abs(abs(rotation_deg(m.frames(TS))[-1]) - 72.0) < 12.0
    assert_pins_hold(m)

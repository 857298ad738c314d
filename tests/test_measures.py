"""Tests for shapemorph.measures: known values, invariances, and agreement with shapely."""

from __future__ import annotations

import dataclasses
import importlib.util
import json
import re
import time
from pathlib import Path

import numpy as np
import pytest
import shapely

from shapemorph.errors import InvalidShapeError
from shapemorph.measures import (
    contour_layout,
    crossing_frames,
    folded_triangles,
    format_report,
    jerk_ratio,
    report,
    rotation_deg,
    spin_deg,
    step_ratios,
    total_turning,
    turning_excess,
    turning_overshoot,
)

TS = np.linspace(0, 1, 41)
SQUARE = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)


def _rot(theta: float) -> np.ndarray:
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s], [s, c]])


def _blob(n: int = 200, lobes: int = 5, amp: float = 0.3, phase: float = 0.0) -> np.ndarray:
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    r = 1 + amp * np.sin(lobes * t + phase)
    return np.column_stack([r * np.cos(t), r * np.sin(t)])


def _lerp(a: np.ndarray, b: np.ndarray, ts: np.ndarray = TS) -> np.ndarray:
    return (1 - ts)[:, None, None] * a + ts[:, None, None] * b


def _rotating(P: np.ndarray, total_deg: float, ts: np.ndarray = TS, shift=(3.0, -1.0)) -> np.ndarray:
    return np.stack([P @ _rot(np.radians(total_deg) * t).T + np.multiply(shift, t) for t in ts])


# ----------------------------------------------------------------------------- spin
@pytest.mark.parametrize("angle", [30.0, -75.0, 200.0])
def test_a_pure_rotation_spins_by_its_angle(angle):
    F = _rotating(_blob(), angle)
    np.testing.assert_allclose(rotation_deg(F), angle * TS, atol=1e-9)  # unwrapped past 180
    assert spin_deg(F) == pytest.approx(abs(angle), abs=1e-9)
    assert spin_deg(F, expected_turn_deg=angle) == pytest.approx(0, abs=1e-9)
    # Turning the wrong way is all spin; turning too far, the excess.
    assert spin_deg(F, expected_turn_deg=-angle) == pytest.approx(abs(angle), abs=1e-9)
    assert spin_deg(F, expected_turn_deg=angle / 2) == pytest.approx(abs(angle) / 2, abs=1e-9)


def test_spin_sees_a_turn_that_comes_back():
    # Out to 40 degrees and back: the ends agree, the frames do not.
    P = _blob()
    F = np.stack([P @ _rot(np.radians(40) * np.sin(np.pi * t)).T for t in TS])
    assert spin_deg(F) == pytest.approx(40, abs=1e-6)


# ----------------------------------------------------------------------------- turning
def test_a_linear_blend_of_two_squares_does_not_overshoot():
    big = 3 * SQUARE @ _rot(0.3).T + [5, 2]  # another square: larger, turned, moved
    F = _lerp(SQUARE, big)
    np.testing.assert_allclose(total_turning(F), 2 * np.pi, rtol=1e-12)
    assert turning_overshoot(F, TS) == pytest.approx(0, abs=1e-12)


def test_a_wobble_overshoots():
    # A circle to a circle through a five-lobed star: the middle turns more than both ends.
    circle = _blob(amp=0.0)
    F = np.stack([_blob(amp=0.25 * np.sin(np.pi * t)) for t in TS])
    assert np.all(turning_excess(F, TS)[[0, -1]] == 0)
    assert turning_overshoot(F, TS) > 0.5
    assert turning_overshoot(_lerp(circle, 2 * circle), TS) == pytest.approx(0, abs=1e-9)


def test_turning_of_open_polylines_and_several_contours():
    ell = np.array([[0, 0], [2, 0], [2, 1]], float)
    zig = np.array([[0, 0], [1, 1], [2, 0], [3, 1]], float)
    F = np.concatenate([ell, zig, SQUARE + 5])[None]
    lay = contour_layout(11, [3, 7], closed=[False, False, True])
    assert total_turning(F, lay)[0] == pytest.approx(np.pi / 2 + np.pi + 2 * np.pi)
    straight = np.array([[[0, 0], [1, 0], [2, 0]], [[0, 0], [1, 0.5], [2, 0]], [[0, 0], [1, 0], [2, 0]]], float)
    ex = turning_excess(straight, [0, 0.5, 1], contour_layout(3, closed=False))
    assert ex[0] == 0 and np.isinf(ex[1])


def test_frames_may_change_their_vertex_count_where_no_correspondence_is_needed():
    t = np.linspace(0, 2 * np.pi, 60, endpoint=False)
    eight = np.column_stack([np.sin(t), np.sin(t) * np.cos(t)])
    frames = [SQUARE, _blob(50, amp=0.0), eight, 2 * SQUARE]
    assert crossing_frames(frames).tolist() == [False, False, True, False]
    np.testing.assert_allclose(total_turning(frames)[[0, 1, 3]], 2 * np.pi)
    assert turning_excess(frames, [0, 0.3, 0.6, 1])[2] > 0.4  # the eight turns about 3 pi
    with pytest.raises(InvalidShapeError):
        total_turning(frames, contour_layout(4))


def test_repeated_points_do_not_add_turning():
    P = np.array([[0, 0], [1, 0], [1, 0], [1, 1], [0, 1]], float)
    assert total_turning(P[None])[0] == pytest.approx(2 * np.pi)


# ----------------------------------------------------------------------------- crossings
def test_a_figure_eight_crosses_itself():
    t = np.linspace(0, 2 * np.pi, 60, endpoint=False)
    eight = np.column_stack([np.sin(t), np.sin(t) * np.cos(t)])
    circle = np.column_stack([np.cos(t), np.sin(t)])
    F = _lerp(circle, eight, np.array([0.0, 0.5, 1.0]))
    assert crossing_frames(F).tolist() == [False, False, True]
    # Open, from the top of one loop: the crossing is in the middle of the polyline.
    assert crossing_frames(np.roll(eight, 15, axis=0)[None], contour_layout(60, closed=False)).tolist() == [True]


def test_two_contours_that_overlap_are_flagged():
    a, b = _blob(80), _blob(80) * 0.5
    lay = contour_layout(160, [80])
    frames = np.stack([np.concatenate([a, b + [dx, 0]]) for dx in (3.0, 1.0, 0.0)])
    assert crossing_frames(frames, lay).tolist() == [False, True, False]  # apart, overlapping, nested
    # Nested outer contours fill over each other: seen once the layout says both are outer.
    lay_outer = contour_layout(160, [80], parents=[-1, -1])
    assert crossing_frames(frames, lay_outer).tolist() == [False, True, True]


def test_a_hole_moved_outside_its_parent_is_flagged():
    outer, hole = _blob(80), _blob(40, amp=0.1)[::-1] * 0.3
    lay = contour_layout(120, [(0, 80), (80, 120)], parents=[-1, 0])
    frames = np.stack([np.concatenate([outer, hole + [dx, 0]]) for dx in (0.0, 0.6, 3.0)])
    assert crossing_frames(frames, lay).tolist() == [False, True, True]  # inside, through the edge, out
    # Without parents only the crossing itself is seen.
    assert crossing_frames(frames, contour_layout(120, [80])).tolist() == [False, True, False]


def test_islands_and_holes_nest_as_the_layout_says():
    # A ring (outer + hole) with an island in the hole, and the island's own hole.
    sq = SQUARE - 0.5
    contours = [8 * sq, 6 * sq[::-1], 4 * sq, 2 * sq[::-1]]
    F = np.concatenate(contours)[None]
    good = contour_layout(16, [4, 8, 12], parents=[-1, 0, -1, 2])
    assert not crossing_frames(F, good)[0]
    assert crossing_frames(F, contour_layout(16, [4, 8, 12], parents=[-1, 0, -1, 0]))[0]  # hole 3 is in the island


def test_crossings_agree_with_shapely_on_random_polygons():
    rng = np.random.default_rng(5)
    frames, expected = [], []
    for _ in range(300):
        n = 24
        ang = np.sort(rng.random(n)) * 2 * np.pi
        r = 1 + rng.normal(0, 0.25, n)
        P = np.column_stack([r * np.cos(ang), r * np.sin(ang)])
        swap = rng.integers(0, n, int(rng.integers(0, 3)))  # a few vertices out of angular order
        P[swap] = P[(swap + 2) % n]
        P = P + rng.normal(0, 1e-3, P.shape)
        frames.append(P)
        expected.append(not shapely.LinearRing(P).is_simple)
    got = crossing_frames(np.stack(frames))
    assert got.tolist() == expected and 0.2 < np.mean(expected) < 0.8


def test_crossings_of_several_contours_agree_with_shapely():
    rng = np.random.default_rng(8)
    seen = set()
    for _ in range(200):
        parts = [_blob(30, lobes=int(rng.integers(2, 6)), amp=0.3) * rng.uniform(0.3, 1) + rng.uniform(-1.5, 1.5, 2)
                 for _ in range(3)]
        rings = [shapely.LinearRing(p) for p in parts]
        expected = any(rings[i].intersects(rings[j]) for i in range(3) for j in range(i + 1, 3))
        seen.add(expected)
        assert crossing_frames(np.concatenate(parts)[None], contour_layout(90, [30, 60]))[0] == expected
    assert seen == {True, False}


def test_crossings_are_fast_on_large_frames():
    ts = np.linspace(0, 1, 41)
    F = np.stack([_blob(4000, lobes=7, amp=0.3 * (1 - t) + 0.1) for t in ts])
    crossing_frames(F[:2])
    started = time.perf_counter()
    assert not crossing_frames(F).any()
    assert time.perf_counter() - started < 1.0


# ----------------------------------------------------------------------------- meshes
def test_a_flipped_triangle_counts():
    V0 = np.array([[0, 0], [1, 0], [0, 1], [1, 1]], float)
    tri = np.array([[0, 1, 2], [1, 3, 2]])
    flipped = V0.copy()
    flipped[3] = [-0.5, -0.5]  # vertex 3 crosses edge 1-2: triangle 1 turns over
    flat = V0.copy()
    flat[3] = [0.5, 0.5]  # on edge 1-2: triangle 1 degenerate
    moved = V0 @ _rot(2.0).T * 7 + 3  # a similarity folds nothing
    assert folded_triangles(np.stack([V0, flipped, flat, moved]), tri).tolist() == [0, 1, 1, 0]
    assert folded_triangles(np.stack([V0, V0[:, ::-1]]), tri).tolist() == [0, 2]  # a mirror folds all


def test_a_triangle_degenerate_at_the_start_counts_everywhere():
    V = np.array([[[0, 0], [1, 0], [2, 0]], [[0, 0], [1, 1], [2, 0]]], float)
    assert folded_triangles(V, [[0, 1, 2]]).tolist() == [1, 1]
    with pytest.raises(InvalidShapeError):
        folded_triangles(V, [[0, 1, 3]])
    with pytest.raises(InvalidShapeError):
        folded_triangles(V, [[0.0, 1.0, 2.0]])


# ----------------------------------------------------------------------------- pacing
def test_an_evenly_paced_morph_has_jerk_ratio_one_and_a_jump_is_large():
    F = _lerp(_blob(), 2 * _blob(phase=1.0) + 4)
    np.testing.assert_allclose(step_ratios(F, TS), 1.0, rtol=1e-9)
    jumped = F.copy()
    jumped[20] += 1.0  # one frame off by ten steps' length (a step is 0.14)
    r = step_ratios(jumped, TS)
    assert jerk_ratio(jumped, TS) > 8 and np.argsort(r)[-2:].tolist() in ([19, 20], [20, 19])


def test_jerk_ratio_is_near_one_for_a_smooth_rotation_and_ignores_uneven_times():
    ts = np.sort(np.r_[0, 1, np.random.default_rng(2).random(39)])
    assert jerk_ratio(_rotating(_blob(), 90, ts, shift=(0, 0)), ts) == pytest.approx(1, abs=0.01)
    # Turning while moving: each vertex's speed changes smoothly, by a third at most here.
    assert jerk_ratio(_rotating(_blob(), 90, ts), ts) < 1.5
    still = np.repeat(_blob()[None], 5, axis=0)
    assert jerk_ratio(still, np.linspace(0, 1, 5)) == 1.0


def test_a_resting_vertex_that_jumps_is_seen():
    F = _lerp(_blob(), _blob() + 3)
    F[:, 0] = F[0, 0]  # vertex 0 rests...
    F[21:, 0] += 1.0  # ...then jumps once
    assert jerk_ratio(F, TS) > 10


# ----------------------------------------------------------------------------- invariances
def test_measures_ignore_similarities_and_the_start_vertex():
    F = np.stack([_blob(amp=0.2 + 0.1 * np.sin(np.pi * t), phase=2 * t) for t in TS])
    G = np.roll(F @ _rot(1.0).T * 1e-3 + 7, 13, axis=1)
    a, b = report(F, TS), report(G, TS)
    for field in ("spin_deg", "overshoot", "jerk_ratio", "n_crossing"):
        assert getattr(a, field) == pytest.approx(getattr(b, field), rel=1e-7, abs=1e-9), field


# ----------------------------------------------------------------------------- report
def test_report_gathers_the_measures_and_is_frozen():
    F = _rotating(_blob(), 60, shift=(0, 0))
    tri = np.array([[0, 50, 100], [0, 100, 150]])
    r = report(F, TS, expected_turn_deg=45, mesh_frames=F, triangles=tri)
    assert r.spin_deg == pytest.approx(15) and r.overshoot == pytest.approx(0, abs=1e-9)
    assert r.n_crossing == 0 and r.n_inbetween == 39 and r.max_folded == 0 and r.n_triangles == 2
    assert r.jerk_ratio == pytest.approx(1, abs=1e-3)
    with pytest.raises(dataclasses.FrozenInstanceError):
        r.spin_deg = 0.0
    with pytest.raises(ValueError):
        r.rotation_deg[0] = 1.0
    text = format_report(r)
    assert "spin" in text and "15.0 deg" in text and "0 of 39" in text and "0 of 2" in text
    assert len(text.splitlines()) == 6


def _table(text):
    """The first line of a formatted report, and ``{measure: (value, detail)}`` of its rows."""
    head, *lines = text.splitlines()
    rows = {}
    for line in lines:
        name, value, detail = re.split(r"\s{2,}", line.strip(), maxsplit=2)
        rows[name] = (value, detail)
    return head, rows


def test_format_report_rounds_noise_to_zero_and_prints_ranges_low_to_high():
    still = np.stack([_blob()] * 5)  # rotations of exactly 0, or float noise around it
    ts = np.linspace(0, 1, 5)
    head, rows = _table(format_report(report(still, ts, expected_turn_deg=-2.84217e-14)))
    assert head == "5 frames, t = 0 .. 1; 1 contour, 200 vertices"
    assert rows["spin"] == ("0 deg", "rotation 0 .. 0 deg, allowed 0 .. 0")
    assert rows["turning overshoot"][0] == "0"
    # A turn of -1.80355 degrees asked for: the range from the lower end.
    F = _rotating(_blob(), -1.80355, ts, shift=(0, 0))
    _, rows = _table(format_report(report(F, ts, expected_turn_deg=-1.80355)))
    assert rows["spin"] == ("0 deg", "rotation -1.8 .. 0 deg, allowed -1.8 .. 0 (largest at t = 1)")
    _, rows = _table(format_report(report(F, ts, expected_turn_deg=12.25)))
    assert rows["spin"] == ("1.8 deg", "rotation -1.8 .. 0 deg, allowed 0 .. 12.2 (largest at t = 1)")


def test_format_report_says_none_for_no_folds_and_counts_the_frames_with_some():
    F = np.stack([SQUARE] * 5)
    ts = np.linspace(0, 1, 5)
    tri = np.array([[0, 1, 2], [0, 2, 3]])
    _, rows = _table(format_report(report(F, ts, mesh_frames=F, triangles=tri)))
    assert rows["folded triangles"] == ("0 of 2", "none in any frame")
    flipped = F.copy()
    flipped[2, 2] = [-1.0, -1.0]  # frame 2 (t = 0.5) turns both triangles over
    flipped[3, 2] = [0.5, -0.2]  # frame 3 (t = 0.75) only the first
    folded = folded_triangles(flipped, tri)
    assert folded.tolist() == [0, 0, 2, 1, 0]
    head, rows = _table(format_report(report(flipped, ts, mesh_frames=flipped, triangles=tri),
                                      sampling="measured on 5 frames"))
    assert head == "measured on 5 frames; 1 contour, 4 vertices"
    assert rows["folded triangles"] == ("2 of 2", "most at t = 0.5, in 2 of 3 in-between frames")


def test_format_report_names_the_crossing_frames():
    t = np.linspace(0, 2 * np.pi, 60, endpoint=False)
    circle = np.column_stack([np.cos(t), np.sin(t)])
    eight = np.column_stack([np.sin(t), np.sin(t) * np.cos(t)])
    ts = np.linspace(0, 1, 5)
    F = np.stack([circle, eight, eight, circle, circle])
    r = report(F, ts)
    assert r.n_crossing == 2 and "at t = 0.25, 0.5" in format_report(r)


@pytest.mark.parametrize(
    "call",
    [
        lambda: report(np.zeros((2, 4, 2)), [0, 1]),
        lambda: report(np.zeros((3, 4, 3)), [0, 0.5, 1]),
        lambda: report(np.full((3, 4, 2), np.nan), [0, 0.5, 1]),
        lambda: report(np.zeros((3, 4, 2)), [0, 1, 0.5]),
        lambda: report(np.zeros((3, 4, 2)), [0, 0.5, 1], layout=contour_layout(5)),
        lambda: report(np.zeros((3, 4, 2)), [0, 0.5, 1], triangles=[[0, 1, 2]]),
        lambda: contour_layout(6, [(0, 4), (3, 6)]),
        lambda: contour_layout(6, [2]),
        lambda: contour_layout(6, [3], closed=[True]),
        lambda: contour_layout(8, [4], parents=[0, -1]),
        lambda: contour_layout(12, [4, 8], parents=[-1, 0, 1]),
        lambda: contour_layout(8, [4], parents=[-1]),
        lambda: contour_layout(8, [[[0]]]),
    ],
)
def test_bad_input_is_refused(call):
    with pytest.raises(InvalidShapeError):
        call()


def test_layout_from_offsets_and_ranges():
    a = contour_layout(10, [4, 7], closed=[True, False, True], parents=[-1, -1, 0])
    b = contour_layout(10, [(0, 4), (4, 7), (7, 10)], closed=(True, False, True), parents=(-1, -1, 0))
    assert a == b and a.n_contours == 3 and a.ranges[1] == (4, 7)
    assert contour_layout(5).ranges == ((0, 5),)


# ----------------------------------------------------------------------------- the public definitions
_SHARED = next((a / "shared" / "bench" for a in Path(__file__).resolve().parents if (a / "shared" / "bench" / "inbetween.py").exists()), None)


@pytest.mark.skipif(_SHARED is None, reason="the reference in-between scorer is not beside the repository")
def test_agrees_with_the_reference_definitions_on_the_real_pairs():
    spec = importlib.util.spec_from_file_location("reference_inbetween", _SHARED / "inbetween.py")
    ref = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ref)
    import shapemorph

    data = Path(__file__).resolve().parents[1] / "benchmarks" / "data" / "real"
    rotated = json.loads((data / "rotated.json").read_text())
    for p in sorted(d for d in data.iterdir() if d.is_dir())[::3]:
        F = shapemorph.morph(ref.load(p / "source.json"), ref.load(p / "target.json"), method="linear").frames(TS)
        e = rotated.get(p.name, 0.0)
        assert spin_deg(F, expected_turn_deg=e) == pytest.approx(ref.spin_deg(list(F), e), abs=1e-9)
        assert turning_overshoot(F, TS) == pytest.approx(ref.overshoot(list(F)), abs=1e-9)
        assert int(crossing_frames(F)[1:-1].sum()) == ref.self_int(list(F))

"""``rotation`` holds at every stage of a morph: several contours, contour pairs the user gives, pins, open curves.

The turn of a morph is measured on its frames, as the report does: the
least-squares rotation of each frame (or of one contour's rows) onto frame 0
through the vertex correspondence.
"""

import json
import subprocess
import sys

import numpy as np
import pytest

import shapemorph
from shapemorph.correspond.contours import ContourMatchParams
from shapemorph.correspond.prior import UPRIGHT_CONE_DEG
from shapemorph.examples import example_shape
from shapemorph.measures import end_turn_deg, rotation_deg

TS = np.linspace(0.0, 1.0, 21)
CONE = UPRIGHT_CONE_DEG + 1e-9


def rot(deg):
    a = np.deg2rad(deg)
    return np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])


def heart_with_holes():
    """A heart with two small hearts cut out, placed asymmetrically: a turn cannot hide in them."""
    heart = example_shape("heart")
    lo, hi = heart.min(0), heart.max(0)
    size = float(np.max(hi - lo))
    small = (heart - heart.mean(0))[::-1]
    return [heart, 0.2 * small + lo + [0.32 * size, 0.55 * size], 0.12 * small + lo + [0.66 * size, 0.6 * size]]


def turned(contours, deg, scale=1.3, shift=(2.0, 1.0)):
    return [scale * c @ rot(deg).T + np.asarray(shift) for c in contours]


def turns(m, ts=TS):
    """Rotation of every frame onto frame 0, of the whole frame and of each contour's rows (degrees)."""
    F = m.frames(ts)
    sp = m.layout.splits
    return rotation_deg(F), [rotation_deg(F[:, sp[k]:sp[k + 1]]) for k in range(m.n_contours)]


def dense(poly, n=12):
    poly = np.asarray(poly, float)
    return np.vstack([a + (b - a) * s for a, b in zip(poly, np.roll(poly, -1, 0))
                      for s in np.linspace(0, 1, n, endpoint=False)])


SQUARE = dense([[0, 0], [1, 0], [1, 1], [0, 1]])
TRIANGLE = dense([[0, 0], [1.2, 0], [0.3, 1.1]])


def swapped():
    """A square and a triangle side by side, and the same two that have swapped places."""
    return [SQUARE, TRIANGLE + [2, 0.3]], [SQUARE + [2, 0.3], TRIANGLE]


# --------------------------------------------------------------------------- several contours
@pytest.mark.parametrize("pairs", [None, [(0, 0), (1, 1), (2, 2)]])
def test_none_keeps_a_turned_copy_of_several_contours_upright(pairs):
    src = heart_with_holes()
    tgt = turned(src, 100.0)
    m = shapemorph.morph(src, tgt, rotation="none", contour_pairs=pairs)
    assert abs(np.rad2deg(m.contours.similarity.rotation_rad)) <= CONE
    whole, per = turns(m)
    # The upright reading: the frames do not turn the shape over (they used to turn it by 100).
    assert np.abs(whole).max() < 10.0
    assert max(np.abs(r).max() for r in per) < 20.0
    for mode in ("auto", "free"):  # a turned copy: it turns, as one piece
        whole, per = turns(shapemorph.morph(src, tgt, rotation=mode, contour_pairs=pairs))
        assert whole[-1] == pytest.approx(100.0, abs=1.0)
        assert np.all(np.diff(whole) > -1e-6) and whole.max() <= 100.0 + 1.0


def test_contour_params_follow_the_morphs_rotation_unless_they_say_otherwise():
    src = heart_with_holes()
    tgt = turned(src, 100.0)
    m = shapemorph.morph(src, tgt, rotation="none", contour_params=ContourMatchParams(unmatched_cost=2.0))
    assert abs(np.rad2deg(m.contours.similarity.rotation_rad)) <= CONE
    m = shapemorph.morph(src, tgt, rotation="none", contour_params=ContourMatchParams(rotation="free"))
    assert np.rad2deg(m.contours.similarity.rotation_rad) == pytest.approx(100.0, abs=1.0)
    assert ContourMatchParams().rotation is None and ContourMatchParams().rotation_mode == "auto"


# --------------------------------------------------------------------------- forced contour pairs
@pytest.mark.parametrize("mode", ["none", "auto"])
def test_contours_paired_across_the_shape_stay_upright(mode):
    """The user's pairs say which contour goes where, not that the shape turns."""
    src, tgt = swapped()
    m = shapemorph.morph(src, tgt, contour_pairs=[(0, 0), (1, 1)], rotation=mode, method="hierarchical")
    sim = m.contours.similarity
    assert abs(np.rad2deg(sim.rotation_rad)) <= CONE
    assert sim.scale == pytest.approx(1.0, rel=0.02)  # was 0: the held fit collapsed the shape
    whole, per = turns(m)
    for r in per:  # each contour keeps its orientation in every frame
        assert np.abs(r).max() <= CONE
    # The arrangement turns by half a turn (the ends ask for it), steadily and no further.
    end = end_turn_deg(m(0.0), m(1.0))
    assert abs(end) > 160.0
    assert np.all(np.sign(end) * np.diff(whole) > -1e-6)
    assert np.abs(whole).max() <= abs(end) + 1e-6


def test_free_reads_contours_paired_across_the_shape_as_a_half_turn():
    src, tgt = swapped()
    m = shapemorph.morph(src, tgt, contour_pairs=[(0, 0), (1, 1)], rotation="free")
    assert abs(np.rad2deg(m.contours.similarity.rotation_rad)) > 160.0


def test_the_report_allows_the_turn_the_ends_ask_for():
    """The allowed turn is the ends' own, measured as the frames are: a morph that goes no further spins 0."""
    src, tgt = swapped()
    m = shapemorph.morph(src, tgt, contour_pairs=[(0, 0), (1, 1)], rotation="none")
    r = m.report(TS)
    assert r.expected_turn_deg == pytest.approx(rotation_deg(m.frames(TS))[-1], abs=1e-9)
    assert abs(r.expected_turn_deg) > 160.0
    assert r.spin_deg == pytest.approx(0.0, abs=1e-6)  # was 164 against an allowed 0 .. -5
    heart = example_shape("heart")
    for mode, want in (("none", 0.0), ("free", 100.0)):
        m = shapemorph.morph(heart, 1.3 * heart[::-1] @ rot(100).T, rotation=mode)
        r = m.report(TS)
        assert r.expected_turn_deg == pytest.approx(rotation_deg(m.frames(TS))[-1], abs=1e-9)
        assert r.expected_turn_deg == pytest.approx(want, abs=10.0)


def test_end_turn_is_taken_within_half_a_turn_of_the_similarity():
    P = SQUARE - 0.5
    Q = P @ rot(180).T
    assert end_turn_deg(P, Q, near_deg=-5.0) == pytest.approx(-180.0)
    assert end_turn_deg(P, Q, near_deg=5.0) == pytest.approx(180.0)
    assert end_turn_deg(P, P @ rot(30).T) == pytest.approx(30.0)
    assert end_turn_deg(P, P @ rot(30).T, near_deg=300.0) == pytest.approx(390.0)


# --------------------------------------------------------------------------- one contour, pins, open curves
def test_none_holds_the_similarity_of_one_contour_upright():
    person, up = example_shape("person_arms_down"), example_shape("person_arms_up") @ rot(100).T
    m = shapemorph.morph(person, up, rotation="none")
    assert abs(np.rad2deg(m.contours.similarity.rotation_rad)) <= CONE  # was 10.7
    assert m.report(TS).spin_deg == pytest.approx(0.0, abs=1e-6)
    m = shapemorph.morph(person, up, rotation="free")
    assert np.rad2deg(m.contours.similarity.rotation_rad) == pytest.approx(100.0, abs=10.0)


def test_none_holds_pinned_contours_upright():
    person, up = example_shape("person_arms_down"), example_shape("person_arms_up") @ rot(100).T
    upright = shapemorph.morph(person, up, rotation="none")
    row = int(upright.pairs[3, 0])
    pin = (tuple(upright(0.0)[row]), tuple(upright(1.0)[row]))  # a pin that agrees with the upright reading
    m = shapemorph.morph(person, up, rotation="none", pins=[pin])
    assert abs(np.rad2deg(m.contours.similarity.rotation_rad)) <= CONE  # was 10.7
    whole, _ = turns(m)
    assert np.abs(whole).max() < 20.0
    assert m.report(TS).spin_deg == pytest.approx(0.0, abs=1e-6)
    np.testing.assert_allclose(m(0.0)[m.pins[0].row], pin[0])
    np.testing.assert_allclose(m(1.0)[m.pins[0].row], pin[1])


def test_none_with_a_pin_that_asks_for_the_turn():
    person, up = example_shape("person_arms_down"), example_shape("person_arms_up") @ rot(100).T
    free = shapemorph.morph(person, up, rotation="free")
    row = int(free.pairs[3, 0])
    pin = (tuple(free(0.0)[row]), tuple(free(1.0)[row]))  # where the turned reading puts this point
    upright = shapemorph.morph(person, up, rotation="none")
    assert np.linalg.norm(np.subtract(pin[1], upright(1.0)[int(upright.pairs[3, 0])])) > 1.0
    m = shapemorph.morph(person, up, rotation="none", pins=[pin])
    # The whole-shape similarity stays upright; the pinned point still goes where it is told, so the
    # ends turn (by the target's 100 degrees) and the frames turn that far, no further.
    assert abs(np.rad2deg(m.contours.similarity.rotation_rad)) <= CONE
    np.testing.assert_allclose(m(0.0)[m.pins[0].row], pin[0])
    np.testing.assert_allclose(m(1.0)[m.pins[0].row], pin[1])
    whole, _ = turns(m)
    assert np.abs(whole).max() == pytest.approx(100.0, abs=3.0)
    assert m.report(TS).spin_deg == pytest.approx(0.0, abs=1e-6)


def test_none_holds_the_similarity_of_an_open_curve_upright():
    t = np.linspace(0.0, 1.0, 60)
    arc = np.column_stack([3.0 * t, 0.6 * np.sin(3.0 * t) + 0.3 * t ** 2])
    target = 1.2 * arc @ rot(100).T
    m = shapemorph.morph(arc, target, closed=False, rotation="none")
    assert abs(np.rad2deg(m.contours.similarity.rotation_rad)) <= CONE  # was 100
    # The ends of an open curve correspond: the frames turn as far as they do, and no further.
    assert m.report(TS).spin_deg == pytest.approx(0.0, abs=1e-6)
    m = shapemorph.morph(arc, target, closed=False, rotation="free")
    assert np.rad2deg(m.contours.similarity.rotation_rad) == pytest.approx(100.0, abs=1.0)


# --------------------------------------------------------------------------- CLI
def _cli(*args):
    r = subprocess.run([sys.executable, "-m", "shapemorph.cli", *map(str, args)], capture_output=True, text=True)
    return r.returncode, r.stdout, r.stderr


def _frames(path):
    doc = json.loads(path.read_text())
    return np.array([np.vstack(f["contours"]) for f in doc["frames"]])


def test_cli_rotation_none_holds_several_contours_and_their_pairs(tmp_path):
    src = heart_with_holes()
    (tmp_path / "a.json").write_text(json.dumps({"contours": [c.tolist() for c in src]}))
    (tmp_path / "b.json").write_text(json.dumps({"contours": [c.tolist() for c in turned(src, 100.0)]}))
    out = tmp_path / "m.json"
    args = ("morph", tmp_path / "a.json", tmp_path / "b.json", "-o", out, "--frames", "11",
            "--contour-pairs", "0:0,1:1,2:2")
    code, _, err = _cli(*args, "--rotation", "none", "--report")
    assert code == 0, err
    F = _frames(out)
    assert np.abs(rotation_deg(F)).max() < 10.0  # was 100
    # The report allows the turn the frames' ends have, no other.
    line = next(ln for ln in err.splitlines() if ln.strip().startswith("spin"))
    low, high = (float(v) for v in line.split("allowed ")[1].split()[0:3:2])  # "allowed LOW .. HIGH", to 0.1
    end = rotation_deg(F)[-1]
    assert (low, high) == (pytest.approx(min(0.0, end), abs=0.051), pytest.approx(max(0.0, end), abs=0.051))
    assert line.split()[1] == "0"
    code, _, err = _cli(*args, "--rotation", "free")
    assert code == 0, err
    assert rotation_deg(_frames(out))[-1] == pytest.approx(100.0, abs=1.0)


def test_cli_rotation_none_holds_swapped_contours_upright(tmp_path):
    src, tgt = swapped()
    (tmp_path / "a.json").write_text(json.dumps({"contours": [c.tolist() for c in src]}))
    (tmp_path / "b.json").write_text(json.dumps({"contours": [c.tolist() for c in tgt]}))
    out = tmp_path / "m.json"
    code, _, err = _cli("morph", tmp_path / "a.json", tmp_path / "b.json", "-o", out, "--frames", "11",
                        "--contour-pairs", "0:0,1:1", "--rotation", "none", "--method", "hierarchical", "--report")
    assert code == 0, err
    doc = json.loads(out.read_text())
    for k in range(2):
        rows = np.array([f["contours"][k] for f in doc["frames"]])
        assert np.abs(rotation_deg(rows)).max() <= CONE
    line = next(ln for ln in err.splitlines() if ln.strip().startswith("spin"))
    assert line.split()[1] == "0"  # was 164.3

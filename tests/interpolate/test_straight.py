"""Straight paths in a turning, growing frame; the untangling blend of the default morph."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import shapemorph
from shapemorph.geometry.intersect import contours_cross
from shapemorph.geometry.contour import area_centroid
from shapemorph.geometry.similarity import rms_radius
from shapemorph.interpolate.straight import StraightPaths

DATA = Path(__file__).resolve().parents[2] / "benchmarks" / "data" / "real"


def _blob(k, seed):
    rng = np.random.default_rng(seed)
    ang = np.sort(rng.uniform(0, 2 * np.pi, k))
    r = rng.uniform(0.5, 1.0, k)
    return np.column_stack([r * np.cos(ang), r * np.sin(ang)])


def _rot(deg):
    a = np.radians(deg)
    return np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])


def test_ends_exact_and_vertices_travel_straight_when_nothing_turns():
    P = _blob(20, 1)
    Q = _blob(20, 2)
    Q = Q - Q.mean(0) + P.mean(0)
    Q = (Q - Q.mean(0)) * rms_radius(P) / rms_radius(Q) + Q.mean(0)  # same size and centre
    ts = np.linspace(0, 1, 9)
    s = StraightPaths(P, Q, reference_rad=0.0)
    F = s(ts)
    np.testing.assert_array_equal(F[0], P)
    np.testing.assert_array_equal(F[-1], Q)
    # Same size and place: the frame turns by t * Phi; undone, each vertex is on the segment P -> Q.
    for t, f in zip(ts, F):
        c = f.mean(0)
        back = (f - c) @ _rot(-np.degrees(t * s.turn_rad)).T + c
        q_back = (Q - Q.mean(0)) @ _rot(-np.degrees(s.turn_rad)).T + Q.mean(0)
        want = (1 - t) * P + t * q_back
        np.testing.assert_allclose(back, want, atol=1e-9)


@pytest.mark.parametrize("deg", [45.0, 130.0, -160.0])
def test_a_turned_scaled_copy_turns_as_one_piece(deg):
    P = _blob(25, 4)
    Q = 3.0 * P @ _rot(deg).T + [5.0, -2.0]
    s = StraightPaths(P, Q, reference_rad=np.radians(deg))
    assert np.degrees(s.turn_rad) == pytest.approx(deg)
    for t in np.linspace(0, 1, 7):
        # Turned by t * deg and scaled by (1 - t) + 3 t about the point it pivots on (the vertex mean by default).
        want = ((1 - t) + 3.0 * t) * (P - P.mean(0)) @ _rot(t * deg).T + (1 - t) * P.mean(0) + t * Q.mean(0)
        np.testing.assert_allclose(s(t), want, atol=1e-9)


@pytest.mark.parametrize("deg", [45.0, -160.0])
def test_a_turned_copy_pivots_on_its_area_centroid_however_it_is_sampled(deg):
    # A square sampled densely on one side: its vertex mean lies off its centre, its area centroid does not.
    side = np.linspace(0.0, 1.0, 40, endpoint=False)
    P = np.concatenate([np.column_stack([side, 0 * side]), [[1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]])
    Q = 3.0 * P @ _rot(deg).T + [5.0, -2.0]
    g, h = area_centroid(P), area_centroid(Q)
    np.testing.assert_allclose(g, [0.5, 0.5], atol=1e-12)
    s = StraightPaths(P, Q, reference_rad=np.radians(deg), centres=(g, h))
    assert np.degrees(s.turn_rad) == pytest.approx(deg)
    for t in np.linspace(0, 1, 7):
        want = ((1 - t) + 3.0 * t) * (P - g) @ _rot(t * deg).T + (1 - t) * g + t * h
        np.testing.assert_allclose(s(t), want, atol=1e-9)
        # The square's centre runs straight, whatever the sampling.
        np.testing.assert_allclose(area_centroid(s(t)), (1 - t) * g + t * h, atol=1e-9)


def test_size_grows_linearly():
    P, Q = _blob(16, 5), 10.0 * _blob(16, 6)
    ts = np.linspace(0, 1, 11)
    F = StraightPaths(P, Q)(ts)
    sizes = [rms_radius(f) for f in F]
    # Not exactly the blend (the two unit shapes differ), but never the larger one's size at once.
    mid = sizes[5]
    assert mid < 0.6 * sizes[-1] and mid > 0.3 * sizes[-1]


def test_tiny_and_huge_coordinates_stay_finite():
    P, Q = _blob(12, 7) * 1e-300, _blob(12, 8) * 1e300
    F = StraightPaths(P, Q)(np.linspace(0, 1, 5))
    assert np.isfinite(F).all()


def _real(name):
    d = DATA / name
    load = lambda p: np.asarray(json.loads(p.read_text())["contours"][0], float)  # noqa: E731
    return load(d / "source.json"), load(d / "target.json")


def _crossing_frames(m, ts):
    sp = m.layout.splits
    return sum(contours_cross([f[sp[k]:sp[k + 1]] for k in range(m.n_contours)], list(m.layout.closed))
               for f in m.frames(ts)[1:-1])


@pytest.mark.parametrize("name", ["icon_rabbit_face_ph__icon_rabbit_mdi", "state_maine__state_maryland"])
def test_the_default_untangles_what_the_straight_paths_fold(name):
    P, Q = _real(name)
    m = shapemorph.morph(P, Q)
    ts = np.linspace(0, 1, 17)
    straight = shapemorph.morph(P, Q)
    straight._untangle = 0.0  # the straight paths alone
    assert _crossing_frames(straight, ts) > 0  # they fold ...
    assert 0.0 < m.untangle_weight <= 1.0
    assert _crossing_frames(m, ts) < _crossing_frames(straight, ts)  # ... the default does less so
    F = m.frames([0.0, 1.0])
    np.testing.assert_array_equal(F[0], m.source)
    np.testing.assert_array_equal(F[1], m.target)


def test_no_blend_where_nothing_folds():
    P, Q = _real("icon_heart_mdi__icon_heart_ph")
    m = shapemorph.morph(P, Q)
    assert m.untangle_weight == 0.0
    ts = np.linspace(0, 1, 9)
    g = area_centroid(m.source), area_centroid(m.target)
    np.testing.assert_allclose(m.frames(ts), StraightPaths(m.source, m.target,
                               m.contours.similarity.rotation_rad, g)(ts), atol=1e-12)


def test_report_measures_the_morph():
    P, Q = _real("icon_star_mdi__icon_star_ph")
    r = shapemorph.morph(P, Q).report()
    text = shapemorph.measures.format_report(r)
    assert "spin" in text and "crossing frames" in text
    assert r.ts.size == 41


def test_two_different_outlines_are_not_read_as_poses():
    for name in ("icon_cactus_mdi__icon_cactus_ph", "state_idaho__state_kentucky", "icon_heart_mdi__icon_heart_ph"):
        assert not shapemorph.morph(*_real(name))._is_pose(), name


def _limb(angle_deg):
    """A body with an arm hinged at its right shoulder, the arm at ``angle_deg`` from horizontal."""
    body = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 2.0], [0.0, 2.0]])
    a = np.radians(angle_deg)
    d, n = np.array([np.cos(a), np.sin(a)]), np.array([-np.sin(a), np.cos(a)])
    hinge = np.array([1.0, 1.8])
    arm = [hinge - 0.15 * n, hinge - 0.15 * n + 1.5 * d, hinge + 0.15 * n + 1.5 * d, hinge + 0.15 * n]
    outline = np.vstack([body[:2], [[1.0, 1.65]], arm[:3], [[1.0, 1.95]], body[2:]])
    from shapemorph.geometry.arclength import resample_uniform

    return resample_uniform(outline, True, 400)


def test_a_figure_swinging_a_limb_is_a_pose_and_a_turned_copy_is_not():
    down, up = _limb(-60.0), _limb(60.0)
    m = shapemorph.morph(down, up)
    assert m._is_pose() and m.untangle_weight == 1.0
    # The arm keeps its reach: the tip stays about 1.5 from the hinge all the way.
    tip = int(np.argmax(np.linalg.norm(m.source - [1.0, 1.8], axis=1)))
    for f in m.frames(np.linspace(0, 1, 9)):
        assert np.linalg.norm(f[tip] - [1.0, 1.8]) > 0.8 * 1.5
    turned = down @ np.array([[0.0, -1.0], [1.0, 0.0]]).T * 2.0
    assert not shapemorph.morph(down, turned)._is_pose()  # one rotation for every triangle


def test_least_untangling_weight_takes_the_smallest_weight_that_removes_the_folds():
    from shapemorph.interpolate.untangle import least_untangling_weight

    straight = np.zeros((5, 3, 2))
    other = np.ones((5, 3, 2))
    calls = []

    def tangled():
        calls.append(1)
        return other

    # A frame "crosses" while its blend weight (its first coordinate) is below 0.6.
    crosses = lambda f: bool(f[0, 0] < 0.6)  # noqa: E731
    assert least_untangling_weight(straight, tangled, crosses) == 0.75
    assert least_untangling_weight(other, tangled, crosses) == 0.0  # nothing crosses: no blend ...
    assert len(calls) == 1  # ... and the other frames are not even computed
    never = lambda f: True  # noqa: E731
    assert least_untangling_weight(straight, tangled, never) == 0.0  # no weight helps: the straight paths



def test_triangles_turned_inside_out_are_not_one_figure_in_two_poses():
    from shapemorph.interpolate.untangle import reads_as_poses

    # Separate triangles, each turned rigidly by its own angle (a spread of rotations): poses.
    base = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    angles = np.radians([-40.0, -20.0, 0.0, 20.0, 40.0, 60.0])
    P = np.vstack([base + [3.0 * k, 0.0] for k in range(angles.size)])
    Q = np.vstack([base @ _rot(np.degrees(a)).T + [3.0 * k, 0.0] for k, a in enumerate(angles)])
    tri = np.arange(P.shape[0]).reshape(-1, 3)
    assert reads_as_poses(P, Q, tri)
    flipped = Q.copy()
    flipped[0:3] = base * [-1.0, 1.0]  # one of six triangles mirrored: turned inside out
    assert not reads_as_poses(P, flipped, tri)


def test_a_copy_twelve_times_larger_grows_about_its_area_centroid():
    # The default morph of a turned copy twelve times larger: every frame is the source turned by
    # t * 40 degrees and scaled by 1 + 11 t about its area centroid, which runs straight across.
    from shapemorph.examples import example_shape

    P = example_shape("heart")
    Q = 12.0 * P @ _rot(40.0).T + [30.0, -5.0]
    m = shapemorph.morph(P, Q)
    ts = np.linspace(0, 1, 9)
    g, h = area_centroid(m.source), area_centroid(m.target)
    for t, f in zip(ts, m.frames(ts)):
        want = (1.0 + 11.0 * t) * (m.source - g) @ _rot(40.0 * t).T + (1 - t) * g + t * h
        np.testing.assert_allclose(f, want, atol=1e-9 * 12.0)


def test_a_limb_swung_a_little_keeps_the_straight_paths():
    # Swung by 20 degrees, the arm would shorten by only cos(10) on straight paths: not worth the
    # rigid frames, which round and thicken the outline.
    m = shapemorph.morph(_limb(-10.0), _limb(10.0))
    assert not m._is_pose() and m.untangle_weight == 0.0
    tip = int(np.argmax(np.linalg.norm(m.source - [1.0, 1.8], axis=1)))
    for f in m.frames(np.linspace(0, 1, 9)):
        assert np.linalg.norm(f[tip] - [1.0, 1.8]) > 0.95 * 1.5


def _body_and_limb(limb_deg, limb_width=0.3):
    """A square body (2 triangles) and a limb hinged at its corner (2 triangles), the limb turned by limb_deg."""
    body = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]])
    limb = np.array([[2.0, 2.0 - limb_width], [3.5, 2.0 - limb_width], [3.5, 2.0], [2.0, 2.0]])
    hinge = np.array([2.0, 2.0 - limb_width / 2])
    turned = (limb - hinge) @ _rot(limb_deg).T + hinge
    tri = np.array([[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]])
    return np.vstack([body, limb]), np.vstack([body, turned]), tri


@pytest.mark.parametrize("deg, shortens", [(120.0, True), (90.0, True), (30.0, False), (0.0, False)])
def test_limbs_shorten_when_straight_paths_cut_a_wide_swing(deg, shortens):
    from shapemorph.interpolate.untangle import limbs_shorten

    P, Q, tri = _body_and_limb(deg)
    middle = StraightPaths(P, Q)(0.5)
    assert limbs_shorten(P, Q, middle, tri) is shortens
    # A turn of the whole figure is followed by the straight paths' frame: nothing shortens.
    turned = P @ _rot(120.0).T * 1.5 + [4.0, -1.0]
    whole = StraightPaths(P, turned, reference_rad=np.radians(120.0))(0.5)
    assert not limbs_shorten(P, turned, whole, tri)


def test_a_sliver_of_a_limb_does_not_make_a_pose():
    from shapemorph.interpolate.untangle import limbs_shorten

    P, Q, tri = _body_and_limb(90.0, limb_width=0.01)  # 0.2% of the area
    assert not limbs_shorten(P, Q, StraightPaths(P, Q)(0.5), tri)


def test_a_runner_swinging_limbs_moderately_keeps_the_straight_paths_and_its_proportions():
    # One figure in two poses (limbs swung about the joints), but no limb swung far enough for
    # straight paths to shorten it: they follow the true in-betweens closely, where the rigid
    # frames thickened the limbs (1 - IoU 0.11 before).
    from shapely.geometry import Polygon

    from shapemorph.interpolate.untangle import reads_as_poses

    d = DATA.parent / "artic" / "person_icon_person_running_ph"
    load = lambda p: np.asarray(json.loads(p.read_text())["contours"][0], float)  # noqa: E731
    truth = json.loads((d / "truth.json").read_text())
    m = shapemorph.morph(load(d / "source.json"), load(d / "target.json"))
    assert reads_as_poses(m._mesh.P, m._mesh.Q, m._mesh.triangles)
    assert not m._is_pose() and m.untangle_weight == 0.0
    for f, g in zip(m.frames(np.asarray(truth["t"])), truth["polygons"]):
        a, b = Polygon(f), Polygon(g)
        assert 1.0 - a.intersection(b).area / a.union(b).area < 0.06

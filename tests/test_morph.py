"""The public morph: ends exact, rigid motions stay rigid, baselines differ, frames vectorised."""

import json
from pathlib import Path

import numpy as np
import pytest

import shapemorph
from shapemorph.geometry.contour import signed_area

BENCH = Path(__file__).resolve().parents[1] / "benchmarks" / "data"
METHODS = ["hierarchical", "intrinsic", "linear"]


def rot(deg):
    a = np.deg2rad(deg)
    return np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])


def diag(P):
    return float(np.hypot(*(P.max(0) - P.min(0))))


def hand():
    """A blob with five fingers of different lengths: fingers are features, no symmetry."""
    t = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    finger = np.maximum(0, np.cos(5 * t)) ** 6
    length = np.array([0.3, 0.5, 0.7, 0.45, 0.6])[np.floor((t + np.pi / 5) / (2 * np.pi / 5)).astype(int) % 5]
    r = 1 + length * finger + 0.1 * np.cos(t)
    return np.c_[r * np.cos(t), r * np.sin(t)]


def test_public_api_is_pinned():
    assert shapemorph.__all__ == sorted(shapemorph.__all__)
    assert {"morph", "Morph", "match_features", "detect_features", "feature_similarity", "align_vertices"} <= set(
        shapemorph.__all__
    )
    missing = [name for name in shapemorph.__all__ if not hasattr(shapemorph, name)]
    assert not missing, missing
    assert shapemorph.morph_shapes is shapemorph.morph and shapemorph.ShapeMorph is shapemorph.Morph


def test_docstring_names_every_method_and_the_default():
    import inspect

    doc = shapemorph.morph.__doc__
    default = inspect.signature(shapemorph.morph).parameters["method"].default
    entry = doc[doc.index("    method :") : doc.index("    closing :")]
    for name in shapemorph.METHODS:
        assert f'"{name}"' in entry, name
    assert f'``"{default}"`` (default)' in entry
    assert default == shapemorph.DEFAULT_METHOD and default in shapemorph.METHODS
    assert inspect.signature(shapemorph.Morph).parameters["method"].default == default


def distance_to_outline(points, outline):
    """Distance of each point to the closed polygon ``outline``."""
    a, b = outline, np.roll(outline, -1, axis=0)
    ab, ap = b - a, points[:, None] - a[None]
    u = np.clip((ap * ab).sum(-1) / (ab * ab).sum(-1), 0.0, 1.0)
    return np.linalg.norm(ap - u[..., None] * ab, axis=2).min(axis=1)


@pytest.mark.parametrize("method", [*METHODS, "straight"])
def test_ends_are_the_inputs(method):
    P = shapemorph.example_shape("star")
    Q = shapemorph.example_shape("heart") * 3 + [5, 1]
    m = shapemorph.morph(P, Q, method=method)
    f = m.frames([0.0, 0.5, 1.0])
    tol = 1e-9 * diag(Q)
    assert np.isfinite(f).all()
    for end, given in ((f[0], P), (f[-1], Q)):
        # Every vertex of the input is a vertex of the end frame, and the end frame adds only points on its outline.
        assert np.linalg.norm(end[:, None] - given[None], axis=2).min(axis=0).max() <= tol
        assert distance_to_outline(end, given).max() <= tol
    np.testing.assert_allclose(m(0.0), f[0], atol=tol)
    np.testing.assert_allclose(m(1.0), f[-1], atol=tol)
    halfway = np.abs(f[1] - 0.5 * (f[0] + f[-1])).max()
    assert halfway <= tol if method == "linear" else halfway > 1e-3 * diag(Q)  # the method reaches the frames


@pytest.mark.parametrize("method", METHODS)
def test_frames_equal_stacked_single_calls(method):
    m = shapemorph.morph(hand(), hand() @ rot(40).T * 1.5, method=method)
    ts = np.linspace(0, 1, 7)
    np.testing.assert_allclose(m.frames(ts), np.stack([m(t) for t in ts]), atol=1e-12)


@pytest.mark.parametrize("deg", [90, 150])
def test_rotated_copy_stays_congruent_with_hierarchical_but_linear_shrinks(deg):
    P = hand()
    Q = np.roll(P @ rot(deg).T, 37, axis=0)
    m = shapemorph.morph(P, Q)
    lin = shapemorph.morph(P, Q, method="linear")
    area0 = signed_area(m.source)
    edges0 = np.linalg.norm(np.roll(m.source, -1, 0) - m.source, axis=1)
    for t in np.linspace(0, 1, 11):
        f = m(t)
        assert signed_area(f) == pytest.approx(area0, rel=1e-6)
        np.testing.assert_allclose(np.linalg.norm(np.roll(f, -1, 0) - f, axis=1), edges0, atol=1e-6)
    assert signed_area(lin(0.5)) < 0.8 * area0


def test_morph_exposes_features_pairs_and_frame_polygons():
    P = shapemorph.example_shape("star")
    Q = shapemorph.example_shape("heart")
    m = shapemorph.morph(P, Q)
    assert m.pairs.shape[1] == 2 and m.pairs.shape[0] == m.anchors.size >= 3
    fp = m.frame_polygons([0.0, 1.0])
    assert set(m.anchors.tolist()) <= set(m.frame_anchors.tolist())
    np.testing.assert_allclose(fp[0], m.source[m.frame_anchors], atol=1e-12)
    np.testing.assert_allclose(fp[1], m.target[m.frame_anchors], atol=1e-12)
    paper = shapemorph.morph(P, Q, max_feature_rel=None)
    np.testing.assert_array_equal(paper.frame_anchors, paper.anchors)
    assert set(m.pairs[:, 0]) <= set(range(len(P)))
    assert "Morph(" in repr(m)


def test_bad_arguments_raise():
    P = shapemorph.example_shape("star")
    with pytest.raises(ValueError):
        shapemorph.morph(P, P, method="warp")
    m = shapemorph.morph(P, P)
    with pytest.raises(ValueError):
        m.frames([1.5])


def _bench_real_pairs():
    root = BENCH / "real"
    return sorted(p for p in root.iterdir() if (p / "source.json").exists()) if root.is_dir() else []


def _outer(path):
    c = json.loads(path.read_text())["contours"]
    return max((np.asarray(a, float) for a in c), key=lambda a: abs(signed_area(a)))


def test_no_popping_on_real_pairs():
    ts = np.linspace(0, 1, 101)
    worst = []
    for pdir in _bench_real_pairs():
        m = shapemorph.morph(_outer(pdir / "source.json"), _outer(pdir / "target.json"))
        f = m.frames(ts)
        assert np.isfinite(f).all(), pdir.name
        step = np.linalg.norm(np.diff(f, axis=0), axis=-1)
        ratio = step.max() / max(np.median(step), 1e-300)
        worst.append((ratio, pdir.name))
    assert max(worst)[0] <= 10.0, sorted(worst)[-3:]


def _area(F):
    x, y = F[..., 0], F[..., 1]
    return 0.5 * np.abs(np.sum(x * np.roll(y, -1, -1) - np.roll(x, -1, -1) * y, axis=-1))


def test_size_correction_follows_the_reference_and_only_scales():
    # A shape stretched 3 : 0.5 (read upright: a stretch, not a turn): blending each
    # triangle's stretch linearly bulges by a fifth.
    tall = hand()
    wide = tall * [3.0, 0.5] + [7.0, 1.0]
    ts = np.linspace(0, 1, 21)
    raw = shapemorph.morph(tall, wide, method="hierarchical", frame="rigid", size_correction=None)
    fixed = shapemorph.morph(tall, wide, method="hierarchical", frame="rigid")
    A_raw, A_fix = _area(raw.frames(ts)), _area(fixed.frames(ts))
    ref = ((1 - ts) * np.sqrt(A_raw[0]) + ts * np.sqrt(A_raw[-1])) ** 2
    assert np.max(np.abs(A_raw - ref) / ref) > 0.15  # the bulge this corrects
    np.testing.assert_allclose(A_fix, ref, rtol=1e-9)
    # Each corrected frame is the raw frame scaled about a point: distances scale uniformly.
    F_raw, F_fix = raw.frames(ts), fixed.frames(ts)
    for a, b in zip(F_raw, F_fix):
        d_a = np.linalg.norm(a[:, None] - a[None, ::7], axis=-1)
        d_b = np.linalg.norm(b[:, None] - b[None, ::7], axis=-1)
        ratio = d_b[d_a > 1e-9] / d_a[d_a > 1e-9]
        assert np.ptp(ratio) < 1e-9 * ratio.mean()
        assert 1 / 1.25 - 1e-12 <= ratio.mean() <= 1.25 + 1e-12
    np.testing.assert_array_equal(F_fix[0], fixed.source)
    np.testing.assert_array_equal(F_fix[-1], fixed.target)


def test_size_correction_is_off_for_baselines_and_validated():
    P, Q = hand(), hand() @ rot(40).T * [2.0, 0.7]
    ts = np.linspace(0, 1, 11)
    for method in ("linear", "intrinsic"):
        np.testing.assert_array_equal(
            shapemorph.morph(P, Q, method=method).frames(ts),
            shapemorph.morph(P, Q, method=method, size_correction=None).frames(ts),
        )
    same = shapemorph.morph(P, Q, size_correction=0)
    np.testing.assert_array_equal(same.frames(ts), shapemorph.morph(P, Q, size_correction=None).frames(ts))
    for bad in (-0.1, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="size_correction"):
            shapemorph.morph(P, Q, size_correction=bad)


def test_two_matched_points_still_make_a_frame_polygon():
    # Two triangles may match with two pairs only; the paper's frame polygon would be one
    # edge traversed twice, so a third vertex is added where the longest gap is halved.
    rng = np.random.default_rng(0)
    seen_two = 0
    for _ in range(120):
        P, Q = rng.random((3, 2)), rng.random((3, 2))
        m = shapemorph.morph(P, Q, max_feature_rel=None)
        seen_two += m.anchors.size == 2
        assert m.frame_anchors.size >= 3
        assert set(m.anchors.tolist()) <= set(m.frame_anchors.tolist())
        assert m.frame_anchors[0] == m.anchors[0]
        F = m.frames(np.linspace(0, 1, 11))
        assert np.isfinite(F).all()
        np.testing.assert_array_equal(F[0], m.source)
        np.testing.assert_array_equal(F[-1], m.target)
    assert seen_two > 10  # the case this guards


def test_frame_interior_is_one_triangulation_valid_at_both_ends():
    P, Q = hand(), hand() @ rot(40).T * [2.0, 1.0]
    m = shapemorph.morph(P, Q, size_correction=None)
    src, tgt, fa = m._unit[0]
    tri = m._mesh.triangles
    assert tri.shape == (fa.size - 2, 3)  # a triangulation of the frame polygon, no Steiner points
    for end, ring in ((m._mesh.P, src[fa]), (m._mesh.Q, tgt[fa])):
        a, b, c = end[tri[:, 0]], end[tri[:, 1]], end[tri[:, 2]]
        area = 0.5 * ((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0])
        assert np.all(area > 0.0)  # no triangle folds at either end
        x, y = ring.T
        assert np.isclose(area.sum(), 0.5 * abs(x @ np.roll(y, -1) - np.roll(x, -1) @ y))  # and they tile it
    # The frame polygon's own (k-1, k, k+1) triangles are weighted out: the interior carries it.
    assert m._mesh.chain_weights == (0.0,)
    assert np.all(m._frame.weights[: fa.size] == 0.0) and np.all(m._frame.weights[fa.size :] > 0.0)


def test_filling_triangles_ignore_rounding_on_straight_runs():
    from shapemorph.interpolate.triangulate import compatible_triangulation

    # A rectangle with evenly spaced vertices on its sides: collinear runs, cocircular corners.
    side = np.linspace(0, 1, 4)[:-1]
    corners = np.array([[-0.5, -0.25], [0.5, -0.25], [0.5, 0.25], [-0.5, 0.25]])
    frame = np.vstack([a + np.outer(side, b - a) for a, b in zip(corners, np.roll(corners, -1, axis=0))])
    key = lambda tri: sorted(map(tuple, np.sort(tri, axis=1).tolist()))  # noqa: E731
    ref, invalid = compatible_triangulation(frame, 1.5 * frame)
    assert invalid == 0
    corners_of = frame[ref]
    e1, e2 = corners_of[:, 1] - corners_of[:, 0], corners_of[:, 2] - corners_of[:, 0]
    area2 = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    assert area2.min() > 1e-3  # no flat triangle along a side
    assert area2.sum() == pytest.approx(2 * 1.0 * 0.5)  # and they tile the rectangle
    for seed in range(20):
        noisy = frame * (1 + 1e-16 * np.random.default_rng(seed).standard_normal(frame.shape))
        assert key(compatible_triangulation(noisy, 1.5 * noisy)[0]) == key(ref)


@pytest.mark.parametrize("method", METHODS)
def test_no_times_give_no_frames(method):
    m = shapemorph.morph(hand(), hand() * [2.0, 0.7], method=method)
    assert m.frames([]).shape == (0, m.n_vertices, 2)
    sm = shapemorph.morph(hand(), [hand() * 2, hand() * 0.3 + [0.2, 0.1]], method=method)
    assert sm.frames([]).shape == (0, sm.n_vertices, 2)


def test_two_anchors_get_a_third_frame_vertex_whatever_max_feature_rel():
    from shapemorph.interpolate.arap import FrameInterpolator
    from shapemorph.interpolate.frame import frame_vertices
    from shapemorph.interpolate.intrinsic import FeatureInterpolator

    t = np.linspace(0, 2 * np.pi, 60, endpoint=False)
    lens = np.c_[np.cos(t), 0.4 * np.sin(t)]
    al = shapemorph.morph(lens, lens * [1.0, 2.0]).correspondence.alignment
    ts = np.linspace(0, 1, 5)
    for rel in (None, 0.5, 1.0):
        fa = frame_vertices(al.source, al.target, al.anchors[:2], True, rel)
        assert fa.size >= 3 and fa[0] == al.anchors[0]
        F = FeatureInterpolator(al.source, al.target, fa)(ts, FrameInterpolator(al.source[fa], al.target[fa])(ts))
        assert np.isfinite(F).all() and np.allclose(F[0], al.source, rtol=0, atol=1e-12)

"""Dense contours are detected on a subset of vertices; corners survive, indices stay original."""

import numpy as np

from shapemorph.features.detect import detect_features
from shapemorph.params import DetectionParams


def dense_rectangle(n_per_side):
    t = np.linspace(0, 1, n_per_side, endpoint=False)
    sides = [np.c_[t * 3, 0 * t], np.c_[3 + 0 * t, t], np.c_[3 - 3 * t, 1 + 0 * t], np.c_[0 * t, 1 - t]]
    return np.vstack(sides)


def test_dense_rectangle_keeps_its_four_corners():
    P = dense_rectangle(3000)  # 12,000 vertices, above the detection limit
    got = detect_features(P)
    corners = np.arange(4) * 3000
    assert sorted(got.tolist()) == corners.tolist()
    exact = detect_features(P, DetectionParams(max_detection_vertices=None))
    assert sorted(exact.tolist()) == corners.tolist()


def test_dense_star_detections_are_original_vertices_near_the_exact_ones():
    t = np.linspace(0, 2 * np.pi, 10, endpoint=False)
    r = np.where(np.arange(10) % 2 == 0, 1.0, 0.45)
    star = np.c_[r * np.cos(t), r * np.sin(t)]
    rng = np.random.default_rng(1)
    u = np.sort(np.concatenate([np.arange(10) / 10, rng.random(9000)]))
    seg = np.floor(u * 10 + 1e-12).astype(int) % 10
    f = np.clip(u * 10 - seg, 0, 1)[:, None]
    P = star[seg] * (1 - f) + star[(seg + 1) % 10] * f
    got = detect_features(P, DetectionParams(max_detection_vertices=2048))
    assert len(got) == 10
    # each detection is (one of) the star's vertices, which are kept as the sharpest turns
    assert np.allclose(np.sort(np.abs(P[got]).sum(1)), np.sort(np.abs(star).sum(1)))


def _star_outline(n, noise, seed=1):
    rng = np.random.default_rng(seed)
    t = np.sort(rng.random(n)) * 2 * np.pi
    r = (1 + 0.3 * np.cos(5 * t)) * (1 + noise * rng.standard_normal(n))
    return np.c_[r * np.cos(t), r * np.sin(t)]


def _decimated(P, widen=1.0):
    """Decimation of ``P`` for the default window, its arms' ``d_max`` times ``widen``."""
    from shapemorph.features.decimate import arm_run, decimation, edges
    from shapemorph.features.detect import _detection_curve
    from shapemorph.features.window import arm_window
    from shapemorph.geometry.contour import as_contour

    params = DetectionParams()
    pts = _detection_curve(as_contour(P), params)
    seg, lengths = edges(pts, True)
    d_max = widen * arm_window(pts, True, lengths, params, 1.0)[1]
    full = arm_run(pts, True, d_max)
    keep = decimation(pts, True, params.max_detection_vertices, seg, lengths, d_max)
    return keep, arm_run(pts[keep], True, d_max), full


def test_crowded_arms_are_thinned_until_they_are_short():
    # A wide window on a noisy outline: every arm walks past hundreds of vertices.
    keep, run, full = _decimated(_star_outline(5000, 0.01), widen=3.0)
    smooth_keep, _, _ = _decimated(_star_outline(5000, 0.0))
    assert full > 3 * 64  # the probe counts up to 256
    assert 64 <= keep.size < 0.5 * smooth_keep.size
    assert run <= 64
    assert np.all(np.diff(keep) > 0) and keep[-1] < 5000


def test_noisy_dense_outline_keeps_about_the_smooth_budget():
    # With the window of its shape (not of its noise) a noisy outline's arms are as short as a smooth one's.
    keep, run, full = _decimated(_star_outline(5000, 0.01))
    smooth_keep, smooth_run, smooth_full = _decimated(_star_outline(5000, 0.0))
    assert full > smooth_full  # the noise lengthens the path inside each disc
    assert run <= 64 and smooth_run <= 64
    assert abs(keep.size - smooth_keep.size) < 0.1 * smooth_keep.size


def test_smooth_dense_outline_keeps_the_full_budget():
    keep, run, _ = _decimated(_star_outline(5000, 0.0))
    assert keep.size >= 3 * 1536 // 4  # the arc-length steps at least: not thinned
    assert run <= 64

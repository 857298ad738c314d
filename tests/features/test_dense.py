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

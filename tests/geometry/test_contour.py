import numpy as np
import pytest

from shapemorph.errors import InvalidShapeError, ShapemorphError
from shapemorph.geometry import as_contour, cumulative_length, points_at_params, resample_uniform, signed_area
from shapemorph.geometry.normalise import normalise_for_matching
from shapemorph.geometry.smoothing import gaussian_smooth

SQUARE_CW = [[0, 0], [0, 1], [1, 1], [1, 0]]


def test_closed_contours_are_oriented_ccw_and_numbering_is_kept():
    c = as_contour(SQUARE_CW)
    assert signed_area(c.points) > 0
    np.testing.assert_array_equal(c.points, np.asarray(SQUARE_CW, float)[c.input_index])


def test_holes_may_keep_their_orientation():
    c = as_contour(SQUARE_CW, orient=False)
    assert signed_area(c.points) < 0


def test_consecutive_duplicates_and_repeated_end_are_dropped():
    c = as_contour([[0, 0], [1, 0], [1, 0], [1, 1], [0, 1], [0, 0]])
    assert c.n_vertices == 4
    assert sorted(c.input_index.tolist()) == [0, 1, 3, 4]


def test_contour_arrays_are_read_only_and_input_untouched():
    src = np.array(SQUARE_CW, float)
    before = src.copy()
    c = as_contour(src)
    with pytest.raises(ValueError):
        c.points[0, 0] = 5
    np.testing.assert_array_equal(src, before)


@pytest.mark.parametrize(
    "points, message",
    [
        ([[0, 0], [1, 1]], "at least 3"),
        ([[0, 0], [1, 1], [2, 2]], "collinear"),
        ([[1, 1]] * 5, "equal"),
        ([[0, 0], [1, np.nan], [0, 1]], "finite"),
        ([[0, 0], [1, np.inf], [0, 1]], "finite"),
        ([[0, 0, 0], [1, 1, 1], [0, 1, 1]], "shape"),
        ([["a", 0], [1, 1], [0, 1]], "not numbers"),
        ([[0, 0], [0, 0], [0, 0], [1, 0]], "at least 3"),
    ],
)
def test_invalid_contours_raise_clear_errors(points, message):
    with pytest.raises(InvalidShapeError, match=message) as info:
        as_contour(points, name="shape.json")
    assert "shape.json" in str(info.value)
    assert isinstance(info.value, ValueError) and isinstance(info.value, ShapemorphError)


def test_open_curves_need_two_points_and_keep_orientation():
    c = as_contour([[1, 0], [0, 0], [0, 1]], closed=False)
    assert not c.closed and c.points[0, 0] == 1
    with pytest.raises(InvalidShapeError):
        as_contour([[0, 0]], closed=False)


def test_tiny_and_huge_scales_are_valid():
    for s in (1e-300, 1e300):
        c = as_contour(np.array(SQUARE_CW, float) * s)
        assert c.n_vertices == 4


def test_arc_length_and_points_at_params():
    P = np.array([[0, 0], [2, 0], [2, 1], [0, 1]], float)
    s = cumulative_length(P, True)
    np.testing.assert_allclose(s, [0, 2, 3, 5, 6])
    np.testing.assert_allclose(points_at_params(P, True, [0.0, 0.5, 1.25]), [[0, 0], [2, 1], [1.5, 0]])
    R = resample_uniform(P, True, 6)
    np.testing.assert_allclose(np.hypot(*np.diff(np.vstack([R, R[:1]]), axis=0).T), 1.0)


def test_normalisation_puts_the_longer_side_at_one():
    P = np.array([[10, 10], [14, 10], [14, 12]], float)
    N = normalise_for_matching(P)
    np.testing.assert_allclose(N.max(0) - N.min(0), [1.0, 0.5])
    np.testing.assert_allclose(0.5 * (N.max(0) + N.min(0)), 0, atol=1e-15)


def test_gaussian_smoothing_keeps_vertices_and_is_sampling_robust():
    t = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    P = np.c_[np.cos(t), np.sin(t)]
    rng = np.random.default_rng(0)
    noisy = P * (1 + 0.02 * rng.standard_normal(400))[:, None]
    sm = gaussian_smooth(noisy, True, sigma=0.05, iterations=2)
    assert sm.shape == P.shape
    r = np.hypot(*sm.T)
    assert r.std() < 0.4 * np.hypot(*noisy.T).std()
    # Uneven sampling: the windowed quadrature matches the dense evaluation.
    u = np.sort(rng.random(300))
    Q = np.c_[np.cos(2 * np.pi * u), 0.5 * np.sin(2 * np.pi * u)]
    a = gaussian_smooth(Q, True, sigma=0.08)
    b = gaussian_smooth(Q, True, sigma=0.08 * 1.0000001)
    np.testing.assert_allclose(a, b, atol=1e-6)
    assert gaussian_smooth(Q, True, sigma=0).tolist() == Q.tolist()


def test_gaussian_smoothing_of_open_curve_keeps_length():
    x = np.linspace(0, 1, 50)
    P = np.c_[x, 0.1 * np.sign(np.sin(40 * x))]
    sm = gaussian_smooth(P, False, sigma=0.3)
    assert sm.shape == P.shape
    assert np.abs(sm[5:-5, 1]).mean() < 0.5 * np.abs(P[5:-5, 1]).mean()
    np.testing.assert_allclose(sm[:, 0], P[:, 0], atol=0.1)


@pytest.mark.parametrize("scale", [1e-300, 1e-200, 1.0, 1e200, 1e300])
def test_orientation_holds_at_any_scale(scale):
    from shapemorph.geometry.contour import orientation

    t = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    ccw = np.c_[np.cos(t), 0.5 * np.sin(t)] * scale
    assert orientation(ccw) == 1.0 and orientation(ccw[::-1]) == -1.0
    assert orientation(np.c_[np.linspace(0, 1, 5), np.linspace(0, 2, 5)] * scale) == 0.0
    # as_contour orients by it: a tiny clockwise contour comes back counter-clockwise
    turned = as_contour(ccw[::-1]).points
    assert orientation(turned) == 1.0
    assert {tuple(p) for p in turned.tolist()} == {tuple(p) for p in ccw.tolist()}

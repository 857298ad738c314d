"""The compiled similarity kernel (``src/kernels/similarity.c``) against the numpy path.

Every output of the similarity table and of the correspondence cost must agree
to rounding (relative 1e-10, plus an absolute 1e-10 of the shape's size where
a value cancels to near zero), and the matcher must pick the same pairs.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from shapemorph.correspond import similarity
from shapemorph.correspond.cost import correspondence_cost, feature_bounds
from shapemorph.correspond.dp import cyclic_dp
from shapemorph.correspond.completion import ensure_points
from shapemorph.correspond.match import match_features
from shapemorph.correspond.similarity import _similarity_table, feature_similarity, similarity_table
from shapemorph.examples import EXAMPLES, example_shape
from shapemorph.geometry import normalise_for_matching

KEYS = ("v", "r", "s", "theta_rad", "scale")
RTOL = 1e-10


def _size(points: np.ndarray) -> float:
    return float(np.ptp(points, axis=0).max())


def _assert_tables_match(got, want, degenerate_got, degenerate_want, size2: float) -> None:
    np.testing.assert_array_equal(degenerate_got, degenerate_want)
    atol = {"v": 1e-10 * size2, "r": 1e-10, "s": 1e-10, "theta_rad": 1e-10, "scale": 0.0}
    for key in KEYS:
        assert got[key].shape == want[key].shape
        if key == "theta_rad":
            # theta is only defined modulo 2 pi: a half turn may come out as -pi + 1e-16 on one side.
            diff = np.abs(np.angle(np.exp(1j * (got[key] - want[key]))))
            assert np.all(diff <= atol[key] + RTOL * np.abs(want[key])), key
        else:
            np.testing.assert_allclose(got[key], want[key], rtol=RTOL, atol=atol[key], err_msg=key)


def _compare(numpy_path, points1, bounds1, points2, bounds2, closed) -> None:
    got, deg_got = _similarity_table(points1, bounds1, points2, bounds2, closed)
    want, deg_want = numpy_path(_similarity_table, points1, bounds1, points2, bounds2, closed)
    _assert_tables_match(got, want, deg_got, deg_want, _size(points2))


# Inputs.


def _random_polygon(rng: np.random.Generator, n: int) -> np.ndarray:
    th = np.sort(rng.uniform(0.0, 2.0 * np.pi, n))
    r = rng.uniform(0.3, 1.0, n)
    return np.column_stack([r * np.cos(th), r * np.sin(th)])


def _noisy_contour(rng: np.random.Generator, n: int, noise: float) -> np.ndarray:
    th = np.sort(rng.uniform(0.0, 2.0 * np.pi, n))
    r = 1.0 + 0.3 * np.sin(3.0 * th + rng.uniform(0, 6)) + 0.1 * np.cos(7 * th) + noise * rng.standard_normal(n)
    return np.column_stack([r * np.cos(th), r * np.sin(th)])


def _random_bounds(rng: np.random.Generator, n: int, f: int, closed: bool) -> np.ndarray:
    """``f`` features between sorted random vertices, as feature_bounds makes them."""
    idx = np.sort(rng.choice(n, size=f, replace=False))
    key = "rt" if rng.uniform() < 0.5 else "lrt"
    return feature_bounds(idx, closed)[key]


@pytest.mark.parametrize("closed", [True, False])
@pytest.mark.parametrize("seed", range(12))
def test_random_polygons(numpy_path, seed, closed):
    rng = np.random.default_rng(seed)
    n1, n2 = int(rng.integers(4, 60)), int(rng.integers(4, 60))
    p1, p2 = _random_polygon(rng, n1), _random_polygon(rng, n2)
    b1 = _random_bounds(rng, n1, int(rng.integers(1, min(n1, 12))), closed)
    b2 = _random_bounds(rng, n2, int(rng.integers(1, min(n2, 12))), closed)
    _compare(numpy_path, p1, b1, p2, b2, closed)


@pytest.mark.parametrize("closed", [True, False])
@pytest.mark.parametrize("seed", range(4))
def test_dense_noisy_contours(numpy_path, seed, closed):
    rng = np.random.default_rng(100 + seed)
    n1, n2 = int(rng.integers(1500, 3000)), int(rng.integers(1500, 3000))
    p1, p2 = _noisy_contour(rng, n1, 0.01), _noisy_contour(rng, n2, 0.02)
    for key in ("rt", "lrt"):
        b1 = feature_bounds(np.sort(rng.choice(n1, 11, replace=False)), closed)[key]
        b2 = feature_bounds(np.sort(rng.choice(n2, 14, replace=False)), closed)[key]
        _compare(numpy_path, p1, b1, p2, b2, closed)


@pytest.mark.parametrize("seed", range(4))
def test_whole_loops_and_single_points(numpy_path, seed):
    rng = np.random.default_rng(200 + seed)
    p1, p2 = _noisy_contour(rng, 80, 0.05), _noisy_contour(rng, 60, 0.05)
    # Closed: end == start is the whole loop from start back to start.
    loops1 = np.column_stack([np.arange(0, 80, 13)] * 2)
    loops2 = np.column_stack([np.arange(5, 60, 11)] * 2)
    _compare(numpy_path, p1, loops1, p2, loops2, True)
    mixed1 = np.vstack([loops1, _random_bounds(rng, 80, 6, True)])
    mixed2 = np.vstack([_random_bounds(rng, 60, 5, True), loops2])
    _compare(numpy_path, p1, mixed1, p2, mixed2, True)
    # Open: end == start is a single point (collapsed: the degeneracy guard).
    points1 = np.column_stack([np.arange(0, 80, 9)] * 2)
    mixed1 = np.vstack([points1, _random_bounds(rng, 80, 7, False)])
    mixed2 = np.vstack([np.array([[0, 0], [59, 59]]), _random_bounds(rng, 60, 6, False)])
    _compare(numpy_path, p1, mixed1, p2, mixed2, False)
    _compare(numpy_path, p2, mixed2, p1, mixed1, False)


@pytest.mark.parametrize("closed", [True, False])
def test_zero_length_and_collinear_features(numpy_path, closed):
    rng = np.random.default_rng(300)
    base = _random_polygon(rng, 12)
    # Repeated vertices (zero-length edges) and a run of one repeated point.
    p1 = np.repeat(base, [1, 3, 1, 1, 2, 1, 4, 1, 1, 1, 2, 1], axis=0)
    # A square whose sides are subdivided: collinear runs, some features straight.
    side = np.linspace(0.0, 1.0, 7)[:-1]
    p2 = np.vstack(
        [
            np.column_stack([side, 0 * side]),
            np.column_stack([1 + 0 * side, side]),
            np.column_stack([1 - side, 1 + 0 * side]),
            np.column_stack([0 * side, 1 - side]),
        ]
    )
    n1, n2 = len(p1), len(p2)
    zero = np.array([[1, 3], [6, 7], [9, 12], [16, 17]])  # only repeats of one point each
    straight = np.array([[0, 5], [7, 11], [13, 18], [2, 4]])
    other1 = feature_bounds(np.array([0, 4, 9, 15, 18]), closed)["lrt"]
    other2 = feature_bounds(np.array([0, 3, 6, 12, 20]), closed)["rt"]
    b1 = np.vstack([zero, other1])
    b2 = np.vstack([straight, other2])
    assert b1.max() < n1 and b2.max() < n2
    _compare(numpy_path, p1, b1, p2, b2, closed)
    _compare(numpy_path, p2, b2, p1, b1, closed)
    # Every feature of contour 1 collapsed to a point: the whole table is guarded.
    got, deg = _similarity_table(p1, zero, p2, b2, closed)
    assert deg.all()
    _compare(numpy_path, p1, zero, p2, b2, closed)


@pytest.mark.parametrize("f1, f2", [(1, 1), (1, 5), (2, 3), (3, 2), (60, 45), (200, 150)])
def test_few_and_many_features(numpy_path, f1, f2):
    rng = np.random.default_rng(400 + f1 + f2)
    p1, p2 = _noisy_contour(rng, 700, 0.01), _noisy_contour(rng, 600, 0.01)
    for closed, key in itertools.product((True, False), ("rt", "lrt")):
        b1 = feature_bounds(np.sort(rng.choice(700, f1, replace=False)), closed)[key]
        b2 = feature_bounds(np.sort(rng.choice(600, f2, replace=False)), closed)[key]
        _compare(numpy_path, p1, b1, p2, b2, closed)


@pytest.mark.parametrize("scale, shift", [(1e-6, 0.0), (1e6, 0.0), (1.0, 1e4), (3e3, -2e6), (1e-3, 50.0)])
def test_large_coordinate_ranges(numpy_path, scale, shift):
    rng = np.random.default_rng(500)
    p1 = scale * _noisy_contour(rng, 400, 0.02) + shift
    p2 = scale * 0.7 * _noisy_contour(rng, 300, 0.02) - 0.5 * shift
    for closed in (True, False):
        b1 = feature_bounds(np.sort(rng.choice(400, 9, replace=False)), closed)["lrt"]
        b2 = feature_bounds(np.sort(rng.choice(300, 7, replace=False)), closed)["rt"]
        _compare(numpy_path, p1, b1, p2, b2, closed)


def _similar_copy(rng: np.random.Generator, points: np.ndarray, start: int) -> np.ndarray:
    angle, scale = rng.uniform(-3.0, 3.0), rng.uniform(0.5, 2.0)
    c, s = np.cos(angle), np.sin(angle)
    return np.roll(scale * points @ np.array([[c, s], [-s, c]]) + rng.normal(size=2), -start, axis=0)


@pytest.mark.parametrize("seed", range(3))
def test_near_exact_fits_use_the_residual(numpy_path, seed):
    """True pairs of a similar copy fit to rounding: both paths integrate the residual."""
    rng = np.random.default_rng(600 + seed)
    n = 300
    p1 = _noisy_contour(rng, n, 0.02)
    start = int(rng.integers(1, n))
    p2 = _similar_copy(rng, p1, start)
    idx1 = np.sort(rng.choice(n, 8, replace=False))
    idx2 = np.sort((idx1 - start) % n)
    for key in ("rt", "lrt"):
        b1, b2 = feature_bounds(idx1, True)[key], feature_bounds(idx2, True)[key]
        got, _ = _similarity_table(p1, b1, p2, b2, True)
        want, _ = numpy_path(_similarity_table, p1, b1, p2, b2, True)
        assert np.sum(got["v"] < 1e-9) >= 8  # the true pairs
        _compare(numpy_path, p1, b1, p2, b2, True)


def _extract(points: np.ndarray, start: int, end: int, closed: bool) -> np.ndarray:
    n = len(points)
    if closed and end <= start:
        end += n
    return points[np.arange(start, end + 1) % n]


@pytest.mark.parametrize("closed", [True, False])
@pytest.mark.parametrize("seed", range(4))
def test_scattered_points_against_the_merged_integral(kernels, seed, closed):
    """Polygons through scattered points: slope jumps of the order of the
    feature at every vertex, and pairs that hardly correlate.  There the
    numpy sweep loses up to ~1e-9 of the fit's scale; the kernel keeps the
    digits of the per-pair merged integral (:func:`feature_similarity`)."""
    rng = np.random.default_rng(1000 + seed)
    n1, n2 = int(rng.integers(100, 300)), int(rng.integers(100, 300))
    p1, p2 = rng.normal(size=(n1, 2)), rng.normal(size=(n2, 2))
    b1 = feature_bounds(np.sort(rng.choice(n1, 6, replace=False)), closed)["lrt"]
    b2 = feature_bounds(np.sort(rng.choice(n2, 5, replace=False)), closed)["rt"]
    table = similarity_table(p1, b1, p2, b2, closed)
    size = _size(p2)
    for i, (s1, e1) in enumerate(b1):
        for j, (s2, e2) in enumerate(b2):
            want = feature_similarity(_extract(p1, s1, e1, closed), _extract(p2, s2, e2, closed))
            assert table["scale"][i, j] == pytest.approx(want.scale, rel=RTOL)
            assert table["v"][i, j] == pytest.approx(want.v, rel=RTOL, abs=1e-10 * size)
            assert table["s"][i, j] == pytest.approx(want.s, rel=RTOL, abs=1e-10)
            assert abs(np.angle(np.exp(1j * (table["theta_rad"][i, j] - want.theta_rad)))) <= 1e-10


def test_the_table_dispatches_to_the_kernel(numpy_path, monkeypatch):
    calls = []
    original = similarity._native_moments

    def spy(*args):
        got = original(*args)
        if got is not None:  # the kernel answered
            calls.append(args)
        return got

    monkeypatch.setattr(similarity, "_native_moments", spy)
    rng = np.random.default_rng(700)
    p = _random_polygon(rng, 30)
    b = feature_bounds(np.array([0, 7, 19]), True)["rt"]
    similarity_table(p, b, p, b)
    assert len(calls) == 1
    numpy_path(similarity_table, p, b, p, b)
    assert len(calls) == 1


def test_non_finite_points_fall_back_to_numpy(numpy_path):
    rng = np.random.default_rng(800)
    p1, p2 = _random_polygon(rng, 20), _random_polygon(rng, 25)
    b1 = feature_bounds(np.array([0, 5, 12]), True)["lrt"]
    b2 = feature_bounds(np.array([3, 9, 20]), True)["rt"]
    for bad in (np.nan, np.inf):
        q = p1.copy()
        q[7, 1] = bad
        with np.errstate(all="ignore"):
            got = similarity_table(q, b1, p2, b2)
            want = numpy_path(similarity_table, q, b1, p2, b2)
        for key in KEYS:
            np.testing.assert_array_equal(got[key], want[key])


# The correspondence cost and the matcher.


@pytest.mark.parametrize("closed", [True, False])
@pytest.mark.parametrize("seed", range(6))
def test_correspondence_cost(numpy_path, seed, closed):
    rng = np.random.default_rng(900 + seed)
    n1, n2 = int(rng.integers(30, 1500)), int(rng.integers(30, 1500))
    p1, p2 = _noisy_contour(rng, n1, 0.01), _noisy_contour(rng, n2, 0.01)
    idx1 = np.sort(rng.choice(n1, int(rng.integers(1, 16)), replace=False))
    idx2 = np.sort(rng.choice(n2, int(rng.integers(1, 16)), replace=False))
    for weights in ((1.0, 0.0, 0.0), (1.0, 0.5, 0.3), (0.0, 1.0, 1.0)):
        theta_ref = float(rng.uniform(-np.pi, np.pi))
        args = (p1, idx1, p2, idx2, weights, closed)
        got = correspondence_cost(*args, theta_ref_rad=theta_ref)
        want = numpy_path(correspondence_cost, *args, theta_ref_rad=theta_ref)
        np.testing.assert_allclose(got, want, rtol=RTOL, atol=1e-10 * max(1.0, _size(p2)))


def _blobby_star(n: int, lobes: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    u = (np.arange(n) + rng.uniform(-0.4, 0.4, n)) / n
    u = np.sort(np.mod(u + 0.08 * np.sin(2 * np.pi * u), 1.0))
    t = 2 * np.pi * u
    r = 1 + 0.3 * np.cos(lobes * t) + 0.08 * np.sin(3 * t + seed) + 0.2 * np.maximum(0, np.cos(lobes * t)) ** 8
    return np.column_stack([r * np.cos(t), r * np.sin(t)])


def _synthetic_pair(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Stars of 5 and 7 lobes, the second turned, smaller and with 5% fewer vertices."""
    p = 250 + 170 * _blobby_star(n, 5, seed=n)
    a = np.deg2rad(20)
    rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    q = 250 + 0.8 * 170 * _blobby_star(int(0.95 * n), 7, seed=n + 1) @ rot.T
    return p, q


def _assert_same_pairs(numpy_path, source, target, **kwargs) -> None:
    got = match_features(source, target, **kwargs)
    want = numpy_path(match_features, source, target, **kwargs)
    np.testing.assert_array_equal(got.pairs, want.pairs)


@pytest.mark.parametrize("pair", list(itertools.combinations_with_replacement(EXAMPLES, 2)))
def test_match_pairs_on_the_bundled_shapes(numpy_path, pair):
    _assert_same_pairs(numpy_path, example_shape(pair[0]), example_shape(pair[1]))
    _assert_same_pairs(numpy_path, example_shape(pair[1]), example_shape(pair[0]))


@pytest.mark.parametrize("pair", list(itertools.combinations_with_replacement(EXAMPLES, 2)))
def test_paper_matcher_costs_on_the_bundled_shapes(numpy_path, pair):
    """The paper's matcher: the same cost and optimum.

    Its cost is blind to mirror images, and the bundled shapes are nearly
    mirror-symmetric: several cyclic shifts tie to the last digit, so which
    of them wins is rounding noise on either path; the pairs are not compared.
    """
    got = match_features(example_shape(pair[0]), example_shape(pair[1]), matcher="paper")
    src, tgt = got.source, got.target
    p, q = normalise_for_matching(src.points), normalise_for_matching(tgt.points)
    idx1, idx2 = ensure_points(got.source_features, p, True), ensure_points(got.target_features, q, True)
    cost = correspondence_cost(p, idx1, q, idx2)
    want = numpy_path(correspondence_cost, p, idx1, q, idx2)
    np.testing.assert_allclose(cost, want, rtol=RTOL, atol=1e-12)
    assert cyclic_dp(cost)[0] == pytest.approx(cyclic_dp(want)[0], rel=1e-12)


@pytest.mark.parametrize("n", [50, 200, 1000, 5000])
def test_match_pairs_on_synthetic_pairs(numpy_path, n):
    p, q = _synthetic_pair(n)
    _assert_same_pairs(numpy_path, p, q)
    m1, m2 = int(0.8 * len(p)), int(0.8 * len(q))
    _assert_same_pairs(numpy_path, p[:m1], q[:m2], closed=False)


def test_feature_whose_last_edge_is_one_ulp_long(kernels, numpy_path):
    # The chord parameter reaches 1 one knot early, where the merged residual once read
    # the slot after the feature's last knot (harmless unless that memory held NaN or
    # inf: only a sanitizer build with a poisoned heap shows the old read reliably).
    rng = np.random.default_rng(1)
    w = np.cumsum(rng.normal(size=(300, 2)), axis=0)
    w = (w - w.mean(0)) / np.abs(w - w.mean(0)).max()
    z = (w[:, 0] + 1j * w[:, 1]) * np.exp(0.3j) * 1.7
    p1 = np.c_[z.real, z.imag]
    q = p1[199].copy()
    q[0] = np.nextafter(q[0], np.inf)
    p1 = np.vstack([p1[:200], q, p1[200:]])
    b1, b2 = np.array([[0, 200]]), np.array([[0, 199]])
    got = _similarity_table(p1, b1, w, b2, True)[0]
    want = numpy_path(_similarity_table, p1, b1, w, b2, True)[0]
    np.testing.assert_allclose(got["v"], want["v"], rtol=1e-6, atol=1e-12)


# The mask: pairs the matcher will not read are left uncomputed.


@pytest.mark.parametrize("closed", [True, False])
@pytest.mark.parametrize("seed", range(6))
def test_masked_pairs_are_the_full_tables_entries(kernels, seed, closed):
    """Computed pairs bit for bit as without the mask; the others not computed (NaN fits)."""
    rng = np.random.default_rng(300 + seed)
    n1, n2 = int(rng.integers(30, 400)), int(rng.integers(30, 400))
    p1, p2 = _noisy_contour(rng, n1, 0.02), _noisy_contour(rng, n2, 0.02)
    b1 = _random_bounds(rng, n1, int(rng.integers(2, 14)), closed)
    b2 = _random_bounds(rng, n2, int(rng.integers(2, 14)), closed)
    need = rng.random((b1.shape[0], b2.shape[0])) < 0.3
    need[:, 0] = False  # a target feature no pair needs
    need[-1, :] = False  # and a source one
    full, deg_full = _similarity_table(p1, b1, p2, b2, closed)
    part, deg_part = _similarity_table(p1, b1, p2, b2, closed, need)
    np.testing.assert_array_equal(deg_part, deg_full)
    for key in KEYS:
        np.testing.assert_array_equal(part[key][need], full[key][need], err_msg=key)
    for key in ("v", "theta_rad", "scale"):  # r and s map a NaN fit to their worst value
        assert np.isnan(part[key][~need & ~deg_full]).all(), key


def test_mask_of_the_wrong_shape_is_refused(numpy_path):
    rng = np.random.default_rng(310)
    p = _noisy_contour(rng, 50, 0.01)
    b = feature_bounds(np.array([0, 10, 30]), True)["rt"]
    with pytest.raises(ValueError, match="need must have shape"):
        _similarity_table(p, b, p, b, True, np.ones((2, 3), bool))
    with pytest.raises(ValueError, match="need must have shape"):
        numpy_path(_similarity_table, p, b, p, b, True, np.ones((3, 2), bool))


@pytest.mark.parametrize("closed", [True, False])
@pytest.mark.parametrize("seed", range(4))
def test_masked_cost_keeps_the_needed_entries(numpy_path, seed, closed):
    """Needed entries as the full cost (either path), the others inf."""
    rng = np.random.default_rng(320 + seed)
    n1, n2 = int(rng.integers(40, 300)), int(rng.integers(40, 300))
    p1, p2 = _noisy_contour(rng, n1, 0.02), _noisy_contour(rng, n2, 0.02)
    i1 = np.sort(rng.choice(n1, int(rng.integers(3, 12)), replace=False))
    i2 = np.sort(rng.choice(n2, int(rng.integers(3, 12)), replace=False))
    need = rng.random((i1.size, i2.size)) < 0.4
    for weights in ((1.0, 0.0, 0.0), (1.0, 0.5, 0.25)):
        full = correspondence_cost(p1, i1, p2, i2, weights, closed, theta_ref_rad=0.3)
        part = correspondence_cost(p1, i1, p2, i2, weights, closed, theta_ref_rad=0.3, need=need)
        slow = numpy_path(correspondence_cost, p1, i1, p2, i2, weights, closed, theta_ref_rad=0.3, need=need)
        np.testing.assert_array_equal(part[need], full[need])
        assert np.isposinf(part[~need]).all() and np.isposinf(slow[~need]).all()
        np.testing.assert_allclose(slow[need], full[need], rtol=RTOL, atol=1e-10)

"""Feature similarity (Eqs. 1-5, Appendix A) and the vectorised table."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize

from shapemorph.correspond.similarity import Similarity, feature_similarity, similarity_table
from shapemorph.geometry import normalise_for_matching

KEYS = ("v", "r", "s", "theta_rad", "scale")


# Independent reference implementation (chord params, merged knots, Simpson).


def _chord(f: np.ndarray) -> np.ndarray:
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(f, axis=0).T))])
    return s / s[-1]


def _at(f: np.ndarray, t: np.ndarray, x: np.ndarray) -> np.ndarray:
    return np.interp(x, t, f[:, 0]) + 1j * np.interp(x, t, f[:, 1])


def _integral(f1: np.ndarray, f2: np.ndarray, fn) -> complex:
    """Simpson on every merged interval: exact for the quadratics used here."""
    t1, t2 = _chord(f1), _chord(f2)
    knots = np.union1d(t1, t2)
    mid = 0.5 * (knots[:-1] + knots[1:])

    def g(x):
        return fn(_at(f1, t1, x), _at(f2, t2, x))

    return np.sum(np.diff(knots) / 6.0 * (g(knots[:-1]) + 4.0 * g(mid) + g(knots[1:])))


def _energy(f1, f2, a, c) -> float:
    return float(_integral(f1, f2, lambda z, w: np.abs(a * z + c - w) ** 2).real)


def _optimal_c(f1, f2, a) -> complex:
    mu_z = _integral(f1, f2, lambda z, w: z)
    mu_w = _integral(f1, f2, lambda z, w: w)
    return mu_w - a * mu_z


def _random_feature(rng: np.random.Generator, m: int) -> np.ndarray:
    f = np.cumsum(rng.normal(size=(m, 2)), axis=0)
    return f / np.ptp(f, axis=0).max()


def _rotate(f: np.ndarray, angle: float, scale: float, shift) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return scale * f @ np.array([[c, s], [-s, c]]) + np.asarray(shift)


def _refine(f: np.ndarray, rng: np.random.Generator, extra: int) -> np.ndarray:
    """The same polyline with ``extra`` points inserted on its edges."""
    u = np.sort(rng.uniform(0.0, len(f) - 1.0, extra))
    k = np.minimum(u.astype(int), len(f) - 2)
    new = f[k] + (u - k)[:, None] * (f[k + 1] - f[k])
    pos = np.concatenate([np.arange(len(f), dtype=float), u])
    return np.concatenate([f, new])[np.argsort(pos, kind="stable")]


# Closed form against brute force.


@pytest.mark.parametrize("seed", range(8))
def test_closed_form_matches_numerical_minimisation(seed):
    rng = np.random.default_rng(seed)
    f1 = _random_feature(rng, int(rng.integers(2, 12)))
    f2 = _random_feature(rng, int(rng.integers(2, 12)))
    sim = feature_similarity(f1, f2)

    res = minimize(
        lambda x: _energy(f1, f2, x[0] + 1j * x[1], x[2] + 1j * x[3]),
        np.array([1.0, 0.0, 0.0, 0.0]),
        method="BFGS",
        options={"gtol": 1e-13, "maxiter": 2000},
    )
    assert sim.v == pytest.approx(np.sqrt(res.fun), abs=1e-8)
    a_num = res.x[0] + 1j * res.x[1]
    assert sim.scale == pytest.approx(abs(a_num), abs=1e-6)
    assert np.angle(a_num * np.exp(-1j * sim.theta_rad)) == pytest.approx(0.0, abs=1e-6)

    # The closed-form (a, c) is a minimiser of the independently computed integral.
    a = sim.scale * np.exp(1j * sim.theta_rad)
    e_closed = _energy(f1, f2, a, _optimal_c(f1, f2, a))
    assert e_closed <= res.fun + 1e-12
    assert np.sqrt(e_closed) == pytest.approx(sim.v, abs=1e-10)


@pytest.mark.parametrize("seed", range(8))
def test_appendix_a_sum_formula(seed):
    rng = np.random.default_rng(100 + seed)
    f1 = _random_feature(rng, int(rng.integers(2, 10)))
    f2 = _random_feature(rng, int(rng.integers(2, 10)))
    sim = feature_similarity(f1, f2)
    a = sim.scale * np.exp(1j * sim.theta_rad)
    c = _optimal_c(f1, f2, a)
    lam, th = sim.scale, sim.theta_rad
    # Row-vector similarity matrix of the paper: [x y 1] A.
    big_a = np.array(
        [[lam * np.cos(th), lam * np.sin(th), 0.0], [-lam * np.sin(th), lam * np.cos(th), 0.0], [c.real, c.imag, 1.0]]
    )
    t1, t2 = _chord(f1), _chord(f2)
    tm = np.union1d(t1, t2)
    p = np.column_stack([np.interp(tm, t1, f1[:, 0]), np.interp(tm, t1, f1[:, 1])])
    q = np.column_stack([np.interp(tm, t2, f2[:, 0]), np.interp(tm, t2, f2[:, 1])])
    total = 0.0
    for i in range(len(tm) - 1):
        a_i = (np.r_[p[i], 1.0] @ big_a)[:2]
        b_i = (np.r_[p[i + 1], 1.0] @ big_a)[:2]
        c_i, d_i = q[i], q[i + 1]
        alpha = np.dot(a_i - c_i, a_i - c_i)
        beta = np.dot(a_i - c_i, -a_i + b_i + c_i - d_i)
        lamb = np.dot(-a_i + b_i + c_i - d_i, -a_i + b_i + c_i - d_i)
        total += (tm[i + 1] - tm[i]) * (alpha + beta + lamb / 3.0)
    assert np.sqrt(total) == pytest.approx(sim.v, abs=1e-10)


def _hook() -> np.ndarray:
    return np.array([[0.0, 0.0], [0.0, 1.0], [0.15, 1.3], [0.5, 1.35], [0.7, 1.1], [0.65, 0.9]])


def test_mirror_image_is_not_similar():
    hook = _hook()
    mirror = hook * np.array([-1.0, 1.0])
    assert feature_similarity(hook, mirror).v > 0.05
    assert feature_similarity(hook, hook).v < 1e-12


@pytest.mark.parametrize("seed", range(6))
def test_similar_copy_resampled(seed):
    rng = np.random.default_rng(200 + seed)
    f1 = _random_feature(rng, int(rng.integers(3, 10)))
    angle = rng.uniform(-3.0, 3.0)
    scale = rng.uniform(0.3, 3.0)
    f2 = _rotate(_refine(f1, rng, int(rng.integers(1, 15))), angle, scale, rng.normal(size=2))
    f1r = _refine(f1, rng, int(rng.integers(0, 7)))
    sim = feature_similarity(f1r, f2)
    assert sim.v < 1e-9
    assert sim.theta_rad == pytest.approx(angle, abs=1e-9)
    assert sim.scale == pytest.approx(scale, rel=1e-9)
    assert sim.r == pytest.approx(abs(angle) / np.pi, abs=1e-9)
    assert sim.s == pytest.approx(1.0 - min(scale, 1.0 / scale), abs=1e-9)


def test_v_is_measured_in_target_units():
    rng = np.random.default_rng(7)
    f1, f2 = _random_feature(rng, 7), _random_feature(rng, 5)
    base = feature_similarity(f1, f2).v
    assert base > 1e-3
    assert feature_similarity(f1, 2.0 * f2).v == pytest.approx(2.0 * base, rel=1e-12)
    assert feature_similarity(3.0 * f1 + 1.0, f2).v == pytest.approx(base, rel=1e-12)
    # The reverse fit is a different number (the metric is asymmetric).
    assert abs(feature_similarity(f2, f1).v - base) > 1e-6


def test_r_and_s_definitions():
    f1 = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    for scale in (0.5, 2.0):
        sim = feature_similarity(f1, _rotate(f1, 0.5 * np.pi, scale, (0.0, 0.0)))
        assert sim.theta_rad == pytest.approx(0.5 * np.pi)
        assert sim.r == pytest.approx(0.5)
        assert sim.s == pytest.approx(0.5)
    half_turn = feature_similarity(f1, -f1)
    assert -np.pi < half_turn.theta_rad <= np.pi
    assert half_turn.r == pytest.approx(1.0)


def test_point_source_is_guarded():
    f2 = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 2.0]])
    sim = feature_similarity([[0.3, 0.4]], f2)
    s_ww = float(_integral(f2, f2, lambda z, w: np.abs(w - _integral(f2, f2, lambda z, w: w)) ** 2).real)
    assert sim == pytest.approx(Similarity(np.sqrt(s_ww), 1.0, 1.0, 0.0, 1.0))
    assert isinstance(sim, Similarity)


def test_feature_similarity_rejects_bad_input():
    with pytest.raises(ValueError):
        feature_similarity(np.zeros((3, 3)), np.zeros((3, 2)))
    with pytest.raises(ValueError):
        feature_similarity([[0.0, np.nan], [1.0, 1.0]], [[0.0, 0.0], [1.0, 1.0]])


# The table against feature_similarity.


def _contour(rng: np.random.Generator, n: int) -> np.ndarray:
    th = np.sort(rng.uniform(0.0, 2.0 * np.pi, n))
    r = 1.0 + 0.3 * np.sin(3.0 * th + rng.uniform(0, 6)) + 0.1 * rng.standard_normal(n)
    return normalise_for_matching(np.column_stack([r * np.cos(th), r * np.sin(th)]))


def _extract(points: np.ndarray, start: int, end: int, closed: bool) -> np.ndarray:
    n = len(points)
    if closed and end <= start:
        end += n
    return points[np.arange(start, end + 1) % n]


def _assert_table_matches(p1, b1, p2, b2, closed, tol=1e-10):
    table = similarity_table(p1, b1, p2, b2, closed)
    assert set(table) == set(KEYS)
    for key in KEYS:
        assert table[key].shape == (len(b1), len(b2))
    for i, (s1, e1) in enumerate(b1):
        for j, (s2, e2) in enumerate(b2):
            ref = feature_similarity(_extract(p1, s1, e1, closed), _extract(p2, s2, e2, closed))
            for key in KEYS:
                got, want = table[key][i, j], getattr(ref, key)
                if key == "theta_rad":
                    diff = abs(np.angle(np.exp(1j * (got - want))))
                else:
                    diff = abs(got - want)
                assert diff <= tol, (key, i, j, got, want)


@pytest.mark.parametrize("seed", range(12))
@pytest.mark.parametrize("closed", [True, False])
def test_table_matches_feature_similarity(seed, closed):
    rng = np.random.default_rng(300 + seed)
    p1, p2 = _contour(rng, int(rng.integers(5, 70))), _contour(rng, int(rng.integers(5, 70)))

    def bounds(n):
        b = rng.integers(0, n, size=(int(rng.integers(1, 8)), 2))
        if not closed:
            b.sort(axis=1)
        b[0, 1] = b[0, 0]  # whole loop (closed) or a single point (open)
        return b

    _assert_table_matches(p1, bounds(len(p1)), p2, bounds(len(p2)), closed)


def test_table_wrapping_features():
    rng = np.random.default_rng(11)
    p1, p2 = _contour(rng, 40), _contour(rng, 33)
    b1 = np.array([[35, 5], [39, 0], [0, 39], [10, 10], [20, 19]])
    b2 = np.array([[30, 2], [32, 0], [5, 5], [1, 0]])
    _assert_table_matches(p1, b1, p2, b2, True)


@pytest.mark.parametrize("seed", range(4))
def test_table_near_exact_pairs(seed):
    # A similar copy: the true pairs fit exactly, others do not.
    rng = np.random.default_rng(400 + seed)
    p1 = _contour(rng, 60)
    noise = 10.0 ** rng.uniform(-9, -4)
    p2 = _rotate(p1, rng.uniform(-3, 3), rng.uniform(0.5, 2), rng.normal(size=2))
    p2 = p2 + noise * rng.standard_normal(p2.shape)
    b = np.sort(rng.choice(60, 6, replace=False))
    bounds = np.column_stack([b, np.roll(b, -1)])
    _assert_table_matches(p1, bounds, p2, bounds, True)
    table = similarity_table(p1, bounds, p2, bounds)
    if noise < 1e-8:
        assert np.diag(table["v"]).max() < 1e-7


def test_table_straight_features_fit_exactly():
    rng = np.random.default_rng(5)
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]) - 0.5

    def dense(m):
        parts = []
        for i in range(4):
            a, b = square[i], square[(i + 1) % 4]
            u = np.sort(rng.uniform(0.0, 1.0, m))
            u[0] = 0.0
            parts.append(a + (b - a) * u[:, None])
        return np.vstack(parts)

    p1, p2 = dense(40), dense(55)
    i1, i2 = np.arange(0, 160, 40), np.arange(0, 220, 55)
    b1 = np.column_stack([i1, np.roll(i1, -1)])
    b2 = np.column_stack([i2, np.roll(i2, -1)])
    table = similarity_table(p1, b1, p2, b2)
    assert table["v"].max() < 1e-12
    assert np.allclose(table["scale"], 1.0)
    _assert_table_matches(p1, b1, p2, b2, True)


def test_table_many_kinks():
    # Enough kinks for several sweep chunks of the vectorised double sum.
    rng = np.random.default_rng(9)
    p1, p2 = _contour(rng, 1500), _contour(rng, 1300)
    s1 = np.sort(rng.choice(1500, 10, replace=False))
    s2 = np.sort(rng.choice(1300, 9, replace=False))
    b1 = np.column_stack([np.roll(s1, 1), np.roll(s1, -1)])
    b2 = np.column_stack([np.roll(s2, 1), np.roll(s2, -1)])
    table = similarity_table(p1, b1, p2, b2)
    for i, j in [(0, 0), (3, 7), (9, 8), (5, 1), (2, 4)]:
        ref = feature_similarity(_extract(p1, *b1[i], True), _extract(p2, *b2[j], True))
        for key in KEYS:
            assert table[key][i, j] == pytest.approx(getattr(ref, key), abs=1e-10)


def test_table_inputs_not_modified_and_validated():
    rng = np.random.default_rng(1)
    p1, p2 = _contour(rng, 20), _contour(rng, 20)
    b = np.array([[0, 5], [5, 0]])
    p1c, bc = p1.copy(), b.copy()
    similarity_table(p1, b, p2, b)
    assert np.array_equal(p1, p1c) and np.array_equal(b, bc)
    with pytest.raises(ValueError):
        similarity_table(p1, np.array([[0, 20]]), p2, b)
    with pytest.raises(ValueError):
        similarity_table(p1, np.array([[5, 2]]), p2, b, closed=False)
    with pytest.raises(ValueError):
        similarity_table(p1, np.array([[0.0, 2.0]]), p2, b)
    empty = similarity_table(p1, np.zeros((0, 2), dtype=int), p2, b)
    assert empty["v"].shape == (0, 2)

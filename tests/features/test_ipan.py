"""IPAN99 passes against direct per-vertex implementations of the same definitions."""

import numpy as np
import pytest

from shapemorph.features import arms as arm_module, ipan_sharpness, opening, suppress_non_maxima, walk as walks


def _arc_lengths(points, closed):
    ring = np.vstack([points, points[:1]]) if closed else points
    seg = np.hypot(*np.diff(ring, axis=0).T)
    return ring, seg, np.concatenate([[0.0], np.cumsum(seg)])


def brute_sharpness(points, closed, d_min, d_max, alpha_max):
    """ALGORITHM §1 pass 1, one vertex at a time, walking each arm sample by sample."""
    P = np.asarray(points, dtype=float)
    n = len(P)
    ring, _, s = _arc_lengths(P, closed)
    total = s[-1]
    h = (d_max - d_min) / 6

    def points_at(arc):
        if closed:
            arc = np.mod(arc, total)
        return np.column_stack([np.interp(arc, s, ring[:, 0]), np.interp(arc, s, ring[:, 1])])

    out = np.full(n, np.nan)
    for i in range(n):
        p = P[i]
        arms = []
        for direction in (1, -1):
            cap = total / 2 if closed else (total - s[i] if direction == 1 else s[i])
            k = np.arange(1, int(cap / h) + 2) if h > 0 else np.arange(0)
            grid = k[k * h <= cap] * h
            offset = (s[:n] - s[i]) * direction
            if closed:
                offset = np.mod(offset, total)
            on_arm = (offset > 0) & (offset <= cap)
            arcs = np.concatenate([grid, offset[on_arm]])
            where = np.concatenate([points_at(s[i] + direction * grid), P[on_arm]])
            arm = []
            for j in np.argsort(arcs, kind="stable"):  # walk outwards from p
                d = np.hypot(*(where[j] - p))
                if d > d_max:
                    break
                if d >= d_min:
                    arm.append(where[j])
            arms.append(np.reshape(arm, (-1, 2)))
        plus, minus = arms[0][:, None, :] - p, arms[1][None, :, :] - p
        if plus.size and minus.size:
            a2 = np.sum(plus**2, axis=-1)
            b2 = np.sum(minus**2, axis=-1)
            c2 = np.sum((plus - minus) ** 2, axis=-1)
            cos = np.clip((a2 + b2 - c2) / (2 * np.sqrt(a2 * b2)), -1, 1)
            best = np.arccos(cos).min()
            if best <= alpha_max:
                out[i] = np.pi - best
    return out


def brute_nms(points, closed, sigma, d_max):
    """ALGORITHM §1 pass 2 as a double loop over vertices."""
    P = np.asarray(points, dtype=float)
    n = len(P)
    _, _, s = _arc_lengths(P, closed)
    total = s[-1]

    def key(i):
        return (np.round(sigma[i] / 1e-9), -i)

    keep = []
    for v in range(n):
        if np.isnan(sigma[v]):
            continue
        suppressed = False
        for direction in (1, -1):
            j = v
            while True:
                j += direction
                if closed:
                    j_mod = j % n
                    if j_mod == v or ((s[j_mod] - s[v]) * direction) % total > total / 2:
                        break
                else:
                    j_mod = j
                    if not 0 <= j_mod < n:
                        break
                if np.hypot(*(P[j_mod] - P[v])) > d_max:
                    break
                if not np.isnan(sigma[j_mod]) and key(j_mod) > key(v):
                    suppressed = True
        if not suppressed:
            keep.append(v)
    return np.array(keep, dtype=np.int64)


def _perimeter(points, closed):
    return _arc_lengths(points, closed)[2][-1]


def _star_polygon(rng, n):
    angle = np.sort(rng.uniform(0, 2 * np.pi, n))
    radius = rng.uniform(0.3, 1.0, n)
    return np.column_stack([radius * np.cos(angle), radius * np.sin(angle)])


def _noisy_curve(rng, n, kind):
    t = np.linspace(0, 2 * np.pi, n, endpoint=False) + rng.uniform(0, 0.02, n)
    r = 1 + 0.3 * np.sin(3 * t)
    if kind == "noise":
        r = r + rng.normal(0, 0.02, n)
    elif kind == "spikes":  # hair-pins: arms whose directions interleave
        r = r + 0.4 * (np.arange(n) % 7 == 0)
    elif kind == "sawtooth":
        r = r + 0.03 * (np.arange(n) % 2)
    return np.column_stack([r * np.cos(t), r * np.sin(t)])


def _assert_same_sharpness(got, want):
    assert np.array_equal(np.isnan(got), np.isnan(want))
    # arccos loses ~1e-8 near 0 and pi; the two implementations agree far better elsewhere.
    np.testing.assert_allclose(got[~np.isnan(got)], want[~np.isnan(want)], rtol=0, atol=1e-7)


def _random_case(rng, trial):
    n = int(rng.integers(4, 40))
    closed = trial % 3 != 0
    points = _star_polygon(rng, n) if closed else np.cumsum(rng.normal(size=(n, 2)), axis=0)
    rel = rng.uniform(0.01, 0.12)
    ratio = rng.uniform(1.1, 3.0)
    alpha_max = np.deg2rad(rng.uniform(140, 178))
    length = _perimeter(points, closed)
    return points, closed, rel * length, rel * ratio * length, alpha_max


def test_sharpness_matches_brute_force_on_random_polygons():
    rng = np.random.default_rng(20240601)
    for trial in range(300):
        points, closed, d_min, d_max, alpha_max = _random_case(rng, trial)
        got = ipan_sharpness(points, closed, d_min, d_max, alpha_max)
        want = brute_sharpness(points, closed, d_min, d_max, alpha_max)
        _assert_same_sharpness(got, want)


@pytest.mark.parametrize("kind", ["smooth", "noise", "spikes", "sawtooth", "open"])
def test_sharpness_matches_brute_force_on_dense_curves(kind):
    rng = np.random.default_rng(7)
    for _ in range(3):
        n = int(rng.integers(80, 160))
        points = _noisy_curve(rng, n, "noise" if kind == "open" else kind)
        closed = kind != "open"
        if not closed:
            points = points[: n // 2]
        length = _perimeter(points, closed)
        rel, ratio = rng.uniform(0.01, 0.05), rng.uniform(1.2, 3.0)
        alpha_max = np.deg2rad(rng.uniform(140, 175))
        got = ipan_sharpness(points, closed, rel * length, rel * ratio * length, alpha_max)
        want = brute_sharpness(points, closed, rel * length, rel * ratio * length, alpha_max)
        _assert_same_sharpness(got, want)


@pytest.mark.parametrize("per_side", [1, 3, 25])
def test_sharpness_matches_brute_force_on_exact_grid_ties(per_side):
    # Axis-aligned straight edges put grid samples exactly on d_min and d_max.
    corners = np.array([(0.0, 0.0), (4.0, 0.0), (4.0, 1.0), (0.0, 1.0)])
    t = np.arange(per_side) / per_side
    nxt = np.roll(corners, -1, axis=0)
    points = np.vstack([a + (b - a) * t[:, None] for a, b in zip(corners, nxt)])
    length = 10.0
    for rel, ratio in [(0.015, 2.0), (0.05, 2.0), (0.1, 1.5)]:
        args = (points, True, rel * length, rel * ratio * length, np.deg2rad(165))
        _assert_same_sharpness(ipan_sharpness(*args), brute_sharpness(*args))


def test_equal_window_uses_vertices_only():
    rng = np.random.default_rng(3)
    points = _star_polygon(rng, 30)
    d = 0.2 * _perimeter(points, True)
    got = ipan_sharpness(points, True, d, d, np.deg2rad(170))
    _assert_same_sharpness(got, brute_sharpness(points, True, d, d, np.deg2rad(170)))


def test_open_curve_endpoints_are_not_candidates():
    points = np.array([(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (2.0, 1.0)])
    sigma = ipan_sharpness(points, False, 0.2, 0.4, np.deg2rad(165))
    assert np.isnan(sigma[[0, -1]]).all()
    assert np.isfinite(sigma[[1, 2]]).all()
    np.testing.assert_allclose(sigma[1:3], np.pi / 2, atol=1e-12)


def test_invalid_window_raises():
    points = np.array([(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)])
    with pytest.raises(ValueError):
        ipan_sharpness(points, True, 0.0, 0.1, 2.8)
    with pytest.raises(ValueError):
        ipan_sharpness(points, True, 0.2, 0.1, 2.8)


def test_inputs_not_mutated():
    rng = np.random.default_rng(11)
    points = _star_polygon(rng, 20)
    copy = points.copy()
    sigma = ipan_sharpness(points, True, 0.1, 0.2, np.deg2rad(165))
    sigma_copy = sigma.copy()
    suppress_non_maxima(points, True, sigma, 0.2)
    np.testing.assert_array_equal(points, copy)
    np.testing.assert_array_equal(sigma, sigma_copy)


def test_suppression_matches_double_loop():
    rng = np.random.default_rng(5)
    for trial in range(200):
        n = int(rng.integers(3, 60))
        closed = trial % 2 == 0
        if closed:
            points = _star_polygon(rng, n)
        else:
            points = np.cumsum(rng.normal(size=(n, 2)), axis=0)
        # Few distinct values (and sub-tolerance offsets) make plenty of ties.
        sigma = rng.integers(0, 4, n) * 0.5 + rng.choice([0.0, 1e-12], n)
        sigma[rng.random(n) < 0.3] = np.nan
        d_max = rng.uniform(0.02, 0.4) * _perimeter(points, closed)
        got = suppress_non_maxima(points, closed, sigma, d_max)
        np.testing.assert_array_equal(got, brute_nms(points, closed, sigma, d_max))
        assert got.dtype == np.int64


def test_suppression_on_real_sharpness():
    rng = np.random.default_rng(8)
    for kind in ("noise", "spikes"):
        points = _noisy_curve(rng, 150, kind)
        length = _perimeter(points, True)
        sigma = ipan_sharpness(points, True, 0.015 * length, 0.03 * length, np.deg2rad(165))
        got = suppress_non_maxima(points, True, sigma, 0.03 * length)
        np.testing.assert_array_equal(got, brute_nms(points, True, sigma, 0.03 * length))


def test_plateau_keeps_one_vertex_per_neighbourhood():
    # A regular polygon: every vertex equally sharp; the lowest index wins.
    t = np.arange(12) * 2 * np.pi / 12
    points = np.column_stack([np.cos(t), np.sin(t)])
    sigma = np.full(12, 0.5) + np.linspace(0, 1e-12, 12)  # differences below the tie tolerance
    d_max = 0.6  # sees one neighbour on each side (edge 0.518, next 1.0)
    np.testing.assert_array_equal(suppress_non_maxima(points, True, sigma, d_max), [0])


def test_no_candidates():
    points = np.array([(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)])
    got = suppress_non_maxima(points, True, np.full(3, np.nan), 0.5)
    assert got.size == 0 and got.dtype == np.int64


def _padded_hull_alpha(walk, arms, f_rows, b_rows, d_min, d_max, h):
    """The hull test on padded (rows, samples) arrays, as first written: the reference for the unpadded one."""
    k = f_rows.size
    ux, uy = arm_module.ref_dir(walk, np.concatenate([f_rows, b_rows]), d_min)
    fx, fy, bx, by = ux[:k], uy[:k], ux[k:], uy[k:]
    rx, ry = fx + bx, fy + by
    norm = np.hypot(rx, ry)
    flat = norm < 1e-6
    rx, ry = np.where(flat, -fy, rx), np.where(flat, fx, ry)
    norm = np.where(flat, 1.0, norm)
    rx, ry = np.tile(rx / norm, 2)[:, None], np.tile(ry / norm, 2)[:, None]
    vx, vy, mask = arm_module.arm_samples(walk, arms, np.concatenate([f_rows, b_rows]), d_min, d_max, h)
    d = np.sqrt(vx * vx + vy * vy)
    den = d + rx * vx + ry * vy
    on_cut = (mask & (den <= 1e-9 * d)).any(axis=1)
    tan = (rx * vy - ry * vx) / np.where(den > 0, den, 1.0)
    lo_v, hi_v = np.where(mask, tan, np.inf), np.where(mask, tan, -np.inf)
    r = np.arange(2 * k)
    j_lo, j_hi = np.argmin(lo_v, axis=1), np.argmax(hi_v, axis=1)
    t_lo, t_hi = lo_v[r, j_lo], hi_v[r, j_hi]
    nonempty = mask.any(axis=1)
    both = nonempty[:k] & nonempty[k:]
    ok = both & ~on_cut[:k] & ~on_cut[k:] & ((t_lo[k:] > t_hi[:k]) | (t_hi[k:] < t_lo[:k]))
    q = np.flatnonzero(ok)
    c = np.maximum(
        opening.cos_angle(vx[q, j_hi[q]], vy[q, j_hi[q]], vx[k + q, j_lo[k + q]], vy[k + q, j_lo[k + q]]),
        opening.cos_angle(vx[q, j_lo[q]], vy[q, j_lo[q]], vx[k + q, j_hi[k + q]], vy[k + q, j_hi[k + q]]),
    )
    out = np.full(k, np.nan)
    out[q] = np.arccos(c)
    return out, both & ~ok


def _hull_cases():
    rng = np.random.default_rng(11)
    for trial in range(120):
        yield _random_case(rng, trial)[:4]
    for kind in ("smooth", "noise", "spikes", "sawtooth"):
        points = _noisy_curve(rng, 300, kind)
        length = _perimeter(points, True)
        yield points, True, 0.015 * length, 0.03 * length
        yield points[:150], False, 0.02 * length, 0.05 * length
    points = _star_polygon(rng, 40)
    d = 0.1 * _perimeter(points, True)
    yield points, True, d, d  # no grid samples


@pytest.mark.parametrize("budget", [None, 7])
def test_unpadded_hull_matches_padded_formulation(monkeypatch, budget):
    if budget is not None:  # many small blocks, and rows larger than a block
        monkeypatch.setattr(opening, "_SAMPLES", budget)
    for points, closed, d_min, d_max in _hull_cases():
        walk = walks.make_walk(np.ascontiguousarray(points, dtype=float), closed)
        h = (d_max - d_min) / 6.0
        arms = arm_module.find_arms(walk, d_min, d_max, h)
        f = np.arange(walk.n)
        b = 2 * walk.n - 1 - f
        got, got_undecided = opening.hull_alpha(walk, arms, f, b, d_min, d_max, h)
        want, want_undecided = _padded_hull_alpha(walk, arms, f, b, d_min, d_max, h)
        np.testing.assert_array_equal(got, want)  # same samples chosen: bit for bit
        np.testing.assert_array_equal(got_undecided, want_undecided)


@pytest.mark.parametrize("strict", [True, False])
def test_first_hit_matches_linear_scan(strict):
    # The arc-length jumps may only pass vertices that are inside the disc.
    rng = np.random.default_rng(5)
    for trial in range(60):
        closed = trial % 2 == 0
        kind = ("smooth", "noise", "spikes", "sawtooth")[trial % 4]
        points = _noisy_curve(rng, int(rng.integers(20, 400)), kind)
        if not closed:
            points = points[: points.shape[0] // 2]
        walk = walks.make_walk(points, closed)
        radius = rng.uniform(0.01, 0.6) * _perimeter(points, closed)
        rows = np.arange(walk.pos.size)
        start = walk.pos + rng.integers(1, 4, rows.size)
        got = walks.first_hit(walk, rows, start.copy(), radius, strict)
        for r in rows:
            want = walk.end[r]
            for m in range(start[r], walk.end[r]):
                dx, dy = walk.x[m] - walk.x[walk.pos[r]], walk.y[m] - walk.y[walk.pos[r]]
                d2 = dx * dx + dy * dy
                if (d2 > radius * radius) if strict else (d2 >= radius * radius):
                    want = m
                    break
            assert got[r] == want

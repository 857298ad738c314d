"""Tests for intrinsic feature interpolation and gap-free reconstruction (Sederberg et al. 1993)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.optimize

from shapemorph.errors import InvalidShapeError
from shapemorph.geometry import resample_uniform
from shapemorph.interpolate import FeatureInterpolator, FrameInterpolator, linear_frames
from shapemorph.interpolate import intrinsic as intrinsic_module
from shapemorph.interpolate.intrinsic import _length_tweak, _similarity_weight, _tweak_weights

CLOSINGS = ["similarity", "paper"]


def _rot(theta: float) -> np.ndarray:
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s], [s, c]])


def _diag(*shapes: np.ndarray) -> float:
    pts = np.vstack(shapes)
    return float(np.hypot(*(pts.max(0) - pts.min(0))))


def _area(poly: np.ndarray) -> float:
    x, y = poly[..., 0], poly[..., 1]
    return 0.5 * (np.sum(x * np.roll(y, -1, -1), -1) - np.sum(np.roll(x, -1, -1) * y, -1))


def _edge_lengths(poly: np.ndarray) -> np.ndarray:
    return np.linalg.norm(np.roll(poly, -1, -2) - poly, axis=-1)


def _ellipse(n: int, a: float = 1.0, b: float = 1.0, phase: float = 0.0) -> np.ndarray:
    s = phase + 2 * np.pi * np.arange(n) / n
    return np.column_stack([a * np.cos(s), b * np.sin(s)])


def _star(n_per_edge: int, points: int = 5, inner: float = 0.4, phase: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Star polygon resampled along its edges; returns the contour and its corner indices."""
    k = 2 * points
    ang = phase + np.pi / 2 + np.pi * np.arange(k) / points
    rad = np.where(np.arange(k) % 2 == 0, 1.0, inner)
    corners = np.column_stack([rad * np.cos(ang), rad * np.sin(ang)])
    return _densify(corners, n_per_edge)


def _densify(corners: np.ndarray, n_per_edge: int) -> tuple[np.ndarray, np.ndarray]:
    u = np.arange(n_per_edge)[:, None] / n_per_edge
    segs = [c0 + u * (c1 - c0) for c0, c1 in zip(corners, np.roll(corners, -1, 0))]
    return np.vstack(segs), n_per_edge * np.arange(corners.shape[0])


def _morph(P, Q, anchors, ts, closed=True, closing="similarity"):
    fi = FrameInterpolator(P[anchors], Q[anchors], closed)
    fe = FeatureInterpolator(P, Q, anchors, closed, closing=closing)
    frames = fi(ts)
    out, ends = fe._evaluate(ts, frames)
    return out, frames, ends


def _check_gap_free(out, frames, ends, anchors, closed, tol):
    next_frame = np.roll(frames, -1, axis=-2) if closed else frames[..., 1:, :]
    assert np.abs(ends - next_frame).max() <= tol
    assert np.abs(out[..., anchors, :] - frames).max() <= tol


def _pairs():
    """(name, P, Q, anchors, closed) test pairs, all seeded."""
    rng = np.random.default_rng(42)
    n = 120
    circle = _ellipse(n)
    anchors_c = np.sort(rng.choice(n, 7, replace=False))
    star, star_idx = _star(12)
    star2, _ = _star(12, inner=0.6, phase=0.3)
    star2 = star2 * [1.4, 0.8] + [0.5, -2.0]
    thin, thin_idx = _densify(np.array([[0, 0], [100, 0], [100, 1], [0, 1]], float), 50)
    thin_q = thin @ _rot(np.pi / 2).T * [1.0, 0.5]
    square, _ = _densify(np.array([[0, 0], [1, 0], [2, 0], [2, 2], [1, 2], [0, 2]], float), 10)
    square_idx = 10 * np.arange(6)  # midpoints of two sides are anchors: collinear frame triangles
    diamond = square @ _rot(np.pi / 4).T * 1.2
    diamond[5:15] += [0.0, 0.3]
    flip_p, flip_idx = _densify(np.array([[0, 0], [2, 0], [2, 1], [1, 0.5], [0, 1]], float), 10)
    flip_q, _ = _densify(np.array([[0, 0], [2, 0], [2, 1], [1, 1.6], [0, 1]], float), 10)
    open_p = np.column_stack([np.linspace(0, 3, 40), np.sin(np.linspace(0, 3, 40))])
    open_q = open_p @ _rot(2.0).T * 0.7 + [1, 1]
    open_q[:, 1] += 0.2 * np.cos(np.linspace(0, 6, 40))
    return [
        ("circle-ellipse", circle, _ellipse(n, 3.0, 0.5, 0.4) + [2, 1], anchors_c, True),
        ("circle-rotated", circle, circle @ _rot(2.5).T, anchors_c, True),
        ("star-star", star, star2, star_idx, True),
        ("star-circle", star, _ellipse(star.shape[0], 1.0, 1.0, np.pi / 2), star_idx, True),
        ("thin-rect", thin, thin_q, thin_idx, True),
        ("thin-ellipse", thin, resample_uniform(_ellipse(400, 50, 0.5), True, thin.shape[0]), thin_idx, True),
        ("collinear-frame", square, diamond, square_idx, True),
        ("convex-reflex-flip", flip_p, flip_q, flip_idx, True),
        ("open", open_p, open_q, np.array([0, 9, 25, 39]), False),
        ("open-one-edge", open_p, open_q, np.array([0, 39]), False),
    ]


PAIRS = _pairs()
IDS = [p[0] for p in PAIRS]


@pytest.mark.parametrize("closing", CLOSINGS)
@pytest.mark.parametrize("name, P, Q, anchors, closed", PAIRS, ids=IDS)
def test_endpoints_gap_free_and_finite(name, P, Q, anchors, closed, closing) -> None:
    tol = 1e-9 * _diag(P, Q)
    ts = np.linspace(0.0, 1.0, 201)
    out, frames, ends = _morph(P, Q, anchors, ts, closed, closing)
    assert np.isfinite(out).all()
    assert np.abs(out[0] - P).max() <= tol
    assert np.abs(out[-1] - Q).max() <= tol
    _check_gap_free(out, frames, ends, anchors, closed, tol)


def test_flip_frame_stays_near_linear_path() -> None:
    _, P, Q, anchors, _ = next(p for p in PAIRS if p[0] == "convex-reflex-flip")
    out, _, _ = _morph(P, Q, anchors, np.array([0.5]))
    assert np.abs(out[0] - 0.5 * (P + Q)).max() < 0.1


@pytest.mark.parametrize("closing", CLOSINGS)
@pytest.mark.parametrize("angle_deg", [90.0, 150.0])
def test_rotated_copy_stays_congruent(angle_deg: float, closing: str) -> None:
    P, _ = _star(10)
    anchors = np.array([0, 10, 20, 35, 50, 60, 80])  # not all at corners: features have corners inside
    Q = P @ _rot(np.deg2rad(angle_deg)).T + [3.0, -1.0]
    ts = np.linspace(0.0, 1.0, 51)
    out, _, _ = _morph(P, Q, anchors, ts, closing=closing)
    np.testing.assert_allclose(_area(out), _area(P), rtol=1e-6)
    np.testing.assert_allclose(_edge_lengths(out), np.broadcast_to(_edge_lengths(P), out.shape[:2]), atol=1e-6)
    # the vertex-wise linear blend visibly shrinks: this pins the difference
    assert _area(linear_frames(P, Q, 0.5)) < 0.8 * _area(P)


@pytest.mark.parametrize("closing", CLOSINGS)
def test_array_equals_stacked_single_calls(closing: str) -> None:
    _, P, Q, anchors, closed = PAIRS[2]
    fi = FrameInterpolator(P[anchors], Q[anchors], closed)
    fe = FeatureInterpolator(P, Q, anchors, closed, closing=closing)
    ts = np.linspace(0.0, 1.0, 9)
    stacked = np.stack([fe(t, fi(t)) for t in ts])
    np.testing.assert_allclose(fe(ts, fi(ts)), stacked, rtol=0, atol=1e-12)
    assert fe(0.5, fi(0.5)).shape == P.shape


def _continuity_pairs():
    star, idx = _star(10)
    warped = star * (1 + 0.2 * np.sin(3 * np.arctan2(star[:, 1], star[:, 0])))[:, None]
    yield star, warped @ _rot(2.4).T + [1, 0], idx
    yield star, _star(10, inner=0.7, phase=0.5)[0] * [1.5, 0.7], idx
    circle = _ellipse(90)
    yield circle, _ellipse(90, 2.0, 0.6, 1.0) @ _rot(-1.2).T, np.array([0, 13, 30, 44, 61, 77])


@pytest.mark.parametrize("k", range(3))
def test_continuity_in_t(k: int) -> None:
    P, Q, anchors = list(_continuity_pairs())[k]
    out, _, _ = _morph(P, Q, anchors, np.linspace(0.0, 1.0, 101))
    steps = np.linalg.norm(np.diff(out, axis=0), axis=-1)
    assert steps.max() <= 10.0 * np.median(steps)


def test_turning_angles_are_blended_unwrapped() -> None:
    # a sharp left spike (tip turn ~ -174 deg) becomes a sharp right spike (~ +174 deg);
    # unwrapped blending passes through a straight edge, shortest-angle blending would fold it
    P = np.array([[0.0, 0.0], [1.0, 0.0], [1.05, 1.0], [1.1, 0.0], [2.0, 0.0]])
    Q = P * [1.0, -1.0]
    anchors = np.array([0, 4])
    fi = FrameInterpolator(P[anchors], Q[anchors], closed=False)
    fe = FeatureInterpolator(P, Q, anchors, closed=False)
    ts = np.array([0.25, 0.5, 0.75])
    out = fe(ts, fi(ts))
    assert np.abs(out[1, :, 1]).max() < 1e-9  # straight at t = 0.5
    assert np.all(np.diff(out[1, :, 0]) > 0)  # and not folded back on itself
    assert out[0, 2, 1] > 0.3 and out[2, 2, 1] < -0.3


def test_loop_feature_with_degenerate_frame_edge() -> None:
    n = 60
    s = 2 * np.pi * np.arange(n) / n
    base = np.column_stack([np.cos(s), np.sin(s)])
    loop_s = np.linspace(0, 2 * np.pi, 13)[1:-1]

    def with_loop(radius: float, phase: float) -> np.ndarray:
        c = base[10] + radius * np.array([np.cos(phase), np.sin(phase)])
        loop = c - radius * np.column_stack([np.cos(phase + loop_s), np.sin(phase + loop_s)])
        return np.vstack([base[:11], loop, base[10:]])  # vertex 10 and 22 coincide

    P, Q = with_loop(0.2, 0.0), with_loop(0.35, 1.0) @ _rot(0.8).T
    anchors = np.array([0, 10, 22, 40, 55])
    for closing in CLOSINGS:
        fe = FeatureInterpolator(P, Q, anchors, closing=closing)
        assert fe._degenerate.tolist() == [False, True, False, False, False]
        out, frames, ends = _morph(P, Q, anchors, np.linspace(0, 1, 101), closing=closing)
        tol = 1e-9 * _diag(P, Q)
        assert np.isfinite(out).all()
        assert np.abs(out[0] - P).max() <= tol and np.abs(out[-1] - Q).max() <= tol
        _check_gap_free(out, frames, ends, anchors, True, tol)


def test_anchor_not_at_vertex_zero() -> None:
    _, P, Q, _, _ = PAIRS[2]
    anchors = np.array([5, 30, 47, 80, 101])
    out, frames, ends = _morph(P, Q, anchors, np.linspace(0, 1, 11))
    tol = 1e-9 * _diag(P, Q)
    assert np.abs(out[0] - P).max() <= tol and np.abs(out[-1] - Q).max() <= tol
    _check_gap_free(out, frames, ends, anchors, True, tol)


def test_paper_closing_only_tweaks_lengths() -> None:
    # with the tweak accepted, edge directions are those of the intrinsic blend:
    # the two closings differ within a feature only by edge lengths (and a rotation per feature)
    _, P, Q, anchors, closed = PAIRS[0]
    fi = FrameInterpolator(P[anchors], Q[anchors], closed)
    frames = fi(0.5)
    sim = FeatureInterpolator(P, Q, anchors, closing="similarity")(0.5, frames)
    pap = FeatureInterpolator(P, Q, anchors, closing="paper")(0.5, frames)
    assert np.abs(sim - pap).max() > 1e-6
    d_sim, d_pap = np.roll(sim, -1, 0) - sim, np.roll(pap, -1, 0) - pap
    turn = lambda d: np.angle((d[1:, 0] + 1j * d[1:, 1]) / (d[:-1, 0] + 1j * d[:-1, 1]))  # noqa: E731
    inner = ~np.isin(np.arange(1, P.shape[0]), anchors)  # turn i is at vertex i + 1
    np.testing.assert_allclose(turn(d_sim)[inner], turn(d_pap)[inner], atol=1e-9)


def test_length_tweak_matches_constrained_optimiser() -> None:
    rng = np.random.default_rng(3)
    m = 7
    L1, L2 = rng.uniform(0.5, 1.5, m), rng.uniform(0.5, 1.5, m)
    beta = np.cumsum(rng.uniform(-0.6, 0.9, m))
    t = 0.4
    lengths = (1 - t) * L1 + t * L2
    unit = np.exp(1j * beta)
    target = np.sum(lengths * unit) + 0.2 - 0.1j
    starts, seg = np.array([0]), np.zeros(m, dtype=int)
    W = _tweak_weights(L1, L2, starts, np.array([m]), seg)
    new, ok = _length_tweak(lengths[None], unit[None], W, np.array([[target]]), starts, seg)
    assert ok.all()
    cons = {"type": "eq", "fun": lambda S: [np.sum((lengths + S) * unit).real - target.real,
                                           np.sum((lengths + S) * unit).imag - target.imag]}
    ref = scipy.optimize.minimize(lambda S: np.sum(S**2 / W), np.zeros(m), constraints=[cons],
                                  method="SLSQP", options={"ftol": 1e-15, "maxiter": 500})
    np.testing.assert_allclose(new[0] - lengths, ref.x, atol=1e-6)
    assert abs(np.sum(new[0] * unit) - target) < 1e-12


def test_length_tweak_parallel_edges_reports_failure() -> None:
    # all edges parallel: the 2x2 system is singular; min-norm cannot reach an off-axis target
    m = 4
    lengths = np.ones((1, m))
    unit = np.ones((1, m), dtype=complex)
    W = np.ones(m)
    starts, seg = np.array([0]), np.zeros(m, dtype=int)
    new, ok = _length_tweak(lengths, unit, W, np.array([[4.4 + 0.0j]]), starts, seg)
    assert ok.all() and np.allclose(new, 1.1)
    new, ok = _length_tweak(lengths, unit, W, np.array([[4.0 + 0.5j]]), starts, seg)
    assert not ok.any() and np.isfinite(new).all()


def test_inputs_are_not_mutated() -> None:
    _, P, Q, anchors, closed = PAIRS[2]
    P0, Q0, a0 = P.copy(), Q.copy(), anchors.copy()
    fi = FrameInterpolator(P[anchors], Q[anchors], closed)
    frames = fi(np.linspace(0, 1, 4))
    f0 = frames.copy()
    FeatureInterpolator(P, Q, anchors, closed)(np.linspace(0, 1, 4), frames)
    for x, y in ((P, P0), (Q, Q0), (anchors, a0), (frames, f0)):
        np.testing.assert_array_equal(x, y)


@pytest.mark.parametrize(
    "anchors, closed, closing",
    [
        ([3, 2, 10], True, "similarity"),
        ([0, 5, 5, 10], True, "similarity"),
        ([0, 5, 200], True, "similarity"),
        ([1, 5, 119], False, "similarity"),
        ([0, 5, 118], False, "similarity"),
        ([0, 5, 10], True, "sederberg"),
        ([], True, "similarity"),
    ],
)
def test_invalid_arguments_raise(anchors, closed, closing) -> None:
    P = _ellipse(120)
    with pytest.raises(InvalidShapeError):
        FeatureInterpolator(P, P, np.array(anchors, dtype=int), closed, closing=closing)


def test_wrong_frames_shape_raises() -> None:
    P = _ellipse(30)
    fe = FeatureInterpolator(P, P, np.array([0, 10, 20]))
    with pytest.raises(InvalidShapeError):
        fe(np.linspace(0, 1, 3), np.zeros((2, 3, 2)))


def test_paper_closing_falls_back_to_similarity_when_tweak_fails() -> None:
    # a quarter-circle feature cannot close onto a nearly zero-length frame edge with
    # positive lengths (its edges all point into one half-plane): per-feature fallback
    P = _ellipse(40)
    anchors = np.array([0, 10, 20, 30])
    frames = P[anchors].copy()
    frames[1] = 0.99 * frames[0] + 0.01 * frames[1]
    ts = np.array([0.5])
    paper, ends = FeatureInterpolator(P, P, anchors, closing="paper")._evaluate(ts, frames[None])
    sim = FeatureInterpolator(P, P, anchors, closing="similarity")(ts, frames[None])
    assert np.isfinite(paper).all()
    _check_gap_free(paper, frames[None], ends, anchors, True, 1e-12)
    np.testing.assert_allclose(paper[0, :10], sim[0, :10], atol=1e-12)
    assert np.abs(paper[0, 10:] - sim[0, 10:]).max() > 1e-6  # the other features were tweaked


def _reference_similarity(fe: FeatureInterpolator, ts: np.ndarray, frames: np.ndarray) -> np.ndarray:
    """The similarity closing written out feature by feature: exp per edge, local sums, no chunks."""
    t = ts[:, None]
    fz = frames[..., 0] + 1j * frames[..., 1]
    axis = fe._unit_axis(fz)
    n_edges = fe._seg.size
    vertex = (fe._a0 + np.arange(n_edges)) % fe._n if fe.closed else np.arange(n_edges)
    out = np.empty((ts.size, fe._n), dtype=np.complex128)
    for f, (s, c) in enumerate(zip(fe._starts, fe._counts)):
        e = slice(s, s + c)
        lengths = fe._L1[e] + t * fe._dL[e]
        edges = lengths * np.exp(1j * (fe._beta1[e] + t * fe._dbeta[e]))
        local = np.cumsum(edges, axis=1) - edges
        end, arc = edges.sum(axis=1), lengths.sum(axis=1)
        v_a, v_b = fz[:, fe._ia[f]], fz[:, fe._ib[f]]
        target = np.conj(axis[:, f]) * (v_b - v_a)
        additive = fe._degenerate[f] | (np.abs(end) <= 1e-6 * arc)
        w = np.where(additive, 0.0, _similarity_weight(np.abs(end) / arc))
        ratio = np.where(additive, 1.0, target / np.where(additive, 1.0, end))
        inc = fe._inc1[e] + t * fe._dinc[e]
        frac = np.cumsum(inc, axis=1) - inc
        local = (w * ratio + 1.0 - w)[:, None] * local + ((1.0 - w) * (target - end))[:, None] * frac
        out[:, vertex[e]] = v_a[:, None] + axis[:, f, None] * local
    if not fe.closed:
        out[:, -1] = fz[:, -1]
    return out.view(np.float64).reshape(ts.size, fe._n, 2)


def _reference_cases():
    for name, P, Q, anchors, closed in PAIRS:
        yield name, P, Q, anchors, closed
    _, P, Q, _, _ = PAIRS[2]
    yield "star-anchor-5", P, Q, np.array([5, 30, 47, 80, 101]), True
    yield "frond", _frond(1.0, 1.0, 0.02), _frond(1.6, 0.7, -0.05) @ _rot(0.7).T, np.array([0, 10, 27, 45, 60]), True


def _frond(length: float, aspect: float, spread: float) -> np.ndarray:
    """An ellipse with a thin frond out of vertex 10 and back: its feature's chord is short."""
    s = 2 * np.pi * np.arange(60) / 60
    base = np.column_stack([np.cos(s), aspect * np.sin(s)])
    out_ = np.column_stack([np.linspace(0.05, length, 8), np.zeros(8)])
    back = np.column_stack([np.linspace(length, 0.05, 8), np.linspace(0.0, spread, 8) + 0.02])
    return np.vstack([base[:11], base[10] + out_, base[10] + back, base[11:]])


@pytest.mark.parametrize("case", list(_reference_cases()), ids=lambda c: c[0])
@pytest.mark.parametrize("chunk", [None, 64])
def test_similarity_closing_matches_feature_by_feature_reference(case, chunk, monkeypatch) -> None:
    # the single running sum over all features, the rotation products of evenly spaced
    # times and the chunking (small chunks with a remainder) against the plain formula
    name, P, Q, anchors, closed = case
    if chunk is not None:
        monkeypatch.setattr(intrinsic_module, "_CHUNK_ELEMENTS", chunk)
        monkeypatch.setattr(intrinsic_module, "_MIN_CHUNK_ROWS", 3)
    fi = FrameInterpolator(P[anchors], Q[anchors], closed)
    fe = FeatureInterpolator(P, Q, anchors, closed)
    tol = 1e-11 * _diag(P, Q)
    for ts in (np.linspace(0.0, 1.0, 101), np.array([0.9, 0.05, 0.37, 0.5, 0.61])):
        frames = fi(ts)
        np.testing.assert_allclose(fe(ts, frames), _reference_similarity(fe, ts, frames), rtol=0, atol=tol)


def test_frond_uses_the_additive_blend() -> None:
    # the reference case above must exercise the blend into the additive closing
    _, P, Q, anchors, closed = next(c for c in _reference_cases() if c[0] == "frond")
    fe = FeatureInterpolator(P, Q, anchors, closed)
    fi = FrameInterpolator(P[anchors], Q[anchors], closed)
    ts = np.linspace(0.0, 1.0, 101)
    out, ends = fe._evaluate(ts, fi(ts))
    z = P[anchors[2]] - P[anchors[1]]
    assert np.hypot(*z) < 0.3 * np.sum(np.hypot(*np.diff(P[anchors[1] : anchors[2] + 1], axis=0).T))
    _check_gap_free(out, fi(ts), ends, anchors, closed, 1e-9 * _diag(P, Q))

import numpy as np
import pytest

from shapemorph.correspond.align import align_vertices


def circle(n, r=1.0, phase=0.0):
    t = np.linspace(0, 2 * np.pi, n, endpoint=False) + phase
    return np.c_[r * np.cos(t), r * np.sin(t)]


def contains_rows(big, small, tol=1e-12):
    d = np.abs(big[:, None, :] - small[None, :, :]).max(-1)
    return (d.min(0) <= tol).all()


@pytest.mark.parametrize("seed", range(5))
def test_alignment_keeps_every_vertex_and_gives_equal_counts(seed):
    rng = np.random.default_rng(seed)
    n1, n2 = rng.integers(10, 60, size=2)
    P = circle(n1) * (1 + 0.1 * rng.random((n1, 1)))
    Q = circle(n2, 2.0) * (1 + 0.1 * rng.random((n2, 1)))
    k = 4
    i = np.sort(rng.choice(n1, k, replace=False))
    j = np.sort(rng.choice(n2, k, replace=False))
    j = np.roll(j, rng.integers(k))  # cyclic start anywhere
    a = align_vertices(P, Q, np.c_[i, j])
    assert a.source.shape == a.target.shape
    assert contains_rows(a.source, P) and contains_rows(a.target, Q)
    np.testing.assert_array_equal(a.source[a.anchors], P[i])
    np.testing.assert_array_equal(a.target[a.anchors], Q[j])
    assert set(a.source_vertex[a.source_vertex >= 0]) == set(range(n1))
    assert set(a.target_vertex[a.target_vertex >= 0]) == set(range(n2))


def test_proportional_chord_length_between_anchors():
    # Source edge [0,0]-[1,0] with midpoint; target edge [0,0]-[4,0] with a vertex at 1.
    P = np.array([[0, 0], [0.5, 0], [1, 0], [1, 1], [0, 1]], float)
    Q = np.array([[0, 0], [1, 0], [4, 0], [4, 4], [0, 4]], float)
    a = align_vertices(P, Q, np.array([[0, 0], [2, 2], [3, 3], [4, 4]]))
    # The target vertex at 1/4 of the feature inserts a source point at x=0.25.
    assert any(np.allclose(p, [0.25, 0]) for p in a.source)
    assert any(np.allclose(q, [2.0, 0]) for q in a.target)  # source midpoint -> x=2 on target
    # Parameters equal for every aligned vertex along the first feature.
    first = slice(a.anchors[0], a.anchors[1] + 1)
    np.testing.assert_allclose(a.source[first, 0] / 1.0, a.target[first, 0] / 4.0)


def test_open_alignment_keeps_endpoints():
    P = np.c_[np.linspace(0, 1, 7), np.zeros(7)]
    Q = np.c_[np.linspace(0, 3, 4), np.ones(4)]
    a = align_vertices(P, Q, np.array([[0, 0], [6, 3]]), closed=False)
    np.testing.assert_array_equal(a.source[[0, -1]], P[[0, -1]])
    np.testing.assert_array_equal(a.target[[0, -1]], Q[[0, -1]])
    np.testing.assert_allclose(a.source[:, 0], a.target[:, 0] / 3)


def _feature_param(points, start, end, closed=True):
    """Chord-length parameter in [0, 1] of each point of a closed polygon's vertex run start..end."""
    n = len(points)
    run = points[np.arange(start, end + (n if end <= start else 0) + 1) % n]
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(run, axis=0).T))])
    return s / s[-1]


@pytest.mark.parametrize("seed", range(6))
def test_every_feature_proportional_including_the_one_that_wraps(seed):
    # Aligned vertex k has the same chord-length parameter in its feature on both
    # contours; the last feature runs from the last anchor back to the first.
    rng = np.random.default_rng(seed)
    n1, n2 = rng.integers(8, 40, size=2)
    P = circle(n1, phase=rng.uniform(0, 6)) * (1 + 0.2 * rng.random((n1, 1)))
    Q = circle(n2, 2.0, phase=rng.uniform(0, 6)) * (1 + 0.2 * rng.random((n2, 1)))
    k = int(rng.integers(1, 5))
    i = np.sort(rng.choice(n1, k, replace=False))
    j = np.roll(np.sort(rng.choice(n2, k, replace=False)), rng.integers(k))
    a = align_vertices(P, Q, np.c_[i, j])
    m = a.source.shape[0]
    ends = np.append(a.anchors[1:], m)
    for f in range(k):
        u_s = _feature_param(a.source, a.anchors[f], ends[f] % m)
        u_t = _feature_param(a.target, a.anchors[f], ends[f] % m)
        np.testing.assert_allclose(u_s, u_t, atol=1e-9)


def test_last_feature_of_two_squares():
    # One square sampled at its corners, one every 0.1: the inserted source vertices
    # of the feature that wraps sit where the target's are.
    S = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    u = np.arange(40) / 10.0
    T = np.array([[x, 0] if x < 1 else [1, x - 1] if x < 2 else [3 - x, 1] if x < 3 else [0, 4 - x] for x in u])
    a = align_vertices(S, T, np.array([[0, 0], [2, 20]]))
    np.testing.assert_allclose(a.source, a.target, atol=1e-12)


def _random_pairs(rng, n1, n2, closed):
    k = int(rng.integers(1 if closed else 2, min(n1, n2) + 1))
    i = np.sort(rng.choice(n1, k, replace=False))
    j = np.sort(rng.choice(n2, k, replace=False))
    if closed:
        return np.c_[i, np.roll(j, rng.integers(k))]
    i[[0, -1]], j[[0, -1]] = [0, n1 - 1], [0, n2 - 1]
    return np.c_[np.unique(i), np.unique(j)] if len(set(i)) == len(set(j)) == k else None


@pytest.mark.parametrize("closed", [True, False])
def test_compiled_alignment_equals_numpy(closed, numpy_path):
    rng = np.random.default_rng(3)
    cases = []
    for _ in range(150):
        n1, n2 = rng.integers(3, 50, size=2)
        P, Q = rng.normal(size=(n1, 2)), rng.normal(size=(n2, 2))
        if rng.random() < 0.4:  # repeated parameters: merges within the tolerance, ties
            P, Q = np.round(P, 1), np.round(Q, 1)
        pairs = _random_pairs(rng, n1, n2, closed)
        if pairs is not None:
            cases.append((P, Q, pairs))
    for P, Q, pairs in cases:
        a = align_vertices(P, Q, pairs, closed=closed)
        b = numpy_path(align_vertices, P, Q, pairs, closed=closed)
        for field in ("source", "target", "anchors", "source_vertex", "target_vertex"):
            np.testing.assert_array_equal(getattr(a, field), getattr(b, field))


@pytest.mark.parametrize(
    "pairs",
    [[[-1, 0], [1, 2]], [[0, 0], [1, 9]], [0, 1]],
    ids=["negative index", "index past the end", "flat pairs"],
)
def test_inputs_the_kernel_declines_take_the_numpy_path(pairs, numpy_path):
    # The kernel reads pairs as (K, 2) indices inside both contours; anything else is
    # left to the numpy path, whose answer (or error) stays what it was.
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    pairs = np.array(pairs)
    try:
        expected = numpy_path(align_vertices, square, square, pairs)
    except Exception as exc:  # noqa: BLE001 - whatever numpy raises, the kernel path must too
        with pytest.raises(type(exc)):
            align_vertices(square, square, pairs)
        return
    got = align_vertices(square, square, pairs)
    np.testing.assert_array_equal(got.source, expected.source)
    np.testing.assert_array_equal(got.target, expected.target)

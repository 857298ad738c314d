import itertools

import numpy as np
import pytest

from shapemorph.correspond.skip_dp import cyclic_skip_dp, open_skip_dp


def brute_cyclic(cost, g1, g2):
    n1, n2 = cost.shape
    best = g1.sum() + g2.sum()  # nothing matched
    for m in range(1, min(n1, n2) + 1):
        for s in itertools.combinations(range(n1), m):
            for t in itertools.combinations(range(n2), m):
                base = g1.sum() - g1[list(s)].sum() + g2.sum() - g2[list(t)].sum()
                for r in range(m):
                    c = base + sum(cost[s[l], t[(l + r) % m]] for l in range(m))
                    best = min(best, c)
    return best


def brute_open(cost, g1, g2):
    n1, n2 = cost.shape
    best = np.inf
    inner1, inner2 = range(1, n1 - 1), range(1, n2 - 1)
    for m in range(0, min(n1, n2) - 1):
        for s in itertools.combinations(inner1, m):
            for t in itertools.combinations(inner2, m):
                c = cost[0, 0] + cost[-1, -1]
                c += sum(cost[a, b] for a, b in zip(s, t))
                c += g1[1:-1].sum() - g1[list(s)].sum() + g2[1:-1].sum() - g2[list(t)].sum()
                best = min(best, c)
    return best


def pair_cost(pairs, cost, g1, g2):
    used1 = set(pairs[:, 0].tolist())
    used2 = set(pairs[:, 1].tolist())
    c = sum(cost[i, j] for i, j in pairs)
    c += sum(g1[i] for i in range(len(g1)) if i not in used1)
    c += sum(g2[j] for j in range(len(g2)) if j not in used2)
    return c


def is_cyclic_monotone(js):
    if len(js) <= 1:
        return True
    drops = sum(1 for a, b in zip(js, np.roll(js, -1)) if b <= a)
    return drops <= 1


@pytest.mark.parametrize("seed", range(40))
def test_cyclic_skip_dp_equals_exhaustive_search(seed):
    rng = np.random.default_rng(seed)
    n1, n2 = rng.integers(1, 6, size=2)
    cost = rng.random((n1, n2))
    g1 = rng.random(n1) * 0.8
    g2 = rng.random(n2) * 0.8
    total, pairs = cyclic_skip_dp(cost, g1, g2)
    assert total == pytest.approx(brute_cyclic(cost, g1, g2), abs=1e-12)
    assert total == pytest.approx(pair_cost(pairs, cost, g1, g2), abs=1e-12)
    assert len(set(pairs[:, 0])) == len(pairs) == len(set(pairs[:, 1]))
    assert np.all(np.diff(pairs[:, 0]) > 0)
    assert is_cyclic_monotone(pairs[:, 1])


@pytest.mark.parametrize("seed", range(30))
def test_open_skip_dp_equals_exhaustive_search(seed):
    rng = np.random.default_rng(100 + seed)
    n1, n2 = rng.integers(2, 7, size=2)
    cost = rng.random((n1, n2))
    g1, g2 = rng.random(n1) * 0.7, rng.random(n2) * 0.7
    total, pairs = open_skip_dp(cost, g1, g2)
    assert total == pytest.approx(brute_open(cost, g1, g2), abs=1e-12)
    assert tuple(pairs[0]) == (0, 0) and tuple(pairs[-1]) == (n1 - 1, n2 - 1)
    assert np.all(np.diff(pairs, axis=0) > 0)


def test_skip_dp_leaves_a_spurious_point_unmatched():
    # Target has an extra point (index 2) that matches nothing well.
    cost = np.full((4, 5), 1.0)
    for i, j in [(0, 0), (1, 1), (2, 3), (3, 4)]:
        cost[i, j] = 0.0
    _, pairs = cyclic_skip_dp(cost, 0.3, 0.3)
    assert pairs.tolist() == [[0, 0], [1, 1], [2, 3], [3, 4]]


def test_infinite_costs_forbid_pairs():
    cost = np.zeros((3, 3))
    cost[0, 0] = np.inf
    _, pairs = cyclic_skip_dp(cost, 1.0, 1.0)
    assert [0, 0] not in pairs.tolist() and len(pairs) == 3


@pytest.mark.parametrize("closed", [True, False])
@pytest.mark.parametrize("seed", range(40))
def test_pairs_priced_above_two_skips_can_be_left_out(seed, closed):
    """The matcher leaves uncomputed (inf) every pair whose prior penalty exceeds two skips.

    With non-negative similarity costs such a pair is on no optimal path and
    sets no table entry, so the matching and its total are the same.
    """
    from shapemorph.correspond.match import _worth_computing

    rng = np.random.default_rng(seed)
    n1, n2 = int(rng.integers(2, 9)), int(rng.integers(2, 9))
    skip = float(rng.uniform(0.05, 0.5))
    similarity = rng.uniform(0.0, 3.0 * skip, (n1, n2))
    penalty = rng.uniform(0.0, 6.0 * skip, (n1, n2))
    penalty[rng.random((n1, n2)) < 0.2] = 2.0 * skip  # on the bound: computed
    need = _worth_computing(penalty, skip, closed)
    masked = np.where(need, similarity + penalty, np.inf)
    dp = cyclic_skip_dp if closed else open_skip_dp
    total_full, pairs_full = dp(similarity + penalty, skip, skip)
    total_masked, pairs_masked = dp(masked, skip, skip)
    np.testing.assert_array_equal(pairs_masked, pairs_full)
    assert total_masked == total_full


@pytest.mark.parametrize("skip", [1e-3, 0.25, 1e4, 1e7])
@pytest.mark.parametrize("seed", range(10))
def test_left_out_pairs_near_the_bound_at_any_cost_scale(seed, skip):
    """Penalties just past the bound, where the DP's relative tie tolerance bites at large scales."""
    from shapemorph.correspond.match import _SKIP_MARGIN, _worth_computing

    rng = np.random.default_rng(1000 + seed)
    n1, n2 = int(rng.integers(3, 12)), int(rng.integers(3, 12))
    largest = max(1.0, (n1 + n2) * skip)
    # Similarity 0; penalties within the DP's tie tolerance of two skips (it prefers such
    # a pair to the two skips), just past the margin, and some cheap pairs.
    kind = rng.integers(0, 3, (n1, n2))
    cost = np.select(
        [kind == 0, kind == 1],
        [2.0 * skip + rng.uniform(0.0, 1e-12, (n1, n2)) * largest,
         2.0 * skip + _SKIP_MARGIN * largest * rng.uniform(1.0, 1.5, (n1, n2))],
        rng.uniform(0.0, skip, (n1, n2)),
    )  # fmt: skip
    for closed, dp in ((True, cyclic_skip_dp), (False, open_skip_dp)):
        need = _worth_computing(cost, skip, closed)
        assert not need.all()
        total_full, pairs_full = dp(cost, skip, skip)
        total_masked, pairs_masked = dp(np.where(need, cost, np.inf), skip, skip)
        np.testing.assert_array_equal(pairs_masked, pairs_full)
        assert total_masked == total_full

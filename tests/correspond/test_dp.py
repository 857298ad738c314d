"""Cyclic and open correspondence DPs against exhaustive enumeration; pruning."""

from __future__ import annotations

import numpy as np
import pytest

from shapemorph.correspond.dp import cyclic_dp, open_dp, prune_one_to_one

MOVES = ((1, 0), (0, 1), (1, 1))


def _lattice_paths(n1: int, n2: int):
    """All monotone E/S/SE lattice paths from (0, 0) to (n1, n2), as node lists."""
    if (n1, n2) == (0, 0):
        yield [(0, 0)]
        return
    for di, dj in MOVES:
        if n1 - di >= 0 and n2 - dj >= 0:
            for p in _lattice_paths(n1 - di, n2 - dj):
                yield p + [(n1, n2)]


def _brute_cyclic(cost: np.ndarray) -> float:
    n1, n2 = cost.shape
    best = np.inf
    for k in range(n2):  # start pair (0, k)
        for path in _lattice_paths(n1, n2):
            # The closing node (n1, n2) is the start pair again: count it once.
            total = sum(cost[i % n1, (j + k) % n2] for i, j in path[:-1])
            best = min(best, total)
    return best


def _brute_open(cost: np.ndarray) -> float:
    n1, n2 = cost.shape
    return min(sum(cost[i, j] for i, j in path) for path in _lattice_paths(n1 - 1, n2 - 1))


def _cases():
    for seed in range(30):
        rng = np.random.default_rng(seed)
        n1, n2 = (int(x) for x in rng.integers(2, 6, size=2))
        yield seed, rng.uniform(0.0, 1.0, size=(n1, n2))


@pytest.mark.parametrize("seed,cost", list(_cases()))
def test_cyclic_dp_equals_exhaustive_enumeration(seed, cost):
    n1, n2 = cost.shape
    total, path = cyclic_dp(cost)
    assert total == pytest.approx(_brute_cyclic(cost), abs=1e-12)
    # The path is a closed cyclic monotone correspondence with that cost
    # (positive costs: no optimal path revisits a pair).
    assert path.shape[1] == 2 and path[0, 0] == 0
    assert len({tuple(p) for p in path}) == len(path)
    assert cost[path[:, 0], path[:, 1]].sum() == pytest.approx(total, abs=1e-12)
    steps = [((b[0] - a[0]) % n1, (b[1] - a[1]) % n2) for a, b in zip(path, np.roll(path, -1, axis=0))]
    assert all(s in MOVES for s in steps)
    assert sum(s[0] for s in steps) == n1 and sum(s[1] for s in steps) == n2


@pytest.mark.parametrize("seed,cost", list(_cases()))
def test_open_dp_equals_exhaustive_enumeration(seed, cost):
    n1, n2 = cost.shape
    total, path = open_dp(cost)
    assert total == pytest.approx(_brute_open(cost), abs=1e-12)
    assert tuple(path[0]) == (0, 0) and tuple(path[-1]) == (n1 - 1, n2 - 1)
    assert all(tuple(s) in MOVES for s in np.diff(path, axis=0))
    assert cost[path[:, 0], path[:, 1]].sum() == pytest.approx(total, abs=1e-12)


@pytest.mark.parametrize("shape", [(1, 1), (1, 4), (4, 1)])
def test_dps_on_degenerate_sizes(shape):
    rng = np.random.default_rng(0)
    cost = rng.uniform(0.0, 1.0, size=shape)
    total, path = cyclic_dp(cost)
    assert total == pytest.approx(_brute_cyclic(cost), abs=1e-12)
    assert len({tuple(p) for p in path}) == len(path)
    total, path = open_dp(cost)
    assert total == pytest.approx(_brute_open(cost), abs=1e-12)


def test_cyclic_dp_is_invariant_to_the_start_points():
    rng = np.random.default_rng(1)
    cost = rng.uniform(0.0, 1.0, size=(7, 9))
    total, _ = cyclic_dp(cost)
    assert cyclic_dp(np.roll(cost, 3, axis=0))[0] == pytest.approx(total, abs=1e-12)
    assert cyclic_dp(np.roll(cost, -4, axis=1))[0] == pytest.approx(total, abs=1e-12)


def test_cyclic_dp_finds_a_planted_shift():
    n = 12
    cost = np.ones((n, n))
    cost[np.arange(n), (np.arange(n) + 5) % n] = 0.0
    total, path = cyclic_dp(cost)
    assert total == 0.0
    assert sorted(map(tuple, path)) == [(i, (i + 5) % n) for i in range(n)]


def test_dp_rejects_bad_cost():
    with pytest.raises(ValueError):
        cyclic_dp(np.zeros((0, 3)))
    with pytest.raises(ValueError):
        open_dp(np.array([[0.0, np.nan]]))


def test_prune_greedy_rule_by_hand():
    cost = np.full((4, 4), 9.0)
    path = np.array([[0, 0], [1, 0], [2, 1], [2, 2], [3, 3]])
    for (i, j), c in zip(path, [0.5, 0.1, 0.3, 0.2, 0.4]):
        cost[i, j] = c
    # Ascending: (1,0) in, (2,2) in, (2,1) out (2 used), (3,3) in, (0,0) out (0 used).
    assert prune_one_to_one(path, cost).tolist() == [[1, 0], [2, 2], [3, 3]]


def test_prune_ties_keep_path_order():
    cost = np.zeros((2, 2))
    path = np.array([[0, 0], [0, 1], [1, 1]])
    assert prune_one_to_one(path, cost).tolist() == [[0, 0], [1, 1]]


@pytest.mark.parametrize("seed", range(20))
def test_prune_gives_a_cyclic_one_to_one_correspondence(seed):
    rng = np.random.default_rng(500 + seed)
    n1, n2 = (int(x) for x in rng.integers(3, 12, size=2))
    cost = rng.uniform(0.0, 1.0, size=(n1, n2))
    _, path = cyclic_dp(cost)
    kept = prune_one_to_one(path, cost)
    assert len(np.unique(kept[:, 0])) == len(kept) == len(np.unique(kept[:, 1]))
    assert set(map(tuple, kept)) <= set(map(tuple, path))
    assert np.all(np.diff(kept[:, 0]) > 0)
    # Targets in source order rise cyclically: at most one wrap-around.
    j = kept[:, 1]
    assert np.sum(np.roll(j, -1) <= j) <= 1 if len(j) > 1 else True
    # Greedy: every rejected path pair shares an index with a cheaper-or-equal kept pair.
    for i, jj in path:
        if (i, jj) in set(map(tuple, kept)):
            continue
        blockers = [(a, b) for a, b in kept if (a == i or b == jj)]
        assert blockers and min(cost[a, b] for a, b in blockers) <= cost[i, jj]

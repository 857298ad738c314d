"""``shapemorph.concurrency.both``: the same results and errors as running the two calls in turn."""

from __future__ import annotations

import multiprocessing
import os
import sys
import threading
import time

import numpy as np
import pytest

import shapemorph
from shapemorph import concurrency


@pytest.fixture
def threads_on(monkeypatch):
    monkeypatch.delenv("SHAPEMORPH_THREADS", raising=False)
    if not concurrency.enabled():
        pytest.skip("one CPU: both() runs everything on the calling thread")


def _where(x):
    return x, threading.get_ident()


def test_second_runs_in_the_background_while_the_first_runs_here(threads_on):
    def slow_first(x):
        if x == "first":
            time.sleep(0.2)  # long enough for the worker to pick up the second
        return _where(x)

    (a, ta), (b, tb) = concurrency.both(slow_first, "first", "second")
    assert (a, b) == ("first", "second")
    assert ta == threading.get_ident() and tb != ta


def test_a_busy_worker_hands_the_second_back(threads_on):
    release = threading.Event()
    blocker = concurrency._worker().submit(release.wait)
    try:
        (a, ta), (b, tb) = concurrency.both(_where, 1, 2)
    finally:
        release.set()
        blocker.result()
    assert (a, b) == (1, 2) and ta == tb == threading.get_ident()


def test_switched_off_by_the_environment(monkeypatch):
    monkeypatch.setenv("SHAPEMORPH_THREADS", "1")
    assert not concurrency.enabled()
    (_, ta), (_, tb) = concurrency.both(_where, 1, 2)
    assert ta == tb == threading.get_ident()


def _fails_on(bad):
    def fn(x):
        if x in bad:
            raise ValueError(f"bad {x}")
        return x

    return fn


@pytest.mark.parametrize("parallel", [True, False])
def test_errors_come_as_in_turn(threads_on, parallel):
    with pytest.raises(ValueError, match="bad 1"):
        concurrency.both(_fails_on({1, 2}), 1, 2, parallel)
    with pytest.raises(ValueError, match="bad 2"):
        concurrency.both(_fails_on({2}), 1, 2, parallel)
    assert concurrency.both(_fails_on(set()), 1, 2, parallel) == (1, 2)


def _child(queue):
    queue.put(concurrency.both(lambda x: 2 * x, 3, 4))


@pytest.mark.skipif(sys.platform == "win32" or not hasattr(os, "fork"), reason="needs fork")
@pytest.mark.filterwarnings("ignore:This process .* is multi-threaded:DeprecationWarning")
def test_a_forked_child_makes_its_own_worker(threads_on):
    concurrency.both(lambda x: x, 1, 2)  # the parent's worker exists
    ctx = multiprocessing.get_context("fork")
    queue = ctx.Queue()
    proc = ctx.Process(target=_child, args=(queue,))
    proc.start()
    try:
        assert queue.get(timeout=30) == (6, 8)  # the inherited executor has no thread: it would hang
    finally:
        proc.join(timeout=30)
    assert proc.exitcode == 0


def _blob(n, lobes, seed):
    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(0, 2 * np.pi, n))
    r = 1 + 0.3 * np.cos(lobes * t) + 0.02 * rng.standard_normal(n)
    return np.column_stack([r * np.cos(t), r * np.sin(t)])


def test_matching_is_the_same_with_and_without_threads(kernels, monkeypatch):
    """Above the size where the two shapes are prepared at once, bit for bit the same result."""
    from shapemorph.correspond import match

    P, Q = _blob(match._PARALLEL_MIN_VERTICES + 200, 5, 1), _blob(match._PARALLEL_MIN_VERTICES + 50, 6, 2)
    monkeypatch.setenv("SHAPEMORPH_THREADS", "1")
    want = shapemorph.match_features(P, Q)
    monkeypatch.delenv("SHAPEMORPH_THREADS")
    calls = []
    real = concurrency.both
    monkeypatch.setattr(concurrency, "both", lambda *a, **k: calls.append(a[-1]) or real(*a, **k))
    got = shapemorph.match_features(P, Q)
    assert calls == [True]  # asked to run at once
    for name in ("source_features", "target_features", "pairs"):
        np.testing.assert_array_equal(getattr(got, name), getattr(want, name))
    np.testing.assert_array_equal(got.alignment.source, want.alignment.source)
    np.testing.assert_array_equal(got.alignment.target, want.alignment.target)


def test_no_second_thread_for_the_numpy_path(numpy_path, monkeypatch):
    """Without the kernels detection holds the GIL: the two shapes are prepared in turn."""
    from shapemorph.correspond import match

    monkeypatch.delenv("SHAPEMORPH_THREADS", raising=False)
    calls = []
    real = concurrency.both
    monkeypatch.setattr(concurrency, "both", lambda *a, **k: calls.append(a[-1]) or real(*a, **k))
    n = match._PARALLEL_MIN_VERTICES + 10
    numpy_path(shapemorph.match_features, _blob(n, 5, 3), _blob(n, 4, 4))
    assert calls == [False]

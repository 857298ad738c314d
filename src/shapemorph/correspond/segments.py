"""Matching between pins: the feature points split into segments, one dynamic program each.

Pins are matched pairs fixed in advance (:mod:`~shapemorph.correspond.pins`).
Between two consecutive pins the feature points of both contours must pair
among themselves, in order: each segment is an open matching whose end pairs
are the two pins (:func:`~shapemorph.correspond.skip_dp.open_skip_dp`, or the
paper's :func:`~shapemorph.correspond.dp.open_dp` with one-to-one pruning),
and a closed contour's last segment wraps round to its first pin.  Pairs
across segments can never be chosen, so their costs are not needed: with
``P`` pins the cost table shrinks by about ``P`` times.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

__all__ = ["PIN_REACH", "pin_prediction", "segment_of", "segment_pairs"]


#: How far (a fraction of the outline) a pin's own offset reaches before the reading takes over.
PIN_REACH = 0.25


def pin_prediction(
    a: np.ndarray, b: np.ndarray, closed: bool, reading: float | None = None
) -> Callable[[np.ndarray], np.ndarray]:
    """Target parameter predicted for a source parameter: piecewise linear through the pins ``a_k -> b_k``.

    ``a``, ``b`` are the pins' normalised arc-length parameters on the source
    and the target, in the same cyclic order (validated by the caller).  A
    single pin on a closed contour gives the shift ``u + b_0 - a_0``, unless
    ``reading`` is given (a whole-outline offset close to the pin's: target
    parameter ``u + reading``): farther than :data:`PIN_REACH` from the pin
    the prediction is then the reading's, so that the pin bends it near
    itself and leaves the far side of the outline to the reading instead of
    shifting the whole outline by its own offset.  Two or more pins are
    interpolated between themselves.
    """
    order = np.argsort(a, kind="stable")
    a, b = np.asarray(a, dtype=np.float64)[order], np.asarray(b, dtype=np.float64)[order]
    if not closed:
        return lambda u: np.interp(u, a, b)
    b = b[0] + np.mod(b - b[0], 1.0)
    b[1:] = np.where(b[1:] <= b[0], b[1:] + 1.0, b[1:])
    if reading is not None and a.size == 1:
        a, b = _with_reading(a, b, float(reading))
    a_ext, b_ext = np.concatenate([a - 1.0, a, a + 1.0]), np.concatenate([b - 1.0, b, b + 1.0])
    return lambda u: np.mod(np.interp(np.mod(u, 1.0), a_ext, b_ext), 1.0)


def _with_reading(a: np.ndarray, b: np.ndarray, reading: float) -> tuple[np.ndarray, np.ndarray]:
    """The pins ``a -> b`` (``a`` sorted in [0, 1), ``b`` unwrapped increasing) with the reading's anchors.

    Each stretch longer than ``2 * PIN_REACH`` between consecutive pins gets
    two anchors, ``PIN_REACH`` after its first pin and before its last, at
    the reading's target parameters, where these keep the pins' order.
    """
    a_next, b_next = np.append(a[1:], a[0] + 1.0), np.append(b[1:], b[0] + 1.0)
    long = a_next - a > 2.0 * PIN_REACH
    near = np.concatenate([a[long] + PIN_REACH, a_next[long] - PIN_REACH])
    lo, hi = np.concatenate([b[long], b[long]]), np.concatenate([b_next[long], b_next[long]])
    # The reading's target parameter, on the turn after the stretch's first pin.
    target = lo + np.mod(near + reading - lo, 1.0)
    first, second = target[: long.sum()], target[long.sum():]
    keep = np.tile((first > lo[: long.sum()]) & (first < second) & (second < hi[: long.sum()]), 2)
    if not keep.any():
        return a, b
    a2, b2 = np.concatenate([a, near[keep]]), np.concatenate([b, target[keep]])
    wrap = a2 >= 1.0  # past the turn: back to [0, 1), one turn less on both sides
    a2[wrap] -= 1.0
    b2[wrap] -= 1.0
    order = np.argsort(a2, kind="stable")
    return a2[order], b2[order]


def segment_of(n: int, pins: np.ndarray, closed: bool) -> np.ndarray:
    """Segment of each of ``n`` sorted feature points, given the pins' positions among them.

    ``pins`` are positions in pin order (cyclically increasing if closed,
    increasing if open).  Segment ``k`` runs from pin ``k`` to pin ``k + 1``
    (the last one of a closed contour back to pin 0); a pin itself gets -1.
    """
    start = int(np.argmin(pins))
    ordered = np.roll(pins, -start)
    seg = np.searchsorted(ordered, np.arange(n), side="right") - 1
    seg = np.where(seg < 0, ordered.size - 1, seg) if closed else seg
    seg = (seg + start) % pins.size
    seg[pins] = -1
    return seg


def _span(first: int, last: int, n: int, closed: bool) -> np.ndarray:
    """Positions from ``first`` to ``last`` inclusive, wrapping round a closed contour."""
    if last > first or not closed:
        return np.arange(first, last + 1)
    return np.concatenate([np.arange(first, n), np.arange(0, last + 1)])


def segment_pairs(
    cost: np.ndarray, rows: np.ndarray, cols: np.ndarray, closed: bool,
    solve: Callable[[np.ndarray], np.ndarray],
) -> np.ndarray:
    """Matched positions ``(r, c)``: the pins, and each segment's inner pairs.

    Parameters
    ----------
    cost : (N1, N2) ndarray
        Pair costs of the feature points (``inf`` where never needed).
    rows, cols : (P,) ndarray of int
        The pins' positions among the source and the target feature points,
        in pin order.
    closed : bool
    solve : callable
        ``solve(sub_cost) -> (K, 2)`` inner pairs of one segment's table,
        whose first and last rows and columns are its two pins.

    Returns
    -------
    (K, 2) ndarray of int
        Sorted by source position.
    """
    n1, n2 = cost.shape
    found = [np.column_stack([rows, cols])]
    n_seg = rows.size if closed else rows.size - 1
    for k in range(n_seg):
        k1 = (k + 1) % rows.size
        r = _span(int(rows[k]), int(rows[k1]), n1, closed)
        c = _span(int(cols[k]), int(cols[k1]), n2, closed)
        if r.size > 2 and c.size > 2:
            inner = np.asarray(solve(cost[np.ix_(r, c)]), dtype=np.int64).reshape(-1, 2)
            if inner.size:
                found.append(np.column_stack([r[inner[:, 0]], c[inner[:, 1]]]))
    out = np.vstack(found)
    out = out[np.argsort(out[:, 0], kind="stable")]
    _, first = np.unique(out[:, 0], return_index=True)
    return out[np.sort(first)]

"""Keyframe chains: one morph through several key shapes, A -> B -> C -> ...

Each segment is a :class:`~shapemorph.morph.Morph` from the key shape as the
previous segment ends (its aligned target, which holds every vertex of the
key) to the next key, so consecutive segments share the key's vertices.
Going back from the last segment, each segment's frames get the vertices
that later segments inserted, on the same edges at the same fractions
(:mod:`~shapemorph.geometry.refinement`): every frame of the chain has the
same vertices, and vertex k is one point throughout, so one animated path
holds the whole chain.  A contour that vanishes in one segment stays a point
after it; one that appears waits as a point before it.

Far off the origin (or far from unit size) every segment works in one exact
unit frame of all the keys (:mod:`~shapemorph.chain_frame`), so that a chain
there gets the vertices and frames it gets at the origin.

Timing.  Key ``k`` is reached at ``key_times[k]``.  With ``timing="smooth"``
(default) the motion runs through the inner keys with continuous velocity:
each segment's frames get a cubic Hermite correction, zero at both of its
keys, that brings every vertex's velocity at an inner key to the weighted
mean of the velocities the two segments give it there (as a Catmull-Rom
spline weighs its neighbours).  With ``timing="hold"`` every segment eases
in and out, so that the motion stops at each key.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike

from shapemorph.chain_frame import unit_key, unit_pins, world_pin
from shapemorph.geometry.refinement import compose_params, refined_params, rows_at
from shapemorph.geometry.unit_frame import UnitFrame
from shapemorph.layout import even_times
from shapemorph.morph import FrameLayout, Morph, checked_times, morph
from shapemorph.shape import Paint, Shape, as_shape

__all__ = ["TIMINGS", "Chain", "sequence"]

TIMINGS = ("smooth", "hold")
_STEP = 1e-4  # time step of the one-sided differences that measure velocities at the keys


@dataclass(frozen=True)
class _Placement:
    """Rows of one segment's frame (then its constant points) from which each chain row is placed."""

    a: np.ndarray
    b: np.ndarray
    frac: np.ndarray
    points: np.ndarray  # (C, 2) constant rows appended to the segment's frame
    contour: tuple[int, ...]  # segment contour of each chain contour, -1 where it is a point


def _per_segment(value, n_seg: int, name: str) -> list:
    """A per-segment option as a list: a mapping ``{segment: value}`` or one value per segment."""
    if value is None:
        return [None] * n_seg
    if isinstance(value, Mapping):
        bad = [k for k in value if not (isinstance(k, int) and 0 <= k < n_seg)]
        if bad:
            raise ValueError(f"{name}: segment {bad[0]!r} does not exist; the chain has segments 0..{n_seg - 1}")
        return [value.get(k) for k in range(n_seg)]
    items = list(value)
    if len(items) != n_seg:
        raise ValueError(f"{name}: expected one entry per segment ({n_seg}), got {len(items)}")
    return items


def _key_times(key_times: ArrayLike | None, n: int) -> np.ndarray:
    if key_times is None:
        return even_times(n)
    kt = np.asarray(key_times, dtype=np.float64).reshape(-1)
    if kt.size != n:
        raise ValueError(f"key_times: expected {n} times (one per key), got {kt.size}")
    if not (np.isfinite(kt).all() and kt[0] == 0.0 and kt[-1] == 1.0 and np.all(np.diff(kt) > 0.0)):
        raise ValueError(f"key_times must rise strictly from 0 to 1; got {', '.join(f'{t:g}' for t in kt)}")
    return kt


def _landing(m: Morph, key: Shape, pin_points) -> tuple[Shape, list[int]]:
    """The shape a segment ends on (its aligned target, contours that vanish left out), and the
    segment contour of each of its contours."""
    lay, end = m.layout, m.target
    kept = [k for k, (_, j) in enumerate(m.contour_pairs) if j >= 0]
    index = {k: n for n, k in enumerate(kept)}
    contours = [lay.contours(end)[k] for k in kept]
    return as_shape(
        contours, closed=[lay.closed[k] for k in kept], holes=[lay.holes[k] for k in kept],
        parents=[index[lay.parents[k]] if lay.holes[k] else -1 for k in kept],
        paints=[key.paints[m.contour_pairs[k][1]] for k in kept], name=key.name, pin_points=pin_points,
    ), kept


class Chain:
    """A morph through several key shapes, evaluated at any t in [0, 1].

    Build it with :func:`sequence`.  ``c.frames(ts)`` gives ``(T, M, 2)``
    with the same vertices in every frame; at ``key_times[k]`` the frame is
    key k (every vertex of the key, plus vertices on its edges).

    Attributes
    ----------
    keys : tuple of Shape
    key_times : ndarray
    timing : str
    segments : tuple of Morph
        Segment k morphs key k (as segment k - 1 ends) into key k + 1, in
        the coordinates of ``unit_frame``.
    unit_frame : UnitFrame
        The exact shift and power-of-two scale the segments work in (the
        identity for keys of ordinary size near the origin); frames and pins
        are in the keys' own coordinates.
    layout : FrameLayout
    pins : tuple of (int, Pin)
        Each segment's pins, with ``row`` the chain row that holds them.
    """

    def __init__(self, keys: Sequence[Shape], *, key_times: ArrayLike | None = None, timing: str = "smooth",
                 pins=None, contour_pairs=None, **options) -> None:
        if len(keys) < 2:
            raise ValueError(f"a chain needs at least two keys, got {len(keys)}")
        if timing not in TIMINGS:
            raise ValueError(f"timing must be one of {', '.join(TIMINGS)}; got {timing!r}")
        self.keys, self.timing = tuple(keys), timing
        n_seg = len(keys) - 1
        self.key_times = _key_times(key_times, len(keys))
        self.key_times.setflags(write=False)
        seg_pins, seg_pairs = _per_segment(pins, n_seg, "pins"), _per_segment(contour_pairs, n_seg, "contour_pairs")
        self.unit_frame = uf = UnitFrame.of(*(c for key in keys for c in key.contours))
        units = [unit_key(key, uf) for key in keys]
        seg_pins = [unit_pins(p, uf) for p in seg_pins]
        segments, origins, landed, source = [], [], [], units[0]
        file_index = list(range(keys[0].n_contours))  # file contour of each contour of the segment's source
        for s in range(n_seg):
            pairs = seg_pairs[s]
            if pairs is not None and s > 0:
                where = {j: n for n, j in enumerate(file_index)}
                pairs = [(where.get(i, -2) if i >= 0 else -1, j) for i, j in pairs]
            m = morph(source, units[s + 1], pins=seg_pins[s], contour_pairs=pairs, **options)
            segments.append(m)
            origins.append(file_index)
            source, kept = _landing(m, units[s + 1], units[s + 1].pin_points)
            landed.append(kept)
            file_index = [m.contour_pairs[k][1] for k in kept]
        self.segments = tuple(segments)
        self._kept = tuple(landed)  # per segment: its contour of each contour of the next key
        self._placements, self.layout, self._paints = self._place()
        self.pins = tuple((s, replace(world_pin(p, uf), row=self._chain_row(s, p.row),
                                      source_contour=origins[s][p.source_contour]))
                          for s, m in enumerate(self.segments) for p in m.pins)
        self._velocities = self._key_velocities() if timing == "smooth" else None

    # -- one vertex set ---------------------------------------------------------
    def _place(self):
        """Each segment's placement of the chain rows, the chain's layout and each contour's paint when a point."""
        n_seg = len(self.segments)
        lay = self.segments[-1].layout
        # Each chain contour's home (the last segment where it has rows), and its history from
        # the last segment back: (contour, a, b, frac) placing its rows, or (-1, points) where it is a point.
        homes = [(n_seg - 1, k) for k in range(lay.n_contours)]
        identity = lambda r: (r, r, np.zeros(r.size))  # noqa: E731
        history = [[(k, *identity(np.arange(lay.splits[k], lay.splits[k + 1])))] for k in range(lay.n_contours)]
        for s in range(n_seg - 2, -1, -1):
            m, nxt, kept = self.segments[s], self.segments[s + 1], self._kept[s]
            for h in history:
                k_next, a, b, f = h[-1]
                if k_next < 0:  # a point stays a point
                    h.append(h[-1])
                elif nxt.contour_pairs[k_next][0] < 0:  # appears in the next segment: a point before
                    h.append((-1, nxt.source[a], None, None))
                else:
                    k = kept[nxt.contour_pairs[k_next][0]]
                    h.append((k, *self._onto(m, k, nxt, k_next, a, b, f)))
            for k, (_, j) in enumerate(m.contour_pairs):
                if j < 0:  # vanishes in this segment: a point after
                    r = np.arange(m.layout.splits[k], m.layout.splits[k + 1])
                    history.append([(-1, m.target[r], None, None)] * (n_seg - 1 - s) + [(k, *identity(r))])
                    homes.append((s, k))
        placements = [self._placement(s, [h[n_seg - 1 - s] for h in history]) for s in range(n_seg)]
        splits = tuple(int(v) for v in np.cumsum([0] + [len(h[0][1]) for h in history]))
        closed, holes, parents = [], [], []
        for s, k in homes:
            home = self.segments[s].layout
            closed.append(home.closed[k])
            holes.append(home.holes[k])
            p = home.parents[k]
            parents.append(-1 if p < 0 else placements[s].contour.index(p))
        paints = [self.segments[s].paints(0.5)[k] for s, k in homes]
        return placements, FrameLayout(splits, tuple(closed), tuple(holes), tuple(parents)), paints

    def _placement(self, s: int, entries: list) -> _Placement:
        """One segment's placement from each chain contour's entry for it."""
        a, b, f, const = [], [], [], []
        at = self.segments[s].n_vertices
        for k, x, y, g in entries:
            if k < 0:  # rows of the constant points appended after the segment's frame
                idx = np.arange(at, at + len(x))
                at += len(x)
                a.append(idx), b.append(idx), f.append(np.zeros(len(x))), const.append(x)
            else:
                a.append(x), b.append(y), f.append(g)
        points = np.vstack(const) if const else np.zeros((0, 2))
        return _Placement(np.concatenate(a), np.concatenate(b), np.concatenate(f), points,
                          tuple(int(e[0]) for e in entries))

    @staticmethod
    def _onto(m: Morph, k: int, nxt: Morph, k_next: int, a: np.ndarray, b: np.ndarray, f: np.ndarray):
        """Rows of segment ``m``'s contour k placing the rows ``(a, b, f)`` of ``nxt``'s contour k_next."""
        lo, hi = m.layout.splits[k], m.layout.splits[k + 1]
        lo2, hi2 = nxt.layout.splits[k_next], nxt.layout.splits[k_next + 1]
        closed = m.layout.closed[k]
        p = refined_params(m.target[lo:hi], nxt.source[lo2:hi2], closed)
        q = compose_params(p[a - lo2], p[b - lo2], f, hi - lo, closed)
        ra, rb, g = rows_at(q, hi - lo, closed)
        return ra + lo, rb + lo, g

    def _chain_row(self, s: int, row: int) -> int:
        pl = self._placements[s]
        return int(np.flatnonzero((pl.a == row) & (pl.frac == 0.0))[0])

    def _segment_frames(self, s: int, ts: np.ndarray) -> np.ndarray:
        """Segment s at its own times ``ts``, on the chain's rows."""
        pl = self._placements[s]
        F = self.segments[s].frames(ts)
        if pl.points.size:
            F = np.concatenate([F, np.broadcast_to(pl.points, (F.shape[0], *pl.points.shape))], axis=1)
        A = F[:, pl.a]
        moving = pl.frac != 0.0
        A[:, moving] += pl.frac[moving, None] * (F[:, pl.b[moving]] - A[:, moving])
        return A

    # -- timing -----------------------------------------------------------------
    def _key_velocities(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """Per segment, the Hermite corrections of velocity at its start and end (local time)."""
        h = _STEP
        ends = []
        for s in range(len(self.segments)):
            F = self._segment_frames(s, np.array([0.0, h, 2 * h, 1.0 - 2 * h, 1.0 - h, 1.0]))
            ends.append(((-3 * F[0] + 4 * F[1] - F[2]) / (2 * h), (3 * F[5] - 4 * F[4] + F[3]) / (2 * h)))
        dt = np.diff(self.key_times)
        out = [[np.zeros((self.n_vertices, 2)), np.zeros((self.n_vertices, 2))] for _ in self.segments]
        for k in range(1, len(self.segments)):
            v_in, v_out = ends[k - 1][1] / dt[k - 1], ends[k][0] / dt[k]
            target = (dt[k - 1] * v_in + dt[k] * v_out) / (dt[k - 1] + dt[k])
            # Rows that are a point on either side keep their own motion.
            still = self._point_rows(k - 1) | self._point_rows(k)
            target[still] = v_in[still]
            out[k - 1][1] = dt[k - 1] * target - ends[k - 1][1]
            out[k][0] = dt[k] * target - ends[k][0]
            out[k][0][still] = 0.0
            out[k - 1][1][still] = 0.0
        return out

    def _point_rows(self, s: int) -> np.ndarray:
        pl = self._placements[s]
        return pl.a >= self.segments[s].n_vertices

    def _locate(self, ts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Segment and local time of each chain time."""
        kt = self.key_times
        seg = np.clip(np.searchsorted(kt, ts, side="right") - 1, 0, len(self.segments) - 1)
        u = np.clip((ts - kt[seg]) / (kt[seg + 1] - kt[seg]), 0.0, 1.0)
        if self.timing == "hold":
            u = u * u * (3.0 - 2.0 * u)
        return seg, u

    # -- what the chain exposes -------------------------------------------------------
    @property
    def n_vertices(self) -> int:
        """Vertices per frame (all contours)."""
        return self.layout.splits[-1]

    @property
    def n_contours(self) -> int:
        """Contours per frame."""
        return self.layout.n_contours

    @property
    def closed(self) -> bool:
        """Whether every contour is closed."""
        return all(self.layout.closed)

    @property
    def holes(self) -> tuple[bool, ...]:
        """Whether each contour is a hole."""
        return self.layout.holes

    @property
    def method(self) -> str:
        """The segments' interpolation method."""
        return self.segments[0].method

    def frames(self, ts: ArrayLike) -> np.ndarray:
        """Frames ``(T, M, 2)`` at chain times ``ts`` in [0, 1]."""
        ts = checked_times(ts)
        out = np.empty((ts.size, self.n_vertices, 2))
        seg, u = self._locate(ts)
        for s in np.unique(seg):
            sel = np.flatnonzero(seg == s)
            F = self._segment_frames(int(s), u[sel])
            if self._velocities is not None:
                t = u[sel][:, None, None]
                start, end = self._velocities[s]
                F += t * (1.0 - t) ** 2 * start + t * t * (t - 1.0) * end
            out[sel] = F
        return self.unit_frame.from_unit(out, out=out)

    def __call__(self, t: float) -> np.ndarray:
        """One frame, ``(M, 2)``."""
        return self.frames(np.array([float(t)]))[0]

    def paints(self, t: float) -> tuple[Paint, ...]:
        """Each contour's paint at chain time t (from the segment that holds t)."""
        seg, u = self._locate(np.array([float(t)]))
        s = int(seg[0])
        blended = self.segments[s].paints(float(u[0]))
        return tuple(blended[k] if k >= 0 else self._paints[c]
                     for c, k in enumerate(self._placements[s].contour))

    def shapes(self, ts: ArrayLike) -> list[Shape]:
        """Each frame as a :class:`~shapemorph.shape.Shape` (trusted, not re-validated)."""
        ts = checked_times(ts)
        lay = self.layout
        return [Shape(tuple(lay.contours(f)), lay.holes, lay.parents, lay.closed, paints=self.paints(t),
                      name=f"t={t:g}") for f, t in zip(self.frames(ts), ts)]

    def save(self, path, **options):
        """Write the chain to ``path`` in the format of its extension (options of
        :func:`~shapemorph.io.save.save_morph`); returns the path written."""
        from shapemorph.io.save import save_with

        return save_with("Chain.save", self, path, options)  # JSON: chain_document, streamed

    def __repr__(self) -> str:
        return f"Chain(keys={len(self.keys)}, timing={self.timing!r}, contours={self.n_contours}, vertices={self.n_vertices})"


def sequence(
    keys: Sequence,
    *,
    key_times: ArrayLike | None = None,
    timing: str = "smooth",
    pins: "Mapping[int, Sequence] | Sequence[Sequence] | None" = None,
    contour_pairs: "Mapping[int, Sequence] | Sequence | None" = None,
    closed: bool = True,
    **options,
) -> Chain:
    """Morph through several key shapes, A -> B -> C -> ..., with one vertex set.

    Parameters
    ----------
    keys : sequence of Shape, (N, 2) array_like or sequences of them
        At least two; inputs as :func:`~shapemorph.morph.morph` takes them.
    key_times : (K,) array_like, optional
        When each key is reached: rising strictly from 0 to 1 (default:
        evenly spaced).
    timing : {"smooth", "hold"}, optional
        ``"smooth"``: vertex velocity continuous at the inner keys;
        ``"hold"``: each segment eases in and out, stopping at every key.
    pins : mapping or sequence, optional
        Each segment's pins (:func:`~shapemorph.morph.morph`'s ``pins``), as
        ``{segment: pins}`` or one list per segment; segment k runs from key
        k to key k + 1, and its pins are points of those two keys.  Named
        pin points (SVG) pair across consecutive keys by themselves.
    contour_pairs : mapping or sequence, optional
        Each segment's contour pairs, in the contour order of its two keys.
    closed : bool, optional
        Whether array inputs are closed.
    **options
        The options of :func:`~shapemorph.morph.morph` (method, matching
        settings...), for every segment.

    Returns
    -------
    Chain
        Its frames at times 0 to 1 pass through every key at its key time.

    Examples
    --------
    >>> import shapemorph
    >>> down, up = (shapemorph.example_shape(f"person_arms_{arms}") for arms in ("down", "up"))
    >>> wave = shapemorph.sequence([down, up, down], key_times=[0, 0.3, 1])
    >>> [shape.n_contours for shape in wave.shapes([0.0, 0.3, 1.0])]
    [1, 1, 1]
    """
    shapes = [as_shape(k, closed=closed, name=f"key {n}") for n, k in enumerate(keys)]
    return Chain(shapes, key_times=key_times, timing=timing, pins=pins, contour_pairs=contour_pairs, **options)


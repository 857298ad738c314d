"""Pins: point pairs the user ties together, honoured exactly by the correspondence.

A pin ``((x0, y0), (x1, y1))`` says that the point of the source outline
nearest to ``(x0, y0)`` becomes the point of the target outline nearest to
``(x1, y1)``, as Flash's shape hints and GSAP MorphSVG's point indices do.
Each pin point snaps to the nearest point of its shape's outline, anywhere
on an edge, and becomes a vertex there (a vertex already within
:data:`SNAP_REL` of the shape's diagonal is used as it is).  The matcher then
runs its dynamic program between consecutive pins
(:func:`~shapemorph.correspond.match.match_features`), so that the pinned
points are matched pairs: vertices of both aligned outlines at the same
index, and frame vertices of the morph.

Pins also say which contour becomes which: a pin from source contour ``i``
to target contour ``j`` pairs them, and a pin between two holes pairs their
outer contours too.  Pins that contradict each other are refused with an
error naming them: two on one point, pins pairing one contour with two
others, a hole with an outer contour, an open curve with a closed one, an
end of an open curve with a point that is not the same end, and pins that
run in different orders along the two outlines.
"""

from __future__ import annotations

import warnings
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace

import numpy as np

from shapemorph.errors import InvalidShapeError, ShapemorphWarning
from shapemorph.shape import Shape

__all__ = ["SNAP_REL", "Pin", "PinPlacement", "merge_contour_pairs", "place_pins"]

#: A pin point this close to a vertex (a fraction of the shape's diagonal) is that vertex.
SNAP_REL = 1e-9
# A pin farther than this from the outline (fraction of the diagonal) is snapped with a warning.
_FAR_REL = 0.05


@dataclass(frozen=True)
class Pin:
    """One pin as the morph uses it.

    Attributes
    ----------
    name : str
        ``"pin 1"``, ``"pin 2"``... in the order given, or the id of an SVG
        ``<circle id="pin-...">``.
    source, target : (float, float)
        The points on the two outlines that correspond (the given points
        snapped onto them).
    given_source, given_target : (float, float)
        The points as given.
    source_contour, target_contour : int
        Contours the points lie on (indices in the shapes as read).
    row : int
        The frame row (vertex) that holds the pin in every frame of a morph;
        -1 before a morph places it.
    """

    name: str
    source: tuple[float, float]
    target: tuple[float, float]
    given_source: tuple[float, float]
    given_target: tuple[float, float]
    source_contour: int
    target_contour: int
    row: int = -1

    def as_dict(self) -> dict:
        """The pin as plain JSON data (what ``morph`` writes under ``"pins"``)."""
        return {"name": self.name, "source": list(self.source), "target": list(self.target),
                "given_source": list(self.given_source), "given_target": list(self.given_target),
                "source_contour": self.source_contour, "target_contour": self.target_contour, "row": self.row}


@dataclass(frozen=True, eq=False)
class PinPlacement:
    """Shapes with the pin points made vertices, and what the pins imply.

    Attributes
    ----------
    source, target : Shape
        The inputs with a vertex inserted at every pin point that was not one
        (its ``input_index`` is -1).
    pins : tuple of Pin
    vertices : tuple of (int, int)
        Vertex index of each pin in its source and in its target contour of
        these shapes.
    contour_pairs : tuple of (int, int)
        Contour pairs the pins imply (a pin's contours, and the outer
        contours of pinned holes).
    """

    source: Shape
    target: Shape
    pins: tuple[Pin, ...]
    vertices: tuple[tuple[int, int], ...]
    contour_pairs: tuple[tuple[int, int], ...]

    def points_on(self, i: int, j: int) -> np.ndarray:
        """``(P, 2, 2)`` source and target points of the pins from source contour i to target contour j."""
        pts = [(p.source, p.target) for p in self.pins if (p.source_contour, p.target_contour) == (i, j)]
        return np.array(pts, dtype=np.float64).reshape(-1, 2, 2)


@dataclass(frozen=True)
class _Snap:
    contour: int
    edge: int  # the vertex itself when frac == 0
    frac: float
    point: tuple[float, float]
    distance: float


def _edges(shape: Shape) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Start points, vectors, contour and edge index of every edge of a shape."""
    starts, vecs, owner, index = [], [], [], []
    for k, (c, closed) in enumerate(zip(shape.contours, shape.closed)):
        end = np.roll(c, -1, axis=0) if closed else c[1:]
        a = c if closed else c[:-1]
        starts.append(a)
        vecs.append(end - a)
        owner.append(np.full(len(a), k))
        index.append(np.arange(len(a)))
    return np.vstack(starts), np.vstack(vecs), np.concatenate(owner), np.concatenate(index)


def _snap_all(shape: Shape, points: np.ndarray) -> list[_Snap]:
    """The nearest outline point of each of ``points`` ``(P, 2)``: on an edge, or a vertex within SNAP_REL."""
    a, d, owner, index = _edges(shape)
    dd = np.maximum((d * d).sum(axis=1), 1e-300)
    tol = SNAP_REL * shape.diagonal
    out = []
    for p in points:
        u = np.clip(((p - a) * d).sum(axis=1) / dd, 0.0, 1.0)
        q = a + u[:, None] * d
        dist = np.hypot(*(q - p).T)
        e = int(np.argmin(dist))
        k, edge, c = int(owner[e]), int(index[e]), shape.contours[int(owner[e])]
        qe = q[e]
        nxt = (edge + 1) % len(c)
        if np.hypot(*(qe - c[edge])) <= tol:
            snap = _Snap(k, edge, 0.0, (float(c[edge][0]), float(c[edge][1])), float(dist[e]))
        elif np.hypot(*(qe - c[nxt])) <= tol:
            snap = _Snap(k, nxt, 0.0, (float(c[nxt][0]), float(c[nxt][1])), float(dist[e]))
        else:
            snap = _Snap(k, edge, float(u[e]), (float(qe[0]), float(qe[1])), float(dist[e]))
        out.append(snap)
    return out


def _as_pins(pins: Iterable) -> list[tuple[str, np.ndarray]]:
    """``[(name, (2, 2) points)]`` from pins given as point pairs or :class:`Pin` objects."""
    out = []
    for n, item in enumerate(pins, start=1):
        if isinstance(item, Pin):
            out.append((item.name, np.array([item.source, item.target], dtype=np.float64)))
            continue
        try:
            pq = np.array(item, dtype=np.float64)
        except (TypeError, ValueError):
            pq = None
        if pq is None or pq.shape != (2, 2) or not np.isfinite(pq).all():
            raise InvalidShapeError(f"pins: pin {n} is not a pair of finite points ((x0, y0), (x1, y1)): {item!r}")
        out.append((f"pin {n}", pq))
    return out


def _named_pins(source: Shape, target: Shape) -> list[tuple[str, np.ndarray]]:
    """Pins from the shapes' named points, paired by name (unpaired ones are reported and left out)."""
    theirs = dict(target.pin_points)
    mine = dict(source.pin_points)
    for name in [n for n in mine if n not in theirs]:
        warnings.warn(f"{source.name}: pin {name!r} has no pin of that id in {target.name}; ignored",
                      ShapemorphWarning, stacklevel=4)
    for name in [n for n in theirs if n not in mine]:
        warnings.warn(f"{target.name}: pin {name!r} has no pin of that id in {source.name}; ignored",
                      ShapemorphWarning, stacklevel=4)
    return [(name, np.array([p, theirs[name]], dtype=np.float64)) for name, p in source.pin_points if name in theirs]


def _insert(shape: Shape, snaps: list[_Snap]) -> tuple[Shape, list[int]]:
    """The shape with a vertex at every snapped point that is not one; each snap's vertex index."""
    contours, index = list(shape.contours), list(shape.input_index)
    vertex = [s.edge for s in snaps]
    for k in {s.contour for s in snaps}:
        mine = [n for n, s in enumerate(snaps) if s.contour == k]
        new = sorted((n for n in mine if snaps[n].frac > 0.0), key=lambda n: (snaps[n].edge, snaps[n].frac))
        if not new:
            continue
        at = np.array([snaps[n].edge + 1 for n in new])
        contours[k] = np.insert(contours[k], at, [snaps[n].point for n in new], axis=0)
        index[k] = np.insert(index[k], at, -1)
        for n in mine:
            vertex[n] = int(at[new.index(n)] + new.index(n)) if n in new else int(snaps[n].edge + np.sum(at <= snaps[n].edge))
    for c in contours + index:
        c.setflags(write=False)
    return replace(shape, contours=tuple(contours), input_index=tuple(index)), vertex


def _names(names: Sequence[str]) -> str:
    quoted = [f"'{n}'" if n.startswith("pin-") else n for n in names]
    return quoted[0] if len(quoted) == 1 else ", ".join(quoted[:-1]) + " and " + quoted[-1]


def _check_distinct(snaps: list[_Snap], names: list[str], side: str, tol: float) -> None:
    for a in range(len(snaps)):
        for b in range(a + 1, len(snaps)):
            sa, sb = snaps[a], snaps[b]
            if sa.contour == sb.contour and np.hypot(sa.point[0] - sb.point[0], sa.point[1] - sb.point[1]) <= tol:
                raise InvalidShapeError(f"pins: {_names([names[a], names[b]])} fall on one point of the {side} "
                                        f"({sa.point[0]:g}, {sa.point[1]:g}); a point can hold one pin")


def _check_pairing(source: Shape, target: Shape, pins: list[Pin]) -> tuple[tuple[int, int], ...]:
    """Contour pairs the pins imply; an error on pins that pair one contour twice or unlike contours."""
    by_source: dict[int, tuple[int, str]] = {}
    by_target: dict[int, tuple[int, str]] = {}
    for p in pins:
        i, j = p.source_contour, p.target_contour
        if source.holes[i] != target.holes[j]:
            raise InvalidShapeError(f"pins: {p.name} ties a {'hole' if source.holes[i] else 'outer contour'} "
                                    f"(source contour {i}) to a {'hole' if target.holes[j] else 'outer contour'} "
                                    f"(target contour {j}); pin holes to holes")
        if source.closed[i] != target.closed[j]:
            raise InvalidShapeError(f"pins: {p.name} ties an open curve to a closed contour "
                                    f"(source contour {i}, target contour {j})")
        for mine, other, side, o_side in ((by_source, i, "source", "target"), (by_target, j, "target", "source")):
            key, partner = (i, j) if side == "source" else (j, i)
            if key in mine and mine[key][0] != partner:
                raise InvalidShapeError(
                    f"pins: {_names([mine[key][1], p.name])} tie {side} contour {key} to two {o_side} contours "
                    f"({mine[key][0]} and {partner}); one contour becomes one contour")
            mine.setdefault(key, (partner, p.name))
    pairs = {i: j for i, (j, _) in by_source.items()}
    for i, (j, name) in list(by_source.items()):
        if source.holes[i]:
            pi, pj = source.parents[i], target.parents[j]
            if pairs.get(pi, pj) != pj or any(t == pj and s != pi for s, t in pairs.items()):
                raise InvalidShapeError(f"pins: {name} ties holes whose outer contours ({pi} and {pj}) "
                                        "other pins pair otherwise")
            pairs[pi] = pj
    return tuple(sorted(pairs.items()))


def _cyclic_rank(values: Sequence[int]) -> list[int]:
    order = sorted(range(len(values)), key=lambda k: values[k])
    return [order.index(k) for k in range(len(values))]


def _where(v: int, n: int) -> str:
    return "start" if v == 0 else "end" if v == n - 1 else "middle"


def _check_order(pins: list[Pin], vertices: list[tuple[int, int]], source: Shape, target: Shape) -> None:
    """Pins on one contour pair must run in the same order along both outlines (ends stay ends on open curves)."""
    groups: dict[tuple[int, int], list[int]] = {}
    for n, p in enumerate(pins):
        groups.setdefault((p.source_contour, p.target_contour), []).append(n)
    for (i, j), members in groups.items():
        n1, n2 = len(source.contours[i]), len(target.contours[j])
        if not source.closed[i]:
            for n in members:
                a, b = vertices[n]
                ends = (a in (0, n1 - 1), b in (0, n2 - 1))
                if any(ends) and not (a == 0 and b == 0 or a == n1 - 1 and b == n2 - 1):
                    raise InvalidShapeError(
                        f"pins: {pins[n].name} ties the {_where(a, n1)} of source curve {i} to the {_where(b, n2)} of "
                        f"target curve {j}; the ends of open curves correspond to each other")
            for x in members:
                for y in members:
                    if vertices[x][0] < vertices[y][0] and vertices[x][1] > vertices[y][1]:
                        raise InvalidShapeError(
                            f"pins: {_names([pins[x].name, pins[y].name])} cross: {pins[x].name} comes first along "
                            f"source curve {i} but after {pins[y].name} along target curve {j}")
            continue
        for x in range(len(members)):
            for y in range(x + 1, len(members)):
                for z in range(y + 1, len(members)):
                    trio = [members[x], members[y], members[z]]
                    src = _cyclic_rank([vertices[n][0] for n in trio])
                    tgt = _cyclic_rank([vertices[n][1] for n in trio])
                    # The same cyclic order iff the ranks differ by a rotation.
                    if not any(tgt == [(r + s) % 3 for r in src] for s in range(3)):
                        raise InvalidShapeError(
                            f"pins: {_names([pins[n].name for n in trio])} run in different orders along source "
                            f"contour {i} and target contour {j}; pins must follow each outline in the same order")


def place_pins(source: Shape, target: Shape, pins: Iterable | None = None) -> PinPlacement:
    """Snap pins onto two shapes, make them vertices and check that they agree.

    Parameters
    ----------
    source, target : Shape
    pins : iterable of ((x0, y0), (x1, y1)) or Pin, optional
        Point pairs in the shapes' coordinates.  The shapes' named pin points
        (:attr:`~shapemorph.shape.Shape.pin_points`) whose names match are
        pins too, after these (a :class:`Pin` given here replaces the named
        pin of its name).

    Returns
    -------
    PinPlacement

    Raises
    ------
    InvalidShapeError
        On a malformed pin or pins that contradict each other (see the module
        docstring); the message names them.

    Warns
    -----
    ShapemorphWarning
        For a pin point farther than 5% of the shape's diagonal from its
        outline (it is snapped all the same), and for named pins without a
        partner.
    """
    explicit = _as_pins(() if pins is None else pins)
    taken = {n for n, _ in explicit}
    given = explicit + [(n, pq) for n, pq in _named_pins(source, target) if n not in taken]
    if not given:
        return PinPlacement(source, target, (), (), ())
    names = [n for n, _ in given]
    if len(set(names)) < len(names):
        dup = next(n for n in names if names.count(n) > 1)
        raise InvalidShapeError(f"pins: {dup!r} is given twice")
    pts = np.array([pq for _, pq in given])
    snaps = []
    for side, shape, col in (("source", source, 0), ("target", target, 1)):
        s = _snap_all(shape, pts[:, col])
        _check_distinct(s, names, side, SNAP_REL * shape.diagonal)
        for name, snap, p in zip(names, s, pts[:, col]):
            if snap.distance > _FAR_REL * shape.diagonal:
                warnings.warn(f"{name}: ({p[0]:g}, {p[1]:g}) is {snap.distance:g} from the {side} outline "
                              f"({snap.distance / shape.diagonal:.0%} of its size); it snaps to "
                              f"({snap.point[0]:g}, {snap.point[1]:g})", ShapemorphWarning, stacklevel=3)
        snaps.append(s)
    placed = [Pin(name, s.point, t.point, (float(pq[0, 0]), float(pq[0, 1])), (float(pq[1, 0]), float(pq[1, 1])),
                  s.contour, t.contour) for name, pq, s, t in zip(names, pts, snaps[0], snaps[1])]
    implied = _check_pairing(source, target, placed)
    new_source, v_source = _insert(source, snaps[0])
    new_target, v_target = _insert(target, snaps[1])
    vertices = list(zip(v_source, v_target))
    _check_order(placed, vertices, new_source, new_target)
    return PinPlacement(new_source, new_target, tuple(placed), tuple(vertices), implied)


def merge_contour_pairs(
    given: Sequence[tuple[int, int]] | None, placement: PinPlacement
) -> list[tuple[int, int]] | None:
    """The user's contour pairs and those the pins imply, as one list; an error where they disagree."""
    implied = list(placement.contour_pairs)
    if not implied:
        return list(given) if given else None
    out = [tuple(int(v) for v in p) for p in (given or ())]
    s_of = {i: j for i, j in out if i >= 0}
    t_of = {j: i for i, j in out if j >= 0}
    for i, j in implied:
        if s_of.get(i, j) != j or t_of.get(j, i) != i:
            who = next((p.name for p in placement.pins if (p.source_contour, p.target_contour) == (i, j)), "the pins")
            raise InvalidShapeError(f"pins: {who} ties source contour {i} to target contour {j}, "
                                    "which contour_pairs pairs otherwise")
        if (i, j) not in out:
            out.append((i, j))
    return out

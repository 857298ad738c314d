"""SVG input: a whole drawing, or the elements picked, as the parts and holes of one shape.

The document is parsed by :mod:`~shapemorph.io.svg_document` (bounded,
nothing fetched) and walked by :mod:`~shapemorph.io.svg_scene` (styles,
transforms, ``<use>``); this module chooses what to keep, flattens the
curves and assembles the :class:`~shapemorph.shape.Shape`.

Frame
    The result is in viewport units (CSS px after ``viewBox`` scaling), y up:
    ``y_up = viewport_height - y_svg``.  Nothing else in the package knows
    that SVG is y-down; messages that name a place (where an outline crosses
    itself) give it in the root's user units, y down: the coordinates of
    the path data of elements drawn without a transform.
What is read
    By default everything visible the drawing fills: every shape element,
    also inside groups and ``<use>`` copies, in painting order.  A first
    element painted white that covers the whole drawing is a background and
    is left out; elements that are only stroked (outlines without fill) are
    left out when anything is filled, and read as curves when nothing is.
    ``element`` picks elements instead, by id or as ``TAG:N`` (the N-th
    ``<path>``, ``<rect>``... of the file, counted from 1): a group or a
    ``<use>`` stands for everything it draws.  Each warning names an element
    by its id or that way, never by an id it does not have.
Parts and holes
    Every subpath becomes a contour; subpaths of a filled element are
    closed (filling closes them), those of an unfilled one only where the
    data says ``Z``.  Holes are found within each element by its
    ``fill-rule``; different elements are parts of their own, overlapping
    where the drawing overlaps them.  Each contour keeps its element's fill
    and stroke as a :class:`~shapemorph.shape.Paint` (opacity folded into
    the alpha).
Curves
    Every segment becomes cubic Béziers (lines and quadratics exactly,
    elliptical arcs within a quarter of the tolerance), sampled as densely
    as Wang's bound requires for the rest of the tolerance, a fraction of
    the bounding-box diagonal of everything read (default
    :data:`~shapemorph.geometry.curves.DEFAULT_TOLERANCE_REL`).
Pins
    ``<circle>`` elements whose id starts with ``pin-`` are not shapes: their
    centres become the shape's named :attr:`~shapemorph.shape.Shape.pin_points`,
    which a morph pairs by id with those of the other file.  With elements
    picked, only the pins inside them or directly in the root ``<svg>``.
Limits
    The input (inflated, for ``.svgz``) within ``max_bytes``; at most
    ``max_elements`` elements in the file, elements drawn (each ``<use>``
    copy counts) and subpaths read.  With ``max_vertices``, a file one of
    whose ``d`` or ``points`` attributes alone holds more vertices is
    refused before it is parsed (:func:`min_path_vertices`).
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np

from shapemorph.errors import InputFileError, InputLimitError, VertexLimitError
from shapemorph.geometry.curves import check_tolerance, flatten_subpaths
from shapemorph.geometry.nesting import classify_groups
from shapemorph.io.base import MAX_INPUT_BYTES, assemble_shape, check_crossings
from shapemorph.io.number_scan import min_path_vertices
from shapemorph.io.streams import input_name, load_input
from shapemorph.io.svg_document import MAX_ELEMENTS, SHAPES, Document, Node, decode_document, inflate, parse_document
from shapemorph.io.svg_scene import Drawn, pin_points, walk
from shapemorph.io.svg_units import root_frame
from shapemorph.shape import Shape

__all__ = ["MAX_ELEMENTS", "min_path_vertices", "read_svg"]

_PICK = re.compile(r"([A-Za-z][\w-]*):(\d+)")
_DRAWING = SHAPES | {"g", "svg", "a", "switch", "symbol", "use"}


def read_svg(
    path: str | Path,
    *,
    element: str | Sequence[str] | None = None,
    tolerance: float | None = None,
    max_vertices: int | None = None,
    max_elements: int = MAX_ELEMENTS,
    max_bytes: int = MAX_INPUT_BYTES,
    repair: bool = False,
    data: bytes | None = None,
) -> Shape:
    """Read the shape an SVG file draws, or that of the elements picked.

    Parameters
    ----------
    path : str or Path
        An ``.svg`` or gzip-compressed ``.svgz`` file, or ``-`` for standard input.
    element : str or sequence of str, optional
        Elements to read, each an id or ``TAG:N``; by default the whole drawing.
    tolerance : float, optional
        Flattening tolerance as a fraction of the bounding-box diagonal of
        everything read (default :data:`~shapemorph.geometry.curves.DEFAULT_TOLERANCE_REL`).
    max_vertices : int, optional
        Refuse, before parsing, a file one of whose ``d`` or ``points``
        attributes already holds more vertices than this.  The flattened
        result may still have more; the caller checks that.
    max_elements : int, optional
        Most elements parsed, drawn (``<use>`` copies included) and subpaths read.
    max_bytes : int, optional
        Largest input read, after inflating an ``.svgz``.
    repair : bool, optional
        Split closed subpaths that cross themselves into loops that do not
        (by the element's fill rule) instead of refusing the file.
    data : bytes, optional
        The file's bytes, when they do not come from ``path`` (which then only names it).

    Returns
    -------
    Shape

    Raises
    ------
    VertexLimitError
        If ``max_vertices`` is given and one ``d`` or ``points`` attribute of
        the file holds more points (checked before parsing).
    InputLimitError
        If the file, its elements or what they draw exceed ``max_bytes`` or ``max_elements``.
    InputFileError
        If the file declares entities, is not well-formed XML, has malformed
        path or points data, a subpath that crosses itself (without
        ``repair``), nothing drawable, or no element ``element``.
    ValueError
        If ``tolerance`` is out of range.
    """
    tol_rel = check_tolerance(tolerance)
    raw = load_input(path, data=data, max_bytes=max_bytes)
    name = input_name(path)
    text = decode_document(name, inflate(name, raw, max_bytes))
    del raw
    if max_vertices is not None:
        found = min_path_vertices(text)
        if found > max_vertices:
            raise VertexLimitError(name, found, int(max_vertices), in_path_data=True)
    doc = parse_document(name, text, max_elements=max_elements)
    del text
    picks = [element] if isinstance(element, str) else list(element or [])
    targets = _targets(doc, name, picks) if picks else None
    drawn, notes = walk(doc, name, max_elements=max_elements, targets=targets)
    if targets is None:
        drawn = _default_choice(drawn, name, notes)
    if not drawn:
        what = "the elements picked draw" if targets else "has"
        raise InputFileError(f"{name}: {what} no drawable shape (path, polygon, rect, circle, ...)"
                             if not targets else f"{name}: {what} nothing visible")
    n_subpaths = sum(len(d.subpaths) for d in drawn)
    if n_subpaths > max_elements:
        raise InputLimitError(name, f"has {n_subpaths} subpaths to read", "max_elements", max_elements)
    pins = pin_points(doc, name, targets)
    shape = _assemble(drawn, name, tol_rel, repair, notes, _to_user_units(doc))
    return replace(shape, pin_points=tuple(pins)) if pins else shape


def _targets(doc: Document, name: str, picks: list[str]) -> list[Node]:
    """The elements named by ``picks``, in document order, none inside another one picked."""
    by_tag: dict[tuple[str, int], Node] = {}
    stack = [doc.root]
    order: dict[int, int] = {}
    while stack:
        node = stack.pop()
        order[id(node)] = len(order)
        if node.tag is not None:
            by_tag[(node.tag, node.ordinal)] = node
        stack.extend(reversed(node.children))
    found = []
    for spec in picks:
        spec = spec.strip()
        m = _PICK.fullmatch(spec)
        node = doc.ids.get(spec) or (by_tag.get((m.group(1), int(m.group(2)))) if m else None)
        if node is None:
            ids = sorted(i for i, n in doc.ids.items() if n.tag in _DRAWING)
            listing = ", ".join(ids[:20]) + (", ..." if len(ids) > 20 else "") if ids else "none"
            if m and int(m.group(2)) == 0:
                why = f": TAG:N counts from 1, {m.group(1)}:1 is the first <{m.group(1)}>"
            elif m:
                count = sum(1 for tag, _ in by_tag if tag == m.group(1))
                held = f"no <{m.group(1)}>" if count == 0 else f"{count} <{m.group(1)}> element{'s' * (count > 1)}"
                why = f": it has {held}, and TAG:N counts from 1"
            else:
                why = " (give an id, or TAG:N for the N-th <TAG>, counting from 1)"
            raise InputFileError(f"{name}: has no element {spec!r}{why}; ids: {listing}")
        if node.tag not in _DRAWING:
            raise InputFileError(f"{name}: element {spec!r} is a <{node.tag}>, which draws no shape")
        found.append(node)
    picked = {id(n) for n in found}
    out = []
    for node in sorted({id(n): n for n in found}.values(), key=lambda n: order[id(n)]):
        up = node.parent
        while up is not None and id(up) not in picked:
            up = up.parent
        if up is None:
            out.append(node)
    return out


def _default_choice(drawn: list[Drawn], name: str, notes: list[str]) -> list[Drawn]:
    """The filled elements (less a white background), or the stroked ones if nothing is filled."""
    filled = [d for d in drawn if d.filled]
    if not filled:
        return drawn
    first = filled[0]
    if len(filled) > 1 and min(first.paint.fill[:3]) >= 0.95 and _covers(first, filled[1:]):
        notes.append(f"{name}: left out {first.label}, a white background behind the drawing "
                     f"(pick it with --element to read it)")
        filled = filled[1:]
    unfilled = len(drawn) - len(filled) - (1 if filled[0] is not first else 0)
    if unfilled:
        notes.append(f"{name}: left out {unfilled} element(s) drawn only as outlines, without fill, such as "
                     f"{next(d.label for d in drawn if not d.filled)} (pick them with --element)")
    return filled


def _covers(back: Drawn, others: list[Drawn]) -> bool:
    """Whether ``back``'s bounding box holds everything else drawn."""
    def box(d: Drawn) -> np.ndarray:
        pts = np.concatenate([np.concatenate([p.reshape(-1, 2) if isinstance(p, np.ndarray) else
                                              np.stack([p.center - abs(p.u) - abs(p.v), p.center + abs(p.u) + abs(p.v)])
                                              for p in s]) for s in d.subpaths])
        return np.concatenate([pts.min(axis=0), pts.max(axis=0)])

    b = box(back)
    rest = np.array([box(d) for d in others])
    return bool(np.all(rest[:, :2] >= b[:2]) and np.all(rest[:, 2:] <= b[2:]))


def _to_user_units(doc: Document):
    """Maps a point of the output frame back to the drawing's own coordinates (the root's user
    units, y down), in which messages name places."""
    base, _ = root_frame(doc.root)
    try:
        inverse = np.linalg.inv(base)
    except np.linalg.LinAlgError:
        return None
    return lambda x, y: tuple(float(v) for v in (inverse @ np.array([x, y, 1.0]))[:2])


def _assemble(drawn: list[Drawn], name: str, tol_rel: float, repair: bool, notes: list[str],
              to_file=None) -> Shape:
    subpaths = [s for d in drawn for s in d.subpaths]
    flags = [c for d in drawn for c in d.closed]
    owner = [k for k, d in enumerate(drawn) for _ in d.subpaths]
    labels = [d.label if len(d.subpaths) == 1 else f"{d.label} subpath {j + 1}"
              for d in drawn for j in range(len(d.subpaths))]
    polys = flatten_subpaths(subpaths, flags, tol_rel)
    keep = [j for j, p in enumerate(polys) if len(p)]
    contours, closed, origin, more = check_crossings(
        [polys[j] for j in keep], [flags[j] for j in keep], source=name,
        fill_rule=[drawn[owner[j]].fill_rule for j in keep], repair=repair, labels=[labels[j] for j in keep],
        to_file=to_file)
    notes.extend(more)
    if not contours:
        raise InputFileError(f"{name}: has no drawable geometry")
    owner = [owner[keep[o]] for o in origin]
    # Holes are found within each element, by its fill rule; elements are parts of their own.
    ring_of: dict[int, list[int]] = {}
    for k, c in enumerate(contours):
        if closed[k] and not isinstance(c, np.ndarray):  # arrays: not usable, reported later
            ring_of.setdefault(owner[k], []).append(k)
    holes, parents = classify_groups([getattr(c, "points", c) for c in contours],
                                     [(ring, drawn[d].fill_rule) for d, ring in ring_of.items()])
    return assemble_shape(contours, closed, source=name, holes=holes, parents=parents,
                          paints=[drawn[d].paint for d in owner], labels=[drawn[d].label for d in owner],
                          warnings=notes, checked=True)

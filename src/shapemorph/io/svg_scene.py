"""What an SVG document draws: every visible shape, where, and how it is painted.

The tree is walked in document (painting) order without recursion, so
10,000 nested groups cost no more than 10,000 siblings.  Along the way:

- transforms, nested ``<svg>`` viewports and ``viewBox``/``preserveAspectRatio``
  compose into one matrix per element, ending in the flip to y up;
- ``<use>`` draws a copy of its target (a ``<symbol>`` with its own
  viewport); a reference to itself or to a ``<use>`` being expanded (a
  cycle) is left out with a note, and so is a reference to another file:
  nothing is ever fetched or read.  Every element drawn, copies included,
  counts towards ``max_elements``, so nested ``<use>``s that would expand a
  few kilobytes into billions of elements (the SVG form of the billion
  laughs) stop with an error at the limit;
- the cascade (:mod:`~shapemorph.io.svg_style`) decides what is drawn:
  ``display: none`` hides an element and its children, ``visibility``
  hides shapes, ``opacity`` multiplies down the tree; elements that are
  never rendered themselves (``<defs>``, ``<clipPath>``, gradients...) are
  skipped, text and images are left out with a note;
- fill and stroke become a :class:`~shapemorph.shape.Paint`
  (:mod:`~shapemorph.io.svg_paint`).

The root's frame is :func:`~shapemorph.io.svg_units.root_frame`; the
element count that bounds a walk before it starts is
:func:`~shapemorph.io.svg_document.drawn_size`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from shapemorph.errors import InputFileError, InputLimitError
from shapemorph.geometry.curves import EllipticalArc
from shapemorph.io.svg_color import parse_color
from shapemorph.io.svg_document import SHAPES, Document, Node, drawn_size
from shapemorph.io.svg_paint import opacity, resolve_paint, rgba_or
from shapemorph.io.svg_path import PathDataError, basic_shape, parse_path, parse_points, points_shape
from shapemorph.io.svg_style import StyleSheet, computed_style, parse_stylesheet
from shapemorph.io.svg_units import parse_length, parse_transform, parse_viewbox, root_frame, viewbox_transform
from shapemorph.shape import Paint

__all__ = ["Drawn", "label", "pin_points", "walk"]

_CONTAINERS = frozenset({"svg", "g", "a", "switch", "symbol"})
_LEFT_OUT = {"text": "text", "image": "images", "foreignObject": "foreign objects"}
_CLOSED_SHAPES = frozenset({"rect", "circle", "ellipse", "polygon"})


@dataclass
class Drawn:
    """One shape element as drawn: its subpaths in the output frame (y up) and its paint."""

    node: Node
    label: str
    subpaths: list[list[object]]
    closed: list[bool]
    fill_rule: str
    filled: bool
    paint: Paint


def label(node: Node) -> str:
    """How an element is named in messages: its id, or ``TAG:N`` (the N-th of its tag) and its line."""
    ident = node.attrib.get("id")
    return f"'{ident}'" if ident else f"{node.tag}:{node.ordinal} (line {node.line})"


@dataclass
class _Visit:
    node: Node
    ctm: np.ndarray
    parent: dict[str, str] | None
    alpha: float
    ref: tuple[float, float]
    chain: tuple[Node, ...]
    forced: bool
    via: str = ""


def walk(doc: Document, name: str, *, max_elements: int, targets: list[Node] | None = None
         ) -> tuple[list[Drawn], list[str]]:
    """The shapes the document draws (or those in ``targets`` and below), and notes for the user.

    Raises
    ------
    InputFileError
        If a shape has malformed geometry or coordinates that are not finite.
    InputLimitError
        If more than ``max_elements`` elements would be drawn, copies made
        by ``<use>`` included.
    """
    notes: dict[str, None] = {}
    rules = []
    for style in doc.styles:
        if style.attrib.get("type", "text/css").strip().lower() in ("", "text/css"):
            found, ignored = parse_stylesheet("".join(style.text), len(rules))
            rules += found
            notes.update(dict.fromkeys(f"{name}: {n}" for n in ignored))
    total = drawn_size(doc, targets or [doc.root])
    if total > max_elements:
        raise InputLimitError(name, f"draws {total} elements, counting each copy <use> makes", "max_elements",
                              max_elements)
    walker = _Walker(doc, name, StyleSheet(rules), max_elements, notes)
    base, ref = root_frame(doc.root)
    if targets is None:
        stack = [_Visit(doc.root, base, None, 1.0, ref, (), False)]
    else:
        stack = [walker.context(t, base, ref) for t in reversed(targets)]
    return walker.run(stack), list(notes)


def pin_points(
    doc: Document, name: str, picked: Sequence[Node] | None = None
) -> list[tuple[str, tuple[float, float]]]:
    """The centres of the ``<circle>`` elements whose id starts with ``pin-``, in the output frame.

    They mark named points for a morph to pair across files, not shapes:
    :func:`walk` leaves them out; here they count wherever they are, hidden or not.
    Where elements are ``picked``, only the pins inside them and those
    directly in the root ``<svg>`` count: a pin inside another element
    belongs to that one (two picks of one drawing, each with its own pins).

    Raises
    ------
    InputFileError
        If a pin's centre is not finite.
    """
    pins = [n for i, n in doc.ids.items() if i.startswith("pin-") and n.tag == "circle"]
    if picked is not None:
        chosen = {id(n) for n in picked}

        def counts(node: Node) -> bool:
            if node.parent is doc.root:
                return True
            while node is not None:
                if id(node) in chosen:
                    return True
                node = node.parent
            return False

        pins = [n for n in pins if counts(n)]
    if not pins:
        return []
    walker = _Walker(doc, name, StyleSheet([]), 1, {})
    base, ref = root_frame(doc.root)
    out = []
    for node in sorted(pins, key=lambda n: n.line):
        visit = walker.context(node, base, ref)
        ctm, own = walker.own_frame(node, visit.ctm, visit.ref)
        centre = np.array([_length(node, "cx", own[0]) or 0.0, _length(node, "cy", own[1]) or 0.0, 1.0])
        with np.errstate(all="ignore"):
            xy = ctm @ centre
        if not np.isfinite(xy).all():
            raise InputFileError(f"{name}: pin {node.attrib['id']!r} has no finite centre")
        out.append((node.attrib["id"], (float(xy[0]), float(xy[1]))))
    return out


class _Walker:
    def __init__(self, doc: Document, name: str, sheet: StyleSheet, max_elements: int, notes: dict) -> None:
        self.doc, self.name, self.sheet, self.max_elements, self.notes = doc, name, sheet, max_elements, notes
        self._declared: dict[int, dict[str, str]] = {}
        self._computed: dict[tuple[int, tuple], tuple[dict[str, str], dict | None]] = {}
        self._transforms: dict[int, np.ndarray | None] = {}
        self._geometry: dict[tuple[int, tuple[float, float]], object] = {}
        self._paints: dict[tuple, tuple] = {}
        self._scales: dict[int, tuple] = {}
        self.count = 0
        self.drawn: list[Drawn] = []
        self._frames: list[np.ndarray] = []  # the transform of each drawn element

    def note(self, message: str) -> None:
        self.notes.setdefault(f"{self.name}: {message}", None)

    def style(self, node: Node, parent: dict[str, str] | None) -> dict[str, str]:
        """The computed style, one shared dict per parent style and declared properties (siblings
        styled alike and ``<use>`` copies reuse it)."""
        declared = self._declared.get(id(node))
        if declared is None:
            declared = self._declared[id(node)] = self.sheet.declared(node)
        key = (id(parent), tuple(declared.items()))
        hit = self._computed.get(key)
        if hit is not None:
            return hit[0]
        style = computed_style(declared, parent)
        self._computed[key] = (style, parent)  # the parent kept alive: its id stays unique
        return style

    def context(self, target: Node, base: np.ndarray, ref: tuple[float, float]) -> _Visit:
        """A visit of a picked element with the transforms and styles of its ancestors."""
        chain = []
        node = target.parent
        while node is not None:
            chain.append(node)
            node = node.parent
        ctm, parent, alpha = base, None, 1.0
        for anc in reversed(chain):
            style = self.style(anc, parent)
            if anc.parent is not None:
                ctm, ref = self.own_frame(anc, ctm, ref)
            alpha *= opacity(style["opacity"])
            parent = style
        return _Visit(target, ctm, parent, alpha, ref, (), True)

    def own_frame(self, node: Node, ctm: np.ndarray, ref: tuple[float, float], use: Node | None = None
                  ) -> tuple[np.ndarray, tuple[float, float]]:
        """``ctm`` with the element's transform (and viewport, for a nested ``svg``) applied."""
        text = node.attrib.get("transform")
        if text is not None:
            if id(node) not in self._transforms:
                self._transforms[id(node)] = parse_transform(text)
            m = self._transforms[id(node)]
            if m is None:
                self.note(f"element {label(node)} has a malformed transform {text[:40]!r}; it is ignored")
            else:
                with np.errstate(all="ignore"):  # out of range: refused where the coordinates are checked
                    ctm = ctm @ m
        if node.tag == "svg" and node.parent is not None or node.tag == "symbol" and use is not None:
            sized = use if use is not None and node.tag == "symbol" else node
            x = _length(node, "x", ref[0]) or 0.0 if node.tag == "svg" else 0.0
            y = _length(node, "y", ref[1]) or 0.0 if node.tag == "svg" else 0.0
            w = _length(sized, "width", ref[0])
            h = _length(sized, "height", ref[1])
            w, h = (ref[0] if w is None else w), (ref[1] if h is None else h)
            with np.errstate(all="ignore"):
                ctm = ctm @ np.array([[1.0, 0.0, x], [0.0, 1.0, y], [0.0, 0.0, 1.0]])
            vb = parse_viewbox(node.attrib.get("viewBox"))
            if vb is not None and w > 0 and h > 0:
                with np.errstate(all="ignore"):
                    ctm = ctm @ viewbox_transform(vb, 0.0, 0.0, w, h, node.attrib.get("preserveAspectRatio"))
                ref = (vb[2], vb[3])
            else:
                ref = (w, h)
        return ctm, ref

    def run(self, stack: list[_Visit]) -> list[Drawn]:
        while stack:
            v = stack.pop()
            self.count += 1
            if self.count > self.max_elements:
                raise InputLimitError(self.name, f"draws more than {self.max_elements} elements, counting each "
                                      "copy <use> makes", "max_elements", self.max_elements)
            node, tag = v.node, v.node.tag
            if tag is None:
                continue
            style = self.style(node, v.parent)
            if style["display"].strip().lower() == "none" and not v.forced:
                continue
            if tag in _LEFT_OUT:
                self.note(f"{_LEFT_OUT[tag]} cannot be read and are left out")
                continue
            if tag not in SHAPES and tag not in _CONTAINERS and tag != "use":
                continue
            if tag == "symbol" and not (v.forced or v.via):
                continue
            alpha = v.alpha * opacity(style["opacity"])
            if alpha <= 0.0:
                continue
            ctm, ref = self.own_frame(node, v.ctm, v.ref, use=v.chain[-1] if v.via and tag == "symbol" else None)
            if tag == "use":
                self.use(node, ctm, style, alpha, ref, v.chain, stack)
            elif tag == "circle" and node.attrib.get("id", "").startswith("pin-"):
                continue  # a named point for the morph (pin_points), not a shape
            elif tag in SHAPES:
                self.shape(node, ctm, style, alpha, ref, v.via)
            else:
                children = node.children if tag != "switch" else node.children[:1]
                for child in reversed(children):
                    stack.append(_Visit(child, ctm, style, alpha, ref, v.chain, False, v.via))
        self._map_all()
        return self.drawn

    def use(self, node: Node, ctm, style, alpha, ref, chain, stack) -> None:
        href = node.attrib.get("href", "").strip()
        where = f"the <use> {label(node)}"
        if not href:
            return
        if not href.startswith("#"):
            self.note(f"{where} refers to another file ({href[:60]}); it is not read (nothing is fetched)")
            return
        target = self.doc.ids.get(href[1:])
        if target is None:
            self.note(f"{where} refers to {href[:60]!r}, which the file does not hold; left out")
            return
        ancestors = set()
        up = node
        while up is not None:
            ancestors.add(id(up))
            up = up.parent
        if target is node or node in chain or id(target) in ancestors:
            self.note(f"{where} refers to itself or to a <use> that contains it (a cycle); left out")
            return
        x, y = _length(node, "x", ref[0]) or 0.0, _length(node, "y", ref[1]) or 0.0
        with np.errstate(all="ignore"):
            ctm = ctm @ np.array([[1.0, 0.0, x], [0.0, 1.0, y], [0.0, 0.0, 1.0]])
        stack.append(_Visit(target, ctm, style, alpha, ref, chain + (node,), False, f" used at line {node.line}"))

    def shape(self, node: Node, ctm, style, alpha, ref, via: str) -> None:
        tag, name = node.tag, label(node) + via
        if style["visibility"].strip().lower() in ("hidden", "collapse"):
            return
        try:
            key = (id(node), ref)
            if key not in self._geometry:
                self._geometry[key] = self.geometry(node, ref)
            geometry = self._geometry[key]
        except PathDataError as exc:
            what = "points" if tag in ("polyline", "polygon") else "path data"
            raise InputFileError(f"{self.name}: malformed {what} in element {name}: {exc}") from None
        if geometry is None or not geometry[0]:
            return
        subpaths, closed = geometry
        fill, stroke, fill_alpha, stroke_alpha, width = self._paint(style, alpha, ref, tag == "line")
        scale = self._scale_of(ctm)
        width = width * scale if math.isfinite(scale) else 0.0
        if stroke_alpha <= 0.0 or width <= 0.0:
            stroke_alpha, width = 0.0, 0.0
        if fill_alpha <= 0.0 and stroke_alpha <= 0.0:
            return
        filled = fill_alpha > 0.0
        if filled or tag in _CLOSED_SHAPES:
            closed = [True] * len(closed)
        base_fill = fill if fill is not None else stroke or (0.0, 0.0, 0.0, 1.0)
        base_stroke = stroke if stroke is not None else base_fill
        paint = Paint(fill=(*base_fill[:3], fill_alpha), stroke=(*base_stroke[:3], stroke_alpha), stroke_width=width)
        rule = style["fill-rule"].strip().lower()
        # Mapped into the output frame later, all elements under one transform at once (_map_all).
        self.drawn.append(Drawn(node, name, subpaths, closed, "evenodd" if rule == "evenodd" else "nonzero",
                                filled, paint))
        self._frames.append(ctm)

    def _map_all(self) -> None:
        """Map every drawn element's subpaths by its transform, and refuse coordinates that end up not finite.

        The straight pieces (cubic arrays) of all elements under one transform are mapped in one product.
        """
        groups: dict[int, list[int]] = {}
        for k, ctm in enumerate(self._frames):
            groups.setdefault(id(ctm), []).append(k)
        for members in groups.values():
            ctm = self._frames[members[0]]
            linear, offset = ctm[:2, :2], ctm[:2, 2]
            arrays = [p for k in members for s in self.drawn[k].subpaths for p in s if isinstance(p, np.ndarray)]
            mapped, finite = iter(()), True
            if arrays:
                flat = np.concatenate([a.reshape(-1, 2) for a in arrays])
                with np.errstate(all="ignore"):
                    flat = flat @ linear.T + offset
                ends = np.cumsum([a.size // 2 for a in arrays]).tolist()
                mapped = iter([flat[lo:hi].reshape(a.shape) for lo, hi, a in zip([0] + ends, ends, arrays)])
                finite = bool(np.isfinite(flat).all())
            with np.errstate(all="ignore"):
                for k in members:
                    d = self.drawn[k]
                    arcs = any(isinstance(p, EllipticalArc) for s in d.subpaths for p in s)
                    d.subpaths = [[p.mapped(linear, offset) if arcs and isinstance(p, EllipticalArc) else next(mapped)
                                   for p in s] for s in d.subpaths]
                    if finite and not arcs:  # straight pieces only, all finite: nothing to check
                        continue
                    arcs_finite = all(np.isfinite(a).all() for s in d.subpaths for p in s
                                      if isinstance(p, EllipticalArc) for a in (p.center, p.u, p.v))
                    if not arcs_finite or not finite and not all(np.isfinite(p).all() for s in d.subpaths
                                                                    for p in s if isinstance(p, np.ndarray)):
                        raise InputFileError(f"{self.name}: element {d.label} has coordinates that are not "
                                             "finite (after its transforms)")

    def _scale_of(self, ctm: np.ndarray) -> float:
        """The transform's scale of lengths (once per transform matrix: siblings share theirs)."""
        hit = self._scales.get(id(ctm))
        if hit is None or hit[0] is not ctm:
            linear = ctm[:2, :2]
            with np.errstate(all="ignore"):  # huge transforms: refused where coordinates are checked
                scale = math.sqrt(abs(float(linear[0, 0] * linear[1, 1] - linear[0, 1] * linear[1, 0])))
            hit = self._scales[id(ctm)] = (ctm, scale)  # holding ctm keeps its id unique
        return hit[1]

    def _paint(self, style: dict[str, str], alpha: float, ref: tuple[float, float], line: bool) -> tuple:
        """Fill and stroke colours, their alphas and the stroke width before the transform's scale.

        One look-up per distinct style: a drawing of many elements painted alike resolves it once.
        """
        key = (style["color"], style["fill"], style["stroke"], style["fill-opacity"], style["stroke-opacity"],
               style["stroke-width"], alpha, ref, line)
        hit = self._paints.get(key)
        if hit is None:
            current = rgba_or(parse_color(style["color"]), (0.0, 0.0, 0.0, 1.0))
            fill = resolve_paint(style["fill"], current, self.doc.ids, self.note)
            stroke = resolve_paint(style["stroke"], current, self.doc.ids, self.note)
            fill_alpha = 0.0 if fill is None or line else fill[3] * opacity(style["fill-opacity"]) * alpha
            stroke_alpha = 0.0 if stroke is None else stroke[3] * opacity(style["stroke-opacity"]) * alpha
            width = parse_length(style["stroke-width"], math.hypot(*ref) / math.sqrt(2), 1.0)
            hit = self._paints[key] = (fill, stroke, fill_alpha, stroke_alpha, max(width, 0.0))
        return hit

    def geometry(self, node: Node, ref: tuple[float, float]):
        tag = node.tag
        if tag == "path":
            return parse_path(node.attrib.get("d", ""))
        if tag in ("polyline", "polygon"):
            return points_shape(parse_points(node.attrib.get("points", "")), tag == "polygon")
        diag = math.hypot(*ref) / math.sqrt(2)
        references = {"x": ref[0], "y": ref[1]}
        attrib = node.attrib

        def get(attr: str, axis: str) -> float | None:  # None where absent, malformed or not finite
            return parse_length(attrib.get(attr), references.get(axis, diag))

        return basic_shape(tag, get)


def _length(node: Node, name: str, reference: float) -> float | None:
    return parse_length(node.attrib.get(name), reference)



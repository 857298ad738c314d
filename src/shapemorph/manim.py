"""manim animations driven by shapemorph: :class:`MorphTransform` and :func:`vmobject_shape`.

manim's ``Transform`` pairs the Bézier points of two mobjects by their
index, so outlines twist, flip and trade parts on the way.
:class:`MorphTransform` is played the same way, but its in-betweens are
shapemorph's: every subpath of both mobjects (outlines, holes, separate
parts, open strokes) is flattened into a :class:`~shapemorph.shape.Shape`,
:func:`~shapemorph.morph.morph` finds which contour and which point goes
where, and each animation frame draws the morph's frame at the animation's
time.  The first and last frames are the two mobjects themselves (their own
curves and styles); in between, every part is a polygon within the
flattening tolerance, its style (fill, stroke, opacity, width) blended from
the source element it comes from to the target element it becomes.

Needs the ``manim`` extra and manim's Cairo renderer (the default).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from shapemorph.errors import InvalidShapeError, MissingDependencyError
from shapemorph.geometry.contour import as_contour
from shapemorph.geometry.curves import check_tolerance, flatten_subpaths, line_cubics
from shapemorph.geometry.nesting import classify_groups
from shapemorph.morph import Morph, morph
from shapemorph.shape import Shape, as_shape

try:
    from manim import Animation, Transform, VMobject
except ImportError as exc:
    raise MissingDependencyError("manim", "manim", "Morphing manim mobjects") from exc

__all__ = ["MorphTransform", "vmobject_shape"]

_CUBIC = 4  # points per curve of the Cairo renderer's VMobjects (the OpenGL renderer's are quadratic)


@dataclass(frozen=True)
class _Outline:
    """A mobject as a shape, with what is needed to draw each contour as manim does.

    ``members`` are the family members holding points, in drawing order;
    ``owner[c]`` is the member contour c comes from and ``curves[c]`` its own
    Bézier points ``(4 K, 3)``.
    """

    shape: Shape
    members: tuple[Any, ...]
    owner: tuple[int, ...]
    curves: tuple[np.ndarray, ...]
    depth: float


def _usable(points: np.ndarray, closed: bool) -> bool:
    """Whether a flattened subpath is a contour (not a dot, a doubled line or a repeated point)."""
    try:
        as_contour(points, closed=closed, orient=False)
    except InvalidShapeError:
        return False
    return True


def _outline(mobject: Any, tolerance_rel: float, name: str) -> _Outline:
    members = [vm for vm in mobject.family_members_with_points() if len(vm.points) >= _CUBIC]
    subpaths, closed, owner, curves = [], [], [], []
    for i, vm in enumerate(members):
        if vm.n_points_per_cubic_curve != _CUBIC:
            raise TypeError(f"{name}: MorphTransform needs manim's Cairo renderer (cubic VMobjects)")
        filled = bool(np.max(vm.get_fill_opacities(), initial=0.0) > 0.0)  # Cairo fills a subpath as if closed
        for sp in vm.get_subpaths():
            sp = np.array(sp, dtype=np.float64)
            subpaths.append([sp[:, :2].reshape(-1, _CUBIC, 2)])
            closed.append(filled or vm.consider_points_equals(sp[0], sp[-1]))
            owner.append(i)
            curves.append(sp)
    polys = flatten_subpaths(subpaths, closed, tolerance_rel)
    keep = [k for k, (p, c) in enumerate(zip(polys, closed)) if _usable(p, c)]
    if not keep:
        raise InvalidShapeError(f"{name}: has no outline to morph (no subpath spans an area or a length)")
    contours = [polys[k] for k in keep]
    # Like Cairo, each member fills its own subpaths by the nonzero rule: holes are cut within a member.
    groups = [([pos for pos, k in enumerate(keep) if owner[k] == i and closed[k]], "nonzero")
              for i in range(len(members))]
    holes, parents = classify_groups(contours, groups)
    shape = as_shape(contours, closed=[closed[k] for k in keep], holes=holes, parents=parents, name=name)
    depth = float(np.mean(np.concatenate([vm.points[:, 2] for vm in members])))
    return _Outline(shape, tuple(members), tuple(owner[k] for k in keep), tuple(curves[k] for k in keep), depth)


def vmobject_shape(mobject: Any, *, tolerance: float | None = None, name: str = "mobject") -> Shape:
    """A manim ``VMobject`` (and its family) as a :class:`~shapemorph.shape.Shape`.

    Every subpath becomes a contour, flattened within ``tolerance``; a
    subpath is closed where its ends meet or its mobject is filled.  Holes
    are found within each family member by the nonzero rule, as Cairo fills
    them.  Useful to save a morph between two mobjects in any of
    shapemorph's formats.

    Parameters
    ----------
    mobject : manim.VMobject
    tolerance : float, optional
        Largest distance between curve and polygon, as a fraction of the
        shape's bounding-box diagonal (default that of the SVG reader, 2.5e-4).
    name : str, optional
        Used in error messages.

    Raises
    ------
    InvalidShapeError
        If no subpath spans an area (closed) or a length (open).
    """
    return _outline(mobject, check_tolerance(tolerance), name).shape


@dataclass(frozen=True)
class _Part:
    """One drawn part of the morph: an outer contour with its holes, or an open curve."""

    vmobject: Any
    rows: tuple[int, ...]  # output contours, the outer one first
    closed: bool
    start: Any  # style models (VMobjects without points), rgbas aligned
    end: Any
    start_points: np.ndarray  # the source's own curves of these contours (none for contours that appear)
    end_points: np.ndarray


def _style(vm: Any) -> Any:
    model = VMobject()
    model.interpolate_color(vm, vm, 1.0)  # copies fill, stroke, background stroke, widths and sheen
    return model


def _curves(outline: _Outline, contours: list[int]) -> np.ndarray:
    pieces = [outline.curves[c] for c in contours if c >= 0]
    return np.concatenate(pieces) if pieces else np.zeros((0, 3))


def _parts(m: Morph, source: _Outline, target: _Outline) -> list[_Part]:
    lay = m.layout
    pairs = m.contour_pairs
    keyed = []
    for k in range(lay.n_contours):
        if lay.holes[k]:
            continue
        rows = (k, *(h for h in range(lay.n_contours) if lay.parents[h] == k))
        i, j = pairs[k]
        a = source.members[source.owner[i]] if i >= 0 else target.members[target.owner[j]]
        b = target.members[target.owner[j]] if j >= 0 else a
        start, end = _style(a), _style(b)
        start.align_rgbas(end)
        part = _Part(VMobject(), rows, lay.closed[k], start, end,
                     _curves(source, [pairs[r][0] for r in rows]), _curves(target, [pairs[r][1] for r in rows]))
        # Drawing order: the source's, parts that appear where the target draws them.
        order = source.owner[i] / len(source.members) if i >= 0 else target.owner[j] / len(target.members)
        keyed.append((order, k, part))
    return [p for _, _, p in sorted(keyed, key=lambda e: e[:2])]


def _polygon_curves(rings: list[np.ndarray], closed: bool, z: float) -> np.ndarray:
    """Straight cubic Béziers ``(4 K, 3)`` along each ring, one subpath per ring."""
    blocks = [line_cubics(np.vstack([r, r[:1]]) if closed else r).reshape(-1, 2) for r in rings]
    flat = np.concatenate(blocks)
    return np.column_stack([flat, np.full(len(flat), z)])


def _take_on(mobject: Any, model: Any) -> None:
    """Make ``mobject`` look like ``model``: its points, style and (copied) submobjects."""
    mobject.set_points(np.array(model.points))
    mobject.interpolate_color(model, model, 1.0)
    mobject.submobjects = [s.copy() for s in model.submobjects]


class MorphTransform(Transform):
    """Transform one ``VMobject`` into another along a shapemorph morph.

    Played like manim's ``Transform``: ``self.play(MorphTransform(a, b))``
    leaves ``a`` looking like ``b`` (its submobjects are then copies of
    ``b``'s); ``replace_mobject_with_target_in_scene=True`` puts ``b``
    itself in the scene instead, as ``ReplacementTransform`` does.  Any
    number of subpaths, holes and family members on either side: contours
    are paired by shapemorph, and one without a partner grows from or
    shrinks into a point.

    Parameters
    ----------
    mobject, target_mobject : manim.VMobject
    tolerance : float, optional
        Flattening tolerance of the in-betweens (:func:`vmobject_shape`).
    morph_options : mapping, optional
        Keyword arguments of :func:`shapemorph.morph` (``method``, ``pins``,
        ``contour_pairs``...).
    **kwargs
        Those of ``Transform`` (``run_time``, ``rate_func``...).
        ``path_arc`` and ``path_func`` have no effect: the paths are the
        morph's.  A rate function's values outside [0, 1] are clipped.

    Attributes
    ----------
    morph : shapemorph.Morph or None
        The morph, built when the animation begins (None before):
        ``morph(rate_func(alpha))`` is the frame shown at ``alpha``.
    """

    def __init__(
        self,
        mobject: Any,
        target_mobject: Any,
        *,
        tolerance: float | None = None,
        morph_options: Mapping[str, Any] | None = None,
        **kwargs: Any,
    ) -> None:
        for what, mob in (("mobject", mobject), ("target_mobject", target_mobject)):
            if not isinstance(mob, VMobject):
                raise TypeError(f"MorphTransform: {what} must be a VMobject, not {type(mob).__name__}")
        self.tolerance = check_tolerance(tolerance)
        self.morph_options = dict(morph_options or {})
        self.morph: Morph | None = None
        self._t = 0.0
        super().__init__(mobject, target_mobject, **kwargs)

    def begin(self) -> None:
        """Build the morph from the mobjects as they are now, and draw its first frame."""
        self.target_mobject = self.create_target()
        self.target_copy = self.target_mobject.copy()
        source = _outline(self.mobject, self.tolerance, "source")
        target = _outline(self.target_copy, self.tolerance, "target")
        self.morph = morph(source.shape, target.shape, **self.morph_options)
        self._depths = (source.depth, target.depth)
        self._source_copy = self.mobject.copy()
        self._parts = _parts(self.morph, source, target)
        # For the whole animation the mobject is the parts (the scene collects its family once).
        self.mobject.clear_points()
        self.mobject.submobjects = [p.vmobject for p in self._parts]
        Animation.begin(self)  # not Transform's, which aligns the two mobjects point by point

    def interpolate_mobject(self, alpha: float) -> None:
        """Draw the morph at ``rate_func(alpha)``: exact ends, polygons with blended styles between."""
        t = float(np.clip(self.get_sub_alpha(alpha, 0, 1), 0.0, 1.0))
        self._t = t
        frame = self.morph(t) if 0.0 < t < 1.0 else None
        z = (1.0 - t) * self._depths[0] + t * self._depths[1]
        splits = self.morph.layout.splits
        for part in self._parts:
            if frame is None:
                points = part.start_points if t == 0.0 else part.end_points
            else:
                points = _polygon_curves([frame[splits[r] : splits[r + 1]] for r in part.rows], part.closed, z)
            part.vmobject.set_points(points)
            part.vmobject.interpolate_color(part.start, part.end, t)

    def finish(self) -> None:
        """Draw the last frame; at either end the mobject takes on that end's own family."""
        super().finish()
        if self._t == 1.0:
            _take_on(self.mobject, self.target_copy)
        elif self._t == 0.0:
            _take_on(self.mobject, self._source_copy)

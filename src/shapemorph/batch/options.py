"""The options of a batch job: manifest columns turned into keyword arguments of the public API.

A column is named as the ``shapemorph morph`` option it stands for, without
dashes (``frames``, ``size-correction`` or ``size_correction``, ``pin``...),
and goes to the call that takes it: :func:`shapemorph.read` (``from``,
``element``, ``threshold``...), :func:`shapemorph.morph` (``method``,
``weights``, ``pin``, and any other keyword of ``morph`` or field of
:class:`~shapemorph.params.MatchParams` by its own name, e.g. ``rotation``),
:meth:`Morph.save <shapemorph.morph.Morph.save>` (``frames``, ``duration``,
``to``, ``animate``...) or its :class:`~shapemorph.io.render.RenderOptions`
(``size``, ``fps``, ``fill``...).  Values are text (CSV) or JSON values
(JSON Lines); each is converted here, and checked by the API it goes to.
"""

from __future__ import annotations

import dataclasses
import functools
import inspect
import json
from collections.abc import Iterable

import shapemorph
from shapemorph.errors import ShapemorphError
from shapemorph.io import RenderOptions

__all__ = ["JobError", "Settings", "settings"]

#: Stages a job's options go to, in the order a job uses them.
STAGES = ("read", "shape", "morph", "save", "render")
# Column (the morph command's long option) -> (stage, keyword, kind of value).
_NAMED = {
    "from": ("read", "fmt", "text"), "element": ("read", "element", "text"),
    "tolerance": ("read", "tolerance", "number"), "threshold": ("read", "threshold", "number"),
    "invert": ("read", "invert", "switch"), "min-area": ("read", "min_area", "number"),
    "glyph": ("read", "glyph", "text"), "max-vertices": ("read", "max_vertices", "whole"),
    "open": ("shape", "open", "switch"),
    "method": ("morph", "method", "text"), "closing": ("morph", "closing", "text"),
    "size-correction": ("morph", "size_correction", "number"),
    "contour-pairs": ("morph", "contour_pairs", "pairs"), "alpha-max": ("morph", "alpha_max_deg", "number"),
    "dmin": ("morph", "d_min_rel", "number"), "dmax-ratio": ("morph", "d_max_ratio", "number"),
    "smooth": ("morph", "smooth", "smooth"), "matcher": ("morph", "matcher", "text"),
    "mirror": ("morph", "mirror", "switch"), "no-mirror": ("morph", "mirror", "unswitch"),
    "tangent-warp": ("morph", "tangent_warp", "switch"), "no-tangent-warp": ("morph", "tangent_warp", "unswitch"),
    "weights": ("morph", "weights", "numbers"), "pin": ("morph", "pins", "pins"),
    "key-times": ("morph", "key_times", "numbers"), "timing": ("morph", "timing", "text"),
    "frames": ("save", "frames", "whole"), "duration": ("save", "duration", "number"),
    "to": ("save", "fmt", "text"), "animate": ("save", "animate", "switch"),
    "easing": ("save", "easing", "text"), "loop": ("save", "loop", "text"),
    "size": ("render", "size", "size"), "fps": ("render", "fps", "number"), "fill": ("render", "fill", "text"),
    "stroke": ("render", "stroke", "text"), "stroke-width": ("render", "stroke_width", "number"),
    "background": ("render", "background", "text"),
}
_NOT_IN_A_BATCH = {"figure", "filmstrip", "report", "output", "quiet", "help", "max-contours", "params",
                   "contour-params"}
_CHAIN_ONLY, _PAIR_ONLY = ("key_times", "timing"), ("contour_pairs",)
_TRUE, _FALSE = {"true", "yes", "1", "on"}, {"false", "no", "0", "off"}


class JobError(ShapemorphError, ValueError):
    """A job that cannot be run as given (an unknown option, a bad value, an output outside the folder...)."""


@dataclasses.dataclass(frozen=True)
class Settings:
    """A job's options as keyword arguments, by the call that takes them (picklable, for any worker)."""

    read: dict
    open: bool
    morph: dict
    save: dict

    def identity(self) -> dict:
        """Everything that shapes the output, as plain JSON values (for the job's key)."""
        save = dict(self.save)
        save["options"] = dataclasses.asdict(save["options"])
        return json.loads(json.dumps({"read": self.read, "open": self.open, "morph": self.morph, "save": save},
                                     sort_keys=True, default=repr))


@functools.lru_cache(maxsize=1)
def _morph_keywords() -> frozenset[str]:
    """Keywords :func:`shapemorph.morph` takes, its matching options included."""
    calls = [shapemorph.morph] + ([shapemorph.sequence] if hasattr(shapemorph, "sequence") else [])
    names = {p.name for call in calls for p in inspect.signature(call).parameters.values()
             if p.kind is p.KEYWORD_ONLY} - {"params", "contour_params", "closed"}
    for cls in (shapemorph.MatchParams, shapemorph.DetectionParams):
        names |= {f.name for f in dataclasses.fields(cls) if f.name != "detection"}
    return frozenset(names)


def _switch(value) -> bool:
    if isinstance(value, bool):
        return value
    word = str(value).strip().lower()
    if word in _TRUE | _FALSE:
        return word in _TRUE
    raise ValueError(f"expected true or false, got {value!r}")


def _number(value) -> float:
    try:
        if isinstance(value, bool):
            raise ValueError
        return float(value)
    except (TypeError, ValueError):
        raise ValueError(f"expected a number, got {value!r}") from None


def _whole(value) -> int:
    number = _number(value)
    if number != int(number):
        raise ValueError(f"expected a whole number, got {value!r}")
    return int(number)


def _items(value, sep: str) -> list:
    return value if isinstance(value, (list, tuple)) else [v for v in str(value).split(sep) if v.strip()]


def _numbers(value) -> tuple[float, ...]:
    return tuple(_number(v) for v in _items(value, ","))


def _point(value) -> tuple[float, float]:
    xy = _numbers(value)
    if len(xy) != 2:
        raise ValueError(f"expected a point X,Y, got {value!r}")
    return xy  # type: ignore[return-value]


def _pins(value) -> tuple:
    """Pins as ``shapemorph morph --pin`` takes them, ``[SEG@]X0,Y0:X1,Y1``, several separated by ``;`` or
    spaces (text), or ``[[[x0, y0], [x1, y1]], ...]``; as ``(segment or None, (source point, target point))``."""
    items = value if isinstance(value, (list, tuple)) else str(value).replace(";", " ").split()
    pins = []
    for item in items:
        segment = None
        if isinstance(item, str) and "@" in item:
            head, _, item = item.rpartition("@")
            segment = _whole(head)
            if segment < 0:
                raise ValueError(f"expected a segment 0 or more before @, got {head!r}")
        ends = item if isinstance(item, (list, tuple)) else str(item).split(":")
        if len(ends) != 2:
            raise ValueError(f"expected pins X0,Y0:X1,Y1 or SEG@X0,Y0:X1,Y1, got {value!r}")
        pins.append((segment, (_point(ends[0]), _point(ends[1]))))
    return tuple(pins)


def _placed_pins(pins: tuple, keys: int):
    """``morph``'s pins (two keys: segment 0 only), or ``sequence``'s ``{segment: pins}`` (a chain)."""
    if keys == 2:
        if any(seg not in (None, 0) for seg, _ in pins):
            raise ValueError("a segment other than 0 needs a chain of three or more inputs")
        return tuple(pair for _, pair in pins)
    by_segment: dict[int, list] = {}
    for seg, pair in pins:
        if (seg or 0) >= keys - 1:
            raise ValueError(f"segment {seg} of a chain of {keys} inputs (it has segments 0 to {keys - 2})")
        by_segment.setdefault(seg or 0, []).append(pair)
    return {seg: tuple(pairs) for seg, pairs in sorted(by_segment.items())}


def _pairs(value) -> tuple[tuple[int, int], ...]:
    pairs = []
    for item in _items(value, ","):
        ends = item if isinstance(item, (list, tuple)) else str(item).split(":")
        if len(ends) != 2:
            raise ValueError(f"expected SRC:DST contour index pairs such as 0:0,1:2, got {value!r}")
        pairs.append((_whole(ends[0]), _whole(ends[1])))
    return tuple(pairs)


def _size(value) -> tuple[int, int]:
    parts = value if isinstance(value, (list, tuple)) else str(value).lower().split("x")
    if len(parts) != 2:
        raise ValueError(f"expected WIDTHxHEIGHT, e.g. 512x512, got {value!r}")
    return _whole(parts[0]), _whole(parts[1])


def _smooth(value):
    return "auto" if str(value).strip().lower() == "auto" else _number(value)


def _any(value):
    """A JSON value as it is; text as the JSON value it spells (``3``, ``true``, ``[1, 2]``), else as text."""
    if not isinstance(value, str):
        return value
    try:
        return json.loads(value)
    except ValueError:
        return value


def _text(value) -> str:
    if not isinstance(value, str):
        raise ValueError(f"expected text, got {value!r}")
    return value


_CONVERT = {"text": _text, "number": _number, "whole": _whole, "switch": _switch,
            "unswitch": lambda value: not _switch(value), "numbers": _numbers,
            "pins": _pins, "pairs": _pairs, "size": _size, "smooth": _smooth, "any": _any}


def _where(name: str, morph_keywords: frozenset[str]) -> tuple[str, str, str]:
    column = name.strip().lstrip("-").lower()
    dashed = column.replace("_", "-")
    if dashed in _NOT_IN_A_BATCH:
        raise JobError(f"column {name!r}: not an option of batch jobs")
    if dashed in _NAMED:
        return _NAMED[dashed]
    if dashed.replace("-", "_") in morph_keywords:
        return "morph", dashed.replace("-", "_"), "any"
    raise JobError(f"column {name!r}: shapemorph morph has no option --{dashed}")


def settings(options: Iterable[tuple[str, object]], keys: int = 2) -> Settings:
    """The keyword arguments of each API call a job of ``keys`` inputs with these ``(column, value)`` options makes.

    Two inputs are morphed with :func:`shapemorph.morph`, three or more (a
    chain) with ``shapemorph.sequence``, which also takes ``key-times`` and
    ``timing`` and per-segment pins (``SEG@X0,Y0:X1,Y1``), but no ``contour-pairs``.

    Raises
    ------
    JobError
        On a column that is no option, a value of the wrong kind (the message
        names the column), or rendering settings ``RenderOptions`` refuses.
    """
    morph_keywords = _morph_keywords()
    stages: dict[str, dict] = {stage: {} for stage in STAGES}
    for name, value in options:
        stage, keyword, kind = _where(name, morph_keywords)
        if keyword in stages[stage]:
            raise JobError(f"column {name!r}: the option is given twice")
        try:
            stages[stage][keyword] = _CONVERT[kind](value)
            if kind == "pins":
                stages[stage][keyword] = _placed_pins(stages[stage][keyword], keys)
        except (TypeError, ValueError) as exc:
            raise JobError(f"column {name!r}: {exc}") from None
    morph = stages["morph"]
    for keyword in _CHAIN_ONLY if keys == 2 else _PAIR_ONLY:
        if keyword in morph:
            what = "needs a chain of three or more inputs" if keys == 2 else "is for two inputs, not a chain"
            raise JobError(f"column {keyword.replace('_', '-')!r}: {what}")
    try:
        render = RenderOptions(**stages["render"])
    except (TypeError, ValueError) as exc:
        raise JobError(f"rendering options: {' '.join(str(exc).split())}") from None
    return Settings(stages["read"], bool(stages["shape"].get("open", False)), stages["morph"],
                    {**stages["save"], "options": render})

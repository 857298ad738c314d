"""Colours of the output options: any CSS colour to RGBA, through the one CSS colour parser (svg_color)."""

from __future__ import annotations

from shapemorph.errors import InvalidShapeError
from shapemorph.io.svg_color import parse_color

__all__ = ["as_rgba", "css_colour", "parse_colour"]

RGBA = tuple[float, float, float, float]


def _parsed(colour: str, name: str, allow_transparent: bool) -> RGBA:
    if not isinstance(colour, str) or not colour.strip():
        raise InvalidShapeError(f"{name} must be a colour string, got {colour!r}")
    text = colour.strip()
    if text.lower() == "transparent" and not allow_transparent:
        raise InvalidShapeError(f"{name} cannot be 'transparent'")
    parsed = parse_color(text) if text.lower() != "currentcolor" else "invalid"
    if parsed is None or isinstance(parsed, str):  # "none", a paint server or not a colour
        raise InvalidShapeError(
            f"{name}: {colour!r} is not a colour (use a CSS colour: a name such as 'white', a hex value such as "
            "'#1f77b4' or '#1f77b480', rgb(...) or hsl(...))"
        )
    return parsed


def parse_colour(colour: str, *, name: str = "colour", allow_transparent: bool = False) -> tuple[int, int, int, int]:
    """Parse a CSS colour into ``(r, g, b, a)`` bytes.

    The one parser of CSS colours (:func:`shapemorph.io.svg_color.parse_color`,
    which SVG input uses too), checked for an option.

    Parameters
    ----------
    colour : str
        A CSS colour: a name such as ``"white"``, ``"#rgb"``, ``"#rrggbb"``,
        ``"#rrggbbaa"``, ``rgb()``/``rgba()``, ``hsl()``/``hsla()``; or
        ``"transparent"`` if ``allow_transparent``.
    name : str, optional
        The option name used in error messages.
    allow_transparent : bool, optional
        Accept ``"transparent"`` (returned as ``(0, 0, 0, 0)``).

    Returns
    -------
    (int, int, int, int)

    Raises
    ------
    InvalidShapeError
        If the colour cannot be parsed.
    """
    return tuple(int(round(v * 255.0)) for v in _parsed(colour, name, allow_transparent))  # type: ignore[return-value]


def as_rgba(colour: str, *, name: str = "colour", allow_transparent: bool = False) -> RGBA:
    """:func:`parse_colour` as floats in ``[0, 1]`` (the convention of :class:`~shapemorph.shape.Paint`)."""
    return _parsed(colour, name, allow_transparent)


def css_colour(rgba: RGBA) -> str:
    """``#rrggbb`` of an RGBA float colour (its alpha is written separately, as an opacity)."""
    r, g, b = (int(round(min(max(v, 0.0), 1.0) * 255.0)) for v in rgba[:3])
    return f"#{r:02x}{g:02x}{b:02x}"

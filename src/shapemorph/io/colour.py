"""Colours of the output options: CSS names and hex strings to RGBA."""

from __future__ import annotations

from shapemorph.errors import InvalidShapeError, MissingDependencyError

__all__ = ["as_rgba", "css_colour", "parse_colour"]

RGBA = tuple[float, float, float, float]

# The HTML 4 colour names, known without Pillow (which knows all of CSS).
_BASIC_NAMES = {
    "black": "#000000", "silver": "#c0c0c0", "gray": "#808080", "grey": "#808080", "white": "#ffffff",
    "maroon": "#800000", "red": "#ff0000", "purple": "#800080", "fuchsia": "#ff00ff", "green": "#008000",
    "lime": "#00ff00", "olive": "#808000", "yellow": "#ffff00", "navy": "#000080", "blue": "#0000ff",
    "teal": "#008080", "aqua": "#00ffff", "orange": "#ffa500",
}


def parse_colour(colour: str, *, name: str = "colour", allow_transparent: bool = False) -> tuple[int, int, int, int]:
    """Parse a CSS colour name or hex string into ``(r, g, b, a)`` bytes.

    Parameters
    ----------
    colour : str
        ``"#rgb"``, ``"#rrggbb"``, ``"#rrggbbaa"``, a CSS name such as
        ``"white"``, or ``"transparent"`` if ``allow_transparent``.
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
    MissingDependencyError
        If ``colour`` is a CSS name other than the HTML 4 ones and Pillow, which knows them all, is missing.
    """
    if not isinstance(colour, str) or not colour.strip():
        raise InvalidShapeError(f"{name} must be a colour string, got {colour!r}")
    text = colour.strip().lower()
    if text == "transparent":
        if allow_transparent:
            return (0, 0, 0, 0)
        raise InvalidShapeError(f"{name} cannot be 'transparent'")
    if text.startswith("#"):
        digits = text[1:]
        if len(digits) in (3, 4):
            digits = "".join(c * 2 for c in digits)
        if len(digits) in (6, 8) and all(c in "0123456789abcdef" for c in digits):
            rgba = [int(digits[i : i + 2], 16) for i in range(0, len(digits), 2)]
            return tuple(rgba + [255] * (4 - len(rgba)))  # type: ignore[return-value]
        raise InvalidShapeError(f"{name}: {colour!r} is not a hex colour (#rgb, #rrggbb or #rrggbbaa)")
    if text in _BASIC_NAMES:
        return parse_colour(_BASIC_NAMES[text], name=name)
    try:
        from PIL import ImageColor
    except ImportError as exc:
        raise MissingDependencyError("pillow", "raster", f"The colour name {colour!r}") from exc
    try:
        rgba = ImageColor.getrgb(text)
    except ValueError:
        raise InvalidShapeError(
            f"{name}: {colour!r} is not a colour (use a CSS name such as 'white' or a hex value such as '#1f77b4')"
        ) from None
    return tuple(rgba) + (255,) * (4 - len(rgba))  # type: ignore[return-value]


def as_rgba(colour: str, *, name: str = "colour", allow_transparent: bool = False) -> RGBA:
    """:func:`parse_colour` as floats in ``[0, 1]`` (the convention of :class:`~shapemorph.shape.Paint`)."""
    return tuple(v / 255.0 for v in parse_colour(colour, name=name, allow_transparent=allow_transparent))  # type: ignore[return-value]


def css_colour(rgba: RGBA) -> str:
    """``#rrggbb`` of an RGBA float colour (its alpha is written separately, as an opacity)."""
    r, g, b = (int(round(min(max(v, 0.0), 1.0) * 255.0)) for v in rgba[:3])
    return f"#{r:02x}{g:02x}{b:02x}"

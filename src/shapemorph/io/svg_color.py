"""CSS colours as SVG uses them: names, ``#rgb``/``#rrggbb(aa)``, ``rgb()``/``rgba()``, ``hsl()``/``hsla()``.

:func:`parse_color` gives ``(r, g, b, a)`` in [0, 1]; paint servers
(``url(#gradient)``) are handed back to the caller, who knows the document.
"""

from __future__ import annotations

import colorsys
import functools
import math
import re

__all__ = ["RGBA", "parse_color"]

RGBA = tuple[float, float, float, float]

_NAMED = {
    "aliceblue": "f0f8ff", "antiquewhite": "faebd7", "aqua": "00ffff", "aquamarine": "7fffd4",
    "azure": "f0ffff", "beige": "f5f5dc", "bisque": "ffe4c4", "black": "000000", "blanchedalmond": "ffebcd",
    "blue": "0000ff", "blueviolet": "8a2be2", "brown": "a52a2a", "burlywood": "deb887",
    "cadetblue": "5f9ea0", "chartreuse": "7fff00", "chocolate": "d2691e", "coral": "ff7f50",
    "cornflowerblue": "6495ed", "cornsilk": "fff8dc", "crimson": "dc143c", "cyan": "00ffff",
    "darkblue": "00008b", "darkcyan": "008b8b", "darkgoldenrod": "b8860b", "darkgray": "a9a9a9",
    "darkgreen": "006400", "darkgrey": "a9a9a9", "darkkhaki": "bdb76b", "darkmagenta": "8b008b",
    "darkolivegreen": "556b2f", "darkorange": "ff8c00", "darkorchid": "9932cc", "darkred": "8b0000",
    "darksalmon": "e9967a", "darkseagreen": "8fbc8f", "darkslateblue": "483d8b", "darkslategray": "2f4f4f",
    "darkslategrey": "2f4f4f", "darkturquoise": "00ced1", "darkviolet": "9400d3", "deeppink": "ff1493",
    "deepskyblue": "00bfff", "dimgray": "696969", "dimgrey": "696969", "dodgerblue": "1e90ff",
    "firebrick": "b22222", "floralwhite": "fffaf0", "forestgreen": "228b22", "fuchsia": "ff00ff",
    "gainsboro": "dcdcdc", "ghostwhite": "f8f8ff", "gold": "ffd700", "goldenrod": "daa520", "gray": "808080",
    "green": "008000", "greenyellow": "adff2f", "grey": "808080", "honeydew": "f0fff0", "hotpink": "ff69b4",
    "indianred": "cd5c5c", "indigo": "4b0082", "ivory": "fffff0", "khaki": "f0e68c", "lavender": "e6e6fa",
    "lavenderblush": "fff0f5", "lawngreen": "7cfc00", "lemonchiffon": "fffacd", "lightblue": "add8e6",
    "lightcoral": "f08080", "lightcyan": "e0ffff", "lightgoldenrodyellow": "fafad2", "lightgray": "d3d3d3",
    "lightgreen": "90ee90", "lightgrey": "d3d3d3", "lightpink": "ffb6c1", "lightsalmon": "ffa07a",
    "lightseagreen": "20b2aa", "lightskyblue": "87cefa", "lightslategray": "778899",
    "lightslategrey": "778899", "lightsteelblue": "b0c4de", "lightyellow": "ffffe0", "lime": "00ff00",
    "limegreen": "32cd32", "linen": "faf0e6", "magenta": "ff00ff", "maroon": "800000",
    "mediumaquamarine": "66cdaa", "mediumblue": "0000cd", "mediumorchid": "ba55d3", "mediumpurple": "9370db",
    "mediumseagreen": "3cb371", "mediumslateblue": "7b68ee", "mediumspringgreen": "00fa9a",
    "mediumturquoise": "48d1cc", "mediumvioletred": "c71585", "midnightblue": "191970",
    "mintcream": "f5fffa", "mistyrose": "ffe4e1", "moccasin": "ffe4b5", "navajowhite": "ffdead",
    "navy": "000080", "oldlace": "fdf5e6", "olive": "808000", "olivedrab": "6b8e23", "orange": "ffa500",
    "orangered": "ff4500", "orchid": "da70d6", "palegoldenrod": "eee8aa", "palegreen": "98fb98",
    "paleturquoise": "afeeee", "palevioletred": "db7093", "papayawhip": "ffefd5", "peachpuff": "ffdab9",
    "peru": "cd853f", "pink": "ffc0cb", "plum": "dda0dd", "powderblue": "b0e0e6", "purple": "800080",
    "rebeccapurple": "663399", "red": "ff0000", "rosybrown": "bc8f8f", "royalblue": "4169e1",
    "saddlebrown": "8b4513", "salmon": "fa8072", "sandybrown": "f4a460", "seagreen": "2e8b57",
    "seashell": "fff5ee", "sienna": "a0522d", "silver": "c0c0c0", "skyblue": "87ceeb", "slateblue": "6a5acd",
    "slategray": "708090", "slategrey": "708090", "snow": "fffafa", "springgreen": "00ff7f",
    "steelblue": "4682b4", "tan": "d2b48c", "teal": "008080", "thistle": "d8bfd8", "tomato": "ff6347",
    "turquoise": "40e0d0", "violet": "ee82ee", "wheat": "f5deb3", "white": "ffffff", "whitesmoke": "f5f5f5",
    "yellow": "ffff00", "yellowgreen": "9acd32",
}
_NUMBER = r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?"
_FUNCTION = re.compile(r"(rgba?|hsla?)\(\s*(.*?)\s*\)", re.I)


@functools.lru_cache(maxsize=4096)
def parse_color(value: str, current: RGBA | None = None) -> RGBA | None | str:
    """A CSS colour as ``(r, g, b, a)`` in [0, 1]; None for ``none``; ``"invalid"`` otherwise.

    ``currentColor`` gives ``current``; a paint server ``url(#id) fallback``
    gives ``"url(#id)"`` followed by the fallback, for the caller to resolve.
    """
    v = value.strip()
    low = v.lower()
    if low == "none":
        return None
    if low == "currentcolor":
        return current if current is not None else (0.0, 0.0, 0.0, 1.0)
    if low.startswith("url("):
        return v
    if low == "transparent":
        return (0.0, 0.0, 0.0, 0.0)
    if low in _NAMED:
        return _hex(_NAMED[low])
    if low.startswith("#"):
        digits = low[1:]
        if re.fullmatch(r"[0-9a-f]{3,4}", digits):
            return _hex("".join(c * 2 for c in digits))
        if re.fullmatch(r"[0-9a-f]{6}|[0-9a-f]{8}", digits):
            return _hex(digits)
        return "invalid"
    m = _FUNCTION.fullmatch(v)
    if m:
        return _function(m.group(1).lower(), m.group(2))
    return "invalid"


def _hex(digits: str) -> RGBA:
    vals = [int(digits[k : k + 2], 16) / 255.0 for k in range(0, len(digits), 2)]
    return (vals[0], vals[1], vals[2], vals[3] if len(vals) == 4 else 1.0)


def _function(name: str, body: str) -> RGBA | str:
    parts = [p for p in re.split(r"\s*[,/]\s*|\s+", body.strip()) if p]
    if len(parts) not in (3, 4):
        return "invalid"

    def num(text: str, scale: float) -> float | None:
        m = re.fullmatch(f"({_NUMBER})(%|deg)?", text)
        if not m:
            return None
        x = float(m.group(1))
        return x / 100.0 if m.group(2) == "%" else x / scale

    alpha = num(parts[3], 1.0) if len(parts) == 4 else 1.0
    if name.startswith("rgb"):
        rgb = [num(p, 255.0) for p in parts[:3]]
    else:
        h, s, li = num(parts[0], 1.0), num(parts[1], 100.0), num(parts[2], 100.0)
        if None in (h, s, li):
            return "invalid"
        rgb = list(colorsys.hls_to_rgb((h % 360.0) / 360.0, min(max(li, 0.0), 1.0), min(max(s, 0.0), 1.0)))
    if None in rgb or alpha is None or not all(math.isfinite(c) for c in (*rgb, alpha)):
        return "invalid"
    r, g, b = (min(max(c, 0.0), 1.0) for c in rgb)
    return (r, g, b, min(max(alpha, 0.0), 1.0))



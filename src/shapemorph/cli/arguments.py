"""The values of the command line's options: each parser turns one argument into a value or a usage error."""

from __future__ import annotations

import argparse

import numpy as np

__all__ = ["contour_pairs", "count", "key_times", "number", "open_unit", "pin", "positive_int", "size", "smooth",
           "weights"]


def _whole_number(minimum: int, bound: str):  # noqa: ANN202 - an argparse type
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"must be {bound}, got {value}")
        return value

    return parse


#: A whole number of at least 1 (counts of frames, vertices, contours...).
positive_int = _whole_number(1, "at least 1")
#: A whole number of at least 0 (worker counts, where 0 means none).
count = _whole_number(0, "0 or more")


def number(low: float | None = None, high: float | None = None, *, strict_low: bool = False):
    """A parser of finite numbers in ``[low, high]`` (``(low, high]`` with ``strict_low``)."""
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
        if not np.isfinite(value):
            raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
        if low is not None and (value <= low if strict_low else value < low):
            raise argparse.ArgumentTypeError(f"must be {'>' if strict_low else '>='} {low:g}, got {value:g}")
        if high is not None and value > high:
            raise argparse.ArgumentTypeError(f"must be <= {high:g}, got {value:g}")
        return value

    return parse


def weights(text: str) -> tuple[float, float, float]:
    """``WV,WR,WS``: three non-negative matching weights, not all zero."""
    parts = text.split(",")
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected three numbers WV,WR,WS, got {text!r}") from None
    if len(values) != 3 or not all(np.isfinite(values)) or min(values) < 0:
        raise argparse.ArgumentTypeError(f"expected three non-negative numbers WV,WR,WS, got {text!r}")
    if sum(values) == 0:
        raise argparse.ArgumentTypeError("the weights must not all be zero")
    return values  # type: ignore[return-value]


def open_unit(text: str) -> float:
    """A number strictly between 0 and 1."""
    value = number(0.0, 1.0, strict_low=True)(text)
    if value >= 1.0:
        raise argparse.ArgumentTypeError(f"must be < 1, got {value:g}")
    return value


def smooth(text: str) -> str | float:
    """``auto`` or a positive smoothing sigma."""
    if text == "auto":
        return "auto"
    try:
        return number(0.0, strict_low=True)(text)
    except argparse.ArgumentTypeError:
        raise argparse.ArgumentTypeError(f"expected 'auto' or a positive number (a sigma in shape units), "
                                         f"got {text!r}") from None


def size(text: str) -> tuple[int, int]:
    """``WIDTHxHEIGHT`` in pixels, each from 1 to 16384."""
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT, e.g. 512x512, got {text!r}") from None
    if not (1 <= w <= 16384 and 1 <= h <= 16384):
        raise argparse.ArgumentTypeError(f"size must be between 1x1 and 16384x16384, got {text!r}")
    return w, h


def contour_pairs(text: str) -> list[tuple[int, int]]:
    """``I:J,...``: source contour I becomes target contour J (-1: no partner)."""
    pairs = []
    for item in text.split(","):
        try:
            i, j = (int(v) for v in item.split(":"))
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"expected SRC:DST contour index pairs such as 0:0,1:2 (-1: no partner), got {text!r}"
            ) from None
        pairs.append((i, j))
    return pairs


def pin(text: str) -> tuple[int | None, tuple[tuple[float, float], tuple[float, float]]]:
    """``[SEG@]X0,Y0:X1,Y1`` -> (segment or None, ((x0, y0), (x1, y1)))."""
    seg, _, body = text.rpartition("@")
    try:
        ends = body.split(":")
        xy = [tuple(float(v) for v in end.split(",")) for end in ends]
        if len(ends) != 2 or any(len(p) != 2 for p in xy) or not np.isfinite(xy).all():
            raise ValueError
        segment = int(seg) if seg else None
        if segment is not None and segment < 0:
            raise ValueError
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected X0,Y0:X1,Y1 (a source point and the target point it becomes), or SEG@X0,Y0:X1,Y1 "
            f"for segment SEG of a chain; got {text!r}") from None
    return segment, (xy[0], xy[1])


def key_times(text: str) -> list[float]:
    """Comma-separated key times."""
    try:
        return [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated times such as 0,0.3,1; got {text!r}") from None

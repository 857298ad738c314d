"""An exact change of coordinates that brings a pair of shapes near the origin and near unit size.

A small shape far off the origin (a 1,000-unit icon at 10^12) keeps only
the last few bits of its coordinates for its own geometry: every
difference, area and fit computed on the raw coordinates loses them again.
A morph therefore works on ``(p - shift) / 2**exponent`` and maps its frames
back with ``q * 2**exponent + shift``.  Both steps are exact where it
matters: the shift is a multiple of a power of two at least the shapes'
extent, checked to subtract without rounding, and scaling by a power of
two is exact, so the inputs' own vertices come back bit for bit and the
results agree with those of the same shapes at the origin to the rounding
of the output coordinates.  Shapes of ordinary size near the origin are
left as they are (shift 0, exponent 0).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["UnitFrame"]

_UNIT_EXPONENT = 64  # shapes beyond 2**64 (or below 2**-64) in size are scaled by a power of two
_FAR = 16.0  # shapes farther off the origin than this many times their extent are shifted


@dataclass(frozen=True)
class UnitFrame:
    """``p -> (p - shift) * 2**-exponent``, exact on the shapes it was made for.

    Attributes
    ----------
    shift : (2,) ndarray
        Subtracted first (per axis; 0 on an axis where the shapes are not far off).
    exponent : int
        The power of two divided by next (0 for shapes of ordinary size).
    """

    shift: np.ndarray
    exponent: int

    @classmethod
    def of(cls, *point_sets: np.ndarray) -> "UnitFrame":
        """The frame for these ``(N, 2)`` point sets (all contours of both shapes)."""
        pts = np.concatenate([np.asarray(p, dtype=np.float64).reshape(-1, 2) for p in point_sets])
        lo = np.array([pts[:, 0].min(), pts[:, 1].min()])
        hi = np.array([pts[:, 0].max(), pts[:, 1].max()])
        centre = 0.5 * lo + 0.5 * hi
        extent = float(np.max(hi - lo))
        shift = np.zeros(2)
        if extent > 0.0 and np.isfinite(extent):
            grid = float(np.ldexp(1.0, int(np.frexp(extent)[1])))  # a power of two >= extent
            for axis in range(2):
                if abs(centre[axis]) > _FAR * extent:
                    s = np.round(centre[axis] / grid) * grid
                    column = pts[:, axis]
                    if np.isfinite(s) and np.array_equal((column - s) + s, column):  # exact both ways
                        shift[axis] = s
        rest = np.abs(pts - shift).max() if pts.size else 0.0
        e = int(np.frexp(rest)[1]) if np.isfinite(rest) and rest > 0.0 else 0
        shift.setflags(write=False)
        return cls(shift, e if abs(e) > _UNIT_EXPONENT else 0)

    @property
    def identity(self) -> bool:
        """Whether the frame changes nothing."""
        return self.exponent == 0 and not self.shift.any()

    def to_unit(self, points: np.ndarray) -> np.ndarray:
        """``(points - shift) * 2**-exponent`` (a new array)."""
        out = np.asarray(points, dtype=np.float64) - self.shift
        return np.ldexp(out, -self.exponent, out=out) if self.exponent else out

    def from_unit(self, points: np.ndarray, *, out: np.ndarray | None = None) -> np.ndarray:
        """``points * 2**exponent + shift``; in place when ``out`` is ``points``."""
        if out is None:
            out = np.array(points, dtype=np.float64)
        elif out is not points:
            out[...] = points
        if self.exponent:
            np.ldexp(out, self.exponent, out=out)
        if self.shift.any():
            out += self.shift
        return out

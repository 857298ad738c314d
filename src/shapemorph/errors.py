"""The error tree: one root, each subclass also a matching builtin."""

from __future__ import annotations

__all__ = [
    "InputFileError",
    "InvalidShapeError",
    "MatchingError",
    "MissingDependencyError",
    "ShapemorphError",
]


class ShapemorphError(Exception):
    """Root of every error shapemorph raises on purpose."""


class InvalidShapeError(ShapemorphError, ValueError):
    """A contour or shape that cannot be used (too few points, NaN, collinear...)."""


class InputFileError(ShapemorphError, ValueError):
    """A file that cannot be read or does not hold a usable shape."""


class MatchingError(ShapemorphError, RuntimeError):
    """Correspondence could not be established."""


class MissingDependencyError(ShapemorphError, ImportError):
    """An optional dependency is missing; the message names the extra to install."""

    def __init__(self, package: str, extra: str, purpose: str) -> None:
        super().__init__(
            f"{purpose} needs the package '{package}': "
            f"install it with  pip install 'shapemorph[{extra}]'"
        )
        self.package = package
        self.extra = extra

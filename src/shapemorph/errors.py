"""The error tree: one root, each subclass also a matching builtin."""

from __future__ import annotations

__all__ = [
    "InputFileError",
    "InvalidShapeError",
    "MatchingError",
    "MissingDependencyError",
    "ShapemorphError",
    "VertexLimitError",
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


class VertexLimitError(InputFileError):
    """A file holding more vertices than the caller allows.

    Attributes
    ----------
    source : str
        The file as named by the user.
    count : int
        The vertices found (a lower bound if ``at_least``).
    limit : int
        The largest number allowed.
    at_least : bool
        Whether ``count`` was estimated before reading the whole file.
    """

    def __init__(self, source: str, count: int, limit: int, *, at_least: bool = False) -> None:
        super().__init__(
            f"{source}: has {'at least ' if at_least else ''}{count} vertices, more than the "
            f"max_vertices limit of {limit}"
        )
        self.source = source
        self.count = count
        self.limit = limit
        self.at_least = at_least

"""The error tree: one root, each subclass also a matching builtin."""

from __future__ import annotations

import importlib
from types import ModuleType

__all__ = [
    "InputFileError",
    "InputLimitError",
    "InvalidShapeError",
    "MatchingError",
    "MissingDependencyError",
    "ShapemorphError",
    "ShapemorphWarning",
    "VertexLimitError",
    "import_optional",
]


class ShapemorphError(Exception):
    """Root of every error shapemorph raises on purpose."""


class ShapemorphWarning(UserWarning):
    """Something the user should know about a result (a contour dropped, a setting ignored...)."""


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


def import_optional(module: str, package: str, extra: str, purpose: str) -> ModuleType:
    """``module`` imported, or a :class:`MissingDependencyError` naming ``package`` and its ``extra``."""
    try:
        importlib.import_module(module.partition(".")[0])  # a package blocked in sys.modules blocks its modules
        return importlib.import_module(module)
    except ImportError as exc:
        raise MissingDependencyError(package, extra, purpose) from exc


class InputLimitError(InputFileError):
    """An input larger than a limit the caller may raise (bytes, pixels, elements...).

    Attributes
    ----------
    source : str
        The input as named by the user.
    what : str
        What was found, as a phrase (``"is 300 MiB"``).
    option : str
        The keyword of :func:`shapemorph.read` that sets the limit (``"max_bytes"``).
    limit : int
        The limit in force.
    """

    def __init__(self, source: str, what: str, option: str, limit: int) -> None:
        super().__init__(f"{source}: {what} (the {option} limit is {limit}; raise it to read the input)")
        self.source = source
        self.what = what
        self.option = option
        self.limit = limit


class VertexLimitError(InputLimitError):
    """A file holding more vertices than the caller allows (the ``max_vertices`` limit).

    Attributes
    ----------
    source, what, limit
        As for :class:`InputLimitError`; ``option`` is ``"max_vertices"``.
    count : int
        The vertices found; if ``in_path_data``, a lower bound on the points
        of one path in the file, counted before it is parsed (whichever
        shape is then read).
    in_path_data : bool
        Whether ``count`` was read from the raw path data of an SVG file.
    """

    def __init__(
        self, source: str, count: int, limit: int, *, in_path_data: bool = False, what: str | None = None
    ) -> None:
        if what is None:
            what = f"a path in it has at least {count} points" if in_path_data else f"has {count} vertices"
        InputFileError.__init__(self, f"{source}: {what}, more than the max_vertices limit of {limit}")
        self.source, self.what, self.option, self.limit = source, what, "max_vertices", limit
        self.count = count
        self.in_path_data = in_path_data

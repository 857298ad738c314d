"""Bundled example shapes (drawn procedurally for this package; no licence strings attached)."""

from __future__ import annotations

import json
import os
from importlib import resources

import numpy as np

__all__ = ["EXAMPLES", "example_shape", "hidden_by_a_file", "names_example"]

EXAMPLES = ("heart", "person_arms_down", "person_arms_up", "star")


def example_shape(name: str) -> np.ndarray:
    """The bundled example contour ``name`` as an ``(N, 2)`` array (y-up, CCW)."""
    if name not in EXAMPLES:
        raise ValueError(f"unknown example {name!r}; choose one of {', '.join(EXAMPLES)}")
    text = resources.files("shapemorph").joinpath("data", f"{name}.json").read_text(encoding="utf-8")
    return np.asarray(json.loads(text)["contours"][0], dtype=np.float64)


def example_path(name: str) -> str:
    """File path of the bundled example ``name`` (for the command line)."""
    return str(resources.files("shapemorph").joinpath("data", f"{name}.json"))


def hidden_by_a_file(spec: str, folder: str | os.PathLike[str] = ".") -> bool:
    """Whether ``spec`` names a bundled example but something in ``folder`` of that name, not a folder, comes first.

    A path given is read as what it names: a file ``star`` in the current
    folder is read instead of the bundled star (and the reader says so).  A
    folder of that name (the PNG frames of ``-o star/``) hides nothing: no
    folder is a shape.
    """
    if spec not in EXAMPLES:
        return False
    path = os.path.join(folder, spec)
    try:
        return os.path.exists(path) and not os.path.isdir(path)
    except (OSError, ValueError):
        return False


def names_example(spec: str, folder: str | os.PathLike[str] = ".") -> bool:
    """Whether ``spec`` (as given, relative to ``folder``) stands for the bundled example of that name."""
    return spec in EXAMPLES and not hidden_by_a_file(spec, folder)

"""Bundled example shapes (drawn procedurally for this package; no licence strings attached)."""

from __future__ import annotations

import json
from importlib import resources

import numpy as np

__all__ = ["EXAMPLES", "example_shape"]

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

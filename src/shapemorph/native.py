"""Compiled kernels for the hot paths, when the installed build has them.

``shapemorph._kernels`` is a C extension built from ``src/kernels`` at install
time if a compiler is present; it is optional, and every caller keeps a numpy
path with the same results (bit for bit, except the similarity table and the
frames, which agree to rounding).  The kernels are plain C functions called
through :mod:`ctypes`, each looked up with :func:`kernel` by the one function
of its module that chooses between it and the numpy twin.  Set
``SHAPEMORPH_NATIVE=0`` to use the numpy paths, or
``SHAPEMORPH_NATIVE_OFF=ipan,align`` to switch off some kernels by the name
of their C file (:data:`KERNELS`; ``benchmarks/kernel_speed.py`` measures
each).
"""

from __future__ import annotations

import ctypes
import importlib.util
import os

import numpy as np

__all__ = ["KERNELS", "available", "kernel", "library"]

# Must equal SM_KERNELS_ABI in src/kernels/kernels.h.
_ABI = 2

F64 = np.ctypeslib.ndpointer(dtype=np.float64, flags="C_CONTIGUOUS")
I64 = np.ctypeslib.ndpointer(dtype=np.int64, flags="C_CONTIGUOUS")


# The kernels by C file (src/kernels/NAME.c), with the prefixes of their entry points.
KERNELS = {
    "align": ("sm_align_",),
    "crossings": ("sm_edge_meetings",),
    "frames": ("sm_feature_frames",),
    "ipan": ("sm_ipan_",),
    "nesting": ("sm_crossings_odd", "sm_points_in_ring"),
    "similarity": ("sm_similarity_",),
}


class _Without:
    """The loaded library with some kernels hidden (``SHAPEMORPH_NATIVE_OFF``): their callers use numpy."""

    def __init__(self, lib: ctypes.CDLL, prefixes: tuple[str, ...]) -> None:
        self._lib, self._prefixes = lib, prefixes

    def __getattr__(self, name: str):
        if name.startswith(self._prefixes):
            raise AttributeError(name)
        return getattr(self._lib, name)


def _switched_off() -> tuple[str, ...]:
    names = os.environ.get("SHAPEMORPH_NATIVE_OFF", "").replace(" ", "").split(",")
    return tuple(p for name in names for p in KERNELS.get(name, ()))


def _load() -> ctypes.CDLL | None:
    if os.environ.get("SHAPEMORPH_NATIVE", "1").strip() == "0":
        return None
    try:
        spec = importlib.util.find_spec("shapemorph._kernels")
    except (ImportError, ValueError):
        return None
    if spec is None or not spec.origin:
        return None
    try:
        lib = ctypes.CDLL(spec.origin)
        lib.sm_abi_version.restype = ctypes.c_int64
        if lib.sm_abi_version() != _ABI:
            return None
    except (OSError, AttributeError):
        return None
    off = _switched_off()
    return _Without(lib, off) if off else lib


_LIB = _load()


def library() -> ctypes.CDLL | None:
    """The loaded kernels, or None (not built, or ``SHAPEMORPH_NATIVE=0``)."""
    return _LIB


def available() -> bool:
    """Whether the compiled kernels are in use."""
    return _LIB is not None


def kernel(name: str, restype, argtypes: list) -> ctypes._CFuncPtr | None:
    """The compiled function ``name`` with its prototype set, or None to use numpy.

    None when the kernels are off or not built, and for a build that lacks
    ``name`` (an older one).
    """
    lib = library()
    fn = getattr(lib, name, None) if lib is not None else None
    if fn is not None and fn.argtypes is None:
        # argtypes last: another thread seeing them set finds restype set too.
        fn.restype = restype
        fn.argtypes = argtypes
    return fn

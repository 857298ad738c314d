"""The machine and versions a benchmark ran on, for its results files."""

from __future__ import annotations

import json
import os
import platform
import shutil
import subprocess
from pathlib import Path

import numpy as np

__all__ = ["machine_info"]

_LOCK = Path(__file__).resolve().parent / "peers" / "package-lock.json"


def _node_version() -> str | None:
    if shutil.which("node") is None:
        return None
    return subprocess.run(["node", "--version"], capture_output=True, text=True).stdout.strip() or None


def _peer_versions() -> dict[str, str]:
    if not _LOCK.exists():
        return {}
    pkgs = json.loads(_LOCK.read_text()).get("packages", {})
    wanted = ("flubber", "gsap", "polymorph-js", "d3-interpolate-path")
    return {n: pkgs[f"node_modules/{n}"]["version"] for n in wanted if f"node_modules/{n}" in pkgs}


def machine_info() -> dict:
    """Cores, Python, NumPy, Node and the peers' pinned versions, plus a one-line summary."""
    import shapemorph
    from shapemorph import native

    info = {
        "cores": os.cpu_count(),
        "platform": platform.platform(),
        "processor": platform.processor() or platform.machine(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "shapemorph": getattr(shapemorph, "__version__", None),
        "compiled_kernels": native.available(),
        "node": _node_version(),
        "peers": _peer_versions(),
    }
    peers = ", ".join(f"{k} {v}" for k, v in info["peers"].items())
    info["summary"] = (
        f"{info['cores']} cores, {info['platform']}, Python {info['python']}, NumPy {info['numpy']}"
        + (", compiled kernels" if info["compiled_kernels"] else ", numpy paths only (no compiled kernels)")
        + (f", Node {info['node']}" if info["node"] else "")
        + (f"; {peers}" if peers else "")
    )
    return info

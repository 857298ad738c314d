"""The optional compiled kernels: loaded when built, off on request."""

import os
import subprocess
import sys

import pytest

from shapemorph import native


def test_built_in_ci():
    # CI installs the package with a compiler, so the kernels must be there.
    if os.environ.get("CI"):
        assert native.available(), "shapemorph._kernels was not built or could not be loaded"
    elif not native.available():
        pytest.skip("compiled kernels not built")
    assert native.library().sm_abi_version() == native._ABI


def test_switched_off_by_environment():
    code = "import shapemorph.native as n; print(n.available(), n.library())"
    env = dict(os.environ, SHAPEMORPH_NATIVE="0")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "None"]


def test_kernels_switched_off_by_name():
    code = (
        "import shapemorph.native as n; lib = n.library(); "
        "print(n.kernel('sm_ipan_cos', None, []) is None, n.kernel('sm_align_vertices', None, []) is None, "
        "getattr(lib, 'sm_feature_frames', None) is None)"
    )
    env = dict(os.environ, SHAPEMORPH_NATIVE_OFF="ipan, frames")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    if not native.available():
        pytest.skip("compiled kernels not built")
    assert out.stdout.split() == ["True", "False", "True"]


def test_every_kernel_entry_point_belongs_to_a_named_kernel():
    if not native.available():
        pytest.skip("compiled kernels not built")
    import re
    from pathlib import Path

    sources = Path(__file__).resolve().parents[1] / "src" / "kernels"
    exported = set()
    for c in sources.glob("*.c"):
        exported |= set(re.findall(r"SM_EXPORT \w+ (sm_\w+)\(", c.read_text()))
    exported.discard("sm_abi_version")
    prefixes = tuple(p for ps in native.KERNELS.values() for p in ps)
    assert exported and all(name.startswith(prefixes) for name in exported), exported
    assert all(hasattr(native.library(), name) for name in exported)

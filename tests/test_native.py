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

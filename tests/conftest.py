"""Shared test configuration: the hypothesis profiles.

``ci`` (the default) is short and deterministic: derandomised, so every run
tries the same examples, and without the example database.  ``long`` is for
hunting by hand: ``HYPOTHESIS_PROFILE=long python -m pytest tests/robustness``.
"""

import os

from hypothesis import HealthCheck, settings

settings.register_profile(
    "ci",
    derandomize=True,
    database=None,
    max_examples=12,
    deadline=None,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
settings.register_profile(
    "long",
    max_examples=1000,
    deadline=None,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


# -- the compiled kernels --------------------------------------------------------------------
import pytest  # noqa: E402

import shapemorph.native  # noqa: E402


@pytest.fixture
def kernels():
    """The compiled kernels, required: a failure when ``CI`` is set (CI builds them), else a skip."""
    lib = shapemorph.native.library()
    if lib is None:
        if os.environ.get("SHAPEMORPH_NATIVE", "1").strip() == "0":
            pytest.skip("compiled kernels switched off by SHAPEMORPH_NATIVE=0")
        if os.environ.get("CI"):
            pytest.fail("CI is set but the compiled kernels (shapemorph._kernels) are not built or do not load")
        pytest.skip("compiled kernels are not built (the test is required when CI is set)")
    return lib


@pytest.fixture
def numpy_path(kernels, monkeypatch):
    """``numpy_path(fn, *args, **kwargs)``: call ``fn`` with the compiled kernels switched off."""

    def run(fn, *args, **kwargs):
        with monkeypatch.context() as m:
            m.setattr(shapemorph.native, "_LIB", None)
            return fn(*args, **kwargs)

    return run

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

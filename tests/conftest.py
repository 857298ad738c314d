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


# -- temporary files in memory ---------------------------------------------------------------
import tempfile  # noqa: E402

#: Where the suite's temporary files go when the machine has it: a RAM file system.
MEMORY_TEMP = "/dev/shm"
#: Free space it needs for a whole run's files (a container's default /dev/shm of 64 MB has not).
MEMORY_TEMP_FREE = 2 * 1024**3


def _free_bytes(path: str) -> int:
    st = os.statvfs(path)
    return st.f_bavail * st.f_frsize


def pytest_configure(config):
    """Put temporary files (``tmp_path`` and ``tempfile``, here and in subprocesses) on tmpfs when there is one.

    Every output shapemorph writes is synced to disk (``fsync`` of the file
    and of its folder) before it is renamed into place, and the suite writes
    thousands of them: on a virtual disk each sync waits milliseconds, which
    added minutes of idle waiting to a run.  On tmpfs the same calls succeed
    at once; what the tests check (whole outputs, renames, clean-up) is the
    same.  A ``--basetemp``, ``TMPDIR`` or ``PYTEST_DEBUG_TEMPROOT`` given
    by the caller is left alone.
    """
    if config.option.basetemp or os.environ.get("TMPDIR") or os.environ.get("PYTEST_DEBUG_TEMPROOT"):
        return
    if os.path.isdir(MEMORY_TEMP) and os.access(MEMORY_TEMP, os.W_OK | os.X_OK) and _free_bytes(MEMORY_TEMP) >= MEMORY_TEMP_FREE:
        os.environ["TMPDIR"] = MEMORY_TEMP
        tempfile.tempdir = None  # gettempdir() reads TMPDIR again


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


# -- a real Chromium, driven by Playwright -----------------------------------------------------
import asyncio  # noqa: E402
import contextlib  # noqa: E402
import shutil  # noqa: E402


def _chromium_path() -> str | None:
    for name in ("chromium", "chromium-browser"):
        found = shutil.which(name)
        if found:
            return found
    return "/usr/bin/chromium" if os.path.exists("/usr/bin/chromium") else None


def require_or_skip(reason: str) -> None:
    """Fail when ``CI`` is set (CI installs every test dependency), else skip with ``reason``."""
    if os.environ.get("CI"):
        pytest.fail(f"CI is set but {reason}")
    pytest.skip(f"{reason} (the test is required when CI is set)")


@pytest.fixture(scope="session")
def missing():
    """:func:`require_or_skip`, for tests whose dependency is found at run time."""
    return require_or_skip


class _SharedChromium:
    """One headless Chromium under Playwright's sync API, started on first use and kept for the session.

    Launching Playwright and Chromium costs a few seconds; a new context per
    test (fresh cookies, storage and clock) costs a fraction of one.  Between
    its sync calls Playwright marks its event loop as the thread's running
    loop, which would make ``asyncio.run``, a second ``sync_playwright()`` or
    Jupyter's clients refuse to run in the tests that come after; so the loop
    is marked running only inside :meth:`active`, around each test that uses
    the browser, and cleared again after it.
    """

    def __init__(self) -> None:
        self._playwright = None
        self._loop = None
        self.browser = None

    def start(self, missing) -> None:
        if self.browser is not None:
            if self.browser.is_connected():
                return
            self.stop()  # it crashed or was closed: a new one
        try:
            from playwright.sync_api import sync_playwright
        except ImportError:
            missing("playwright is not installed (pip install '.[test]')")
        path = _chromium_path()
        if path is None:
            missing("chromium is not installed")
        self._playwright = sync_playwright().start()
        self._loop = asyncio.get_running_loop()  # Playwright's, marked running by start()
        try:
            self.browser = self._playwright.chromium.launch(executable_path=path,
                                                            args=["--no-sandbox", "--disable-gpu"])
        except BaseException:
            self.stop()
            raise
        finally:
            asyncio._set_running_loop(None)

    @contextlib.contextmanager
    def active(self):
        asyncio._set_running_loop(self._loop)
        try:
            yield self.browser
        finally:
            asyncio._set_running_loop(None)

    def stop(self) -> None:
        if self._playwright is None:
            return
        asyncio._set_running_loop(self._loop)
        try:
            if self.browser is not None:
                self.browser.close()
        finally:
            self._playwright.stop()  # clears the running loop on its way out
            self._playwright = self.browser = None


@pytest.fixture(scope="session")
def _shared_chromium():
    shared = _SharedChromium()
    yield shared
    shared.stop()


@pytest.fixture
def chromium_browser(_shared_chromium, missing):
    """The session's headless Chromium (Debian's ``/usr/bin/chromium``, Playwright's sync API), for this test.

    Open pages in contexts of your own (``chromium_browser.new_page()`` opens
    one per page): every context the test leaves open is closed after it.
    """
    _shared_chromium.start(missing)
    with _shared_chromium.active() as browser:
        try:
            yield browser
        finally:
            for context in browser.contexts:
                context.close()


@pytest.fixture
def chromium_page(chromium_browser):
    """A fresh page of headless Chromium in a context of its own, under Playwright's sync API.

    Device pixel ratio 1 and no network: every request is aborted and
    recorded, ``page.requests`` lists the URLs the page tried to load besides
    ``about:``/``data:`` ones.  The browser is the session's
    (:func:`chromium_browser`); the context, and so cookies, storage and the
    page clock, is new for each test.
    """
    context = chromium_browser.new_context(device_scale_factor=1, viewport={"width": 1024, "height": 768})
    page = context.new_page()
    page.requests = []

    def refuse(route):
        url = route.request.url
        if not url.startswith(("data:", "about:")):
            page.requests.append(url)
        route.abort()

    page.route("**/*", refuse)
    yield page

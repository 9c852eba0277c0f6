"""Shared test set-up: the small instances, the run cache, the tools, and the browser tests.

Fixtures ``small_params`` / ``small_users`` (the one small instance of
:data:`setups.SMALL`, N = 25, K = 2, and its paper drop), ``paper`` (Table 1
and the authors' drop of users), ``run_cache`` (an empty run cache for one
test, also as ``$THZUUR_CACHE``) and ``tool`` (``tool("browsercheck")``
loads ``tools/browsercheck.py``).  The constants themselves are in
``tests/setups.py``.

Tests marked ``browser`` (``pytestmark = pytest.mark.browser``) drive Debian's
Chromium through Playwright.  Without Chromium (or Playwright) they are
skipped, and the run ends with ONE line that says so and names the install
command, so that the README's test command passes on a fresh machine.

``THZUUR_REQUIRE_BROWSER=1`` (set by ``.ci/run``) turns the absence into a
failure: CI never skips them.  ``THZUUR_CHROMIUM`` (or ``CHROMIUM``) points at
another Chromium binary; the default is ``/usr/bin/chromium``.

Tests marked ``integration`` (registered in ``pyproject.toml``: a Dask cluster,
JupyterLab, Chromium, book builds, each chapter's notebook, worker processes,
paper-size runs) are left out of a plain ``python -m pytest``, the fast
default of the README (the files of :data:`INTEGRATION_FILES`, all of whose
tests are marked, are not even imported); ``--integration`` runs them too (the
README's second test line, and ``.ci/run``), an explicit ``-m`` expression
decides alone, and a test file or folder named on the command line runs
everything it holds.
"""
from __future__ import annotations

import importlib.util
import os
from pathlib import Path

import pytest

import thzuur_lib as tl
from setups import SMALL, load_tool

CHROMIUM = os.environ.get("THZUUR_CHROMIUM") or os.environ.get("CHROMIUM") or "/usr/bin/chromium"
INSTALL_HINT = "apt-get install chromium"
_SKIPPED: list = []


def browser_missing() -> str | None:
    """Why the browser tests cannot run here, or None when they can."""
    if not Path(CHROMIUM).exists():
        return f"no Chromium at {CHROMIUM}"
    if importlib.util.find_spec("playwright") is None:
        return "Playwright is not installed (`pip install -r requirements.txt`)"
    return None


def browser_required() -> bool:
    return os.environ.get("THZUUR_REQUIRE_BROWSER", "").strip().lower() not in ("", "0", "false", "no")


_LEFT_OUT: list = []


def pytest_addoption(parser):
    parser.addoption("--integration", action="store_true", default=False,
                     help="also run the tests marked integration (slow; CI runs them)")


def pytest_configure(config):
    config.addinivalue_line("markers", "browser: needs Debian's Chromium and Playwright "
                                       f"(`{INSTALL_HINT}`); skipped without them unless "
                                       "THZUUR_REQUIRE_BROWSER=1")


#: Test files whose every test is marked integration: the fast default does not even
#: import them (otter-grader's import alone takes seconds).
INTEGRATION_FILES = ("test_browser.py", "test_dask.py", "test_fresh_pages.py", "test_grading.py",
                     "test_jupyterlab.py")
_IGNORED: list = []


def _fast(config) -> bool:
    """The fast default: no --integration, no -m expression, no test file or folder named."""
    return not (config.getoption("--integration") or config.option.markexpr
                or config.args_source == pytest.Config.ArgsSource.ARGS)


def pytest_ignore_collect(collection_path, config):
    if _fast(config) and collection_path.name in INTEGRATION_FILES:
        _IGNORED.append(collection_path.name)
        return True
    return None


def _leave_out_integration(config, items):
    if not _fast(config):
        return
    keep = [i for i in items if i.get_closest_marker("integration") is None]
    gone = [i for i in items if i.get_closest_marker("integration") is not None]
    if gone:
        config.hook.pytest_deselected(items=gone)
        items[:] = keep
        _LEFT_OUT.extend(i.nodeid for i in gone)


def pytest_collection_modifyitems(config, items):
    _leave_out_integration(config, items)
    why = browser_missing()
    if why is None or browser_required():
        return  # run them (and fail loudly if the browser is missing but required)
    mark = pytest.mark.skip(reason=f"browser test: {why}; install it with `{INSTALL_HINT}`")
    for item in items:
        if item.get_closest_marker("browser") is not None:
            item.add_marker(mark)
            _SKIPPED.append(item.nodeid)


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    if _LEFT_OUT or _IGNORED:
        files = f" and the files {', '.join(sorted(set(_IGNORED)))}" if _IGNORED else ""
        terminalreporter.write_line(
            f"left out {len(_LEFT_OUT)} integration test(s){files}; `python -m pytest "
            "--integration` runs everything (as CI does)", bold=True)
    if _SKIPPED:
        files = sorted({n.split("::")[0] for n in _SKIPPED})
        terminalreporter.write_line(
            f"SKIPPED {len(_SKIPPED)} browser test(s) in {', '.join(files)}: {browser_missing()}; "
            f"install it with `{INSTALL_HINT}` (CI sets THZUUR_REQUIRE_BROWSER=1 and never skips them)",
            yellow=True, bold=True)


@pytest.fixture(scope="session")
def chromium() -> str:
    """Path of the Chromium binary; fails (does not skip) when it is missing here."""
    why = browser_missing()
    if why is not None:
        pytest.fail(f"{why}: install it (`{INSTALL_HINT}`); THZUUR_REQUIRE_BROWSER is set, "
                    "so the browser tests must run", pytrace=False)
    return CHROMIUM


# ------------------------------------------------------------ shared set-ups
@pytest.fixture(scope="session")
def small_params() -> tl.Params:
    """The small instance (:data:`setups.SMALL`: N = 25 slots, K = 2, circle start)."""
    return SMALL


@pytest.fixture(scope="session")
def small_users(small_params):
    """The paper's drop of users for :data:`setups.SMALL`, ``(2, 2)`` in m."""
    return tl.paper_drop(small_params)


@pytest.fixture(scope="session")
def paper():
    """``(Params(), ue)``: Table 1 and the authors' companion-code drop of users."""
    p = tl.Params()
    return p, tl.paper_drop(p)


@pytest.fixture
def run_cache(tmp_path, monkeypatch) -> Path:
    """An empty run cache for one test (also ``$THZUUR_CACHE``, so defaults use it)."""
    folder = tmp_path / "run-cache"
    monkeypatch.setenv("THZUUR_CACHE", str(folder))
    return folder


@pytest.fixture(scope="session")
def tool():
    """``tool(name)``: the project tool ``tools/<name>.py`` as a module."""
    return load_tool

"""Shared pytest configuration: headless plotting, the repository on sys.path, the markers'
rule and the one Chromium fixture.

Markers (declared in ``pyproject.toml``; pytest runs with ``--strict-markers``):

- ``slow``: full closed-loop trials, studies, Dask clusters, real-time sessions, CLI runs in a
  subprocess (tens of seconds each);
- ``browser``: starts headless Chromium (every test that uses the ``chromium`` fixture);
- ``notebook``: executes a notebook.

The quick subset is ``python -m pytest -q -m "not slow and not browser and not notebook"``;
``python -m pytest -q`` (what ``.ci/run`` runs) runs everything.

Browser policy: the ``chromium`` fixture skips its test, with the reason, when Debian's
``chromium`` is not installed, unless the environment variable ``SC_DRAKE_REQUIRE_BROWSER`` is
set (to anything but ``""``, ``0``, ``false`` or ``no``): then a missing browser fails the
test. ``.ci/run`` installs Chromium and sets it, so CI never skips a browser test.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")
ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

#: Environment variable that turns a missing Chromium from a skip into a failure.
REQUIRE_BROWSER_ENV = "SC_DRAKE_REQUIRE_BROWSER"


def browser_required() -> bool:
    """True when :data:`REQUIRE_BROWSER_ENV` asks for the browser tests to run (CI)."""
    return os.environ.get(REQUIRE_BROWSER_ENV, "").strip().lower() not in ("", "0", "false", "no")


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """A test that uses the ``chromium`` fixture must carry the ``browser`` marker, so that
    ``-m "not browser"`` never starts a browser."""
    unmarked = [
        item.nodeid
        for item in items
        if "chromium" in getattr(item, "fixturenames", ())
        and item.get_closest_marker("browser") is None
    ]
    if unmarked:
        raise pytest.UsageError(
            "tests that use the chromium fixture need @pytest.mark.browser: " + ", ".join(unmarked)
        )


@pytest.fixture(scope="session")
def chromium() -> str:
    """Path of Debian's ``chromium`` for :class:`browser_util.HeadlessChromium`.

    Skips the test when the browser is missing, or fails it when :data:`REQUIRE_BROWSER_ENV`
    is set (see the module docstring). ``SC_DRAKE_CHROMIUM`` names another executable.
    """
    from browser_util import find_chromium

    path = find_chromium()
    if path is None:
        reason = (
            "chromium is not installed (Debian: apt-get install chromium chromium-driver; "
            ".ci/run does it)"
        )
        if browser_required():
            pytest.fail(f"{REQUIRE_BROWSER_ENV} is set, so a missing browser fails: {reason}")
        pytest.skip(reason)
    return path

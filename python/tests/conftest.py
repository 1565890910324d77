"""Shared set-up of the aibo_nav test suite.

The dictionary cache is a fresh folder for the session (``XDG_CACHE_HOME``), shared by the
Python environments and the CLI the tests start, so the tests see what a fresh install sees: the
wheel's prebuilt dictionary seeds the cache where it fits the graphics adapter, else the first
environment builds it. ``AIBO_NAV_TEST_CACHE=DIR`` keeps the cache between sessions instead.
Every environment runs its actions open loop (the test mode) unless a test says otherwise.
"""

from __future__ import annotations

import atexit
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

_CACHE = os.environ.get("AIBO_NAV_TEST_CACHE")
if not _CACHE:
    _CACHE = tempfile.mkdtemp(prefix="aibo-nav-test-cache-")
    atexit.register(shutil.rmtree, _CACHE, True)
os.environ["XDG_CACHE_HOME"] = _CACHE

REPO = Path(__file__).resolve().parents[2]


def aibo_nav_command() -> list[str]:
    """The ``aibo-nav`` command line to compare against: ``AIBO_NAV_BIN`` (the cargo-built
    binary, as ``make python-test`` passes it), else the package's own console script."""
    binary = os.environ.get("AIBO_NAV_BIN")
    if binary:
        return [binary]
    script = shutil.which("aibo-nav", path=str(Path(sys.executable).parent))
    if script:
        return [script]
    return [sys.executable, "-m", "aibo_nav.cli"]


def run_cli(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    """Runs ``aibo-nav ARGS`` with the session's cache; fails the test on a non-zero exit."""
    result = subprocess.run(
        [*aibo_nav_command(), *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        env={**os.environ, "XDG_CACHE_HOME": _CACHE},
        check=False,
    )
    assert result.returncode == 0, f"aibo-nav {' '.join(args)}: {result.stderr}"
    return result


def pytest_report_header() -> list[str]:
    import aibo_nav

    return [
        f"aibo_nav {aibo_nav.__version__} from {Path(aibo_nav.__file__).parent}",
        f"aibo-nav CLI: {' '.join(aibo_nav_command())}; dictionary cache: {_CACHE}",
    ]


@pytest.fixture(scope="session")
def cache_dir() -> Path:
    return Path(_CACHE)

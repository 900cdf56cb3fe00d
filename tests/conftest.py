"""Shared test helpers.

Tests that need an outside tool (Chromium, avr-gcc, simavr) skip with the install line when it is
missing on a developer's machine, but fail under CI (`CI=true`), where `.ci/run` installs them:
a green CI must never hide a skipped suite.
"""

from __future__ import annotations

import os
import shutil

import pytest


def require_tools(*executables: str, install: str) -> None:
    """Skip (locally) or fail (under CI) unless every executable is on PATH."""
    missing = [exe for exe in executables if shutil.which(exe) is None]
    if not missing:
        return
    message = f"missing {', '.join(missing)}: install with `{install}`"
    if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
        pytest.fail(message)
    pytest.skip(message)


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption(
        "--jacket-port", metavar="URL", default=None,
        help="run the jacket driver suite against this port (a real board or simavr pty) "
        "instead of the emulator",
    )

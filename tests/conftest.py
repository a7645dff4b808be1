"""Fixtures shared by every test package."""

from __future__ import annotations

import os
import shutil
from pathlib import Path
from typing import Final

import pytest
from hypothesis import HealthCheck, settings

# Hypothesis judges time too: a 200 ms deadline per example and a health check that fails
# when generating data is slow. On a loaded machine both fail tests that are right, so
# neither applies here (each test's own settings still choose how many examples it runs).
settings.register_profile("ergotrack", deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("ergotrack")

REPO = Path(__file__).resolve().parents[1]
#: The shared folder beside the repository, never inside it: the real recordings (``data``,
#: see shared/data/README.md) and the reference material (``reference``). A checkout kept
#: elsewhere (a git worktree) points at it with ERGOTRACK_TEST_SHARED=/path/to/shared.
SHARED: Final = Path(os.environ.get("ERGOTRACK_TEST_SHARED") or REPO.parent / "shared")
SHARED_DATA: Final = SHARED / "data"
#: CI always has ../shared: there a test that needs it and does not find it fails, because a
#: silently skipped suite is not a passing one. On a developer's machine it skips.
CI: Final = os.environ.get("CI", "").strip().lower() in ("true", "1", "yes")


def shared_path(sub: str) -> Path:
    """Path of ``../shared/<sub>``. When absent: skips the test with a clear message, or fails
    it when ``CI=true``."""
    path = SHARED / sub
    if not path.exists():
        message = f"shared test data not found: ../shared/{sub} (looked at {path.resolve()})"
        if CI:
            pytest.fail(f"{message}; CI=true needs ../shared beside the checkout", pytrace=False)
        pytest.skip(f"{message}; see shared/data/README.md")
    return path


def shared_data(sub: str) -> Path:
    """Path of ``../shared/data/<sub>`` (see :func:`shared_path`: skip, or fail under CI)."""
    return shared_path(f"data/{sub}")


def system_part(what: str, present: bool) -> None:
    """Go on when ``present``; else skip the test, saying which part ``what`` is missing, or
    fail it when ``CI=true`` (scripts/setup installs every system part a test needs, so in CI
    a missing one is a broken set-up, not a reason to test less)."""
    if present:
        return
    message = f"{what} not found: scripts/setup (scripts/system-deps.sh) installs it"
    if CI:
        pytest.fail(f"{message}; CI=true runs scripts/setup first", pytrace=False)
    pytest.skip(message)


def system_tool(name: str, package: str) -> str:
    """Path of the command ``name`` from the Debian ``package`` (see :func:`system_part`)."""
    path = shutil.which(name)
    system_part(f"{name} (Debian package {package})", path is not None)
    assert path is not None
    return path

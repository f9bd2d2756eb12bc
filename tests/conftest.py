"""Test-suite guards: no socket may send to or connect to an address outside 127.0.0.0/8."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import netguard  # noqa: E402  (the guard lives in tests/netguard.py)

#: ../shared beside the project's root (CI lays it there too)
SHARED = Path(__file__).resolve().parents[1].parent / "shared"


def pytest_configure(config):
    """Install the guard before any test module is imported."""
    netguard.install()


def pytest_unconfigure(config):
    netguard.uninstall()


@pytest.fixture(scope="session")
def shared_dir() -> Path:
    """The project's ../shared folder (specs, fixtures); skip loudly if it is absent."""
    if not SHARED.is_dir():
        pytest.fail(f"../shared not found at {SHARED}: the fixtures live there")
    return SHARED

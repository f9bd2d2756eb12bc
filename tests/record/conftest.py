"""Fixtures of the recorder tests: one recorded lockstep flight shared by the whole folder."""

from __future__ import annotations

import pytest
from record_flights import SCENARIO, fly


@pytest.fixture(scope="session")
def scenario(tmp_path_factory):
    """The simulator scenario file of the recorded flight."""
    path = tmp_path_factory.mktemp("scenario") / "drift.yaml"
    path.write_text(SCENARIO, encoding="utf-8")
    return path


@pytest.fixture(scope="session")
def flight(tmp_path_factory, scenario):
    """(log path, the closed runtime that wrote it)."""
    path = tmp_path_factory.mktemp("rec") / "hop.gcslog"
    return path, fly(path, scenario)

"""Fixtures of the simulator tests: a SimDrone with a byte-level client (``client.py``)."""

from __future__ import annotations

from collections.abc import Callable

import pytest

from ardrone_gcs.sim import Scenario, SimDrone

from .client import CoreClient


@pytest.fixture
def make_client() -> Callable[..., CoreClient]:
    def make(scenario: Scenario | None = None, **fields: object) -> CoreClient:
        sc = scenario if scenario is not None else Scenario(tags={}, **fields)  # type: ignore[arg-type]
        return CoreClient(SimDrone(sc))
    return make

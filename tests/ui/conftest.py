"""Fixtures of the UI tests: lockstep runtimes (placeholder parts, or the real simulator)."""

from __future__ import annotations

import asyncio
import inspect
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))   # tests/ for runtime.fakes

from runtime.fakes import FakeFactory  # noqa: E402

from ardrone_gcs.runtime import Runtime  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
SQUARE = ROOT / "plans" / "square.yaml"


@pytest.fixture
def fake_runtime():
    """A lockstep runtime on placeholder parts (fast, independent of the simulator), 1 s in."""
    factory = FakeFactory()
    rt = Runtime.lockstep(plan=SQUARE, factory=factory)
    rt.step(1.0)
    rt.fake_link = factory.link
    yield rt
    rt.close()


@pytest.hookimpl(tryfirst=True)
def pytest_pyfunc_call(pyfuncitem):
    """Run ``async def`` tests with asyncio.run (no asyncio plugin is installed)."""
    if inspect.iscoroutinefunction(pyfuncitem.obj):
        names = pyfuncitem._fixtureinfo.argnames
        asyncio.run(pyfuncitem.obj(**{n: pyfuncitem.funcargs[n] for n in names}))
        return True
    return None


@pytest.fixture
def sim_runtime():
    """A lockstep runtime on the real simulator, link, estimator and autopilot (seed 1), 1 s in."""
    rt = Runtime.lockstep(plan=SQUARE, seed=1)
    rt.step(1.0)
    yield rt
    rt.close()

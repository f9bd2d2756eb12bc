"""The replay through the TUI: the widgets show the recorded flight; keys send nothing."""

from __future__ import annotations

import asyncio

import pytest

from ardrone_gcs.record.replay import Replay
from ardrone_gcs.runtime.views import command_text
from ardrone_gcs.ui.app import GcsApp

pytestmark = pytest.mark.ui


def test_the_tui_shows_the_replayed_flight_and_sends_nothing(flight):
    """Stepping a replay under the app: airborne state, a fix, recorded events and the recorded
    command appear in the panels; the take-off key is dropped by the replay link."""
    path, _ = flight

    async def go(rp: Replay) -> None:
        app = GcsApp(rp.runtime)
        async with app.run_test(size=(120, 40)) as pilot:
            for _ in range(500):                  # 5 s of recorded cycles
                rp.step()
            app.refresh_panels()
            await pilot.pause()
            status = app.query_one("#status").text.plain
            events = app.query_one("#events").text.plain
            autopilot = app.query_one("#autopilot").text.plain
            assert "HOVERING" in status or "FLYING" in status or "TAKEOFF" in status
            assert f"replay of {path.name}" in status
            assert "[rec] autopilot ON" in events
            shown = command_text(rp.link.recorded_command)
            assert rp.link.recorded_command is not None and shown in autopilot
            await pilot.press("t")
            await pilot.pause()
            assert rp.link.not_sent >= 1
            assert rp.runtime.snapshot().current.has_fix

    with Replay(path) as rp:
        asyncio.run(go(rp))

"""The replay through the TUI: the recorded flight as it was, the replay's own keys, nothing sent."""

from __future__ import annotations

import asyncio
import time

import pytest

from ardrone_gcs.cli.replay import ReplayDriver
from ardrone_gcs.record.replay import Replay
from ardrone_gcs.runtime.views import command_text
from ardrone_gcs.ui.app import GcsApp
from ardrone_gcs.ui.replay_app import ReplayApp

pytestmark = pytest.mark.ui


def text(app, panel_id: str) -> str:
    return app.query_one(f"#{panel_id}").text.plain


def test_the_tui_shows_the_replayed_flight_as_recorded(flight):
    """Stepping a replay under the app: a REPLAY badge (not LINK OK), the autopilot ON as it was
    recorded, each recorded event once, the recorded command; the take-off key sends nothing."""
    path, _ = flight

    async def go(rp: Replay) -> None:
        app = GcsApp(rp.runtime)
        async with app.run_test(size=(120, 40)) as pilot:
            for _ in range(500):                  # 5 s of recorded cycles
                rp.step()
            app.refresh_panels()
            await pilot.pause()
            status = text(app, "status")
            events = [e.text for e in rp.runtime.snapshot().events]
            assert "HOVERING" in status or "FLYING" in status or "TAKEOFF" in status
            assert "REPLAY" in status and "LINK OK" not in status
            assert "AP ON" in status and " ON " in text(app, "autopilot")
            assert events.count("autopilot ON") == 1 and not any("[rec]" in e for e in events)
            reached = [e for e in events if "waypoint 1 reached" in e]
            assert len(reached) <= 1
            shown = command_text(rp.link.recorded_command)
            assert rp.link.recorded_command is not None and shown in text(app, "autopilot")
            await pilot.press("t")
            await pilot.pause()
            assert rp.link.not_sent >= 1
            assert rp.runtime.snapshot().current.has_fix

    with Replay(path) as rp:
        asyncio.run(go(rp))


async def wait_for(pilot, condition, timeout: float = 20.0) -> None:
    """Let the driver's thread work until ``condition()`` holds (bounded)."""
    end = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < end, "the replay driver did not get there"
        await pilot.pause(0.02)


def test_replay_keys_pause_step_seek_speed_and_refuse_operator_keys(flight):
    """space pauses, → steps one cycle while paused, + / - change the speed, ↑ skips 30 s (to
    'replay finished'), ← goes back 5 s (a replay from the start); p is refused and says so."""
    path, _ = flight

    async def go(rp: Replay) -> None:
        driver = ReplayDriver(rp, 1.0, rebuild=lambda: Replay(path))
        app = ReplayApp(rp.runtime, driver)
        driver.on_swap = lambda fresh: setattr(app, "runtime", fresh.runtime)
        rp.paused = True
        driver.start()
        try:
            async with app.run_test(size=(120, 40)) as pilot:
                cycles = rp.cycles
                await pilot.press("right")
                await wait_for(pilot, lambda: rp.cycles == cycles + 1)
                await pilot.press("right")
                await wait_for(pilot, lambda: rp.cycles == cycles + 2)
                app.refresh_panels()
                assert "PAUSED" in text(app, "status")
                await pilot.press("plus")
                await wait_for(pilot, lambda: rp.speed == 2.0)
                await pilot.press("minus", "minus")
                await wait_for(pilot, lambda: rp.speed == 0.5)
                sent = rp.link.not_sent
                await pilot.press("p")
                await pilot.press("space")          # not the emergency: the pause
                await wait_for(pilot, lambda: not rp.paused)
                assert app.refused == 1 and rp.link.not_sent == sent
                assert not any("EMERGENCY" in e.text or "autopilot" in e.text.split(":")[0]
                               and "operator" in e.text for e in rp.runtime.snapshot().events)
                await pilot.press("space")
                await wait_for(pilot, lambda: rp.paused)
                await pilot.press("up")              # +30 s: past the end of the 9 s log
                await wait_for(pilot, lambda: rp.done)
                app.refresh_panels()
                assert "replay finished" in text(app, "status")
                assert sum("replay finished" in e.text
                           for e in rp.runtime.snapshot().events) == 1
                end = rp.now
                await pilot.press("left")            # back 5 s: replayed again from the start
                await wait_for(pilot, lambda: driver.replay is not rp)
                fresh = driver.replay
                assert app.runtime is fresh.runtime and abs(fresh.now - (end - 5.0)) < 0.1
                assert fresh.paused
        finally:
            driver.close()
            if driver.replay is not rp:
                driver.replay.close()

    with Replay(path) as rp:
        asyncio.run(go(rp))

"""The TUI with ``--drone ADDR`` against a separate drone process: link up, ``p`` flies, it lands;
and quitting while the drone flies lands it first (after the confirmation).

The app is driven by Textual's Pilot in real time (the runtime built from the command line
exactly as ``ardrone-gcs --drone ADDR --plan F`` builds it; ``ui.app.serve`` is what
``run_app`` runs, landing before leaving included).
"""

from __future__ import annotations

import asyncio
import time

import pytest

from ardrone_gcs.cli import build_parser
from ardrone_gcs.runtime import Runtime
from ardrone_gcs.ui.app import serve
from field.conftest import HOP

pytestmark = [pytest.mark.integration, pytest.mark.ui]


def field_runtime(address: str) -> Runtime:
    parser, _ = build_parser()
    return Runtime.from_args(parser.parse_args(["--drone", address, "--plan", str(HOP),
                                                "--no-record"]))


def status(app) -> str:
    return app.query_one("#status").text.plain


async def until(app, pilot, predicate, timeout_s: float) -> bool:
    """Let the app run in real time until ``predicate()`` holds (True) or ``timeout_s`` passes."""
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        app.refresh_panels()
        await pilot.pause(0.2)
        if predicate():
            return True
    return False


def piloted(script):
    """A ``run`` for ``serve``: the app under a Pilot, ``script(app, pilot)`` at 120x40."""
    def run(app) -> None:
        async def main() -> None:
            async with app.run_test(size=(120, 40)) as pilot:
                await script(app, pilot)
        asyncio.run(main())
    return run


@pytest.mark.field("tui")
def test_tui_reaches_link_ok_flies_on_p_and_lands(field_drone, capsys):
    seen: dict[str, object] = {}

    async def script(app, pilot) -> None:
        assert await until(app, pilot, lambda: "LINK OK" in status(app), 10), status(app)
        assert await until(app, pilot, lambda: app.runtime.snapshot().ready, 10), \
            app.runtime.snapshot().failed_checks
        await pilot.press("p")
        assert await until(app, pilot, lambda: status(app).lstrip().startswith("FLYING"), 15), \
            status(app)
        landed = await until(app, pilot, lambda: "plan done" in app.query_one("#waypoints").text.plain
                             and status(app).lstrip().startswith("LANDED"), 60)
        seen["status"], seen["landed"] = status(app), landed
        seen["reached"] = len(app.runtime.pipe.queue.state().reached)
        await pilot.press("ctrl+q")

    code = serve(field_runtime(field_drone.address), piloted(script))
    assert seen["landed"], seen
    assert seen["reached"] == 2
    assert code == 0
    assert "landing before leaving" not in capsys.readouterr().out     # it was on the ground
    assert field_drone.landed_at(after=3, timeout_s=2) is not None, field_drone.out.text


@pytest.mark.field("tui")
def test_tui_quit_while_flying_asks_then_lands_before_leaving(field_drone, capsys):
    seen: dict[str, object] = {}

    async def script(app, pilot) -> None:
        assert await until(app, pilot, lambda: app.runtime.snapshot().ready, 15)
        await pilot.press("p")
        assert await until(app, pilot, lambda: status(app).lstrip().startswith("FLYING"), 15)
        await pilot.press("ctrl+q")                    # asks: the drone is flying
        await pilot.pause(0.3)
        seen["still_running"] = app.is_running
        seen["mark"] = len(field_drone.out.lines)
        await pilot.press("ctrl+q")                    # the confirmation

    code = serve(field_runtime(field_drone.address), piloted(script))
    out = capsys.readouterr().out
    assert seen["still_running"] is True
    assert code == 0
    lines = [line for line in out.splitlines() if "landing before leaving" in line]
    assert len(lines) == 1 and lines[0].startswith("quit: the drone is in the air"), out
    assert "landed before leaving" in lines[0], out
    assert field_drone.landed_at(after=seen["mark"], timeout_s=2) is not None, field_drone.out.text

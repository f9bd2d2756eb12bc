"""The app against the lockstep simulator: a whole plan and the emergency key, seen in the widgets."""

from __future__ import annotations

import pytest

from ardrone_gcs.ui.app import GcsApp
from ui.ui_steps import step as _step, text

pytestmark = [pytest.mark.ui, pytest.mark.scenario]


async def step(app, pilot, seconds: float, dt: float = 0.25) -> None:
    await _step(app, pilot, seconds, dt)


async def test_autopilot_takes_off_flies_the_square_and_lands(sim_runtime):
    """p: take-off, the state machine through every waypoint (ticked in order), landing."""
    app = GcsApp(sim_runtime)
    async with app.run_test(size=(80, 24)) as pilot:
        assert "READY" in app.query_one("#checklist").border_title
        await pilot.press("p")
        assert " ON " in text(app, "autopilot")
        statuses, states, ticks = set(), set(), []
        for _ in range(90 * 2):
            await step(app, pilot, 0.5)
            statuses.add(text(app, "status").split()[0])
            states.add(text(app, "autopilot").split("\n")[0].split()[-1])
            ticks.append(text(app, "waypoints").count("✓"))
            if "plan done" in text(app, "waypoints") and text(app, "status").startswith(" LANDED"):
                break
        assert {"TRANS_TAKEOFF", "FLYING", "TRANS_LANDING", "LANDED"} <= statuses
        assert {"Normal", "In_Destination"} <= states
        assert ticks == sorted(ticks) and ticks[-1] == 5 and len(set(ticks)) == 6
        assert "plan done" in text(app, "waypoints")
        truth = app.runtime.snapshot().truth
        assert abs(truth[0] - 1000) < 150 and abs(truth[1] - 1000) < 150 and truth[2] < 50
        assert "fix" in text(app, "position") and "no fix" not in text(app, "position")


@pytest.mark.parametrize("when", ["landed", "taking off", "flying", "landing"])
async def test_emergency_key_cuts_the_simulated_motors(sim_runtime, when):
    """space in every state: the drone reports EMERGENCY, the motors stop, it is on the floor."""
    app = GcsApp(sim_runtime)
    async with app.run_test(size=(80, 24)) as pilot:
        if when != "landed":
            await pilot.press("p")
            await step(app, pilot, {"taking off": 1.0, "flying": 8.0, "landing": 7.0}[when])
        if when == "landing":
            await pilot.press("l")
            await step(app, pilot, 0.5)
        snap = app.runtime.snapshot()
        expected = {"landed": "LANDED", "taking off": "TRANS_TAKEOFF", "flying": "FLYING",
                    "landing": "TRANS_LANDING"}[when]
        assert snap.navdata.control_state == expected, snap.navdata.control_state
        await pilot.press("space")
        await step(app, pilot, 2.0)
        snap = app.runtime.snapshot()
        assert snap.navdata.emergency and not snap.navdata.flying
        assert "EMERGENCY: MOTORS CUT" in text(app, "status")
        assert " OFF " in text(app, "autopilot")
        assert snap.truth[2] < 50

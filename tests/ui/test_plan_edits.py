"""Plan edits in flight through the TUI: typed in the plan prompt, flown by the DiaSpec autopilot."""

from __future__ import annotations

import math

import pytest

from ardrone_gcs.ui.app import GcsApp
from ui.ui_steps import step, text

pytestmark = pytest.mark.ui


async def command(app, pilot, line: str) -> None:
    """Open the plan prompt (:), type ``line``, enter."""
    await pilot.press("colon")
    await pilot.pause()
    app.screen.query_one("#edit-input").value = line
    await pilot.press("enter")
    await pilot.pause()


@pytest.mark.scenario
async def test_in_flight_a_deleted_waypoint_is_skipped_and_an_added_one_flown(sim_runtime):
    """After waypoint 1: 'delete 3' drops (3000,3000) and 'add 2000,2000' ends the plan there;
    the simulated drone never goes near the deleted point, flies the new one and lands on it."""
    app = GcsApp(sim_runtime)
    rt = sim_runtime
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("p")
        for _ in range(60):
            await step(app, pilot, 0.5, 0.25)
            if rt.snapshot().plan.current == 1:
                break
        await command(app, pilot, "delete 3")
        await command(app, pilot, "add 2000,2000")
        await step(app, pilot, 0.0, 0.25)    # every panel redrawn and laid out after the edits
        plan = rt.snapshot().plan
        assert [(w.x, w.y) for w in plan.waypoints] == [
            (1000, 1000), (3000, 1000), (1000, 3000), (1000, 1000), (2000, 2000)]
        assert "(2000,2000)" in text(app, "waypoints") or "2000" in text(app, "waypoints")
        events = " ".join(e.text for e in rt.snapshot().events)
        assert "waypoint 3 deleted" in events and "(2000, 2000) added" in events
        nearest_deleted = math.inf
        for _ in range(240):
            await step(app, pilot, 0.5, 0.25)
            truth = rt.snapshot().truth
            nearest_deleted = min(nearest_deleted, math.hypot(truth[0] - 3000, truth[1] - 3000))
            snap = rt.snapshot()
            if snap.plan.current is None and snap.navdata.control_state == "LANDED":
                break
        snap = rt.snapshot()
        assert snap.plan.current is None and len(rt.pipe.queue.state().reached) == 5
        assert nearest_deleted > 800.0
        truth = snap.truth
        assert math.hypot(truth[0] - 2000, truth[1] - 2000) < 150.0
        assert "AP off" in text(app, "status") and "plan done" in text(app, "waypoints")


async def test_a_refused_edit_says_why_and_changes_nothing(fake_runtime):
    """A point far outside the table's area is refused with the reason; the plan is kept."""
    app = GcsApp(fake_runtime)
    async with app.run_test(size=(80, 24)) as pilot:
        before = fake_runtime.snapshot().plan
        await command(app, pilot, "add 90000,0")
        assert fake_runtime.snapshot().plan == before
        assert any("plan edit refused" in e.text and "outside the tag table's area" in e.text
                   for e in fake_runtime.snapshot().events)


async def test_fly_to_tag_from_the_palette_and_return_home(fake_runtime):
    """The palette's 'Fly to tag 6' makes tag 6 the current destination; 'Return home' leaves
    the first waypoint alone in the plan."""
    app = GcsApp(fake_runtime)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("ctrl+p")
        await pilot.press(*"Fly to tag 6")
        await pilot.pause(0.3)
        await pilot.press("enter")
        await pilot.pause()
        tag = dict((v, (x, y)) for v, x, y in fake_runtime.snapshot().table.tags)[6]
        plan = fake_runtime.snapshot().plan
        assert (plan.waypoints[plan.current].x, plan.waypoints[plan.current].y) == tag
        app._plan_command("return home")
        plan = fake_runtime.snapshot().plan
        assert [(w.x, w.y) for w in plan.waypoints] == [(1000, 1000)]


async def test_saving_over_the_original_plan_asks_first(fake_runtime, tmp_path):
    """'save FILE' writes a new file at once; over the loaded plan's own file only after y."""
    app = GcsApp(fake_runtime)
    original = fake_runtime.pipe.plan.path
    before = open(original).read()
    async with app.run_test(size=(80, 24)) as pilot:
        await command(app, pilot, "add 2000,2000")
        out = tmp_path / "edited.yaml"
        await command(app, pilot, f"save {out}")
        assert out.exists() and "2000" in out.read_text()
        await command(app, pilot, f"save {original}")
        assert app.screen.__class__.__name__ == "ConfirmScreen"
        await pilot.press("n")
        await pilot.pause()
        assert open(original).read() == before

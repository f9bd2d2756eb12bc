"""The app's keys and panels, driven with Pilot against a lockstep runtime on placeholder parts."""

from __future__ import annotations

import pytest

from ardrone_gcs.messages import Action, Motion
from ardrone_gcs.ui.app import GcsApp
from ui.ui_steps import step as _step, text

pytestmark = pytest.mark.ui


async def step(app, pilot, seconds: float, dt: float = 0.5) -> None:
    await _step(app, pilot, seconds, dt)


async def test_autopilot_key_flies_the_plan_through_the_widgets(fake_runtime):
    """p starts the autopilot; the widgets show take-off, each waypoint ticked, landing."""
    app = GcsApp(fake_runtime)
    async with app.run_test(size=(80, 24)) as pilot:
        assert "LANDED" in text(app, "status")
        await pilot.press("p")
        assert " ON " in text(app, "autopilot")
        await step(app, pilot, 0.5)
        assert "TRANS_TAKEOFF" in text(app, "status")
        await step(app, pilot, 1.5)
        assert "FLYING" in text(app, "telemetry") or "HOVERING" in text(app, "telemetry")
        ticks = []
        for _ in range(120):
            await step(app, pilot, 0.5)
            ticks.append(text(app, "waypoints").count("✓"))
            if "LANDED" in text(app, "status") and "plan done" in text(app, "waypoints"):
                break
        assert "plan done" in text(app, "waypoints")
        assert "LANDED" in text(app, "status")
        assert ticks == sorted(ticks) and len(set(ticks)) >= 4    # ticked one after another
        assert "waypoint 5 reached" in " ".join(e.text for e in app.runtime.snapshot().events)


@pytest.mark.parametrize("when", ["landed", "takeoff", "flying", "landing"])
async def test_emergency_key_cuts_the_motors_from_any_state(fake_runtime, when):
    """space sends EMERGENCY from every state; the status bar confirms the motors are cut."""
    app = GcsApp(fake_runtime)
    link = fake_runtime.fake_link
    async with app.run_test(size=(80, 24)) as pilot:
        if when != "landed":
            await pilot.press("t")
            await step(app, pilot, 0.3 if when == "takeoff" else 2.0, dt=0.1)
        if when == "flying":
            await pilot.press("p")
            await step(app, pilot, 1.0, dt=0.1)
            assert "FLYING" in text(app, "status")
        if when == "landing":
            await pilot.press("l")
            await step(app, pilot, 0.3, dt=0.1)
            assert "TRANS_LANDING" in text(app, "status")
        await pilot.press("space")
        assert link.sent[-1].action is Action.EMERGENCY
        await step(app, pilot, 0.2, dt=0.1)
        assert "EMERGENCY: MOTORS CUT" in text(app, "status")
        assert " OFF " in text(app, "autopilot")
        assert not app.runtime.snapshot().navdata.flying


async def test_manual_keys_are_progressive_with_a_deadman(fake_runtime):
    """Repeated arrow presses grow the motion; when they stop the runtime falls back to hover."""
    app = GcsApp(fake_runtime)
    link = fake_runtime.fake_link
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("t")
        await step(app, pilot, 2.0, dt=0.1)
        for _ in range(3):
            await pilot.press("up")
            app.runtime.step(0.1)
        assert link.sent[-1].motion == Motion(pitch=-0.3)
        assert "MANUAL" in text(app, "autopilot")
        await pilot.press("right")
        assert link.sent[-1].motion == Motion(pitch=-0.3, roll=0.1)
        await step(app, pilot, 1.0, dt=0.1)
        assert link.sent[-1].motion is None and link.sent[-1].action is None
        assert "MANUAL" not in text(app, "autopilot")


async def test_refused_start_names_the_failed_checks(fake_runtime):
    """With the battery under the floor, p does not engage, and the checklist shows why."""
    fake_runtime.fake_link.battery = 12
    app = GcsApp(fake_runtime)
    async with app.run_test(size=(80, 24)) as pilot:
        await step(app, pilot, 0.2, dt=0.1)
        await pilot.press("p")
        assert " OFF " in text(app, "autopilot")
        assert "✗bat" in text(app, "checklist")
        assert "12%" in text(app, "telemetry")


async def test_help_and_load_plan_screens(fake_runtime, tmp_path):
    """? shows the help over the panels and escape (or q, ?) hides it; while it shows, the
    other keys do nothing; o loads a plan: a bad one is reported, none lost."""
    app = GcsApp(fake_runtime)
    link = fake_runtime.fake_link
    async with app.run_test(size=(100, 30)) as pilot:
        help_box = app.query_one("#help-text")
        assert not help_box.display
        await pilot.press("question_mark")
        assert help_box.display and "EMERGENCY" in str(help_box.render())
        sent = len(link.sent)
        await pilot.press("t", "p", "o")             # swallowed: no take-off, no plan prompt
        assert help_box.display and app.screen is app.screen_stack[0]
        assert not any(getattr(c, "action", None) is Action.TAKEOFF for c in link.sent[sent:])
        await pilot.press("escape")
        assert not help_box.display
        for key in ("q", "question_mark"):
            await pilot.press("question_mark")
            assert help_box.display
            await pilot.press(key)
            assert not help_box.display
        bad = tmp_path / "bad.yaml"
        bad.write_text("name: x\nwaypoints: 3\n")
        await pilot.press("o")
        inp = app.screen.query_one("#plan-input")
        inp.value = str(bad)
        await pilot.press("enter")
        await pilot.pause()
        assert "(3000,3000)" in text(app, "waypoints")              # the square is kept
        assert any(e.level == "error" and str(bad) in e.text
                   for e in app.runtime.snapshot().events)


async def test_emergency_key_works_inside_a_modal(fake_runtime):
    """space is a priority binding: it cuts the motors even with the help shown."""
    app = GcsApp(fake_runtime)
    link = fake_runtime.fake_link
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("t")
        await step(app, pilot, 2.0, dt=0.1)
        await pilot.press("question_mark")
        await pilot.press("l")                   # landing works with the help shown, too
        assert link.sent[-1].action is Action.LAND
        await pilot.press("space")
        assert link.sent[-1].action is Action.EMERGENCY


async def test_quit_while_flying_needs_a_second_press(fake_runtime):
    """ctrl+q in the air only warns; a second ctrl+q within 3 s quits."""
    app = GcsApp(fake_runtime)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("t")
        await step(app, pilot, 2.0, dt=0.1)
        await pilot.press("ctrl+q")
        await pilot.pause()
        assert app.is_running and app.return_code is None
        await pilot.press("ctrl+q")
        await pilot.pause()
        assert not app.is_running and app.return_code == 0


async def test_event_log_screen_shows_every_event(fake_runtime):
    """e opens the whole log (more than the panel shows); e closes it."""
    app = GcsApp(fake_runtime)
    async with app.run_test(size=(80, 24)) as pilot:
        for key in "hfhf":
            await pilot.press(key)
        await pilot.press("e")
        assert app.screen.__class__.__name__ == "EventLogScreen"
        shown = str(app.screen.query_one("#log-text").render())
        assert "started: simulator (lockstep)" in shown and "operator: flat trim" in shown
        assert len(app.runtime.snapshot().events) > app.query_one("#events").content_size.height
        await pilot.press("e")
        assert app.screen.__class__.__name__ != "EventLogScreen"


async def test_after_the_plan_every_panel_and_the_status_line_agree(fake_runtime):
    """Plan flown and landed: the status line says AP off, the autopilot panel OFF / plan done,
    the plan panel plan done; on the ground 'tag in view' is not a green tick."""
    app = GcsApp(fake_runtime)
    async with app.run_test(size=(80, 24)) as pilot:
        await step(app, pilot, 0.2, dt=0.1)
        assert "◌tag" in text(app, "checklist") and "✓tag" not in text(app, "checklist")
        assert "checked after take-off" in text(app, "tags")
        await pilot.press("p")
        for _ in range(150):
            await step(app, pilot, 0.5)
            if "LANDED" in text(app, "status") and "plan done" in text(app, "waypoints"):
                break
        await step(app, pilot, 0.5)
        assert "AP off" in text(app, "status")
        assert " OFF " in text(app, "autopilot") and "plan done: landed" in text(app, "autopilot")
        assert "plan done" in text(app, "waypoints")
        assert not app.runtime.snapshot().autopilot.engaged
        assert any("plan done: landed, autopilot off" in e.text
                   for e in app.runtime.snapshot().events)


async def test_a_lost_link_rings_once_and_shows_a_red_banner_until_acknowledged(fake_runtime):
    """Navdata stops in flight: the bell rings once, the banner says LINK LOST and stays over
    several polls; x acknowledges it; a new alert (low battery) rings again."""
    app = GcsApp(fake_runtime)
    rings = []
    app.bell = lambda: rings.append(1)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("t")
        await step(app, pilot, 2.0, dt=0.1)
        assert text(app, "alerts") == "" and not rings
        fake_runtime.fake_link.answers = False
        await step(app, pilot, 2.0, dt=0.1)
        for _ in range(5):
            await step(app, pilot, 0.2, dt=0.1)
            assert "LINK LOST" in text(app, "alerts")
        assert app.query_one("#alerts").has_class("-active") and len(rings) == 1
        await pilot.press("x")
        assert text(app, "alerts") == "" and not app.query_one("#alerts").has_class("-active")
        fake_runtime.fake_link.answers = True
        fake_runtime.fake_link.battery = 15
        await step(app, pilot, 1.0, dt=0.1)
        assert "LOW BATTERY: 15%" in text(app, "alerts") and len(rings) == 2

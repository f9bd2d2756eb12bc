"""Each failsafe in lockstep with the simulator, triggered by the disturbance it is there for."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from ardrone_gcs.autopilot import AutopilotConfig
from ardrone_gcs.cli.fly import FlyFactory
from ardrone_gcs.messages import Action, DroneCommand
from ardrone_gcs.runtime import Runtime
from ardrone_gcs.runtime.config import RuntimeConfig
from ardrone_gcs.sim.scenario import Scenario

pytestmark = pytest.mark.scenario

ROOT = Path(__file__).resolve().parents[2]
SQUARE = ROOT / "plans" / "square.yaml"
DEMO = ROOT / "tag_tables" / "demo.yaml"
BASE = Scenario(seed=5, start_x=1000.0, start_y=1000.0, tags_path=DEMO)
#: the failsafes' actions before returns existed: hover, then land on a timer
HOVER_LAND = AutopilotConfig(fix_stale_action="hover_land", geofence_action="hover_land",
                             battery_low_action="land")
#: how far from the last good fix a return may land (the issue's criterion)
RETURN_MM = 300.0


def fly(scenario: Scenario = BASE, cfg: AutopilotConfig | None = None) -> Runtime:
    """A lockstep runtime on the square, autopilot switched on, stepped until the plan is flown."""
    rt = Runtime(RuntimeConfig(mode="lockstep", sim=True, plan=SQUARE), FlyFactory(scenario, cfg))
    rt.start()
    until(rt, lambda: rt.start_autopilot(), 10.0)
    return rt


def until(rt: Runtime, pred, timeout: float, dt: float = 0.1) -> float:
    end = rt.time_s() + timeout
    while not pred():
        assert rt.time_s() < end, f"not reached in {timeout} s: {status(rt)}"
        rt.step(dt)
    return rt.time_s()


def status(rt: Runtime):
    return rt.pipe.autopilot.status()


def sim(rt: Runtime):
    return rt.pipe.bundle.link.sim


def ctrl(rt: Runtime) -> str:
    nav = rt.snapshot().navdata
    return nav.control_state if nav is not None else "?"


def moving(rt: Runtime) -> bool:
    return status(rt).reached >= 1 and status(rt).state == "Normal"


def test_no_tag_fix_after_takeoff_hovers_then_lands():
    """A floor without tags: airborne with no fix -> 'no_fix', hover, then land after the timeout."""
    cfg = AutopilotConfig(no_fix_land_s=3.0)
    rt = fly(replace(BASE, tags={}), cfg)         # a bare floor: no tag at all
    with rt:
        until(rt, lambda: "no_fix" in status(rt).failsafes, 15.0)
        assert status(rt).command.action is Action.HOVER and status(rt).state == "Normal"
        until(rt, lambda: ctrl(rt) == "LANDED", 10.0)
        assert status(rt).reached == 0 and not status(rt).on
        assert "landed by failsafe: no_fix" in status(rt).monitor


def test_fix_too_old_hovers_until_a_tag_is_seen_again():
    """Video lost in flight (action hover_land): the fix ages -> 'fix_stale', hover; video back
    -> the plan resumes."""
    rt = fly(cfg=HOVER_LAND)
    with rt:
        until(rt, lambda: moving(rt), 20.0)
        sim(rt).scenario = replace(sim(rt).scenario, video_loss=1.0)
        t0 = rt.time_s()
        until(rt, lambda: "fix_stale" in status(rt).failsafes, 10.0)
        assert rt.time_s() - t0 >= AutopilotConfig().fix_stale_s - 0.5
        rt.step(1.0)
        assert status(rt).command.action is Action.HOVER and "holding" in status(rt).monitor
        sim(rt).scenario = replace(sim(rt).scenario, video_loss=0.0)
        until(rt, lambda: not status(rt).failsafes, 10.0)
        reached = status(rt).reached
        until(rt, lambda: status(rt).reached > reached, 20.0)


def test_navdata_lost_hovers_then_lands():
    """Navdata stops arriving: 'navdata_lost' and hover at once, land after link_land_s."""
    rt = fly()
    with rt:
        until(rt, lambda: moving(rt), 20.0)
        sim(rt).scenario = replace(sim(rt).scenario, navdata_loss=1.0)
        until(rt, lambda: "navdata_lost" in status(rt).failsafes, 2.0)
        assert status(rt).command.action is Action.HOVER
        until(rt, lambda: status(rt).command.action is Action.LAND, 5.0)
        until(rt, lambda: rt.snapshot().truth is not None and sim(rt).truth().on_ground, 10.0)


def test_battery_low_lands():
    """The battery falls below the threshold in flight (action land): 'battery_low', land,
    autopilot off."""
    rt = fly(cfg=HOVER_LAND)
    with rt:
        until(rt, lambda: moving(rt), 20.0)
        sim(rt).firmware.battery_pct = 15.0
        until(rt, lambda: "battery_low" in status(rt).failsafes, 2.0)
        until(rt, lambda: ctrl(rt) == "LANDED", 10.0)
        rt.step(0.5)
        assert not status(rt).on and len(rt.pipe.queue) > 0


def test_leaving_the_tag_area_hovers_and_lands():
    """A gust blows the drone out of the table's area + margin (action hover_land): 'geofence',
    hover, then land."""
    rt = fly(cfg=HOVER_LAND)
    with rt:
        until(rt, lambda: moving(rt), 20.0)
        sim(rt).scenario = replace(sim(rt).scenario, wind_y=-2500.0)
        until(rt, lambda: "geofence" in status(rt).failsafes, 10.0)
        sim(rt).scenario = replace(sim(rt).scenario, wind_y=0.0)
        assert status(rt).command.action is Action.HOVER
        until(rt, lambda: ctrl(rt) == "LANDED", 10.0)
        assert sim(rt).truth().y < 0.0 - AutopilotConfig().geofence_margin_mm
        assert "landed by failsafe: geofence" in status(rt).monitor


def test_pilot_stop_hovers_and_release_resumes():
    """The pilot's stop: hover while on (the drone slows to a stop); released, the plan goes on."""
    rt = fly()
    with rt:
        until(rt, lambda: moving(rt), 20.0)
        rt.step(1.0)
        rt.pipe.autopilot.set_pilot_stop(True)
        rt.step(3.0)
        s = status(rt)
        assert s.failsafes == ("pilot_stop",) and s.command.action is Action.HOVER
        truth = sim(rt).truth()
        assert (truth.vx ** 2 + truth.vy ** 2) ** 0.5 < 100.0
        rt.pipe.autopilot.set_pilot_stop(False)
        until(rt, lambda: status(rt).reached >= 2, 20.0)


def test_emergency_stops_the_autopilot_for_good():
    """The drone goes into emergency in flight: the autopilot is off at once and never re-takes off."""
    rt = fly()
    with rt:
        until(rt, lambda: moving(rt), 20.0)
        rt.pipe.bundle.link.send(DroneCommand(action=Action.EMERGENCY))
        until(rt, lambda: "emergency" in status(rt).failsafes, 3.0)
        assert not status(rt).on and not status(rt).engaged
        rt.step(5.0)
        assert sim(rt).truth().on_ground
        assert status(rt).command.action is not Action.TAKEOFF


def landed_back(rt: Runtime, name: str) -> float:
    """Step until the return of failsafe ``name`` has landed; the landing point's distance (mm,
    the simulator's truth) from the last good fix the return flew to."""
    until(rt, lambda: status(rt).returning == name, 15.0)
    point = status(rt).return_point
    good = status(rt).last_good_fix       # it goes on following fresh fixes (battery_low)
    assert point is not None and good is not None
    assert ((point[0] - good[0]) ** 2 + (point[1] - good[1]) ** 2) ** 0.5 < 100.0
    assert f"returning: {name}" in status(rt).monitor
    alerts = rt.snapshot().alerts              # the pilot's red banner (until acknowledged)
    assert any(a.kind == "failsafe" and name in a.text for a in alerts), alerts
    until(rt, lambda: ctrl(rt) == "LANDED", 60.0)
    rt.step(0.5)
    assert f"off (returned and landed: {name})" in status(rt).monitor and not status(rt).on
    truth = sim(rt).truth()
    return ((truth.x - point[0]) ** 2 + (truth.y - point[1]) ** 2) ** 0.5


def test_fix_stale_returns_to_the_last_good_fix_and_lands_there():
    """Video lost for good in flight (action return): 'fix_stale', the drone flies back by dead
    reckoning to the last good fix and lands within 300 mm of it."""
    rt = fly()
    with rt:
        until(rt, lambda: moving(rt), 20.0)
        rt.step(1.0)
        sim(rt).scenario = replace(sim(rt).scenario, video_loss=1.0)
        assert landed_back(rt, "fix_stale") < RETURN_MM


def test_geofence_returns_inside_and_lands_at_the_last_good_fix():
    """A gust blows the drone out of the table's area (action return): 'geofence', it flies back
    to the last good fix inside the fence and lands within 300 mm of it."""
    rt = fly()
    with rt:
        until(rt, lambda: moving(rt), 20.0)
        sim(rt).scenario = replace(sim(rt).scenario, wind_y=-2500.0)
        until(rt, lambda: "geofence" in status(rt).failsafes, 10.0)
        sim(rt).scenario = replace(sim(rt).scenario, wind_y=0.0)
        assert landed_back(rt, "geofence") < RETURN_MM


def test_battery_low_near_a_tag_returns_to_it_and_lands():
    """The battery falls low while a tag is near (action return): back to the last good fix,
    landed within 300 mm of it; the plan is left unfinished."""
    rt = fly()
    with rt:
        until(rt, lambda: moving(rt), 20.0)
        rt.step(1.0)
        sim(rt).firmware.battery_pct = 15.0
        assert landed_back(rt, "battery_low") < RETURN_MM
        assert len(rt.pipe.queue) > 0

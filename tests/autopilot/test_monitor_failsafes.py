"""The autopilot monitor (seed 5.1.1) and each failsafe, as pure logic."""

from __future__ import annotations

from ardrone_gcs.autopilot.components.drone_monitor import Monitor
from ardrone_gcs.autopilot.components.safety import Failsafes
from ardrone_gcs.autopilot.config import AutopilotConfig
from ardrone_gcs.autopilot.datatypes import DroneMode as M, Fix, FlightOrder, Position, SafetyStatus

#: the failsafes' actions as they were before returns (hover, then land on a timer)
CFG = AutopilotConfig(fix_stale_action="hover_land", geofence_action="hover_land",
                      battery_low_action="land")
OK = SafetyStatus()
FRESH = Fix(valid=True, age=0.1, link_ok=True)
HERE = Position(0.0, 0.0, 1000.0)


def test_monitor_off_does_nothing():
    """Switched off, the monitor orders nothing and does not engage the state machine."""
    m = Monitor(CFG)
    m.route(True)
    d = m.decide(0.0, M.LANDED, OK)
    assert d.order is FlightOrder.NONE and not d.engaged and d.status == "off"


def test_switching_off_in_flight_says_off_at_once():
    """The pilot takes over: no decision follows, so the switch itself must reset the status."""
    m = Monitor(CFG)
    m.switch(True)
    m.route(True)
    assert m.decide(1.0, M.FLYING, OK).status == "flying the plan"
    m.switch(False)
    assert m.status == "off"


def test_monitor_takes_off_with_a_plan_and_engages_when_flying():
    """On + plan + landed -> take off; engaged only once airborne (Normal waits for take-off)."""
    m = Monitor(CFG)
    m.switch(True)
    assert m.decide(0.0, M.LANDED, OK).order is FlightOrder.NONE       # no plan yet
    m.route(True)
    d = m.decide(0.1, M.LANDED, OK)
    assert d.order is FlightOrder.TAKE_OFF and not d.engaged
    assert m.decide(0.2, M.LANDED, OK).order is FlightOrder.NONE       # sent once...
    assert m.decide(0.1 + CFG.retry_s, M.LANDED, OK).order is FlightOrder.TAKE_OFF   # ...then resent
    assert not m.decide(3.0, M.TAKING_OFF, OK).engaged
    assert m.decide(4.0, M.HOVERING, OK).engaged


def test_monitor_wakes_up_on_route_change_and_lands_when_empty():
    """A route change with destinations left wakes the machine; an empty route lands."""
    m = Monitor(CFG)
    m.switch(True)
    m.route(True)
    assert m.decide(1.0, M.FLYING, OK).wake_up           # the route load itself is a change
    assert not m.decide(1.5, M.FLYING, OK).wake_up       # ...consumed once
    m.route(True)
    d = m.decide(2.0, M.FLYING, OK)
    assert d.engaged and d.wake_up
    assert not m.decide(2.1, M.FLYING, OK).wake_up
    m.route(False)
    d = m.decide(3.0, M.FLYING, OK)
    assert d.order is FlightOrder.LAND and not d.engaged and "plan done" in d.status
    assert m.decide(5.0, M.LANDED, OK).order is FlightOrder.NONE     # stays on the ground


def test_monitor_low_battery_lands_and_refuses_take_off():
    """Battery low (a land failsafe): land, then switch off; never take off with it."""
    m = Monitor(CFG)
    m.switch(True)
    m.route(True)
    low = SafetyStatus(failsafes=["battery_low"], land=True)
    d = m.decide(1.0, M.FLYING, low)
    assert d.order is FlightOrder.LAND and "battery_low" in d.status
    d = m.decide(4.0, M.LANDED, low)
    assert d.order is FlightOrder.NONE and not m.on
    m2 = Monitor(CFG)
    m2.switch(True)
    m2.route(True)
    assert m2.decide(0.0, M.LANDED, low).order is FlightOrder.NONE


def test_monitor_emergency_switches_off():
    """Emergency: the monitor turns the autopilot off and orders nothing."""
    m = Monitor(CFG)
    m.switch(True)
    m.route(True)
    d = m.decide(1.0, M.EMERGENCY, SafetyStatus(failsafes=["emergency"]))
    assert not d.engaged and d.order is FlightOrder.NONE and not m.on


def test_monitor_hover_failsafe_holds():
    """A hover failsafe keeps the machine engaged but holding."""
    m = Monitor(CFG)
    m.switch(True)
    m.route(True)
    d = m.decide(1.0, M.FLYING, SafetyStatus(failsafes=["pilot_stop"], hover=True))
    assert d.engaged and d.hold and "pilot_stop" in d.status


def test_failsafe_no_fix_hovers_then_lands():
    """No tag fix after take-off: hover and wait; land after no_fix_land_s in the air."""
    f = Failsafes(CFG)
    none = Fix(valid=False, link_ok=True)
    s = f.evaluate(10.0, M.HOVERING, none, HERE, False, False)
    assert s.failsafes == ["no_fix"] and s.hover and not s.land
    s = f.evaluate(10.0 + CFG.no_fix_land_s, M.HOVERING, none, HERE, False, False)
    assert s.land
    assert f.evaluate(10.0, M.LANDED, none, HERE, False, False).failsafes == []


def test_failsafe_stale_fix_hovers_until_a_fresh_one():
    """Fix older than fix_stale_s: hover until one younger than fix_fresh_s; land if it lasts."""
    f = Failsafes(CFG)
    s = f.evaluate(1.0, M.FLYING, Fix(True, CFG.fix_stale_s + 0.1, True), HERE, False, False)
    assert s.failsafes == ["fix_stale"] and s.hover
    s = f.evaluate(2.0, M.FLYING, Fix(True, CFG.fix_stale_s - 0.5, True), HERE, False, False)
    assert s.failsafes == ["fix_stale"]                 # not fresh enough yet
    s = f.evaluate(3.0, M.FLYING, Fix(True, 0.1, True), HERE, False, False)
    assert s.failsafes == [] and not s.hover
    f.evaluate(4.0, M.FLYING, Fix(True, 10.0, True), HERE, False, False)
    assert f.evaluate(4.0 + CFG.stale_land_s, M.FLYING, Fix(True, 40.0, True), HERE, False, False).land


def test_failsafe_navdata_lost_hovers_then_lands():
    """Navdata lost: hover; lost for link_land_s: land (latched until on the ground)."""
    f = Failsafes(CFG)
    lost = Fix(True, 0.1, link_ok=False)
    s = f.evaluate(1.0, M.FLYING, lost, HERE, False, False)
    assert s.failsafes == ["navdata_lost"] and s.hover and not s.land
    assert f.evaluate(1.0 + CFG.link_land_s, M.FLYING, lost, HERE, False, False).land
    s = f.evaluate(5.0, M.FLYING, FRESH, HERE, False, False)
    assert s.land and "navdata_lost" in s.failsafes       # latched
    assert not f.evaluate(9.0, M.LANDED, FRESH, HERE, False, False).land


def test_failsafe_geofence():
    """Outside the table's area by more than the margin: hover, then land."""
    f = Failsafes(CFG, geofence=(0.0, 0.0, 2000.0, 2000.0))
    inside = Position(2000.0 + CFG.geofence_margin_mm - 1, 1000.0, 1000.0)
    outside = Position(2000.0 + CFG.geofence_margin_mm + 1, 1000.0, 1000.0)
    assert f.evaluate(1.0, M.FLYING, FRESH, inside, False, False).failsafes == []
    s = f.evaluate(2.0, M.FLYING, FRESH, outside, False, False)
    assert s.failsafes == ["geofence"] and s.hover and not s.land
    assert f.evaluate(2.0 + CFG.geofence_land_s, M.FLYING, FRESH, outside, False, False).land


def test_failsafe_pilot_stop_and_battery():
    """The pilot's stop hovers (no landing); low battery lands."""
    f = Failsafes(CFG)
    s = f.evaluate(1.0, M.FLYING, FRESH, HERE, True, False)
    assert s.failsafes == ["pilot_stop"] and s.hover and not s.land
    s = f.evaluate(1.0, M.FLYING, FRESH, HERE, False, True)
    assert s.failsafes == ["battery_low"] and s.land


def test_failsafe_emergency_overrides_everything():
    """Emergency is reported alone and resets the timers."""
    f = Failsafes(CFG)
    f.evaluate(1.0, M.FLYING, Fix(True, 0.1, False), HERE, True, True)
    s = f.evaluate(1.1, M.EMERGENCY, Fix(True, 0.1, False), HERE, True, True)
    assert s.failsafes == ["emergency"] and not s.land and not s.hover


def test_failsafe_return_goes_back_to_the_last_good_fix_inside_the_fence():
    """geofence (action return): go back to the last position with a fresh fix inside the
    fence, not to where it is now; no hover, no landing timer; latched until landed."""
    f = Failsafes(AutopilotConfig(), geofence=(0.0, 0.0, 2000.0, 2000.0))
    assert not f.evaluate(1.0, M.FLYING, FRESH, Position(1800.0, 1500.0, 1000.0), False, False).go_back
    s = f.evaluate(2.0, M.FLYING, FRESH, Position(2600.0, 1500.0, 1000.0), False, False)
    assert s.go_back and (s.back.x, s.back.y) == (1800.0, 1500.0) and s.reason == "geofence"
    assert not s.hover and not s.land
    s = f.evaluate(9.0, M.FLYING, FRESH, Position(1900.0, 1500.0, 1000.0), False, False)
    assert s.go_back and s.back.x == 1800.0 and "geofence" in s.failsafes
    assert not f.evaluate(10.0, M.LANDED, FRESH, HERE, False, False).go_back


def test_failsafe_battery_low_returns_only_to_a_near_fix():
    """battery_low (action return): back to the last good fix when within return_near_mm,
    else land at once; a return taking longer than return_timeout_s lands where it is."""
    cfg = AutopilotConfig()
    f = Failsafes(cfg)
    f.evaluate(1.0, M.FLYING, FRESH, Position(0.0, 0.0, 1000.0), False, False)
    far = Position(0.0, cfg.return_near_mm + 100.0, 1000.0)
    stale = Fix(True, 1.0, True)
    s = f.evaluate(2.0, M.FLYING, stale, far, False, True)
    assert s.land and not s.go_back
    f = Failsafes(cfg)
    f.evaluate(1.0, M.FLYING, FRESH, Position(0.0, 0.0, 1000.0), False, False)
    s = f.evaluate(2.0, M.FLYING, stale, Position(0.0, 800.0, 1000.0), False, True)
    assert s.go_back and not s.land and s.reason == "battery_low"
    assert f.evaluate(2.0 + cfg.return_timeout_s, M.FLYING, stale, HERE, False, True).land


"""The Autopilot facade on a simple kinematic drone: missions, orders, status, failsafes end to end."""

from __future__ import annotations

import math

from ardrone_gcs.autopilot import Autopilot, AutopilotConfig
from ardrone_gcs.messages import Action
from ardrone_gcs.plan.flight_plan import FlightPlanQueue, Waypoint

from tests.autopilot.kinematic import HOVERING, LANDED, KinematicDrone, fly

SQUARE = [Waypoint(0, 1500), Waypoint(1500, 1500), Waypoint(1500, 0), Waypoint(0, 0)]


def mission(waypoints, drone=None, config=None, seconds=120.0):
    q = FlightPlanQueue(waypoints)
    ap = Autopilot(q, config)
    ap.switch_on()
    d = drone or KinematicDrone()
    fly(ap, d, seconds, until=lambda dr: dr.mode == LANDED and dr.t > 3 and not len(q))
    return ap, d, q


def test_square_is_flown_and_landed_at_the_last_point():
    """The square: every point reached in order, landed within 100 mm of the last one."""
    ap, d, q = mission(SQUARE)
    assert d.mode == LANDED and len(q.reached) == 4
    assert math.hypot(d.x, d.y) < 100.0
    events = [t.event for t in ap.transitions]
    assert events.count("E3") == 3 and events.count("E4") == 3 and "E7" in events
    ap.step(d.current(), d.t)
    assert ap.status().monitor == "idle: no plan" and ap.status().on


def test_heading_first_when_the_destination_is_behind():
    """A destination behind the drone: E1 (rotate in place) before translating, then E2."""
    ap, d, q = mission([Waypoint(0, -1500)])
    events = [t.event for t in ap.transitions]
    assert events[:3] == ["ON", "E1", "E2"]
    assert math.hypot(d.x, d.y + 1500) < 100.0
    assert abs(abs(d.yaw) - 180.0) < 10.0


def test_seed_numbers_also_fly_the_square():
    """The seed's limiter (figure 5.2 verbatim) and 250 mm E7 range also complete the square."""
    ap, d, q = mission(SQUARE, config=AutopilotConfig().seed(), seconds=240.0)
    assert d.mode == LANDED and len(q.reached) == 4
    assert math.hypot(d.x, d.y) < 260.0


def test_wind_is_rejected_and_the_last_point_held_upwind():
    """200 mm/s side wind: every point passed; the last one held wind x landing_drift_s upwind."""
    arrived = []
    q = FlightPlanQueue(SQUARE)
    q.add_listener(lambda state: arrived.append((d.x - state.reached[-1].x, d.y - state.reached[-1].y)))
    ap = Autopilot(q)
    ap.switch_on()
    d = KinematicDrone(wind=(0.0, 200.0))
    fly(ap, d, 120.0, until=lambda dr: not len(q))
    assert len(q.reached) == 4
    assert max(math.hypot(*e) for e in arrived[:3]) < 500.0
    cfg = AutopilotConfig()
    ex, ey = arrived[3]
    assert math.hypot(ex, ey + 200.0 * cfg.landing_drift_s) < cfg.final_mm + 15.0


def test_first_command_is_takeoff_only_when_on_with_a_plan():
    """Off: hover; on without a plan: hover; on with a plan: TAKEOFF."""
    q = FlightPlanQueue([])
    ap = Autopilot(q)
    d = KinematicDrone()
    assert ap.step(d.current(), 0.0).action is Action.HOVER
    ap.switch_on()
    assert ap.step(d.current(), 0.1).action is Action.HOVER
    q.append(Waypoint(0, 1000))
    assert ap.step(d.current(), 0.2).action is Action.TAKEOFF
    assert ap.status().monitor == "taking off"


def test_switch_off_in_flight_hovers_and_stops_the_machine():
    """Switching off in the air: the state machine stops and the command is hover."""
    q = FlightPlanQueue([Waypoint(0, 3000)])
    ap = Autopilot(q)
    ap.switch_on()
    d = KinematicDrone()
    fly(ap, d, 5.0)
    assert ap.status().engaged and ap.status().command.motion is not None
    ap.switch_off()
    cmd = ap.step(d.current(), d.t)
    assert cmd.action is Action.HOVER and not ap.status().engaged and ap.status().state == "Off"


def test_status_shows_state_target_and_distance():
    """status(): state-machine state, monitor text, current target and distance, last command."""
    q = FlightPlanQueue([Waypoint(0, 3000), Waypoint(1000, 3000)])
    ap = Autopilot(q)
    ap.switch_on()
    d = KinematicDrone()
    fly(ap, d, 3.0)
    s = ap.status()
    assert s.on and s.engaged and s.state == "Normal" and s.monitor == "flying the plan"
    assert s.target == (0.0, 3000.0) and 0 < s.distance_mm <= 3000.0
    assert s.failsafes == () and s.command is not None and s.reached == 0


def test_pilot_stop_hovers_and_resumes():
    """The pilot's stop holds the drone (hover, failsafe shown); releasing it resumes the plan."""
    q = FlightPlanQueue([Waypoint(0, 3000)])
    ap = Autopilot(q)
    ap.switch_on()
    d = KinematicDrone()
    fly(ap, d, 4.0)
    ap.set_pilot_stop(True)
    fly(ap, d, 2.0)
    assert ap.status().failsafes == ("pilot_stop",) and ap.status().command.action is Action.HOVER
    y = d.y
    ap.set_pilot_stop(False)
    fly(ap, d, 60.0, until=lambda dr: dr.mode == LANDED)
    assert d.y > y and len(q.reached) == 1


def test_low_battery_lands_in_flight():
    """The battery drops below the threshold in flight (action land): land and switch off."""
    q = FlightPlanQueue([Waypoint(0, 5000)])
    ap = Autopilot(q, AutopilotConfig(battery_low_action="land"))
    ap.switch_on()
    d = KinematicDrone()
    fly(ap, d, 4.0)
    d.battery = 15
    cmd = ap.step(d.current(), d.t)
    assert cmd.action is Action.LAND and "battery_low" in ap.status().failsafes
    fly(ap, d, 5.0)
    assert d.mode == LANDED and not ap.status().on and len(q.reached) == 0


def test_no_fix_after_takeoff_hovers_then_lands():
    """No tag ever seen after take-off: hover with 'no_fix', then land after the timeout."""
    q = FlightPlanQueue([Waypoint(0, 2000)])
    ap = Autopilot(q)
    ap.switch_on()
    d = KinematicDrone(fix=False, fix_age=None)
    fly(ap, d, 3.0, until=lambda dr: dr.mode == HOVERING)
    fly(ap, d, 1.0)
    assert "no_fix" in ap.status().failsafes and ap.status().command.action is Action.HOVER
    fly(ap, d, AutopilotConfig().no_fix_land_s + 3.0)
    assert d.mode == LANDED and len(q.reached) == 0
    assert "no_fix" in ap.status().monitor


def test_emergency_stops_everything():
    """Emergency reported by the drone: the autopilot is off at once and stays off."""
    q = FlightPlanQueue([Waypoint(0, 2000)])
    ap = Autopilot(q)
    ap.switch_on()
    d = KinematicDrone()
    fly(ap, d, 4.0)
    d.emergency = True
    ap.step(d.current(), d.t)
    s = ap.status()
    assert not s.on and not s.engaged and s.failsafes == ("emergency",)
    d.emergency = False
    d.mode = LANDED
    assert ap.step(d.current(), d.t + 1).action is Action.HOVER      # no automatic take-off


def test_every_declared_input_is_read_during_a_mission():
    """After a full mission no 'get' of autopilot.diaspec went unread (no unused input)."""
    ap, d, q = mission(SQUARE, drone=KinematicDrone(wind=(100.0, 0.0)))
    assert len(q.reached) == 4
    assert ap.app.unused_inputs() == []
    assert ap.app.warnings == []


def test_stale_fix_returns_slowly_to_the_last_good_fix_and_lands_there():
    """fix_stale (action return): the route becomes the last good fix alone, flown at the
    return speed by dead reckoning; the drone lands there and the plan's queue is untouched."""
    q = FlightPlanQueue([Waypoint(0, 3000), Waypoint(3000, 3000)])
    cfg = AutopilotConfig()
    ap = Autopilot(q, cfg)
    ap.switch_on()
    d = KinematicDrone()
    fly(ap, d, 9.0)
    assert d.y > 300
    d.fix = False                                 # no more tags: the fix ages
    lost_at = (d.x, d.y)
    fly(ap, d, 30.0, until=lambda dr: ap.status().returning is not None)
    s = ap.status()
    good = s.last_good_fix                        # fresh for fix_fresh_s after the last tag
    assert s.returning == "fix_stale" and s.return_point == good and s.target == good
    assert math.hypot(good[0] - lost_at[0], good[1] - lost_at[1]) < cfg.fix_fresh_s * 800
    assert math.hypot(d.x - good[0], d.y - good[1]) > 1000      # it flew on meanwhile
    assert "returning: fix_stale" in s.monitor
    queue_then = (q.reached, q.state().remaining)
    speeds = []
    fly(ap, d, 40.0, until=lambda dr: (speeds.append(math.hypot(dr.vx, dr.vy)), dr.mode == LANDED)[1])
    assert max(speeds[len(speeds) // 3:]) <= cfg.return_speed_mm_s * 1.15
    assert math.hypot(d.x - good[0], d.y - good[1]) < 150
    fly(ap, d, 0.5)
    assert "off (returned and landed: fix_stale)" in ap.status().monitor and not ap.status().on
    assert (q.reached, q.state().remaining) == queue_then and len(q) >= 1

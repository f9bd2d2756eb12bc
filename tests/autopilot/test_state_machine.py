"""The five-state machine of seed figure 5.1: each event E1-E7 and what each state commands."""

from __future__ import annotations

import math

import pytest

from ardrone_gcs.autopilot.components.command import StateMachine
from ardrone_gcs.autopilot.config import AutopilotConfig
from ardrone_gcs.autopilot.datatypes import (
    CommandType, MonitorDecision, NavigationState as S, Relative, RelativeDifferences, Target,
    Velocity,
)

CFG = AutopilotConfig()
STILL = Velocity()


def rel(distance: float, angle: float = 0.0, next_angle: float | None = None,
        next_distance: float = 1000.0, hold: float = 0.0) -> RelativeDifferences:
    return RelativeDifferences(
        current=Relative(distance, angle, 0.0),
        next=Relative(next_distance, next_angle or 0.0, 0.0),
        current_valid=True, next_valid=next_angle is not None, hold=hold)


def engaged(cfg: AutopilotConfig = CFG, state: S = S.NORMAL) -> StateMachine:
    m = StateMachine(cfg)
    m.on_decision(MonitorDecision(engaged=True), 0.0)
    m.state = state
    return m


def test_engaging_starts_in_normal():
    """The monitor turns the machine on: it starts in Normal (seed 5.1.1)."""
    m = StateMachine(CFG)
    assert m.step(rel(2000.0), STILL, 0.0) is None          # off: publishes nothing
    m.on_decision(MonitorDecision(engaged=True), 1.0)
    assert m.state is S.NORMAL
    assert m.transitions[-1].event == "ON"


def test_e1_large_angle_far_rotates_first():
    """E1: |angleDifference| > 30 deg and not near -> Normal_Rotation, braking and turning."""
    m = engaged()
    cmd = m.step(rel(2000.0, angle=31.0), STILL, 1.0)
    assert m.state is S.NORMAL_ROTATION and m.transitions[-1].event == "E1"
    assert cmd.type is CommandType.ROTATE and cmd.brake and cmd.target is Target.CURRENT
    assert cmd.heading_error == pytest.approx(31.0)


def test_no_e1_at_30_deg_or_when_near():
    """Exactly 30 deg, or within 0.5 m, stays in Normal."""
    m = engaged()
    m.step(rel(2000.0, angle=30.0), STILL, 1.0)
    assert m.state is S.NORMAL
    m.step(rel(499.0, angle=120.0), Velocity(200, 0), 1.1)
    assert m.state is S.NORMAL


def test_e2_aligned_back_to_normal():
    """E2: in Normal_Rotation, angleDifference ~ 0 -> Normal."""
    m = engaged(state=S.NORMAL_ROTATION)
    m.step(rel(2000.0, angle=20.0), STILL, 1.0)
    assert m.state is S.NORMAL_ROTATION
    cmd = m.step(rel(2000.0, angle=CFG.aligned_deg - 0.1), STILL, 1.5)
    assert m.state is S.NORMAL and m.transitions[-1].event == "E2"
    assert cmd.type is CommandType.TRANSLATE_AND_ROTATE


def test_normal_translates_in_drone_frame():
    """Normal moves along the drone's axes: forward = d cos(angle), right = d sin(angle)."""
    m = engaged()
    cmd = m.step(rel(1000.0, angle=20.0), STILL, 1.0)
    assert cmd.forward == pytest.approx(1000 * math.cos(math.radians(20)))
    assert cmd.right == pytest.approx(1000 * math.sin(math.radians(20)))
    assert cmd.target is Target.CURRENT


def test_e3_near_with_next_destination():
    """E3: near (< 0.5 m) and a valid next destination -> Intermediate_Rotation toward the next."""
    m = engaged()
    m.step(rel(600.0, next_angle=90.0), STILL, 1.0)
    assert m.state is S.NORMAL
    cmd = m.step(rel(499.0, next_angle=90.0), Velocity(0, 300), 1.1)
    assert m.state is S.INTERMEDIATE_ROTATION and m.transitions[-1].event == "E3"
    assert cmd.target is Target.NEXT and cmd.heading_error == pytest.approx(90.0)
    assert cmd.type is CommandType.TRANSLATE_AND_ROTATE and cmd.forward == pytest.approx(499.0)


def test_no_e3_without_next_or_with_hold():
    """No next destination (or a hold time here) keeps Normal near the destination."""
    m = engaged()
    m.step(rel(400.0), Velocity(0, 300), 1.0)
    assert m.state is S.NORMAL
    m.step(rel(400.0, next_angle=90.0, hold=2.0), Velocity(0, 300), 1.1)
    assert m.state is S.NORMAL


def test_e4_aligned_with_next_destination():
    """E4: in Intermediate_Rotation, aligned with the next destination -> In_Destination."""
    m = engaged(state=S.INTERMEDIATE_ROTATION)
    m.step(rel(300.0, next_angle=45.0), STILL, 1.0)
    assert m.state is S.INTERMEDIATE_ROTATION
    cmd = m.step(rel(300.0, next_angle=2.0), STILL, 1.2)
    assert m.state is S.IN_DESTINATION and m.transitions[-1].event == "E4"
    assert cmd.reached


def test_e5_deleted_then_e6_wake_up():
    """E5: the destination deleted (the monitor reports the route changed) -> Waiting; E6: wake-up -> Normal."""
    m = engaged(state=S.INTERMEDIATE_ROTATION)
    m.step(rel(300.0, next_angle=0.0), STILL, 1.0)
    assert m.state is S.IN_DESTINATION and m.reported
    m.on_decision(MonitorDecision(engaged=True, wake_up=True), 1.03)
    events = [t.event for t in m.transitions[-2:]]
    assert events == ["E5", "E6"] and m.state is S.NORMAL


def test_e5_when_plan_empty_waits_disengaged():
    """After the last destination the monitor disengages: E5 to Waiting, and no more commands."""
    m = engaged()
    m.step(rel(10.0), STILL, 1.0)                # settled over it: reported at once
    assert m.state is S.IN_DESTINATION and m.reported
    m.on_decision(MonitorDecision(engaged=False), 1.03)
    assert m.state is S.WAITING and m.transitions[-1].event == "E5"
    assert m.step(rel(50.0), STILL, 1.06) is None


def test_waiting_hovers_until_woken():
    """Waiting publishes hover and ignores the route until the wake-up."""
    m = engaged(state=S.WAITING)
    cmd = m.step(rel(2000.0, angle=90.0), STILL, 1.0)
    assert m.state is S.WAITING and cmd.type is CommandType.HOVER
    m.on_decision(MonitorDecision(engaged=True, wake_up=False), 1.1)
    assert m.state is S.WAITING
    m.on_decision(MonitorDecision(engaged=True, wake_up=True), 1.2)
    assert m.state is S.NORMAL and m.transitions[-1].event == "E6"


def test_e7_final_range_and_low_velocity():
    """E7: last destination, within the final range and slow -> In_Destination."""
    m = engaged()
    m.step(rel(CFG.final_mm - 1), Velocity(CFG.low_velocity_mm_s + 10, 0), 1.0)
    assert m.state is S.NORMAL                           # too fast
    m.step(rel(CFG.final_mm + 1), STILL, 1.1)
    assert m.state is S.NORMAL                           # too far
    cmd = m.step(rel(CFG.final_mm - 1), Velocity(10, 0), 1.2)
    assert m.state is S.IN_DESTINATION and m.transitions[-1].event == "E7"
    assert not cmd.reached                               # not yet settled over it
    assert m.step(rel(10.0), STILL, 1.3).reached


def test_last_destination_reported_once_settled():
    """The last destination is reported (the landing follows) only once the drone is within
    settle_mm of it and slow, or settle_max_s after its hold at the latest."""
    m = engaged()
    assert not m.step(rel(50.0, hold=1.0), STILL, 1.0).reached
    assert m.state is S.IN_DESTINATION
    assert not m.step(rel(50.0, hold=1.0), STILL, 2.5).reached       # hold over, 50 mm off
    assert not m.step(rel(10.0, hold=1.0), Velocity(0, 200), 2.6).reached   # near, too fast
    assert m.step(rel(10.0, hold=1.0), STILL, 4.0).reached           # slowed down: settled
    late = engaged()
    late.step(rel(50.0), STILL, 1.0)
    assert not late.step(rel(50.0), STILL, 1.0 + CFG.settle_max_s - 0.1).reached
    assert late.step(rel(50.0), STILL, 1.0 + CFG.settle_max_s).reached    # never settled


def test_settling_counts_the_landing_brake():
    """Moving toward the point, the drone is settled where its braking will take it."""
    cfg = CFG
    toward = engaged()                 # 25 mm ahead (+Y, psi 0), moving at 25 mm/s toward it
    toward.step(rel(25.0), Velocity(0, 25.0), 1.0)
    assert toward.reported             # 25 - 25 x 0.43 = 14 mm < settle_mm
    away = engaged()
    away.step(rel(25.0), Velocity(0, -25.0), 1.0)
    assert not away.reported and cfg.landing_brake_s > 0


def test_seed_numbers_report_the_last_destination_at_once():
    """The seed's preset lands as soon as E7 holds (figure 5.1: no settling)."""
    m = engaged(CFG.seed())
    assert m.step(rel(200.0), Velocity(5, 0), 1.0).reached


def test_e7_seed_range_is_250_mm():
    """With the seed's numbers, isInDestinationRange is 0.25 m."""
    cfg = CFG.seed()
    m = engaged(cfg)
    m.step(rel(249.0), Velocity(5, 0), 1.0)
    assert m.state is S.IN_DESTINATION


def test_hold_time_delays_the_report():
    """A destination with hold seconds is reported reached only after holding that long."""
    m = engaged()
    cmd = m.step(rel(10.0, hold=2.0), STILL, 1.0)
    assert m.state is S.IN_DESTINATION and not cmd.reached
    assert cmd.type is CommandType.TRANSLATE                 # keeps station while holding
    assert not m.step(rel(10.0, hold=2.0), STILL, 2.9).reached
    assert m.step(rel(10.0, hold=2.0), STILL, 3.0).reached
    assert not m.step(rel(10.0, hold=2.0), STILL, 3.1).reached     # once


def test_monitor_hold_hovers_without_transitions():
    """A failsafe hold makes every state hover and freezes the transitions."""
    m = engaged()
    m.on_decision(MonitorDecision(engaged=True, hold=True), 1.0)
    cmd = m.step(rel(2000.0, angle=90.0), STILL, 1.1)
    assert cmd.type is CommandType.HOVER and m.state is S.NORMAL


def test_one_transition_per_activation():
    """E2 followed by E3 takes two activations, so every state is visible."""
    m = engaged(state=S.NORMAL_ROTATION)
    m.step(rel(400.0, angle=1.0, next_angle=50.0), STILL, 1.0)
    assert m.state is S.NORMAL
    m.step(rel(400.0, angle=1.0, next_angle=50.0), STILL, 1.1)
    assert m.state is S.INTERMEDIATE_ROTATION

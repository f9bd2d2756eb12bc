"""Command: the autopilot state machine of the seed's figure 5.1 (five states, events E1-E7).

* E1 Normal -> Normal_Rotation: ``|angleDifference| > 30 deg`` and not near (>= 0.5 m).
* E2 Normal_Rotation -> Normal: aligned (``|angleDifference| <= aligned_deg``, the seed's "== 0").
* E3 Normal -> Intermediate_Rotation: near (< 0.5 m) and a valid next destination (and no hold
  time at the current one: a destination with ``hold`` is flown like a final one).
* E4 Intermediate_Rotation -> In_Destination: aligned with the next destination.
* E5 In_Destination -> Waiting: the destination was deleted (the route changed).
* E6 Waiting -> Normal: the monitor's wake-up.
* E7 Normal -> In_Destination: in the final range and low velocity.
* At the last destination (ours), In_Destination reports it reached (the landing follows) only
  once its hold is over *and* the drone has settled over it: within ``settle_mm`` of the
  (upwind) point at a smoothed speed under ``settle_mm_s``, or ``settle_max_s`` after the hold
  at the latest. The landing cannot correct: what is off when it starts stays off.
* RETURN (ours): a failsafe's return replaced the route: from any state to Waiting (then E6).

In Normal the drone translates toward the current destination (and turns toward it while not
near); in Normal_Rotation it brakes and turns; in Intermediate_Rotation it keeps translating
toward the current destination while turning toward the next; In_Destination holds the
position for the destination's ``hold`` seconds, then reports it reached; Waiting hovers.
One transition at most per activation, so each is visible.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from ardrone_gcs.autopilot.config import AutopilotConfig
from ardrone_gcs.autopilot.datatypes import (
    CommandType, MonitorDecision, NavigationCommand, NavigationState as S, Relative,
    RelativeDifferences, Target, Velocity,
)
from ardrone_gcs.autopilot.diaspec.runtime import Context, Discover


@dataclass(frozen=True)
class Transition:
    """One state change: when, which event, from which state to which."""

    t: float
    event: str
    source: S
    target: S


class StateMachine:
    """The pure state machine; time is an argument."""

    def __init__(self, cfg: AutopilotConfig) -> None:
        self.cfg = cfg
        self.state = S.WAITING
        self.engaged = False
        self.hold = False
        self.tick = 0
        self.entered = 0.0
        self.reported = False
        self.transitions: list[Transition] = []
        self._v = (0.0, 0.0)                 # smoothed velocity (settle_tau_s), world mm/s
        self._v_t: float | None = None

    def _go(self, now: float, event: str, target: S) -> None:
        self.transitions.append(Transition(now, event, self.state, target))
        del self.transitions[:-50]
        self.state = target
        self.entered = now
        self.reported = False

    def on_decision(self, d: MonitorDecision, now: float) -> None:
        """The monitor engages (starts in Normal), disengages, holds, or wakes the machine up."""
        if d.engaged and not self.engaged:
            self._go(now, "ON", S.NORMAL)
        elif d.engaged and d.go_back:
            # a failsafe's return replaces the route: wait (hover) for the new route, which
            # wakes the machine up at the next decision (E6), this cycle's differences being
            # those of the old route
            self._go(now, "RETURN", S.WAITING)
        self.engaged = d.engaged
        self.hold = d.hold
        if self.state is S.IN_DESTINATION and self.reported and (d.wake_up or not d.engaged):
            self._go(now, "E5", S.WAITING)
        if self.state is S.WAITING and d.wake_up and d.engaged:
            self._go(now, "E6", S.NORMAL)

    def step(self, rel: RelativeDifferences, vel: Velocity, now: float,
             wind: Velocity | None = None, psi_deg: float = 0.0) -> NavigationCommand | None:
        """One activation: maybe a transition, then the command of the (new) state.

        ``wind`` (world, mm/s): near the last destination the drone aims ``wind *
        landing_drift_s`` upwind of it, so that the landing's drift brings it back.
        """
        if not self.engaged:
            return None
        self.tick += 1
        cfg = self.cfg
        self._smooth(vel, now)
        if wind is not None and rel.current_valid and not rel.next_valid \
                and rel.current.distance < cfg.near_mm and cfg.landing_drift_s > 0:
            # the landing's drift: the wind's, and the hover's own (optical-flow bias; only
            # beyond the estimator's noise floor, hover_drift_min_mm_s)
            dvx, dvy = dead_band(vel.drift_vx, vel.drift_vy, cfg.hover_drift_min_mm_s)
            total = Velocity(wind.vx + dvx * cfg.hover_drift_s / cfg.landing_drift_s,
                             wind.vy + dvy * cfg.hover_drift_s / cfg.landing_drift_s)
            rel = upwind(rel, total, psi_deg, cfg.landing_drift_s)
        cur, nxt = rel.current, rel.next
        if self.hold:
            return self._command(self.state, CommandType.HOVER, rel, Target.NONE)
        if not rel.current_valid:
            if self.state is not S.WAITING and self.state is not S.IN_DESTINATION:
                self._go(now, "EMPTY", S.WAITING)
            return self._command(self.state, CommandType.HOVER, rel, Target.NONE)
        near = cur.distance < cfg.near_mm
        stop_here = not rel.next_valid or rel.hold > 0
        low_velocity = math.hypot(vel.vx, vel.vy) < cfg.low_velocity_mm_s
        if self.state is S.NORMAL:
            if abs(cur.angle) > cfg.heading_threshold_deg and not near:
                self._go(now, "E1", S.NORMAL_ROTATION)
            elif near and not stop_here:
                self._go(now, "E3", S.INTERMEDIATE_ROTATION)
            elif stop_here and cur.distance < cfg.final_mm and low_velocity:
                self._go(now, "E7", S.IN_DESTINATION)
        elif self.state is S.NORMAL_ROTATION:
            if abs(cur.angle) <= cfg.aligned_deg:
                self._go(now, "E2", S.NORMAL)
        elif self.state is S.INTERMEDIATE_ROTATION:
            if abs(nxt.angle) <= cfg.aligned_deg:
                self._go(now, "E4", S.IN_DESTINATION)
        state = self.state
        if state is S.NORMAL:
            target = Target.CURRENT if not near else Target.NONE
            return self._command(state, CommandType.TRANSLATE_AND_ROTATE, rel, target)
        if state is S.NORMAL_ROTATION:
            return self._command(state, CommandType.ROTATE, rel, Target.CURRENT, brake=True)
        if state is S.INTERMEDIATE_ROTATION:
            return self._command(state, CommandType.TRANSLATE_AND_ROTATE, rel, Target.NEXT)
        if state is S.IN_DESTINATION:
            waited = now - self.entered - rel.hold
            reached = not self.reported and waited >= 0.0
            if reached and not rel.next_valid and waited < cfg.settle_max_s:
                reached = self._settled(cur, psi_deg)
            self.reported = self.reported or reached
            return self._command(state, CommandType.TRANSLATE, rel, Target.NONE, reached=reached)
        return self._command(state, CommandType.HOVER, rel, Target.NONE)

    def _settled(self, cur: Relative, psi_deg: float) -> bool:
        """Slow, and where the landing's braking (``landing_brake_s`` of the present velocity)
        takes the drone is within ``settle_mm`` of the (upwind) point."""
        vx, vy = self._v
        if math.hypot(vx, vy) >= self.cfg.settle_mm_s:
            return False
        rad = math.radians(cur.angle + psi_deg)              # world bearing to the point
        dx, dy = cur.distance * math.sin(rad), cur.distance * math.cos(rad)
        b = self.cfg.landing_brake_s
        return math.hypot(dx - vx * b, dy - vy * b) < self.cfg.settle_mm

    def _smooth(self, vel: Velocity, now: float) -> None:
        """Low-pass the measured velocity (its noise is tens of mm/s from picture to picture)."""
        dt = 0.0 if self._v_t is None else max(0.0, min(0.2, now - self._v_t))
        self._v_t = now
        g = 1.0 - math.exp(-dt / self.cfg.settle_tau_s) if dt > 0 else 1.0
        self._v = (self._v[0] + (vel.vx - self._v[0]) * g, self._v[1] + (vel.vy - self._v[1]) * g)

    def _command(self, state: S, kind: CommandType, rel: RelativeDifferences, target: Target,
                 brake: bool = False, reached: bool = False) -> NavigationCommand:
        cur = rel.current
        rad = math.radians(cur.angle)
        heading = {Target.CURRENT: cur.angle, Target.NEXT: rel.next.angle}.get(target, 0.0)
        valid = rel.current_valid
        return NavigationCommand(
            state=state, type=kind, target=target,
            forward=cur.distance * math.cos(rad) if valid else 0.0,
            right=cur.distance * math.sin(rad) if valid else 0.0,
            vertical=cur.dz if valid else 0.0,
            heading_error=heading, brake=brake, reached=reached, tick=self.tick,
        )


def dead_band(x: float, y: float, floor: float) -> tuple[float, float]:
    """The vector (x, y) shortened by ``floor`` (zero when shorter)."""
    n = math.hypot(x, y)
    if n <= floor:
        return 0.0, 0.0
    return x * (n - floor) / n, y * (n - floor) / n


def upwind(rel: RelativeDifferences, wind: Velocity, psi_deg: float, drift_s: float) -> RelativeDifferences:
    """The current destination moved by ``-wind * drift_s`` (world), seen from the nose."""
    cur = rel.current
    rad = math.radians(cur.angle)
    fwd, right = cur.distance * math.cos(rad), cur.distance * math.sin(rad)
    ox, oy = -wind.vx * drift_s, -wind.vy * drift_s
    s, c = math.sin(math.radians(psi_deg)), math.cos(math.radians(psi_deg))
    fwd, right = fwd + ox * s + oy * c, right + ox * c - oy * s
    moved = Relative(math.hypot(fwd, right), math.degrees(math.atan2(right, fwd)), cur.dz)
    return replace(rel, current=moved)


class Command(Context):
    """The state machine as a context: stores the monitor's decision, steps on each position."""

    spec_name = "Command"

    def __init__(self, cfg: AutopilotConfig) -> None:
        self.machine = StateMachine(cfg)

    def on_drone_monitor(self, decision: MonitorDecision, discover: Discover) -> None:
        self.machine.on_decision(decision, discover.now)

    def on_angle_difference(self, rel: RelativeDifferences, discover: Discover) -> NavigationCommand | None:
        wind = discover.context("WindEstimate")
        psi = discover.source("psi", "Drone")
        return self.machine.step(rel, discover.source("velXYZ", "Drone"), discover.now, wind, psi)

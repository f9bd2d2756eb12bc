"""A simple kinematic drone for the autopilot's unit tests: first-order velocity, yaw rate, modes.

Velocities are relative to the air, odometry reports them over the ground (+ wind).
Not the simulator: no protocol, no sensors, perfect position unless told otherwise. Body
velocity follows ``K * tilt command`` with the lag ``tau`` (the autopilot's own model), yaw
follows the yaw-rate command, take-off and landing take ``transition_s``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ardrone_gcs.messages import Action, DroneCommand
from ardrone_gcs.position.current import CurrentData

LANDED, FLYING, HOVERING, TAKEOFF, LANDING = 2, 3, 4, 6, 8


@dataclass
class KinematicDrone:
    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0
    vx: float = 0.0
    vy: float = 0.0
    alt: float = 0.0
    mode: int = LANDED
    battery: int = 90
    emergency: bool = False
    tau: float = 1.72                # the autopilot's own model: tum_ardrone 1/c1
    k: float = 3638.0                # mm/s at full tilt: 17.5 m/s x sin 12 deg (tum c2)
    transition_s: float = 1.5
    wind: tuple[float, float] = (0.0, 0.0)
    fix: bool = True                 # tag fixes keep arriving
    fix_age: float | None = 0.0
    link_ok: bool = True
    t: float = 0.0
    _mode_t: float = 0.0
    _target: tuple[float, float] = (0.0, 0.0)   # body-frame steady-state speed (fwd, right)
    _yaw_rate: float = 0.0
    _hover: bool = True
    log: list[DroneCommand] = field(default_factory=list)

    def command(self, cmd: DroneCommand) -> None:
        self.log.append(cmd)
        if self.emergency:
            return
        if cmd.action is Action.TAKEOFF and self.mode == LANDED and self.battery >= 10:
            self.mode, self._mode_t = TAKEOFF, self.t
        elif cmd.action is Action.LAND and self.mode in (FLYING, HOVERING, TAKEOFF):
            self.mode, self._mode_t = LANDING, self.t
        elif cmd.action is Action.HOVER or (cmd.action is None and cmd.motion is None):
            self._hover, self._target, self._yaw_rate = True, (0.0, 0.0), 0.0
        elif cmd.motion is not None:
            m = cmd.motion
            self._hover = False
            self._target = (-m.pitch * self.k, m.roll * self.k)
            self._yaw_rate = m.yaw * 100.0

    def advance(self, dt: float) -> None:
        self.t += dt
        if self.mode == TAKEOFF and self.t - self._mode_t >= self.transition_s:
            self.mode, self.alt = HOVERING, 1000.0
        if self.mode == LANDING and self.t - self._mode_t >= self.transition_s:
            self.mode, self.alt = LANDED, 0.0
        airborne = self.mode in (FLYING, HOVERING)
        if airborne and not self._hover:
            self.mode = FLYING
        if airborne:
            s, c = math.sin(math.radians(self.yaw)), math.cos(math.radians(self.yaw))
            fwd, right = self._target
            tx, ty = fwd * s + right * c, fwd * c - right * s
            tau = 0.5 if self._hover else self.tau
            self.vx += (tx - self.vx) * dt / tau
            self.vy += (ty - self.vy) * dt / tau
            self.yaw = (self.yaw + self._yaw_rate * dt + 180.0) % 360.0 - 180.0
            self.x += (self.vx + self.wind[0]) * dt
            self.y += (self.vy + self.wind[1]) * dt
        else:
            self.vx = self.vy = 0.0
        if self.fix and self.fix_age is not None:
            self.fix_age = 0.0
        elif self.fix_age is not None:
            self.fix_age += dt

    @property
    def ground(self) -> tuple[float, float]:
        """Velocity over the ground (what odometry measures): air velocity + wind."""
        if self.mode not in (FLYING, HOVERING):
            return (0.0, 0.0)
        return (self.vx + self.wind[0], self.vy + self.wind[1])

    def current(self) -> CurrentData:
        return CurrentData(
            battery_pct=self.battery, control_state=self.mode,
            flying=self.mode in (FLYING, HOVERING, TAKEOFF, LANDING), emergency=self.emergency,
            x=self.x, y=self.y, yaw_deg=self.yaw, altitude_mm=self.alt, vx=self.ground[0], vy=self.ground[1],
            fix_age_s=self.fix_age, sigma_xy_mm=10.0, sigma_yaw_deg=1.0,
            odometry_x=self.x, odometry_y=self.y, odometry_yaw_deg=self.yaw, link_ok=self.link_ok,
            time_s=self.t,
        )


def fly(autopilot, drone: KinematicDrone, seconds: float, dt: float = 0.03,
        until=None) -> float:
    """Step autopilot and drone together for ``seconds`` (or until ``until(drone)``); returns t."""
    end = drone.t + seconds
    while drone.t < end:
        drone.command(autopilot.step(drone.current(), drone.t))
        drone.advance(dt)
        if until is not None and until(drone):
            break
    return drone.t

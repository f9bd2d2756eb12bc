"""The simulated drone's rigid-body model: first-order responses to set-points, ground, wind.

The identified AR.Drone model (the seed's references) is a set of first-order lags: roll and
pitch follow their set-point with tau ~0.14 s, the yaw rate with ~0.04 s, the climb rate with
~1.25 s, and the horizontal speed (relative to the air) follows ``speed_per_deg x tilt`` with
~1.7 s. ``speed_per_deg`` is our choice: 2500/12 mm/s per degree, so that the indoor full tilt
of 12 deg gives a steady 2.5 m/s, a plausible figure for the AR.Drone 1.0 indoors.

Each lag is integrated exactly for a piecewise-constant set-point (x += (target - x) *
(1 - exp(-dt / tau))), so the step responses hold for any ``dt``. With the motors off the body
falls under gravity and stops on the floor. Wind moves the air: ground velocity = air velocity
+ wind. Units: mm, mm/s, degrees; heading 0 = nose along world +Y, clockwise positive.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

GRAVITY_MM_S2 = 9806.65


@dataclass(frozen=True, slots=True)
class DynamicsParams:
    """The constants of the model (defaults: the identified AR.Drone 1.0 values)."""

    tau_tilt_s: float = 0.14
    tau_yaw_s: float = 0.04
    tau_speed_s: float = 1.7
    tau_climb_s: float = 1.25
    speed_per_deg: float = 2500.0 / 12.0      # mm/s of steady air speed per degree of tilt
    drag_tau_s: float = 1.7                   # horizontal speed decay with the motors off


@dataclass(frozen=True, slots=True)
class Setpoint:
    """What the firmware's inner loops ask of the body for the next step."""

    motors: bool = False
    roll_deg: float = 0.0         # + = right side down (moves right)
    pitch_deg: float = 0.0        # - = nose down (moves forward)
    yaw_rate_deg_s: float = 0.0   # + = clockwise seen from above
    vz_mm_s: float = 0.0          # + = up


@dataclass(frozen=True, slots=True)
class Body:
    """The true state of the drone: world position and velocities, attitude, rates."""

    x: float = 0.0
    y: float = 0.0
    z: float = 0.0                # altitude of the body over the floor, mm
    air_vx: float = 0.0           # velocity relative to the air, world frame, mm/s
    air_vy: float = 0.0
    vx: float = 0.0               # velocity over the ground, world frame, mm/s
    vy: float = 0.0
    vz: float = 0.0
    yaw_deg: float = 0.0
    yaw_rate_deg_s: float = 0.0
    roll_deg: float = 0.0
    pitch_deg: float = 0.0
    on_ground: bool = True

    def body_velocity(self) -> tuple[float, float]:
        """Ground velocity in the body frame: (forward, right) in mm/s."""
        return world_to_body(self.vx, self.vy, self.yaw_deg)


def world_to_body(vx: float, vy: float, yaw_deg: float) -> tuple[float, float]:
    """A world-frame vector as (forward, right) components for a heading ``yaw_deg``."""
    s, c = math.sin(math.radians(yaw_deg)), math.cos(math.radians(yaw_deg))
    return (vx * s + vy * c, vx * c - vy * s)


def body_to_world(forward: float, right: float, yaw_deg: float) -> tuple[float, float]:
    """A (forward, right) body-frame vector in world X, Y for a heading ``yaw_deg``."""
    s, c = math.sin(math.radians(yaw_deg)), math.cos(math.radians(yaw_deg))
    return (forward * s + right * c, forward * c - right * s)


def _lag(value: float, target: float, dt: float, tau: float) -> float:
    return target + (value - target) * math.exp(-dt / tau)


def wrap_deg(angle: float) -> float:
    """An angle in degrees folded into (-180, 180]."""
    a = math.fmod(angle + 180.0, 360.0)
    if a <= 0:
        a += 360.0
    return a - 180.0


def step(body: Body, sp: Setpoint, dt: float, params: DynamicsParams,
         wind: tuple[float, float] = (0.0, 0.0)) -> Body:
    """The body ``dt`` seconds later under set-point ``sp`` and ``wind`` (mm/s, world)."""
    if dt <= 0:
        return body
    if body.on_ground and not (sp.motors and sp.vz_mm_s > 0):
        # resting on the floor: nothing moves (the motors may idle at zero climb)
        return replace(body, z=0.0, air_vx=0.0, air_vy=0.0, vx=0.0, vy=0.0, vz=0.0,
                       yaw_rate_deg_s=0.0, roll_deg=0.0, pitch_deg=0.0, on_ground=True)
    if sp.motors:
        roll = _lag(body.roll_deg, sp.roll_deg, dt, params.tau_tilt_s)
        pitch = _lag(body.pitch_deg, sp.pitch_deg, dt, params.tau_tilt_s)
        rate = _lag(body.yaw_rate_deg_s, sp.yaw_rate_deg_s, dt, params.tau_yaw_s)
        # the speed follows the tilt of this step (the tilt lag is much the faster one)
        fwd_t = -params.speed_per_deg * 0.5 * (pitch + body.pitch_deg)
        right_t = params.speed_per_deg * 0.5 * (roll + body.roll_deg)
        tx, ty = body_to_world(fwd_t, right_t, body.yaw_deg)
        air_vx = _lag(body.air_vx, tx, dt, params.tau_speed_s)
        air_vy = _lag(body.air_vy, ty, dt, params.tau_speed_s)
        vz = _lag(body.vz, sp.vz_mm_s, dt, params.tau_climb_s)
    else:
        roll = _lag(body.roll_deg, 0.0, dt, params.tau_tilt_s)
        pitch = _lag(body.pitch_deg, 0.0, dt, params.tau_tilt_s)
        rate = _lag(body.yaw_rate_deg_s, 0.0, dt, params.tau_yaw_s)
        air_vx = _lag(body.air_vx, 0.0, dt, params.drag_tau_s)
        air_vy = _lag(body.air_vy, 0.0, dt, params.drag_tau_s)
        vz = body.vz - GRAVITY_MM_S2 * dt
    vx, vy = air_vx + wind[0], air_vy + wind[1]
    x = body.x + 0.5 * (body.vx + vx) * dt
    y = body.y + 0.5 * (body.vy + vy) * dt
    z = body.z + 0.5 * (body.vz + vz) * dt
    yaw = wrap_deg(body.yaw_deg + 0.5 * (body.yaw_rate_deg_s + rate) * dt)
    if z <= 0.0:
        # touching the floor: the floor stops the fall and holds the drone
        return replace(body, x=x, y=y, z=0.0, air_vx=0.0, air_vy=0.0, vx=0.0, vy=0.0, vz=0.0,
                       yaw_deg=yaw, yaw_rate_deg_s=0.0, roll_deg=0.0, pitch_deg=0.0,
                       on_ground=True)
    return Body(x=x, y=y, z=z, air_vx=air_vx, air_vy=air_vy, vx=vx, vy=vy, vz=vz, yaw_deg=yaw,
                yaw_rate_deg_s=rate, roll_deg=roll, pitch_deg=pitch, on_ground=False)

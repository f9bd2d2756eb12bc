"""The simulated drone's rigid-body model: first-order responses to set-points, ground, wind.

The model is the one Engel, Sturm and Cremers identified from flight data of the AR.Drone
("Camera-Based Navigation of a Low-Cost Quadrocopter", IROS 2012; "Scale-Aware Navigation of a
Low-Cost Quadrocopter with a Monocular Camera", RAS 2014, section on the state prediction), as
its published EKF (tum-vision/tum_ardrone) runs it. Every lag is first order::

    d roll/dt  = c3 (roll_ref - roll)        d yaw_rate/dt = c5 (c6 u_yaw - yaw_rate)
    d v/dt     = c1 (c2 f(roll, pitch) - v)  d vz/dt       = c7 (c8 u_gaz (x2 if < 0) - vz)

with f the horizontal component of the thrust direction (forward -sin(pitch), right
sin(roll) cos(pitch)) and the constants of its parameter file, ``cfg/StateestimationParams.cfg``
lines 33-40 (commit 12f59835): c1 = 0.58 1/s, c2 = 17.5 m/s, c3 = 7 1/s, c4 = 24 deg (x the
command, clamped to +-0.5, i.e. 12 deg), c5 = 25 1/s, c6 = 90 deg/s, c7 = 0.8 1/s, c8 = 0.6 m/s.
(The constructor of ``src/stateestimation/DroneKalmanFilter.cpp`` holds older values, c1 = 0.58,
c2 = 17.8, c3 = 10, c4 = 35, c5 = 10, c6 = 25, c7 = 1.4, c8 = 1.0, which the parameter file's
defaults replace at start-up: we take the parameter file, the values the published system flies.)

Hence tau_tilt = 1/c3 = 0.143 s, tau_yaw = 1/c5 = 0.04 s, tau_speed = 1/c1 = 1.72 s,
tau_climb = 1/c7 = 1.25 s; the steady air speed is c2 sin(tilt) = 305 mm/s per degree at small
tilt (the first builds guessed 208); the climb rate 0.6 m/s per unit of gaz up and 1.2 m/s down
(scaled here to the firmware's ``control:control_vz_max``, whose SDK default 700 mm/s is what
the fit was flown with: 0.857 and 1.714 x vz_max); the yaw rate c6 = 90 deg/s per unit command,
0.9 x the SDK default ``control:control_yaw`` of 100 deg/s.

Each lag is integrated exactly for a piecewise-constant set-point (x += (target - x) *
(1 - exp(-dt / tau))), so the step responses hold for any ``dt``. With the motors off the body
falls under gravity and stops on the floor. Wind moves the air: ground velocity = air velocity
+ wind. Units: mm, mm/s, degrees; heading 0 = nose along world +Y, clockwise positive.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

GRAVITY_MM_S2 = 9806.65


#: tum_ardrone cfg/StateestimationParams.cfg, lines 33-40 (see the module text)
TUM_C1, TUM_C2_MM_S, TUM_C3, TUM_C5, TUM_C6_DEG_S, TUM_C7, TUM_C8_MM_S = 0.58, 17500.0, 7.0, 25.0, 90.0, 0.8, 600.0
#: the SDK 1.x defaults the identification was flown with (control:control_vz_max, control_yaw)
SDK_VZ_MAX_MM_S, SDK_YAW_DEG_S = 700.0, 100.0
_SIN_1DEG = math.sin(math.radians(1.0))


@dataclass(frozen=True, slots=True)
class DynamicsParams:
    """The constants of the model (defaults: the published identification; the scenario's
    ``dynamics:`` section overrides any of them by name)."""

    tau_tilt_s: float = 1.0 / TUM_C3          # 0.143 s, tum_ardrone c3
    tau_yaw_s: float = 1.0 / TUM_C5           # 0.040 s, c5
    tau_speed_s: float = 1.0 / TUM_C1         # 1.724 s, c1
    tau_climb_s: float = 1.0 / TUM_C7         # 1.250 s, c7
    speed_per_deg_mm_s: float = TUM_C2_MM_S * _SIN_1DEG   # 305.4 mm/s per degree (small tilt), c2
    climb_gain: float = TUM_C8_MM_S / SDK_VZ_MAX_MM_S     # 0.857 x vz_max per unit gaz up, c8
    descent_gain: float = 2 * TUM_C8_MM_S / SDK_VZ_MAX_MM_S  # 1.714 down: the fit's factor 2
    yaw_rate_gain: float = TUM_C6_DEG_S / SDK_YAW_DEG_S   # 0.9 x control_yaw per unit, c6
    #: horizontal drag with the motors off: no published figure; the fitted drag of the flying
    #: drone (1/c1) is the nearest measured one, so the same by default
    drag_tau_s: float = 1.0 / TUM_C1
    #: delays the published EKF compensates (DroneKalmanFilter.cpp, "assumed delays in ms"):
    #: control 100 ms = base_delayControl 50 ms + twice the 25 ms navdata ping it assumes; the
    #: link's own latency is the scenario's latency_ms, so the drone adds the base 50 ms
    command_delay_s: float = 0.050
    #: velocities and altitude lag the attitude by base_delayXYZ = 40 ms (same file)
    navdata_delay_s: float = 0.040
    #: a picture is ready base_delayVideo = 50 ms after the attitude of its instant (same file)
    video_delay_s: float = 0.050

    @property
    def speed_per_deg(self) -> float:
        """mm/s of steady air speed per degree of tilt at small tilt (the old name)."""
        return self.speed_per_deg_mm_s

    def steady_speed(self, tilt_deg: float) -> float:
        """The steady air speed (mm/s) at a held tilt: c2 sin(tilt), scaled to our constant."""
        return self.speed_per_deg_mm_s * math.sin(math.radians(tilt_deg)) / _SIN_1DEG


#: the first builds' guessed model (speed 2500/12 mm/s per degree, no delays), for comparison
GUESSED = DynamicsParams(tau_tilt_s=0.14, tau_yaw_s=0.04, tau_speed_s=1.7, tau_climb_s=1.25,
                         speed_per_deg_mm_s=2500.0 / 12.0, climb_gain=1.0, descent_gain=1.0,
                         yaw_rate_gain=1.0, drag_tau_s=1.7, command_delay_s=0.0,
                         navdata_delay_s=0.0, video_delay_s=0.0)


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


#: the slots' own setters, field by field (``_body``, ``moving_setpoint``)
_BODY_SET = tuple(Body.__dict__[f.name].__set__ for f in fields(Body))
_SETPOINT_SET = tuple(Setpoint.__dict__[f.name].__set__ for f in fields(Setpoint))


def _body(x: float, y: float, z: float, air_vx: float, air_vy: float, vx: float, vy: float,
          vz: float, yaw_deg: float, rate: float, roll: float, pitch: float, on_ground: bool,
          _new: Any = object.__new__, _s: tuple[Any, ...] = _BODY_SET) -> Body:
    """``Body(x, y, ...)`` (all 13 fields, in order) built 2-3x faster: a frozen dataclass's
    ``__init__`` sets each field through ``object.__setattr__`` (3.3 us for the 13 here, the
    largest single item of a control tick); the slots' setters do the same stores. The same
    frozen object, equal to the one ``Body(...)`` makes (``tests/sim/test_dynamics.py``)."""
    b = _new(Body)
    _s[0](b, x)
    _s[1](b, y)
    _s[2](b, z)
    _s[3](b, air_vx)
    _s[4](b, air_vy)
    _s[5](b, vx)
    _s[6](b, vy)
    _s[7](b, vz)
    _s[8](b, yaw_deg)
    _s[9](b, rate)
    _s[10](b, roll)
    _s[11](b, pitch)
    _s[12](b, on_ground)
    return b


def moving_setpoint(roll: float, pitch: float, rate: float, vz: float,
                    _new: Any = object.__new__, _s: tuple[Any, ...] = _SETPOINT_SET) -> Setpoint:
    """``Setpoint(True, roll, pitch, rate, vz)`` built as ``_body`` builds a Body (the
    firmware makes one every control tick in flight)."""
    sp = _new(Setpoint)
    _s[0](sp, True)
    _s[1](sp, roll)
    _s[2](sp, pitch)
    _s[3](sp, rate)
    _s[4](sp, vz)
    return sp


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


@dataclass(frozen=True, slots=True)
class Decays:
    """The factors exp(-dt / tau) of every lag for one step length (``decays``): a simulator
    stepping at a fixed ``dt`` computes them once instead of five exponentials a step."""

    dt: float
    tilt: float
    yaw: float
    speed: float
    climb: float
    drag: float
    thrust_mm_s: float            # speed_per_deg_mm_s / sin(1 deg): c2 in mm/s


def decays(params: DynamicsParams, dt: float) -> Decays:
    """The lag factors of ``params`` for steps of ``dt`` seconds."""
    return Decays(dt, math.exp(-dt / params.tau_tilt_s), math.exp(-dt / params.tau_yaw_s),
                  math.exp(-dt / params.tau_speed_s), math.exp(-dt / params.tau_climb_s),
                  math.exp(-dt / params.drag_tau_s), params.speed_per_deg_mm_s / _SIN_1DEG)


def step(body: Body, sp: Setpoint, dt: float, params: DynamicsParams,
         wind: tuple[float, float] = (0.0, 0.0), decay: Decays | None = None) -> Body:
    """The body ``dt`` seconds later under set-point ``sp`` and ``wind`` (mm/s, world).

    ``decay``: ``decays(params, dt)`` computed beforehand (the same numbers; computed here when
    not given or made for another ``dt``). Each lag is ``target + (value - target) * factor``
    with ``factor = exp(-dt / tau)``, the exact solution over the step (``_lag``).
    """
    if dt <= 0:
        return body
    if body.on_ground and not (sp.motors and sp.vz_mm_s > 0):
        # resting on the floor: nothing moves (the motors may idle at zero climb)
        # (``_body``: a frozen dataclass's own constructor costs ~2x more)
        #           x       y       z    air_vx air_vy vx   vy   vz   yaw_deg      rate roll pitch ground
        return _body(body.x, body.y, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, body.yaw_deg, 0.0, 0.0, 0.0, True)
    if decay is None or decay.dt != dt:
        decay = decays(params, dt)
    b_roll, b_pitch, b_rate = body.roll_deg, body.pitch_deg, body.yaw_rate_deg_s
    if sp.motors:
        k_tilt, t_roll, t_pitch, t_rate = decay.tilt, sp.roll_deg, sp.pitch_deg, sp.yaw_rate_deg_s
        roll = t_roll + (b_roll - t_roll) * k_tilt
        pitch = t_pitch + (b_pitch - t_pitch) * k_tilt
        rate = t_rate + (b_rate - t_rate) * decay.yaw
        # the speed follows the thrust's horizontal part at this step's mean tilt (tum_ardrone's
        # f: forward -sin(pitch), right sin(roll) cos(pitch))
        p_mid = math.radians(0.5 * (pitch + b_pitch))
        r_mid = math.radians(0.5 * (roll + b_roll))
        k = decay.thrust_mm_s
        fwd_t = -k * math.sin(p_mid)
        right_t = k * math.sin(r_mid) * math.cos(p_mid)
        yaw_r = math.radians(body.yaw_deg)                  # body_to_world, inlined
        sy, cy = math.sin(yaw_r), math.cos(yaw_r)
        tx, ty = fwd_t * sy + right_t * cy, fwd_t * cy - right_t * sy
        k_speed = decay.speed
        air_vx = tx + (body.air_vx - tx) * k_speed
        air_vy = ty + (body.air_vy - ty) * k_speed
        t_vz = sp.vz_mm_s
        vz = t_vz + (body.vz - t_vz) * decay.climb
    else:
        k_tilt, k_drag = decay.tilt, decay.drag
        roll = 0.0 + b_roll * k_tilt                     # _lag toward 0 (the 0.0 + keeps its
        pitch = 0.0 + b_pitch * k_tilt                   # signed zeros)
        rate = 0.0 + b_rate * decay.yaw
        air_vx = 0.0 + body.air_vx * k_drag
        air_vy = 0.0 + body.air_vy * k_drag
        vz = body.vz - GRAVITY_MM_S2 * dt
    vx, vy = air_vx + wind[0], air_vy + wind[1]
    x = body.x + 0.5 * (body.vx + vx) * dt
    y = body.y + 0.5 * (body.vy + vy) * dt
    z = body.z + 0.5 * (body.vz + vz) * dt
    yaw = wrap_deg(body.yaw_deg + 0.5 * (b_rate + rate) * dt)
    if z <= 0.0:
        # touching the floor: the floor stops the fall and holds the drone
        return _body(x, y, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, yaw, 0.0, 0.0, 0.0, True)
    return _body(x, y, z, air_vx, air_vy, vx, vy, vz, yaw, rate, roll, pitch, False)

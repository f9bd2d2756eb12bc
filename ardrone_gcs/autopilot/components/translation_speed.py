"""Translation Speed: the seed's acceleration limiter (figures 5.2, 5.3) and the tilt it needs.

Per drone axis (forward, right), with ``d`` the distance to the current destination along the
axis and ``v`` the drone's velocity along it:

* figure 5.2 (``seed_acceleration``): ``base = a_max * sign(d) * min(1, |d| / nearDistance)``,
  ``decrement = a_max * v / v_max``, ``a = base - decrement``. The seed writes
  ``if (distance < nearDistance)``; we read it as ``|d|`` (a destination behind is as near as
  one ahead), otherwise a far destination behind would ask an unbounded acceleration.
* figure 5.3 (``seed_stop_acceleration``), used in Normal_Rotation: ``a = -v / v_max * a_max``.
* the profile limiter (``profile_acceleration``, the default, "then better"): the velocity the
  drone should have at distance ``d`` so that it can still stop at ``profile_brake x a_max`` (capped by
  ``v_max`` and by ``gain * |d|`` at the very end), reached with a first-order velocity loop;
  the result is bounded by ``a_max``, and by ``2 a_max`` only when it opposes the current
  velocity (the seed: "accelerations above the max value are only permitted to stop the
  drone").

From acceleration to tilt command: a drag-free body tilted by theta accelerates at
``g * tan(theta)`` (``drag_free_tilt_deg``). The AR.Drone does not: its velocity follows the tilt
with a lag, ``dv/dt = (K * cmd - v) / tau`` (K = steady-state speed at full command, tau the
horizontal lag), so a zero tilt already decelerates it at ``v / tau``. We therefore use the
first-order model: to get ``a`` at velocity ``v``, command ``cmd = (v + tau * a) / K``
(``tilt_command``), clipped to ``max_tilt_cmd``. The seed's numbers (``AutopilotConfig.seed()``)
use ``cmd = tau * a / K`` instead (``tilt_model="rest"``): figure 5.2's velocity decrement and
figure 5.3's braking were tuned on a drone whose drag brakes too, and cancelling that drag
makes them too weak (the drone overshoots by metres).

The drag acts on the velocity through the air: in a wind ``w`` (``WindEstimate``, pulled) the
command is ``(v - w + tau * a) / K`` (``wind_feedforward``), so the drone leans into the wind
and holds a point without an integral term (which, wound up over the approach, made the hold
swing by +-50 mm; ``integral_gain`` is 0 by default). The profile limiter adds the profile's
own rate of change (``profile_feedforward``): without it the braking lagged the parabola by
``a x velocity_tau_s`` and the drone overshot its destinations by ~100 mm.
"""

from __future__ import annotations

import math
from dataclasses import replace

from ardrone_gcs.autopilot.config import AutopilotConfig
from ardrone_gcs.autopilot.datatypes import (CommandType, NavigationCommand, NavigationState,
                                             TranslationCommand, Velocity)
from ardrone_gcs.autopilot.diaspec.runtime import Context, Discover

G_MM_S2 = 9806.65


def seed_acceleration(distance: float, velocity: float, cfg: AutopilotConfig) -> float:
    """Figure 5.2 for one axis (mm, mm/s -> mm/s^2)."""
    base = math.copysign(cfg.max_acceleration, distance) if distance else 0.0
    if abs(distance) < cfg.near_distance_mm:
        base = cfg.max_acceleration * (distance / cfg.near_distance_mm)
    decrement = cfg.max_acceleration * (velocity / cfg.max_velocity)
    return base - decrement


def seed_stop_acceleration(velocity: float, cfg: AutopilotConfig) -> float:
    """Figure 5.3 for one axis: always against the velocity."""
    return (-velocity / cfg.max_velocity) * cfg.max_acceleration


def bound_acceleration(a: float, velocity: float, cfg: AutopilotConfig) -> float:
    """``a_max``, or ``2 a_max`` when braking (``a`` opposes ``velocity``)."""
    limit = cfg.max_acceleration * (2.0 if a * velocity < 0 else 1.0)
    return max(-limit, min(limit, a))


def profile_speed(distance: float, cfg: AutopilotConfig) -> float:
    """The signed velocity wanted at ``distance`` from the destination along one axis."""
    d = abs(distance)
    speed = min(cfg.max_velocity, math.sqrt(2.0 * cfg.profile_brake * cfg.max_acceleration * d),
                cfg.profile_gain * d)
    return math.copysign(speed, distance) if d else 0.0


def profile_slope(distance: float, cfg: AutopilotConfig) -> float:
    """d(profile speed)/d(distance) at ``distance`` (1/s): 0 at cruise, ``a / v`` on the
    braking parabola, ``profile_gain`` at the very end."""
    d = abs(distance)
    if d <= 0.0:
        return cfg.profile_gain
    parabola = math.sqrt(2.0 * cfg.profile_brake * cfg.max_acceleration * d)
    speed = min(cfg.max_velocity, parabola, cfg.profile_gain * d)
    if speed >= cfg.max_velocity:
        return 0.0
    if speed >= parabola:
        return cfg.profile_brake * cfg.max_acceleration / parabola
    return cfg.profile_gain


def profile_acceleration(distance: float, velocity: float, cfg: AutopilotConfig,
                         bias: float = 0.0) -> float:
    """The profile limiter for one axis (``bias``: the integral term's velocity, mm/s).

    With ``profile_feedforward`` the profile's own rate of change along the way,
    ``-slope(d) * velocity``, is added: a first-order loop alone lags a braking profile by
    ``a * velocity_tau_s`` (~100 mm/s at the end of the braking: the drone overshot the
    destination by ~100 mm), and at the very end the term damps the position loop.
    """
    a = (profile_speed(distance, cfg) + bias - velocity) / cfg.velocity_tau_s
    if cfg.profile_feedforward:
        a -= profile_slope(distance, cfg) * velocity
    return bound_acceleration(a, velocity, cfg)


def profile_stop_acceleration(velocity: float, cfg: AutopilotConfig) -> float:
    """The profile limiter's brake: velocity to zero, bounded like any braking."""
    return bound_acceleration(-velocity / cfg.velocity_tau_s, velocity, cfg)


def tilt_command(acceleration: float, velocity: float, cfg: AutopilotConfig,
                 wind: float = 0.0) -> float:
    """Tilt command fraction giving ``acceleration`` at ``velocity`` under the first-order model.

    The drag acts on the velocity through the air, ``velocity - wind`` (``wind``: the estimated
    wind along the same axis, mm/s; 0 without an estimate): at rest over the ground in a wind
    the drone must lean into it by ``wind / K`` to stay put.
    With ``tilt_model="rest"`` the velocity term is left out: the command gives ``acceleration``
    from rest and the drone's drag (``v / tau``) comes on top, as a drag-free reading of the
    seed's limiter (``a = K cmd / tau``, the analogue of ``g tan(theta)``) would have it.
    """
    v = velocity - wind if cfg.tilt_model == "lag" else 0.0
    cmd = (v + cfg.horizontal_tau_s * acceleration) / cfg.speed_per_tilt_mm_s
    return max(-cfg.max_tilt_cmd, min(cfg.max_tilt_cmd, cmd))


def drag_free_tilt_deg(acceleration: float) -> float:
    """The tilt (deg) at which a drag-free body accelerates at ``acceleration``: atan(a / g)."""
    return math.degrees(math.atan(acceleration / G_MM_S2))


def body_velocity(vel: Velocity, psi_deg: float) -> tuple[float, float]:
    """World velocity -> (forward, right) in the drone frame (psi clockwise from +Y)."""
    s, c = math.sin(math.radians(psi_deg)), math.cos(math.radians(psi_deg))
    return vel.vx * s + vel.vy * c, vel.vx * c - vel.vy * s


def body_to_world(forward: float, right: float, psi_deg: float) -> tuple[float, float]:
    """A drone-frame (forward, right) vector in world X, Y."""
    s, c = math.sin(math.radians(psi_deg)), math.cos(math.radians(psi_deg))
    return forward * s + right * c, forward * c - right * s


def translation(cmd: NavigationCommand, vel: Velocity, psi_deg: float, cfg: AutopilotConfig,
                bias: tuple[float, float] = (0.0, 0.0),
                wind: Velocity | None = None) -> TranslationCommand:
    """Accelerations and tilt commands for one navigation command.

    ``bias`` is the profile's integral velocity term in the drone frame (forward, right);
    ``wind`` the estimated wind (world), whose drag the tilt cancels (``wind_feedforward``).
    """
    if cmd.type is CommandType.HOVER:
        return TranslationCommand(type=cmd.type, tick=cmd.tick)
    v_fwd, v_right = body_velocity(vel, psi_deg)
    seed = cfg.limiter == "seed"
    if cmd.brake or cmd.type is CommandType.ROTATE:
        stop = seed_stop_acceleration if seed else profile_stop_acceleration
        a_fwd, a_right = stop(v_fwd, cfg), stop(v_right, cfg)
    else:
        if seed:
            a_fwd = seed_acceleration(cmd.forward, v_fwd, cfg)
            a_right = seed_acceleration(cmd.right, v_right, cfg)
        else:
            a_fwd = profile_acceleration(cmd.forward, v_fwd, cfg, bias[0])
            a_right = profile_acceleration(cmd.right, v_right, cfg, bias[1])
    climb = max(-cfg.max_gaz, min(cfg.max_gaz, cfg.vertical_gain * cmd.vertical / cfg.control_vz_mm_s))
    w_fwd, w_right = body_velocity(wind, psi_deg) if wind is not None and cfg.wind_feedforward \
        else (0.0, 0.0)
    return TranslationCommand(
        type=cmd.type,
        roll=tilt_command(a_right, v_right, cfg, w_right),  # + = bank right
        pitch=-tilt_command(a_fwd, v_fwd, cfg, w_fwd),      # - = nose down = forward
        gaz=climb,
        forward_acc=a_fwd,
        right_acc=a_right,
        tick=cmd.tick,
    )


class PositionIntegral:
    """The profile's integral term (world frame): removes the steady offset a wind leaves.

    Integrates the position error while within ``integral_near_mm`` of a destination the drone
    stops at, translating (not over the whole approach: the error of the braking there would
    wind it up and overshoot the destination; nor while passing an intermediate destination,
    whose error is the turn's); the velocity it adds, ``integral_gain * integral``, is
    bounded by ``integral_max_mm_s`` and kept while far (the wind does not stop between
    destinations).
    """

    def __init__(self, cfg: AutopilotConfig) -> None:
        self.cfg = cfg
        self.ix = self.iy = 0.0
        self.last_t: float | None = None

    def update(self, cmd: NavigationCommand, psi_deg: float, now: float) -> tuple[float, float]:
        """Integrate this command's error; returns the bias in the drone frame (forward, right)."""
        cfg = self.cfg
        dt = 0.0 if self.last_t is None else max(0.0, min(0.2, now - self.last_t))
        self.last_t = now
        moving = cmd.type in (CommandType.TRANSLATE, CommandType.TRANSLATE_AND_ROTATE) and not cmd.brake
        passing = cmd.state is NavigationState.INTERMEDIATE_ROTATION   # flown through, not held
        if moving and not passing and math.hypot(cmd.forward, cmd.right) < cfg.integral_near_mm:
            ex, ey = body_to_world(cmd.forward, cmd.right, psi_deg)
            limit = cfg.integral_max_mm_s / cfg.integral_gain if cfg.integral_gain else 0.0
            self.ix = max(-limit, min(limit, self.ix + ex * dt))
            self.iy = max(-limit, min(limit, self.iy + ey * dt))
        bx, by = cfg.integral_gain * self.ix, cfg.integral_gain * self.iy
        return body_velocity(Velocity(bx, by), psi_deg)


class TranslationSpeed(Context):
    """Activated by the state machine's command; pulls the velocity and the heading."""

    spec_name = "TranslationSpeed"

    def __init__(self, cfg: AutopilotConfig) -> None:
        self.cfg = cfg
        self.integral = PositionIntegral(cfg)
        self._slow: AutopilotConfig | None = None

    def on_command(self, cmd: NavigationCommand, discover: Discover) -> TranslationCommand:
        vel = discover.source("velXYZ", "Drone")
        psi = discover.source("psi", "Drone")
        dest = discover.source("currDest", "FlightRoute")
        cfg = self.cfg
        speed = float(getattr(dest, "speed", 0.0) or 0.0)
        if 0.0 < speed < cfg.max_velocity:       # a slower destination (a failsafe's return)
            if self._slow is None or self._slow.max_velocity != speed:
                self._slow = replace(cfg, max_velocity=speed)
            cfg = self._slow
        bias = self.integral.update(cmd, psi, discover.now) if cfg.limiter != "seed" else (0.0, 0.0)
        wind = discover.context("WindEstimate") if cfg.wind_feedforward else None
        return translation(cmd, vel, psi, cfg, bias, wind)

"""Wind Estimate: the wind, from the tilt the drone was commanded and the velocity it measures.

The horizontal model of Translation Speed says the air velocity follows ``K * tilt command``
with the lag ``tau``; the odometry measures the velocity over the ground, air + wind. So
``wind ~ measured - modelled air velocity``. The raw difference is low-passed (``wind_tau_s``)
and only learnt while the drone is slow (below ``wind_learn_mm_s``): at speed the odometry's
scale error would read as wind. The modelled air velocity answers the command of
``wind_model_lag_s`` ago (the command's transport, the tilt's lag and the navdata's delay):
without it every acceleration read as a wind of ``a x lag`` (~50 mm/s in calm air). Hover commands (the firmware's own braking, not modelled)
freeze the estimate. Command pulls it to hold the last destination upwind before landing.
"""

from __future__ import annotations

import math
from collections import deque

from ardrone_gcs.autopilot.components.translation_speed import body_to_world
from ardrone_gcs.autopilot.config import AutopilotConfig
from ardrone_gcs.autopilot.datatypes import CommandType, TranslationCommand, Velocity
from ardrone_gcs.autopilot.diaspec.runtime import Context, Discover


class WindObserver:
    """Pure observer; time is an argument."""

    def __init__(self, cfg: AutopilotConfig) -> None:
        self.cfg = cfg
        self.air: tuple[float, float] | None = None
        self.wind = (0.0, 0.0)
        self.last_t: float | None = None
        self._targets: deque[tuple[float, tuple[float, float]]] = deque()

    def update(self, cmd: TranslationCommand, vel: Velocity, psi_deg: float, now: float) -> None:
        cfg = self.cfg
        dt = 0.0 if self.last_t is None else max(0.0, min(0.2, now - self.last_t))
        self.last_t = now
        if cmd.type is CommandType.HOVER:
            self.air = None
            return
        if self.air is None:
            self.air = (vel.vx - self.wind[0], vel.vy - self.wind[1])
            self._targets.clear()
        k = cfg.speed_per_tilt_mm_s
        self._targets.append((now, body_to_world(-cmd.pitch * k, cmd.roll * k, psi_deg)))
        # the measured velocity answers the command of wind_model_lag_s ago
        while len(self._targets) > 1 and self._targets[1][0] <= now - cfg.wind_model_lag_s:
            self._targets.popleft()
        tx, ty = self._targets[0][1]
        f = 1.0 - math.exp(-dt / cfg.horizontal_tau_s) if dt > 0 else 0.0
        ax, ay = self.air[0] + (tx - self.air[0]) * f, self.air[1] + (ty - self.air[1]) * f
        self.air = (ax, ay)
        if math.hypot(vel.vx, vel.vy) < cfg.wind_learn_mm_s and dt > 0:
            g = 1.0 - math.exp(-dt / cfg.wind_tau_s)
            wx, wy = vel.vx - ax, vel.vy - ay
            self.wind = (self.wind[0] + (wx - self.wind[0]) * g, self.wind[1] + (wy - self.wind[1]) * g)

    def value(self) -> Velocity:
        return Velocity(self.wind[0], self.wind[1], 0.0)


class WindEstimate(Context):
    """Learns on every translation command (no publish); answers Command's pulls."""

    spec_name = "WindEstimate"

    def __init__(self, cfg: AutopilotConfig) -> None:
        self.observer = WindObserver(cfg)

    def on_translation_speed(self, cmd: TranslationCommand, discover: Discover) -> None:
        self.observer.update(cmd, discover.source("velXYZ", "Drone"), discover.source("psi", "Drone"),
                             discover.now)

    def get_value(self, discover: Discover) -> Velocity:
        return self.observer.value()

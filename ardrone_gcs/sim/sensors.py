"""The simulated drone's sensors as the real one reports them, with its faults.

- heading psi = true heading + a slow drift (``yaw_drift_deg_s``, integrated from boot) + noise;
- theta/phi = true pitch/roll + a small attitude bias that a flat trim (AT*FTRIM) removes;
- vx, vy in the body frame (forward, right) with the distance scale error ``odometry_scale``
  (0.87: 1.5 m flown reads as 1.3 m) and noise; vz up positive;
- ultrasound altitude, sampled at 25 Hz (``pic:ultrasound_freq`` 8) with noise, 0 on the floor.

Noise comes from a ``random.Random`` the caller seeds: the same seed gives the same readings.
"""

from __future__ import annotations

import random
from dataclasses import dataclass

from ardrone_gcs.sim.dynamics import Body, wrap_deg

ULTRASOUND_PERIOD_S = 1.0 / 25.0


@dataclass(frozen=True, slots=True)
class SensorParams:
    """The faults and noise levels of the sensors."""

    odometry_scale: float = 0.87
    yaw_drift_deg_s: float = 0.02
    psi_noise_deg: float = 0.05
    tilt_noise_deg: float = 0.05
    velocity_noise_mm_s: float = 15.0
    altitude_noise_mm: float = 4.0
    trim_bias_max_deg: float = 1.0


@dataclass(frozen=True, slots=True)
class Reading:
    """One set of measurements: the values of the demo option (units of the wire)."""

    theta_mdeg: float
    phi_mdeg: float
    psi_mdeg: float
    altitude_mm: int
    vx_mm_s: float
    vy_mm_s: float
    vz_mm_s: float


class Sensors:
    """Turns the true body into the drone's own, imperfect, measurements."""

    def __init__(self, params: SensorParams, rng: random.Random) -> None:
        self.params = params
        self._rng = rng
        self.drift_deg = 0.0
        b = params.trim_bias_max_deg
        self.bias_theta = rng.uniform(-b, b)
        self.bias_phi = rng.uniform(-b, b)
        self._altitude = 0.0
        self._next_echo = 0.0

    def flat_trim(self) -> None:
        """AT*FTRIM on a level floor: the attitude bias is learnt and removed."""
        self.bias_theta = 0.0
        self.bias_phi = 0.0

    def update(self, body: Body, now: float, dt: float) -> None:
        """Advance the drifts and the ultrasound sampler by one control tick."""
        self.drift_deg += self.params.yaw_drift_deg_s * dt
        if now >= self._next_echo:
            self._next_echo = now + ULTRASOUND_PERIOD_S
            if body.on_ground:
                self._altitude = 0.0
            else:
                self._altitude = max(0.0, body.z + self._rng.gauss(0.0, self.params.altitude_noise_mm))

    def read(self, body: Body) -> Reading:
        """The measurements a navdata packet carries now."""
        p, g = self.params, self._rng.gauss
        psi = wrap_deg(body.yaw_deg + self.drift_deg + g(0.0, p.psi_noise_deg))
        if body.on_ground:
            fwd = right = vz = 0.0
            theta = self.bias_theta
            phi = self.bias_phi
        else:
            f, r = body.body_velocity()
            fwd = f * p.odometry_scale + g(0.0, p.velocity_noise_mm_s)
            right = r * p.odometry_scale + g(0.0, p.velocity_noise_mm_s)
            vz = body.vz + g(0.0, p.velocity_noise_mm_s)
            theta = body.pitch_deg + self.bias_theta + g(0.0, p.tilt_noise_deg)
            phi = body.roll_deg + self.bias_phi + g(0.0, p.tilt_noise_deg)
        return Reading(theta_mdeg=theta * 1000.0, phi_mdeg=phi * 1000.0, psi_mdeg=psi * 1000.0,
                       altitude_mm=int(round(self._altitude)), vx_mm_s=fwd, vy_mm_s=right,
                       vz_mm_s=vz)

"""The simulated drone's sensors as the real one reports them, with its faults.

- heading psi = true heading + a slow drift (``yaw_drift_deg_s``, integrated from boot) + noise;
- theta/phi = true pitch/roll + a small attitude bias that a flat trim (AT*FTRIM) removes;
- vx, vy in the body frame (forward, right): the drone's optical-flow velocity over the floor
  (Bristeau et al. 2011, "The Navigation and Control technology inside the AR.Drone micro UAV",
  section IV: the vertical camera's flow, scaled by the ultrasound altitude), with its errors:
  a scale ``odometry_scale`` (0.87: the seed's 1.5 m flown that read as 1.3 m, thesis 2.2) that
  also changes with altitude (``odometry_scale_per_m`` per metre above 1 m), a slowly
  wandering bias (``hover_drift_mm_s``, an Ornstein-Uhlenbeck process of that sigma and a 20 s
  correlation time) and white noise growing with altitude and over texture-poor floors
  (``TEXTURE_QUALITY``). The firmware's hover brakes on this same estimate, so a bias makes the
  hovering drone drift at about -bias/scale (the real drone's hover holds the flow at zero, not a
  position: Bristeau 2011 section V). No published figure gives the bias, the altitude
  dependence or the texture factors: stated plausible values, each a scenario key;
- the velocities and the altitude are those of ``navdata_delay_s`` earlier than the attitude
  (the 40 ms tum_ardrone's EKF compensates, sim/dynamics.py); vz up positive;
- ultrasound altitude, sampled at 25 Hz (``pic:ultrasound_freq`` 8) with noise, 0 on the floor.

Noise comes from a ``random.Random`` the caller seeds: the same seed gives the same readings.
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass

from ardrone_gcs.sim.dynamics import Body, world_to_body, wrap_deg

ULTRASOUND_PERIOD_S = 1.0 / 25.0
FLOW_BIAS_TAU_S = 20.0            # correlation time of the flow bias (no source: plausible)
#: how well the optical flow sees each floor (1 = richly textured); noise / quality, bias /
#: quality. No published figure: plain (nearly uniform) floors are known to make the AR.Drone
#: drift (the manual asks for a textured floor), the factors are our plausible values
TEXTURE_QUALITY = {"plain": 0.5, "wood": 0.8, "carpet": 1.0, "photo-brick": 1.0,
                   "photo-grass": 1.0, "photo-gravel": 1.0}


@dataclass(frozen=True, slots=True)
class SensorParams:
    """The faults and noise levels of the sensors."""

    odometry_scale: float = 0.87
    odometry_scale_per_m: float = 0.03        # scale change per metre above 1 m (plausible)
    hover_drift_mm_s: float = 0.0             # sigma of the flow bias (no published figure: off)
    #: a constant part of the flow bias, (forward, right) mm/s (no published figure: off)
    flow_bias_mm_s: tuple[float, float] = (0.0, 0.0)
    texture_quality: float = 1.0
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
        self.flow_bias = (0.0, 0.0)           # (forward, right) mm/s
        self._bias_rng = random.Random(rng.random())

    def flat_trim(self) -> None:
        """AT*FTRIM on a level floor: the attitude bias is learnt and removed."""
        self.bias_theta = 0.0
        self.bias_phi = 0.0

    def update(self, body: Body, now: float, dt: float) -> None:
        """Advance the drifts and the ultrasound sampler by one control tick."""
        self.drift_deg += self.params.yaw_drift_deg_s * dt
        p = self.params
        if p.hover_drift_mm_s > 0:
            a = math.exp(-dt / FLOW_BIAS_TAU_S)
            b = p.hover_drift_mm_s / max(p.texture_quality, 0.05) * math.sqrt(1 - a * a)
            g = self._bias_rng.gauss
            self.flow_bias = (a * self.flow_bias[0] + b * g(0, 1), a * self.flow_bias[1] + b * g(0, 1))
        if now >= self._next_echo:
            self._next_echo = now + ULTRASOUND_PERIOD_S
            if body.on_ground:
                self._altitude = 0.0
            else:
                self._altitude = max(0.0, body.z + self._rng.gauss(0.0, self.params.altitude_noise_mm))

    def scale(self, altitude_mm: float) -> float:
        """The flow's distance scale at an altitude."""
        p = self.params
        return p.odometry_scale * (1.0 + p.odometry_scale_per_m * (altitude_mm - 1000.0) / 1000.0)

    def flow(self, body: Body, noisy: bool = True) -> tuple[float, float]:
        """The optical-flow velocity estimate (forward, right) mm/s the firmware works with."""
        if body.on_ground:
            return (0.0, 0.0)
        p = self.params
        f, r = world_to_body(body.vx, body.vy, body.yaw_deg)     # body.body_velocity()
        k = p.odometry_scale * (1.0 + p.odometry_scale_per_m * (body.z - 1000.0) / 1000.0)  # scale()
        c = p.flow_bias_mm_s
        fwd, right = f * k + self.flow_bias[0] + c[0], r * k + self.flow_bias[1] + c[1]
        if noisy and p.velocity_noise_mm_s > 0:
            sigma = p.velocity_noise_mm_s * max(body.z, 300.0) / 1000.0 / max(p.texture_quality, 0.05)
            fwd += self._rng.gauss(0.0, sigma)
            right += self._rng.gauss(0.0, sigma)
        return (fwd, right)

    def read(self, body: Body, late: Body | None = None) -> Reading:
        """The measurements a navdata packet carries now (``late``: the body of
        ``navdata_delay_s`` ago, for the velocities and the altitude)."""
        p, g = self.params, self._rng.gauss
        late = body if late is None else late
        psi = wrap_deg(body.yaw_deg + self.drift_deg + g(0.0, p.psi_noise_deg))
        if body.on_ground:
            fwd = right = vz = 0.0
            theta = self.bias_theta
            phi = self.bias_phi
        else:
            fwd, right = self.flow(late)
            vz = late.vz + g(0.0, p.velocity_noise_mm_s)
            theta = body.pitch_deg + self.bias_theta + g(0.0, p.tilt_noise_deg)
            phi = body.roll_deg + self.bias_phi + g(0.0, p.tilt_noise_deg)
        return Reading(theta_mdeg=theta * 1000.0, phi_mdeg=phi * 1000.0, psi_mdeg=psi * 1000.0,
                       altitude_mm=int(round(self._altitude)), vx_mm_s=fwd, vy_mm_s=right,
                       vz_mm_s=vz)

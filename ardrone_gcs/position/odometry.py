"""Dead reckoning from the navdata: one sample per navdata, integrated into a raw odometry pose.

The drone reports body-frame velocities (vx forward, vy right, mm/s) and its own heading psi
(clockwise from its own idea of north). Integrated with that heading they give the drone's own
odometry: distance under-read by its scale error, heading wandering with its yaw drift. The
position calculators correct both with tag fixes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from ardrone_gcs.position.current import EMERGENCY_BIT


@dataclass(frozen=True, slots=True)
class NavSample:
    """What the position layer uses of one navdata packet, in mm, mm/s, degrees, seconds."""

    t: float
    vx: float              # forward, body frame
    vy: float              # right, body frame
    vz: float
    psi_deg: float         # the drone's heading (its own reference)
    theta_deg: float       # pitch, < 0 nose down
    phi_deg: float         # roll, > 0 right side down
    altitude_mm: float
    battery_pct: int = 0
    ctrl_state: int = 0
    state: int = 0

    @property
    def emergency(self) -> bool:
        """True when the navdata state word has its emergency bit set."""
        return bool(self.state & EMERGENCY_BIT)


def sample_from_navdata(nav: Any, now: float) -> NavSample | None:
    """The sample of a decoded ``Navdata`` received at ``now`` (None without a demo option)."""
    demo = getattr(nav, "demo", None)
    if demo is None:
        return None
    return NavSample(
        t=float(now), vx=float(demo.vx_mm_s), vy=float(demo.vy_mm_s), vz=float(demo.vz_mm_s),
        psi_deg=float(demo.psi_mdeg) / 1000.0, theta_deg=float(demo.theta_mdeg) / 1000.0,
        phi_deg=float(demo.phi_mdeg) / 1000.0, altitude_mm=float(demo.altitude_mm),
        battery_pct=int(demo.battery_pct), ctrl_state=int(demo.ctrl_state), state=int(nav.state))


def body_to_world(vx_forward: float, vy_right: float, heading_deg: float) -> tuple[float, float]:
    """A body-frame vector (forward, right) as world (X, Y) for a heading clockwise from +Y."""
    h = math.radians(heading_deg)
    c, s = math.cos(h), math.sin(h)
    return (vy_right * c + vx_forward * s, -vy_right * s + vx_forward * c)


def mean_angle_deg(a: float, b: float) -> float:
    """The mid-angle of two headings in degrees, across the +-180 seam."""
    d = math.fmod(b - a + 540.0, 360.0) - 180.0
    return a + d / 2.0


def step_displacement(prev: NavSample, cur: NavSample) -> tuple[float, float]:
    """World displacement (X, Y) in the drone's own frame from ``prev`` to ``cur`` (trapezoid)."""
    dt = cur.t - prev.t
    heading = mean_angle_deg(prev.psi_deg, cur.psi_deg)
    dx, dy = body_to_world((prev.vx + cur.vx) / 2.0, (prev.vy + cur.vy) / 2.0, heading)
    return (dx * dt, dy * dt)


class Odometer:
    """The drone's raw odometry: integrates navdata samples, no correction at all."""

    def __init__(self, max_step_s: float = 0.5) -> None:
        self.x = 0.0
        self.y = 0.0
        self.last: NavSample | None = None
        self.max_step_s = max_step_s

    @property
    def yaw_deg(self) -> float:
        """The drone's own heading of the last sample (0 before any)."""
        return self.last.psi_deg if self.last is not None else 0.0

    def update(self, sample: NavSample) -> tuple[float, float]:
        """Integrate one sample; returns the displacement added (0, 0 for the first one)."""
        prev, self.last = self.last, sample
        if prev is None or not (0.0 < sample.t - prev.t <= self.max_step_s):
            return (0.0, 0.0)
        dx, dy = step_displacement(prev, sample)
        self.x += dx
        self.y += dy
        return (dx, dy)

"""Rotation Speed: the yaw command that turns the nose toward the current or next destination.

The drone takes a yaw *rate* (no angular inertia to manage, seed 5.3): positive turns right
(clockwise). Rate = ``yaw_gain * headingError``, bounded by ``max_yaw_rate_deg_s``, as a fraction
of the firmware's ``control_yaw`` (100 deg/s at command 1.0).
"""

from __future__ import annotations

from ardrone_gcs.autopilot.config import AutopilotConfig
from ardrone_gcs.autopilot.datatypes import NavigationCommand, RotationCommand, Target
from ardrone_gcs.autopilot.diaspec.runtime import Context, Discover


def yaw_rate_deg_s(heading_error_deg: float, cfg: AutopilotConfig) -> float:
    """The bounded proportional yaw rate for a heading error (deg -> deg/s)."""
    rate = cfg.yaw_gain * heading_error_deg
    return max(-cfg.max_yaw_rate_deg_s, min(cfg.max_yaw_rate_deg_s, rate))


def rotation(cmd: NavigationCommand, cfg: AutopilotConfig) -> RotationCommand:
    """Yaw command fraction toward the command's target (zero when there is none)."""
    if cmd.target is Target.NONE:
        return RotationCommand(yaw=0.0, tick=cmd.tick)
    return RotationCommand(yaw=yaw_rate_deg_s(cmd.heading_error, cfg) / cfg.control_yaw_deg_s,
                           tick=cmd.tick)


class RotationSpeed(Context):
    """Published on every command."""

    spec_name = "RotationSpeed"

    def __init__(self, cfg: AutopilotConfig) -> None:
        self.cfg = cfg

    def on_command(self, cmd: NavigationCommand, discover: Discover) -> RotationCommand:
        return rotation(cmd, self.cfg)

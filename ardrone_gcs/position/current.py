"""The drone's current data: one frozen snapshot that every layer above position/ reads."""

from __future__ import annotations

from dataclasses import dataclass

from ardrone_gcs.protocol.navdata import EMERGENCY_BIT, control_major
from ardrone_gcs.protocol.navdata import is_airborne as is_flying

__all__ = ["EMERGENCY_BIT", "CurrentData", "control_major", "is_flying", "unknown_current_data"]


@dataclass(frozen=True, slots=True)
class CurrentData:
    """Everything known about the drone at one instant (seed 4.3), in world units.

    ``x, y, yaw_deg`` are the corrected estimate (tags + odometry) in the tag table's frame;
    ``odometry_*`` the raw dead reckoning from the navdata alone, in the drone's own frame.
    ``vx, vy`` are world-frame velocities in mm/s (odometry scale applied). ``fix_age_s`` is
    None until a first tag fix was accepted. ``sigma_*`` are one-sigma uncertainties.
    """

    battery_pct: int
    control_state: int            # major ControlState value (raw ctrl_state >> 16)
    flying: bool
    emergency: bool
    x: float
    y: float
    yaw_deg: float
    altitude_mm: float
    vx: float
    vy: float
    fix_age_s: float | None
    sigma_xy_mm: float
    sigma_yaw_deg: float
    odometry_x: float
    odometry_y: float
    odometry_yaw_deg: float
    link_ok: bool
    # beyond the contract (defaults keep the contract's constructor working)
    vz: float = 0.0
    time_s: float = 0.0
    odometry_scale: float = 1.0
    #: the velocity the firmware's hover drifts at: the optical flow's bias the estimator learnt,
    #: as a world velocity (the hover holds the flow, not the position, at zero)
    hover_drift_vx: float = 0.0
    hover_drift_vy: float = 0.0
    fixes_accepted: int = 0
    fixes_rejected: int = 0
    navdata_age_s: float | None = None

    @property
    def xyz(self) -> tuple[float, float, float]:
        """Position as (x, y, altitude) in mm (the Drone device's XYZ source)."""
        return (self.x, self.y, self.altitude_mm)

    @property
    def has_fix(self) -> bool:
        """True once a tag fix anchored the estimate to the world frame."""
        return self.fix_age_s is not None


def unknown_current_data(now: float = 0.0) -> CurrentData:
    """The snapshot before any navdata arrived: zeros, no fix, link down, huge uncertainty."""
    return CurrentData(
        battery_pct=0, control_state=0, flying=False, emergency=False,
        x=0.0, y=0.0, yaw_deg=0.0, altitude_mm=0.0, vx=0.0, vy=0.0,
        fix_age_s=None, sigma_xy_mm=float("inf"), sigma_yaw_deg=float("inf"),
        odometry_x=0.0, odometry_y=0.0, odometry_yaw_deg=0.0, link_ok=False, time_s=now,
    )

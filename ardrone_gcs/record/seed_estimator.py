"""SeedEstimator: the thesis's position calculator behind the estimator interface (for replays).

``position.seed.SeedPositionCalculator`` has ``on_navdata`` and ``on_sightings`` but no
``current(now)``; this adapter adds it (a ``CurrentData`` from the seed's x, y, yaw and the last
navdata sample) so that a replay can run the seed's method through the same pipeline.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from ardrone_gcs.config import LINK_LOST_S
from ardrone_gcs.plan.tag_table import TagTable
from ardrone_gcs.position.current import CurrentData, control_major, is_flying, unknown_current_data
from ardrone_gcs.position.seed import SeedPositionCalculator
from ardrone_gcs.position.tagfix import SightingLike
from ardrone_gcs.position.tagwatch import MovedTag
from ardrone_gcs.protocol.navdata import Navdata


class SeedEstimator:
    """``on_navdata``, ``on_sightings`` (the fix replaces the position), ``current(now)``."""

    def __init__(self, table: TagTable | Mapping[int, tuple[float, float]],
                 link_timeout_s: float = LINK_LOST_S) -> None:
        self.link_timeout_s = link_timeout_s
        self.calc = SeedPositionCalculator(table)
        self.accepted = 0
        self.rejected = 0
        self.last_fix_t: float | None = None

    #: the seed never finds a tag moved (the interface's ``moved`` and ``revoked`` stay empty)
    moved: Mapping[int, MovedTag] = {}
    revoked: Sequence[tuple[MovedTag, int, float]] = ()

    def on_navdata(self, nav: Navdata, now: float) -> None:
        if not nav.checksum_ok:
            return
        self.calc.on_navdata(nav, now)

    def on_sightings(self, sightings: Sequence[SightingLike], nav_at_capture: Navdata | None,
                     t_capture: float, now: float) -> bool:
        """The seed fixes on the tag nearest the centre with the *latest* navdata (no delay model)."""
        ok = self.calc.on_sightings(sightings, nav_at_capture, t_capture, now)
        if ok:
            self.accepted += 1
            self.last_fix_t = now
        return ok

    def current(self, now: float) -> CurrentData:
        s = self.calc.last
        if s is None:
            return unknown_current_data(now)
        c = self.calc
        h = math.radians(c.yaw_deg)
        vx = s.vy * math.cos(h) + s.vx * math.sin(h)
        vy = -s.vy * math.sin(h) + s.vx * math.cos(h)
        odo = c.odometer
        return CurrentData(
            battery_pct=s.battery_pct, control_state=control_major(s.ctrl_state),
            flying=is_flying(s.ctrl_state), emergency=s.emergency,
            x=float(c.x), y=float(c.y), yaw_deg=float(c.yaw_deg), altitude_mm=s.altitude_mm,
            vx=vx, vy=vy, vz=s.vz,
            fix_age_s=None if self.last_fix_t is None else max(0.0, now - self.last_fix_t),
            sigma_xy_mm=float("nan"), sigma_yaw_deg=float("nan"),
            odometry_x=odo.x, odometry_y=odo.y, odometry_yaw_deg=odo.yaw_deg,
            link_ok=now - s.t <= self.link_timeout_s, time_s=now, fixes_accepted=self.accepted,
            navdata_age_s=now - s.t)

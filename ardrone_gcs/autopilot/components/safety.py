"""Safety: the failsafes, each named in the status the UI shows, and what each asks for.

* ``emergency``: the drone is in emergency: nothing else matters (the monitor disengages).
* ``battery_low``: land (the seed's Status Verifier verdict).
* ``navdata_lost``: hover; still lost after ``link_land_s``: land.
* ``no_fix``: flying and no tag fix yet: hover and wait; after ``no_fix_land_s`` in the air: land.
* ``fix_stale``: the last fix is older than ``fix_stale_s``: hover until one is younger than
  ``fix_fresh_s``; stale for ``stale_land_s``: land.
* ``geofence``: the position is outside the tag table's area by more than the margin: hover,
  then land after ``geofence_land_s``.
* ``pilot_stop``: the pilot's stop: hover while it is on.

A land request is latched until the drone is on the ground again. Each failsafe's action
(``AutopilotConfig.<name>_action``, set in the configuration's ``failsafes:`` section) is
``hover_land`` (hover, then land after its timer: the behaviour above), ``land`` (land as soon
as it fires) or ``return`` (tracker issue 19 flies back to the first waypoint; until then it
acts as ``hover_land``).
"""

from __future__ import annotations

from ardrone_gcs.autopilot.config import AutopilotConfig
from ardrone_gcs.autopilot.datatypes import DroneMode, Fix, Position, SafetyStatus
from ardrone_gcs.autopilot.diaspec.runtime import Context, Discover

AIRBORNE = (DroneMode.FLYING, DroneMode.HOVERING)
Bounds = tuple[float, float, float, float]


class Failsafes:
    """Pure failsafe logic; time is an argument."""

    def __init__(self, cfg: AutopilotConfig, geofence: Bounds | None = None) -> None:
        self.cfg = cfg
        self.geofence = geofence
        self.reset()

    def reset(self) -> None:
        """Forget every timer and latch."""
        self.airborne_since: float | None = None
        self.link_lost_since: float | None = None
        self.stale_since: float | None = None
        self.outside_since: float | None = None
        self.battery_since: float | None = None
        self.land_reason: str | None = None

    def outside(self, pos: Position) -> bool:
        """Beyond the tag table's bounds by more than the margin."""
        if self.geofence is None:
            return False
        x0, y0, x1, y1 = self.geofence
        m = self.cfg.geofence_margin_mm
        return not (x0 - m <= pos.x <= x1 + m and y0 - m <= pos.y <= y1 + m)

    def evaluate(self, now: float, mode: DroneMode, fix: Fix, pos: Position,
                 pilot_stop: bool, battery_low: bool) -> SafetyStatus:
        cfg = self.cfg
        if mode is DroneMode.EMERGENCY:
            self.reset()
            return SafetyStatus(failsafes=["emergency"])
        active: list[str] = []
        hover = False
        land = False
        airborne = mode in AIRBORNE
        if airborne and self.airborne_since is None:
            self.airborne_since = now
        if mode is DroneMode.LANDED:
            self.airborne_since = None
            self.land_reason = None
        if battery_low:
            self.battery_since = now if self.battery_since is None else self.battery_since
            active.append("battery_low")
            hover = hover or cfg.battery_low_action != "land"
            land = self._due(cfg.battery_low_action, now, self.battery_since, cfg.battery_land_s)
        else:
            self.battery_since = None
        if not fix.link_ok:
            self.link_lost_since = now if self.link_lost_since is None else self.link_lost_since
            active.append("navdata_lost")
            hover = True
            land = land or self._due(cfg.navdata_lost_action, now, self.link_lost_since,
                                     cfg.link_land_s)
        else:
            self.link_lost_since = None
        if airborne and fix.link_ok:
            if not fix.valid:
                active.append("no_fix")
                hover = True
                assert self.airborne_since is not None
                land = land or self._due(cfg.no_fix_action, now, self.airborne_since,
                                         cfg.no_fix_land_s)
            else:
                if self.stale_since is None and fix.age > cfg.fix_stale_s:
                    self.stale_since = now
                elif self.stale_since is not None and fix.age <= cfg.fix_fresh_s:
                    self.stale_since = None
                if self.stale_since is not None:
                    active.append("fix_stale")
                    hover = True
                    land = land or self._due(cfg.fix_stale_action, now, self.stale_since,
                                             cfg.stale_land_s)
                if self.outside(pos):
                    self.outside_since = now if self.outside_since is None else self.outside_since
                    active.append("geofence")
                    hover = True
                    land = land or self._due(cfg.geofence_action, now, self.outside_since,
                                             cfg.geofence_land_s)
                else:
                    self.outside_since = None
        if pilot_stop:
            active.append("pilot_stop")
            hover = True
        if land and self.land_reason is None:
            self.land_reason = next((f for f in active if f != "pilot_stop"), "failsafe")
        if self.land_reason is not None and mode is not DroneMode.LANDED:
            land = True
            if self.land_reason not in active:
                active.append(self.land_reason)
        return SafetyStatus(failsafes=active, hover=hover, land=land)

    @staticmethod
    def _due(action: str, now: float, since: float, land_after_s: float) -> bool:
        """Whether a failsafe active since ``since`` asks to land now, by its ``action``."""
        return action == "land" or now - since >= land_after_s


class Safety(Context):
    """Activated by every fix report (one per navdata cycle); always publishes its verdict."""

    spec_name = "Safety"

    def __init__(self, cfg: AutopilotConfig, geofence: Bounds | None = None) -> None:
        self.failsafes = Failsafes(cfg, geofence)

    def on_fix_from_drone(self, fix: Fix, discover: Discover) -> SafetyStatus:
        return self.failsafes.evaluate(
            discover.now,
            discover.source("droneMode", "Drone"),
            fix,
            discover.source("xyz", "Drone"),
            discover.source("pilotStop", "UserInterface"),
            discover.context("StatusVerifier"),
        )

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

What ``battery_low``, ``navdata_lost``, ``no_fix``, ``fix_stale`` and ``geofence`` do is each
one's *action* in the config (``<name>_action``): ``land`` at once, ``hover_land`` (hover, then
land after the timer above: the behaviour described there), or ``return``: fly back, slowly and
by dead reckoning, to the last good fix (the last position with a fresh fix inside the fence),
else home (the plan's first waypoint), and land there (``go_back`` with the point; the monitor
turns the route into that point alone). ``battery_low`` returns only when the last good fix is
within ``return_near_mm`` (a tag near), else lands; ``navdata_lost`` never returns (no navdata,
no position). A return still under way after ``return_timeout_s`` lands where it is.

A land request, and a return, are latched until the drone is on the ground again.
"""

from __future__ import annotations

import math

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
        self.home: Position | None = None        # the plan's first waypoint (set by the facade)
        self.last_good: Position | None = None   # the last position with a fresh fix, inside
        self.reset()

    def reset(self) -> None:
        """Forget every timer and latch."""
        self.airborne_since: float | None = None
        self.link_lost_since: float | None = None
        self.stale_since: float | None = None
        self.outside_since: float | None = None
        self.battery_since: float | None = None
        self.land_reason: str | None = None
        self.back: Position | None = None        # a return under way: to where
        self.back_reason: str | None = None
        self.back_since: float | None = None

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
        wants_back: list[str] = []
        airborne = mode in AIRBORNE
        if airborne and self.airborne_since is None:
            self.airborne_since = now
        if mode is DroneMode.LANDED:
            self.airborne_since = None
            self.land_reason = None
            self.back = self.back_reason = self.back_since = None

        def act(name: str, timed_out: bool) -> None:
            """Apply ``name``'s configured action; ``timed_out``: its hover_land timer ran out."""
            nonlocal hover, land
            action = cfg.action(name)
            if action == "return" and airborne:
                wants_back.append(name)
            elif action == "land":
                land = True
            else:
                hover = True
                land = land or timed_out

        if battery_low:
            self.battery_since = now if self.battery_since is None else self.battery_since
            active.append("battery_low")
            near = self.last_good is not None and \
                math.hypot(self.last_good.x - pos.x, self.last_good.y - pos.y) <= cfg.return_near_mm
            if cfg.action("battery_low") == "return" and not near and self.back is None:
                land = True                       # no tag near: do not fly on an empty battery
            else:
                act("battery_low", now - self.battery_since >= cfg.battery_land_s)
        else:
            self.battery_since = None
        if not fix.link_ok:
            self.link_lost_since = now if self.link_lost_since is None else self.link_lost_since
            active.append("navdata_lost")
            hover = True
            land = land or cfg.action("navdata_lost") == "land" or \
                now - self.link_lost_since >= cfg.link_land_s
        else:
            self.link_lost_since = None
        if airborne and fix.link_ok:
            if not fix.valid:
                active.append("no_fix")
                assert self.airborne_since is not None
                act("no_fix", now - self.airborne_since >= cfg.no_fix_land_s)
            else:
                if self.stale_since is None and fix.age > cfg.fix_stale_s:
                    self.stale_since = now
                elif self.stale_since is not None and fix.age <= cfg.fix_fresh_s:
                    self.stale_since = None
                outside = self.outside(pos)
                if fix.age <= cfg.fix_fresh_s and not outside:
                    self.last_good = Position(pos.x, pos.y, pos.z)
                if self.stale_since is not None:
                    active.append("fix_stale")
                    act("fix_stale", now - self.stale_since >= cfg.stale_land_s)
                if outside:
                    self.outside_since = now if self.outside_since is None else self.outside_since
                    active.append("geofence")
                    act("geofence", now - self.outside_since >= cfg.geofence_land_s)
                else:
                    self.outside_since = None
        if wants_back and self.back is None and self.land_reason is None:
            self.back_reason = wants_back[0]
            self.back = self.last_good or self.home or Position(pos.x, pos.y, pos.z)
            self.back_since = now
        if self.back is not None and self.back_since is not None and \
                now - self.back_since >= cfg.return_timeout_s:
            land = True                           # not back in time: land where it is
        if pilot_stop:
            active.append("pilot_stop")
            hover = True
        if land and self.land_reason is None:
            self.land_reason = self.back_reason or next(
                (f for f in active if f != "pilot_stop"), "failsafe")
        if self.land_reason is not None and mode is not DroneMode.LANDED:
            land = True
            if self.land_reason not in active:
                active.append(self.land_reason)
        going_back = self.back is not None and not land
        if going_back and self.back_reason not in active:
            active.append(self.back_reason or "return")
        reason = self.land_reason or self.back_reason or ""
        return SafetyStatus(failsafes=active, hover=hover, land=land, go_back=going_back,
                            back=self.back or Position(), reason=reason)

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

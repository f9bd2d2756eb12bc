"""The ideal flight time of a plan: the fastest flight under the autopilot's own limits.

Computed analytically from the plan and the start pose, with the same manoeuvres as the
autopilot: the take-off and the landing (the drone's own, ``takeoff_s`` and ``landing_s``);
heading first (a leg whose bearing differs from the heading by more than the E1 threshold is
preceded by a rotation in place at ``max_yaw_rate_deg_s``); legs flown with the limiter's
``max_acceleration`` and ``max_velocity`` (a trapezoidal speed profile, rest to rest); a stop at
every destination with a hold time, at the last one and wherever the route turns by more than
the E1 threshold; where it turns less, consecutive legs are flown as one. At a stop with a
turn, the rotation toward the next leg overlaps the last ``near_mm`` of the deceleration (the
seed's Intermediate_Rotation); only what does not fit there is added. Holds are added as is.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from ardrone_gcs.autopilot.config import AutopilotConfig
from ardrone_gcs.plan.flight_plan import Waypoint


@dataclass(frozen=True)
class IdealFlight:
    """The ideal duration and its parts (seconds)."""

    total_s: float
    takeoff_s: float
    landing_s: float
    translation_s: float
    rotation_s: float
    hold_s: float
    distance_mm: float


def trapezoid_s(distance: float, v_max: float, a_max: float) -> float:
    """Time to fly ``distance`` from rest to rest under ``v_max`` and ``a_max``."""
    if distance <= 0:
        return 0.0
    if distance >= v_max * v_max / a_max:
        return 2.0 * v_max / a_max + (distance - v_max * v_max / a_max) / v_max
    return 2.0 * math.sqrt(distance / a_max)


def tail_s(distance: float, near: float, v_max: float, a_max: float) -> float:
    """Time the rest-to-rest profile over ``distance`` spends in its last ``near`` mm."""
    if distance <= 0:
        return 0.0
    return trapezoid_s(distance, v_max, a_max) - _time_to(distance - min(near, distance),
                                                           distance, v_max, a_max)


def _time_to(x: float, distance: float, v_max: float, a_max: float) -> float:
    """Time at which the rest-to-rest profile over ``distance`` has covered ``x`` (x <= distance)."""
    v_peak = min(v_max, math.sqrt(a_max * distance))
    d_acc = v_peak * v_peak / (2.0 * a_max)
    if x <= d_acc:
        return math.sqrt(2.0 * x / a_max)
    t_acc = v_peak / a_max
    d_cruise = distance - 2.0 * d_acc
    if x <= d_acc + d_cruise:
        return t_acc + (x - d_acc) / v_peak
    rest = distance - x                       # distance still to go while decelerating
    return trapezoid_s(distance, v_max, a_max) - math.sqrt(2.0 * rest / a_max)


def _turn(a: float, b: float) -> float:
    return abs((b - a + 180.0) % 360.0 - 180.0)


def ideal_flight(start: tuple[float, float, float], waypoints: Sequence[Waypoint],
                 cfg: AutopilotConfig, takeoff_s: float, landing_s: float) -> IdealFlight:
    """The ideal flight from ``start`` (x, y, yaw) through ``waypoints`` (x, y, hold_s)."""
    v, a, w = cfg.max_velocity, cfg.max_acceleration, cfg.max_yaw_rate_deg_s
    threshold = cfg.heading_threshold_deg
    legs: list[tuple[float, float | None, float]] = []        # (length, bearing, hold at end)
    x, y = start[0], start[1]
    for wp in waypoints:
        dx, dy = float(wp.x) - x, float(wp.y) - y
        length = math.hypot(dx, dy)
        bearing = math.degrees(math.atan2(dx, dy)) if length > 1.0 else None
        legs.append((length, bearing, float(wp.hold_s or 0.0)))
        x, y = float(wp.x), float(wp.y)
    heading = start[2]
    translation = rotation = hold = 0.0
    run = 0.0                    # length of the run of legs flown without a stop
    stopped = True               # the drone is at rest (start, after a stop)
    for i, (length, bearing, hold_here) in enumerate(legs):
        if bearing is not None:
            turn = _turn(heading, bearing)
            if turn > threshold and stopped:
                rotation += turn / w
            heading = bearing
            run += length
            stopped = False
        nxt = next((b for _, b, _ in legs[i + 1:] if b is not None), None)
        last = i == len(legs) - 1
        turn_next = _turn(heading, nxt) if nxt is not None else 0.0
        if hold_here > 0 or last or turn_next > threshold:
            translation += trapezoid_s(run, v, a)
            if hold_here <= 0 and not last and turn_next > threshold:
                overlap = tail_s(run, cfg.near_mm, v, a)
                rotation += max(0.0, turn_next / w - overlap)
                heading = nxt if nxt is not None else heading
                stopped = False
            else:
                stopped = True
            run = 0.0
            hold += hold_here
    total = takeoff_s + translation + rotation + hold + landing_s
    distance = sum(length for length, _, _ in legs)
    return IdealFlight(total, takeoff_s, landing_s, translation, rotation, hold, distance)

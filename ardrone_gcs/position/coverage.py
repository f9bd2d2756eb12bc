"""Coverage of a plan before take-off: where no tag is in the bottom camera's view, and the
dead-reckoning error the position filter expects at the end of each such stretch.

The drone flies each leg nose first (the autopilot turns to the destination) at the leg's
altitude (its destination's ``z``, else ``DEFAULT_ALTITUDE_MM``). A point of a leg is *covered*
when some tag of the table (at its yaw) lies wholly in the picture a level camera takes there
(``position.camera``). Over a blind stretch the estimate runs on odometry alone: its error is
the filter's own covariance (``PositionEstimator``'s propagation, with ``EstimatorConfig``'s
noise) grown from what a fix leaves (the fix floors) over the stretch flown at ``speed_mm_s``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ardrone_gcs.config import EstimatorConfig
from ardrone_gcs.position import camera
from ardrone_gcs.position.odometry import NavSample
from ardrone_gcs.vision.tagcode import TAG_SIZE_MM

#: the altitude a leg without ``z`` is flown at (the AR.Drone's take-off height, about 1 m)
DEFAULT_ALTITUDE_MM = 1000.0
#: the cruise speed assumed for the blind time (the autopilot's limit is 700 mm/s; legs
#: accelerate and brake, so on average less)
CRUISE_MM_S = 500.0
#: the one-sigma of the odometry scale once the filter has learnt it over a few tags (an
#: assumption of ours: the filter starts at 0.15 and learns it down with every fix)
LEARNT_SCALE_SIGMA = 0.05
NAVDATA_DT_S = 1.0 / 15.0          # demo navdata rate (spec: 15 Hz)


@dataclass(frozen=True)
class Stretch:
    """A blind part of a leg: from ``start_mm`` to ``end_mm`` along it, and the expected
    one-sigma error of the estimate (mm, each axis) at its end."""

    start_mm: float
    end_mm: float
    expected_error_mm: float

    @property
    def length_mm(self) -> float:
        return self.end_mm - self.start_mm


@dataclass(frozen=True)
class LegCoverage:
    """One leg: its ends, altitude, length and blind stretches."""

    index: int
    start: tuple[float, float]
    end: tuple[float, float]
    altitude_mm: float
    length_mm: float
    stretches: tuple[Stretch, ...]

    @property
    def worst_error_mm(self) -> float:
        return max((s.expected_error_mm for s in self.stretches), default=0.0)


def tag_wholly_in_view(tag: Sequence[float], x: float, y: float, altitude_mm: float, heading_deg: float) -> bool:
    """Whether the 200 mm square of ``tag`` (x, y[, yaw]) is inside the level camera's picture."""
    pose = camera.CameraPose(x, y, altitude_mm, heading_deg)
    yaw = math.radians(tag[2]) if len(tag) > 2 else 0.0
    c, s = math.cos(yaw), math.sin(yaw)
    half = TAG_SIZE_MM / 2
    for dx, dy in ((-half, -half), (half, -half), (half, half), (-half, half)):
        try:
            u, v = camera.floor_to_pixel(tag[0] + dx * c + dy * s, tag[1] - dx * s + dy * c, pose)
        except ValueError:
            return False
        if not (-0.5 <= u <= camera.WIDTH - 0.5 and -0.5 <= v <= camera.HEIGHT - 0.5):
            return False
    return True


def covered(tags: Mapping[int, Sequence[float]], x: float, y: float, altitude_mm: float,
            heading_deg: float) -> bool:
    """Whether some tag is wholly in view from (x, y) at this altitude and heading."""
    reach = math.hypot(*camera_footprint(altitude_mm)) / 2 + TAG_SIZE_MM
    return any(math.hypot(t[0] - x, t[1] - y) <= reach and tag_wholly_in_view(t, x, y, altitude_mm, heading_deg)
               for t in tags.values())


def camera_footprint(altitude_mm: float) -> tuple[float, float]:
    """(across, along) the floor a level bottom camera sees at ``altitude_mm``."""
    return (altitude_mm * camera.WIDTH / camera.FX, altitude_mm * camera.HEIGHT / camera.FY)


def dead_reckoning_error(distance_mm: float, config: EstimatorConfig | None = None,
                         speed_mm_s: float = CRUISE_MM_S, scale_sigma: float = LEARNT_SCALE_SIGMA) -> float:
    """The filter's one-sigma position error (mm, per axis) after ``distance_mm`` on odometry
    alone, starting from what a fix leaves: its own propagation of the covariance."""
    from ardrone_gcs.position.estimator import PositionEstimator

    cfg = config or EstimatorConfig()
    est = PositionEstimator({}, cfg)
    # the filter's own state and covariance at start (whatever states it has), with what a fix
    # leaves for position and heading and a learnt scale; the rest as the filter starts them
    x = est._x0.copy()
    x[:4] = (0.0, 0.0, 0.0, 1.0)
    p = est._p0.copy()
    p[:4, :4] = np.diag([cfg.fix_xy_floor_mm ** 2, cfg.fix_xy_floor_mm ** 2,
                         math.radians(cfg.fix_yaw_floor_deg) ** 2, scale_sigma ** 2])
    steps = max(1, int(math.ceil(distance_mm / speed_mm_s / NAVDATA_DT_S)))
    prev = NavSample(0.0, speed_mm_s, 0.0, 0.0, 0.0, 0.0, 0.0, 1000.0)
    for i in range(1, steps + 1):
        cur = NavSample(i * NAVDATA_DT_S, speed_mm_s, 0.0, 0.0, 0.0, 0.0, 0.0, 1000.0)
        x, p = est._propagate(prev, cur, x, p)          # the filter's own model, unchanged
        prev = cur
    return math.sqrt(max(0.0, (p[0, 0] + p[1, 1]) / 2.0))


def plan_coverage(waypoints: Sequence[object], tags: Mapping[int, Sequence[float]],
                  config: EstimatorConfig | None = None, step_mm: float = 50.0,
                  speed_mm_s: float = CRUISE_MM_S) -> list[LegCoverage]:
    """Every leg of a plan (``Waypoint``-likes) with its blind stretches."""
    legs: list[LegCoverage] = []
    altitude = DEFAULT_ALTITUDE_MM
    for i, (a, b) in enumerate(zip(waypoints, waypoints[1:])):
        altitude = float(b.z) if getattr(b, "z", None) is not None else altitude   # type: ignore[attr-defined]
        ax, ay, bx, by = float(a.x), float(a.y), float(b.x), float(b.y)           # type: ignore[attr-defined]
        length = math.hypot(bx - ax, by - ay)
        heading = math.degrees(math.atan2(bx - ax, by - ay)) if length > 0 else 0.0
        n = max(1, int(math.ceil(length / step_mm)))
        seen = [covered(tags, ax + (bx - ax) * k / n, ay + (by - ay) * k / n, altitude, heading)
                for k in range(n + 1)]
        stretches: list[Stretch] = []
        k = 0
        while k <= n:
            if seen[k]:
                k += 1
                continue
            j = k
            while j + 1 <= n and not seen[j + 1]:
                j += 1
            start, end = max(0.0, (k - 0.5) * length / n), min(length, (j + 0.5) * length / n)
            stretches.append(Stretch(start, end, dead_reckoning_error(end - start, config, speed_mm_s)))
            k = j + 1
        legs.append(LegCoverage(i + 1, (ax, ay), (bx, by), altitude, length, tuple(stretches)))
    return legs


def coverage_lines(legs: Sequence[LegCoverage], limit_mm: float) -> tuple[list[str], int]:
    """The report of ``check --coverage``: one line per leg, warnings above ``limit_mm``."""
    lines: list[str] = []
    warnings = 0
    for leg in legs:
        blind = sum(s.length_mm for s in leg.stretches)
        head = (f"  leg {leg.index} ({leg.start[0]:g}, {leg.start[1]:g}) -> ({leg.end[0]:g}, {leg.end[1]:g}) "
                f"at {leg.altitude_mm:.0f} mm: {leg.length_mm:.0f} mm")
        if not leg.stretches:
            lines.append(head + ", a tag in view all along")
            continue
        parts = ", ".join(f"{s.start_mm:.0f}-{s.end_mm:.0f} mm (error ~{s.expected_error_mm:.0f} mm at its end)"
                          for s in leg.stretches)
        lines.append(f"{head}, {blind:.0f} mm without a tag in view: {parts}")
        if leg.worst_error_mm > limit_mm:
            warnings += 1
            lines.append(f"  warning: leg {leg.index} flies blind long enough for the estimate to drift "
                         f"~{leg.worst_error_mm:.0f} mm (> {limit_mm:.0f} mm): add a tag on it or a waypoint over one")
    return lines, warnings

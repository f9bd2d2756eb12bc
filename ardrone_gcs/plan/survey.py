"""Survey plans: a lawn-mower over a rectangle of floor, at an altitude where the bottom camera's
footprint overlaps between passes, starting (and ending) over the origin tag.

The footprint of the bottom camera at altitude ``h`` is ``h * WIDTH / FX`` across the picture
(image right = the drone's right) and ``h * HEIGHT / FY`` along it (``position.camera``: the
seed's apertures, 51.62 x 43.18 deg). The drone flies each pass nose first, so the width of a
pass is the picture's width. A tag counts as seen only when it is wholly in the picture; a tag
laid at any yaw fits in a circle of half its diagonal (141 mm), so a pass covers a band
``h * WIDTH / FX - 2 * 141`` mm wide in which every tag is wholly seen. Passes are spaced at
``(1 - overlap)`` of that band (default overlap 0.3), so that a drone drifting off its line
(it flies on odometry between sightings of the known tags) still sees every tag of the area.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ardrone_gcs.position import camera
from ardrone_gcs.vision.tagcode import TAG_SIZE_MM

#: the altitudes at which the detector reads every tag value (README: 0.6 to 1.6 m)
ALTITUDE_RANGE_MM = (700.0, 1600.0)
DEFAULT_ALTITUDE_MM = 1400.0
DEFAULT_OVERLAP = 0.3
#: half the diagonal of a tag's square: a tag at any yaw lies within this of its centre
TAG_RADIUS_MM = TAG_SIZE_MM / math.sqrt(2.0)


def footprint_mm(altitude_mm: float) -> tuple[float, float]:
    """(across, along) the floor seen by the bottom camera of a level drone at ``altitude_mm``."""
    return (altitude_mm * camera.WIDTH / camera.FX, altitude_mm * camera.HEIGHT / camera.FY)


def band_mm(altitude_mm: float) -> float:
    """The width of floor a pass sees every tag of wholly (any yaw)."""
    return footprint_mm(altitude_mm)[0] - 2.0 * TAG_RADIUS_MM


def spacing_for(altitude_mm: float, overlap: float = DEFAULT_OVERLAP) -> float:
    """The pass spacing at ``altitude_mm`` with this overlap of the bands."""
    return band_mm(altitude_mm) * (1.0 - overlap)


def altitude_for(spacing_mm: float, overlap: float = DEFAULT_OVERLAP) -> float:
    """The altitude at which passes ``spacing_mm`` apart overlap by ``overlap``."""
    return (spacing_mm / (1.0 - overlap) + 2.0 * TAG_RADIUS_MM) * camera.FX / camera.WIDTH


@dataclass(frozen=True)
class SurveyPlan:
    """A lawn-mower over [0, width] x [0, height]: waypoints (x, y), altitude, pass spacing."""

    width_mm: float
    height_mm: float
    altitude_mm: float
    spacing_mm: float
    overlap: float
    waypoints: tuple[tuple[float, float], ...]

    passes: int = 0


    @property
    def length_mm(self) -> float:
        """The length of the path, mm."""
        return sum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(self.waypoints, self.waypoints[1:]))


def lawn_mower(width_mm: float, height_mm: float, spacing_mm: float | None = None,
               altitude_mm: float | None = None, overlap: float = DEFAULT_OVERLAP) -> SurveyPlan:
    """The survey of [0, width] x [0, height] (ValueError with the reason when it cannot be flown).

    Give the spacing or the altitude (or neither: 1.4 m); the other follows from the footprint.
    Passes run along X at evenly spaced y from 0 to ``height``; the path starts over the origin
    (0, 0) and comes back to it to land (a loop closure for the survey).
    """
    if not (0.0 < overlap < 0.9):
        raise ValueError(f"overlap must be in 0..0.9, got {overlap:g}")
    for name, v in (("width", width_mm), ("height", height_mm)):
        if not (math.isfinite(v) and 0.0 < v <= 50_000.0):
            raise ValueError(f"{name} must be a positive number of mm up to 50000, got {v:g}")
    lo, hi = ALTITUDE_RANGE_MM
    if altitude_mm is None:
        altitude_mm = DEFAULT_ALTITUDE_MM if spacing_mm is None else altitude_for(spacing_mm, overlap)
        if altitude_mm > hi:
            raise ValueError(f"passes {spacing_mm:g} mm apart need the camera at {altitude_mm:.0f} mm, above the "
                             f"{hi:.0f} mm where the detector still reads tags: at most "
                             f"{spacing_for(hi, overlap):.0f} mm apart")
        altitude_mm = max(lo, altitude_mm)
    if not lo <= altitude_mm <= hi:
        raise ValueError(f"altitude {altitude_mm:g} mm is outside {lo:.0f}..{hi:.0f} mm, where the "
                         "detector reads every tag")
    widest = spacing_for(altitude_mm, overlap)
    if spacing_mm is None:
        spacing_mm = widest
    elif not (100.0 <= spacing_mm <= widest + 1e-6):
        raise ValueError(f"spacing {spacing_mm:g} mm: at {altitude_mm:.0f} mm the passes overlap by "
                         f"{overlap:.0%} only up to {widest:.0f} mm apart (and at least 100 mm)")
    n = max(1, math.ceil(height_mm / spacing_mm - 1e-9))
    step = height_mm / n                          # even passes, none wider than asked
    points: list[tuple[float, float]] = [(0.0, 0.0)]
    for k in range(n + 1):
        y = round(k * step, 1)
        row = [(0.0, y), (width_mm, y)] if k % 2 == 0 else [(width_mm, y), (0.0, y)]
        for p in row:
            if p != points[-1]:
                points.append(p)
    if points[-1] != (0.0, 0.0):
        points.append((0.0, 0.0))
    return SurveyPlan(width_mm, height_mm, float(altitude_mm), float(step), overlap, tuple(points), n + 1)


def plan_yaml(plan: SurveyPlan, tags_ref: str, name: str = "survey") -> str:
    """The flight plan file of a survey (``tags_ref``: the table's path relative to the plan)."""
    across, along = footprint_mm(plan.altitude_mm)
    lines = [
        f"# Survey of x 0..{plan.width_mm:g}, y 0..{plan.height_mm:g} mm: {plan.passes} passes "
        f"{plan.spacing_mm:.0f} mm apart at {plan.altitude_mm:.0f} mm",
        f"# (footprint {across:.0f} x {along:.0f} mm, bands of wholly seen tags overlapping by "
        f"{plan.overlap:.0%}); {plan.length_mm / 1000:.1f} m of path.",
        "# Fly it, then: ardrone-gcs survey table LOG --out tag_tables/surveyed.yaml",
        f"name: {name}",
        f"tags: {tags_ref}",
        f"area: {{x0: 0, y0: 0, x1: {plan.width_mm:g}, y1: {plan.height_mm:g}}}",
        "waypoints:",
    ]
    z = int(round(plan.altitude_mm))
    for i, (x, y) in enumerate(plan.waypoints):
        hold = ", hold_s: 2" if i in (0, len(plan.waypoints) - 1) else ""
        lines.append(f"  - {{x: {x:g}, y: {y:g}, z: {z}{hold}}}")
    return "\n".join(lines) + "\n"

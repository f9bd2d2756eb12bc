"""A tag fix: the drone's world position and yaw from the tag circles seen in one picture.

Each circle centre in the picture is a ray; with the altitude and the tilt (roll, pitch) of the
moment the picture was taken, the ray meets the floor at an offset from the point under the
camera, expressed in the drone's *heading frame* (x right, y forward, level). The table gives
the same circles in the world frame. A 2-D rigid fit (yaw and x, y; least squares over every
circle point of every tag in view) then gives the drone's pose; with exact inputs it is exact
for any yaw and tilt. The navdata heading is not used: the fix is what corrects it.

The pixels are those of the real, distorted picture: each circle centre is undistorted with the
station's camera model (``cameramodel.CameraModel``, from the configuration's ``camera:``
section; ``cameramodel.NOMINAL`` by default) before it becomes a ray.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ardrone_gcs import cameramodel as camera
from ardrone_gcs.cameramodel import CameraModel
from ardrone_gcs.vision.tagcode import CIRCLE_NAMES, CIRCLE_POSITIONS

#: circle centres in the tag frame (mm from the tag centre; docs/tags.md): A black
#: top-left, B top-right, C bottom-left, D bottom-right; the order of TagSighting.circles
CIRCLE_OFFSETS_MM: tuple[tuple[float, float], ...] = tuple(
    (float(CIRCLE_POSITIONS[n][0]), float(CIRCLE_POSITIONS[n][1])) for n in CIRCLE_NAMES)
#: a tag's fit residual above this (mm RMS) marks the tag as inconsistent with the others
TAG_RESIDUAL_LIMIT_MM = 40.0


class SightingLike(Protocol):
    """What the fix needs of a sighting (``vision.sighting.Sighting``; read only)."""

    @property
    def value(self) -> int: ...

    @property
    def center(self) -> tuple[float, float]: ...

    @property
    def circles(self) -> Sequence[tuple[float, float]]: ...


@dataclass(frozen=True, slots=True)
class TagFix:
    """The drone pose a picture gives: world x, y (mm) and yaw (deg, clockwise from +Y)."""

    x: float
    y: float
    yaw_deg: float
    residual_mm: float         # RMS distance between fitted and table circle points
    points: int                # circle points used
    tags: tuple[int, ...]      # tag values used
    sigma_xy_mm: float         # one-sigma of x and y (each) from pixel noise and residual
    sigma_yaw_deg: float
    dropped: tuple[int, ...] = ()   # known tags in view left out: they disagreed with the others


def heading_offsets(pixels: np.ndarray, altitude_mm: float, roll_deg: float, pitch_deg: float,
                    model: CameraModel | None = None) -> np.ndarray:
    """Floor offsets (N x 2, mm, heading frame: right, forward) seen at ``pixels`` (N x 2).

    ``model``: the camera that took the picture (None: ``cameramodel.NOMINAL``).
    """
    if altitude_mm <= 0:
        raise ValueError(f"altitude must be positive for a tag fix (got {altitude_mm} mm)")
    model = camera.NOMINAL if model is None else model
    rot = camera.world_from_camera(roll_deg, pitch_deg, 0.0)
    rays = model.pixels_to_rays(pixels) @ rot.T
    if np.any(rays[:, 2] >= 0):
        raise ValueError("a circle ray does not meet the floor")
    t = -altitude_mm / rays[:, 2]
    return rays[:, :2] * t[:, None]


def rigid_fit(local: np.ndarray, world: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """Least-squares yaw and translation with world ~= R(yaw) @ local + t.

    ``yaw`` is in radians, clockwise (the heading convention): R(yaw) maps (right, forward) to
    (X, Y). Returns (yaw, t, residuals per point in mm). On Python floats: a fix has 4-24
    points, where numpy's per-call cost is most of the work.
    """
    lp = local.tolist()
    wp = world.tolist()
    n = len(lp)
    lcx = sum(p[0] for p in lp) / n
    lcy = sum(p[1] for p in lp) / n
    wcx = sum(p[0] for p in wp) / n
    wcy = sum(p[1] for p in wp) / n
    dot = cross = 0.0
    for (lx, ly), (wx, wy) in zip(lp, wp):
        ax, ay, bx, by = lx - lcx, ly - lcy, wx - wcx, wy - wcy
        dot += ax * bx + ay * by
        cross += ax * by - ay * bx
    ccw = math.atan2(cross, dot)
    c, s = math.cos(ccw), math.sin(ccw)
    tx = wcx - (c * lcx - s * lcy)
    ty = wcy - (s * lcx + c * lcy)
    resid = [math.hypot(c * lx - s * ly + tx - wx, s * lx + c * ly + ty - wy)
             for (lx, ly), (wx, wy) in zip(lp, wp)]
    return -ccw, np.array((tx, ty)), np.array(resid)


def wrap_deg(angle: float) -> float:
    """An angle in degrees wrapped to (-180, 180]."""
    a = math.fmod(angle, 360.0)
    if a <= -180.0:
        a += 360.0
    elif a > 180.0:
        a -= 360.0
    return a


def tag_circles_world(where: Sequence[float]) -> list[tuple[float, float]]:
    """The world positions (mm) of a tag's four circles, A B C D, from its (x, y[, yaw_deg]).

    ``yaw_deg`` turns the tag's +Y arrow clockwise from world +Y (as a heading turns the nose).
    """
    x, y = float(where[0]), float(where[1])
    yaw = math.radians(float(where[2])) if len(where) > 2 else 0.0
    c, s = math.cos(yaw), math.sin(yaw)
    return [(x + ox * c + oy * s, y - ox * s + oy * c) for ox, oy in CIRCLE_OFFSETS_MM]


def _points(sightings: Sequence[SightingLike], table: Mapping[int, Sequence[float]]
            ) -> tuple[list[int], np.ndarray, np.ndarray]:
    values: list[int] = []
    pix: list[tuple[float, float]] = []
    world: list[tuple[float, float]] = []
    for s in sightings:
        where = table.get(int(s.value))
        if where is None or len(s.circles) != 4:
            continue
        values.append(int(s.value))
        for (u, v), (wx, wy) in zip(s.circles, tag_circles_world(where)):
            pix.append((float(u), float(v)))
            world.append((wx, wy))
    return values, np.array(pix, dtype=float).reshape(-1, 2), np.array(world, dtype=float).reshape(-1, 2)


def solve_fix(sightings: Sequence[SightingLike], table: Mapping[int, Sequence[float]],
              altitude_mm: float, roll_deg: float, pitch_deg: float,
              pixel_sigma: float = 0.5, model: CameraModel | None = None) -> TagFix | None:
    """The pose from every known tag in ``sightings`` (None if none is in ``table``).

    ``table`` maps a value to its tag's (x, y) or (x, y, yaw_deg) (``TagTable.poses()``).

    With several tags, a tag whose own residual exceeds ``TAG_RESIDUAL_LIMIT_MM`` (a misread
    value, a tag moved on the floor) is dropped and the fit redone without it.
    """
    values, pix, world = _points(sightings, table)
    if not values:
        return None
    model = camera.NOMINAL if model is None else model
    local = heading_offsets(pix, altitude_mm, roll_deg, pitch_deg, model)
    dropped: list[int] = []
    while True:
        yaw, t, resid = rigid_fit(local, world)
        if len(values) == 1:
            break
        per_tag = np.sqrt(np.mean(resid.reshape(-1, 4) ** 2, axis=1))
        worst = int(np.argmax(per_tag))
        if per_tag[worst] <= TAG_RESIDUAL_LIMIT_MM:
            break
        keep = np.ones(len(values), dtype=bool)
        keep[worst] = False
        dropped.append(values[worst])
        values = [v for v, k in zip(values, keep) if k]
        mask = np.repeat(keep, 4)
        local, world = local[mask], world[mask]
    n = len(local)
    rms = math.sqrt(sum(r * r for r in resid.tolist()) / n)
    # per-point noise: pixel noise at this altitude, or the misfit if larger (dof-corrected)
    mm_per_px = altitude_mm / model.fx
    dof = max(1, 2 * n - 3)
    point_sigma = max(pixel_sigma * mm_per_px, rms * math.sqrt(2 * n / dof) / math.sqrt(2))
    lp = local.tolist()
    mx = sum(p[0] for p in lp) / n
    my = sum(p[1] for p in lp) / n
    spread = math.sqrt(sum((x - mx) ** 2 + (y - my) ** 2 for x, y in lp))
    sigma_yaw = math.degrees(point_sigma / max(spread, 1e-6))
    # the drone point lies |mean offset| from the points' centroid: yaw error moves it too
    lever = math.hypot(mx, my)
    sigma_xy = math.hypot(point_sigma / math.sqrt(n), lever * math.radians(sigma_yaw))
    return TagFix(x=float(t[0]), y=float(t[1]), yaw_deg=wrap_deg(math.degrees(yaw)), residual_mm=rms,
                  points=n, tags=tuple(values), sigma_xy_mm=sigma_xy, sigma_yaw_deg=sigma_yaw,
                  dropped=tuple(dropped))

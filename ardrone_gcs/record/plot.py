"""The flight map as a picture (OpenCV): tags, plan, and the estimate, odometry and truth tracks.

World X to the right and Y up the picture, one scale for both axes. ``Projection`` is the
world-to-pixel mapping used for the drawing, public so that tests can check pixels at the
projected positions of samples. Lines are drawn without anti-aliasing, in exact colours.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Sequence

import cv2
import numpy as np

Point = tuple[float, float]
BGR = tuple[int, int, int]

BACKGROUND: BGR = (255, 255, 255)
GRID: BGR = (235, 235, 235)
TAG: BGR = (170, 170, 170)
PLAN: BGR = (200, 90, 0)             # blue
ESTIMATE: BGR = (0, 150, 0)          # green
ODOMETRY: BGR = (0, 140, 255)        # orange
TRUTH: BGR = (0, 0, 220)             # red
TEXT: BGR = (40, 40, 40)
TAG_SIZE_MM = 200.0
MARGIN_PX = 40
SIZE = (900, 900)                    # width, height


@dataclass(frozen=True)
class Projection:
    """World mm -> pixel (column, row): x right, y up, equal scale, content centred."""

    scale: float                     # pixels per mm
    x0: float                        # world x at column ``cx0``
    y0: float                        # world y at row ``cy0``
    cx0: float
    cy0: float

    @classmethod
    def fit(cls, points: Iterable[Point], size: tuple[int, int] = SIZE,
            margin: int = MARGIN_PX) -> "Projection":
        pts = list(points) or [(0.0, 0.0)]
        xs = [p[0] for p in pts]
        ys = [p[1] for p in pts]
        xmin, xmax, ymin, ymax = min(xs), max(xs), min(ys), max(ys)
        span_x, span_y = max(xmax - xmin, 500.0), max(ymax - ymin, 500.0)
        w, h = size
        scale = min((w - 2 * margin) / span_x, (h - 2 * margin - 30) / span_y)
        return cls(scale, (xmin + xmax) / 2.0, (ymin + ymax) / 2.0, w / 2.0, (h + 30) / 2.0)

    def px(self, x: float, y: float) -> tuple[int, int]:
        """The pixel (column, row) of world point (x, y)."""
        return (int(round(self.cx0 + (x - self.x0) * self.scale)),
                int(round(self.cy0 - (y - self.y0) * self.scale)))


def draw_map(tags: dict[int, Point], plan: Sequence[Point], tracks: Sequence[tuple[str, Sequence[Point], BGR]],
             size: tuple[int, int] = SIZE, title: str = "") -> tuple[np.ndarray, Projection]:
    """The map picture (BGR, ``size`` = width x height) and its projection."""
    half = TAG_SIZE_MM / 2.0
    extent: list[Point] = [p for x, y in tags.values() for p in ((x - half, y - half), (x + half, y + half))]
    extent += list(plan)
    for _, track, _ in tracks:
        extent += list(track)
    proj = Projection.fit(extent, size)
    w, h = size
    img = np.full((h, w, 3), BACKGROUND, np.uint8)
    _grid(img, proj)
    for value, (x, y) in sorted(tags.items()):
        a, b = proj.px(x - half, y + half), proj.px(x + half, y - half)
        cv2.rectangle(img, a, b, TAG, 1, cv2.LINE_8)
        cv2.putText(img, str(value), (a[0] + 2, b[1] - 3), cv2.FONT_HERSHEY_PLAIN, 0.9, TAG, 1, cv2.LINE_8)
    if plan:
        pts = np.array([proj.px(x, y) for x, y in plan], np.int32)
        cv2.polylines(img, [pts], False, PLAN, 1, cv2.LINE_8)
        for i, p in enumerate(pts, 1):
            cv2.circle(img, (int(p[0]), int(p[1])), 6, PLAN, 1, cv2.LINE_8)
            cv2.putText(img, str(i), (int(p[0]) + 8, int(p[1]) - 8), cv2.FONT_HERSHEY_PLAIN, 1.0,
                        PLAN, 1, cv2.LINE_8)
    for _, points, colour in tracks:
        if len(points) >= 2:
            pts = np.array([proj.px(x, y) for x, y in points], np.int32)
            cv2.polylines(img, [pts], False, colour, 2, cv2.LINE_8)
        elif points:
            cv2.circle(img, proj.px(*points[0]), 2, colour, -1, cv2.LINE_8)
    _legend(img, [("plan", PLAN)] + [(name, colour) for name, pts, colour in tracks if pts], title)
    return img, proj


def _grid(img: np.ndarray, proj: Projection, step_mm: float = 1000.0) -> None:
    h, w = img.shape[:2]
    left = proj.x0 - proj.cx0 / proj.scale
    right = proj.x0 + (w - proj.cx0) / proj.scale
    bottom = proj.y0 - (h - proj.cy0) / proj.scale
    top = proj.y0 + proj.cy0 / proj.scale
    x = np.floor(left / step_mm) * step_mm
    while x <= right:
        c = proj.px(x, 0.0)[0]
        cv2.line(img, (c, 30), (c, h - 1), GRID, 1, cv2.LINE_8)
        x += step_mm
    y = np.floor(bottom / step_mm) * step_mm
    while y <= top:
        r = proj.px(0.0, y)[1]
        if r >= 30:
            cv2.line(img, (0, r), (w - 1, r), GRID, 1, cv2.LINE_8)
        y += step_mm


def _legend(img: np.ndarray, items: list[tuple[str, BGR]], title: str) -> None:
    """The title on the left of the 30-pixel header, the legend right-aligned beside it."""
    if title:
        cv2.putText(img, title, (8, 20), cv2.FONT_HERSHEY_PLAIN, 1.1, TEXT, 1, cv2.LINE_8)
    width = sum(40 + 11 * len(name) for name, _ in items)
    x = max(8, img.shape[1] - width - 8)
    for name, colour in items:
        cv2.line(img, (x, 15), (x + 24, 15), colour, 2, cv2.LINE_8)
        cv2.putText(img, name, (x + 30, 20), cv2.FONT_HERSHEY_PLAIN, 1.1, TEXT, 1, cv2.LINE_8)
        x += 40 + 11 * len(name)

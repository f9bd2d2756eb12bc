"""Draw tags into rasters: the white square and its four circles, anti-aliased, at any scale.

Used by the PNG/PDF generator and by the simulator's floor renderer. A raster here is a BGR
uint8 image whose columns go along the tag's +x and whose rows go along the tag's -y (the page
read upright), so a tag drawn on a world-aligned floor raster lies with its axes on the world
axes.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from ardrone_gcs.vision import tagcode

_SHIFT = 4                      # fixed-point bits for sub-pixel drawing with cv2
_ONE = 1 << _SHIFT


def bgr(name: str) -> tuple[int, int, int]:
    """The BGR triple of a palette colour."""
    r, g, b = tagcode.PALETTE[name]
    return (b, g, r)


def _fx(v: float) -> int:
    return int(round(v * _ONE))


def draw_tag(img: np.ndarray, value: int, center_px: tuple[float, float], px_per_mm: float,
             *, paper: bool = True, yaw_deg: float = 0.0) -> None:
    """Draw tag ``value`` into ``img`` (BGR uint8, in place) centred at ``center_px`` (col, row).

    ``px_per_mm`` is the raster's scale; ``paper`` also paints the 200 mm white square;
    ``yaw_deg`` turns the tag's +Y arrow clockwise from the raster's up (a tag laid rotated).
    """
    if img.ndim != 3 or img.shape[2] != 3 or img.dtype != np.uint8:
        raise ValueError("draw_tag needs a BGR uint8 image")
    cu, cv = center_px
    c, s = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))

    def at(x_mm: float, y_mm: float) -> tuple[float, float]:
        """Raster (col, row) of a point of the tag frame (x right, y up, mm from the centre)."""
        wx, wy = x_mm * c + y_mm * s, -x_mm * s + y_mm * c
        return (cu + wx * px_per_mm, cv - wy * px_per_mm)

    if paper:
        half = tagcode.TAG_SIZE_MM / 2
        corners = np.array([at(-half, half), at(half, half), at(half, -half), at(-half, -half)])
        pts = np.round(corners * _ONE).astype(np.int32).reshape(-1, 1, 2)
        cv2.fillPoly(img, [pts], bgr("white"), lineType=cv2.LINE_AA, shift=_SHIFT)
    radius = tagcode.CIRCLE_RADIUS_MM * px_per_mm
    for circle in tagcode.circles(value):
        u, v = at(circle.x_mm, circle.y_mm)
        r, g, b = circle.rgb
        cv2.circle(img, (_fx(u), _fx(v)), _fx(radius), (b, g, r), thickness=-1,
                   lineType=cv2.LINE_AA, shift=_SHIFT)


def tag_image(value: int, px_per_mm: float = 2.0, *, border_mm: float = 0.0,
              background: tuple[int, int, int] = (255, 255, 255)) -> np.ndarray:
    """A BGR picture of tag ``value`` alone: its 200 mm square plus ``border_mm`` around it."""
    side_mm = tagcode.TAG_SIZE_MM + 2 * border_mm
    n = int(round(side_mm * px_per_mm))
    img = np.empty((n, n, 3), np.uint8)
    img[:] = background
    c = (n - 1) / 2
    draw_tag(img, value, (c, c), n / side_mm)
    return img

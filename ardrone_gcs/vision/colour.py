"""Colour sampling and the classification of a tag's coded circles against its black and white.

A coded circle is judged relative to the tag's own references: each channel is normalised to
0 (the black circle) .. 1 (the white centre), so that the lighting's level and tint cancel; then
the circle's chroma (the normalised colour minus its grey mean) is either small (gray) or points
towards blue, red or green. The prototypes come from the reference palette, but only their
chroma *directions* matter, so faded prints and colour bleeding of the 4:2:0 video still read.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence

import numpy as np

from ardrone_gcs.vision.tagcode import CODED_COLOURS, PALETTE

MIN_CONTRAST = 40.0             # grey levels between the black circle and the white centre
GRAY_CHROMA = 0.095             # chroma below this (in black..white units) is gray


def _chroma_dir(name: str) -> np.ndarray:
    r, g, b = PALETTE[name]
    n = np.array([b, g, r], dtype=np.float64) / 255.0
    c = n - n.mean()
    return c / np.linalg.norm(c)


_DIRS = {name: tuple(float(v) for v in _chroma_dir(name)) for name in CODED_COLOURS if name != "gray"}
#: for each chroma direction, how far its nearest rival is (1 - cosine): a perfect reading's margin
_IDEAL_GAP = {a: 1.0 - max(float(np.dot(da, db)) for b, db in _DIRS.items() if b != a) for a, da in _DIRS.items()}


def bilinear(bgr: np.ndarray, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
    """BGR values (m, 3) at sub-pixel points (xs, ys), bilinear, clamped to the picture."""
    h, w = bgr.shape[:2]
    xs = np.clip(xs, 0.0, w - 1.001)
    ys = np.clip(ys, 0.0, h - 1.001)
    x0 = xs.astype(np.intp)
    y0 = ys.astype(np.intp)
    fx = (xs - x0)[:, None]
    fy = (ys - y0)[:, None]
    p00 = bgr[y0, x0].astype(np.float32)
    p01 = bgr[y0, x0 + 1].astype(np.float32)
    p10 = bgr[y0 + 1, x0].astype(np.float32)
    p11 = bgr[y0 + 1, x0 + 1].astype(np.float32)
    top = p00 + (p01 - p00) * fx
    bot = p10 + (p11 - p10) * fx
    return top + (bot - top) * fy


def patch_offsets(size: float) -> np.ndarray:
    """Offsets (n*n, 2) of an n x n pixel patch centred on a point, n = round(size) >= 1."""
    return _offsets(max(1, int(round(size))))


@functools.lru_cache(maxsize=64)
def _offsets(n: int) -> np.ndarray:
    o = np.arange(n, dtype=np.float64) - (n - 1) / 2
    gx, gy = np.meshgrid(o, o)
    return np.column_stack([gx.ravel(), gy.ravel()])


def luma(bgr: Sequence[float]) -> float:
    """The luminance (Rec. 601) of a BGR colour."""
    return 0.114 * bgr[0] + 0.587 * bgr[1] + 0.299 * bgr[2]


def classify_one(colour: Sequence[float], black: Sequence[float],
                 white: Sequence[float]) -> tuple[str, float]:
    """The coded colour name of one circle and a margin in 0..1 (0 = on a decision boundary)."""
    n = [(colour[i] - black[i]) / max(white[i] - black[i], 8.0) for i in range(3)]
    mean = (n[0] + n[1] + n[2]) / 3
    chroma = [n[0] - mean, n[1] - mean, n[2] - mean]
    mag = math.sqrt(chroma[0] ** 2 + chroma[1] ** 2 + chroma[2] ** 2)
    if mag < GRAY_CHROMA:
        return "gray", min(1.0, (GRAY_CHROMA - mag) / GRAY_CHROMA * 2)
    sims = sorted(((chroma[0] * d[0] + chroma[1] * d[1] + chroma[2] * d[2]) / mag, name)
                  for name, d in _DIRS.items())
    best, name = sims[-1]
    angle_margin = (best - sims[-2][0]) / _IDEAL_GAP[name]
    mag_margin = min(1.0, (mag - GRAY_CHROMA) / GRAY_CHROMA)
    return name, max(0.0, min(1.0, angle_margin, mag_margin))


def classify(black: Sequence[float], white: Sequence[float], coded: Sequence[Sequence[float]],
             lum_sorted: Sequence[float]) -> tuple[tuple[str, str, str], float] | None:
    """Names of the three coded circles (B, C, D) and a confidence, or None if not a tag."""
    lb = luma(black)
    contrast = luma(white) - lb
    if contrast < MIN_CONTRAST:
        return None
    if lum_sorted[1] - lum_sorted[0] < 0.05 * contrast:
        return None                                  # no clearly darkest circle
    for c in coded:
        if (luma(c) - lb) / contrast > 0.85:
            return None                              # a "circle" as light as the paper
    names = []
    conf = 1.0
    for c in coded:
        name, margin = classify_one(c, black, white)
        names.append(name)
        conf = min(conf, 0.3 + 0.7 * margin)
    if not math.isfinite(conf):
        return None
    return (names[0], names[1], names[2]), conf

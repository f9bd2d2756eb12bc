"""Colour sampling and the classification of a tag's coded circles against its black and white.

A coded circle is judged relative to the tag's own references: each channel is normalised to
0 (the black circle) .. 1 (the white centre), so that the lighting's level and tint cancel; then
the circle's chroma (the normalised colour minus its grey mean) is either small (gray) or points
towards blue, red or green. The prototypes come from the reference palette, but only their
chroma *directions* matter, so faded prints and colour bleeding of the 4:2:0 video still read.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from ardrone_gcs.vision.tagcode import CODED_COLOURS, PALETTE

MIN_CONTRAST = 40.0             # grey levels between the black circle and the white centre
GRAY_CHROMA = 0.095             # chroma below this (in black..white units) is gray
_LUMA_BGR = np.array([0.114, 0.587, 0.299])


def _chroma_dir(name: str) -> np.ndarray:
    r, g, b = PALETTE[name]
    n = np.array([b, g, r], dtype=np.float64) / 255.0
    c = n - n.mean()
    return c / np.linalg.norm(c)


_DIRS = {name: _chroma_dir(name) for name in CODED_COLOURS if name != "gray"}


def sample(bgr: np.ndarray, point: tuple[float, float], size: float) -> np.ndarray:
    """Mean BGR of a ``size``-pixel square patch centred at the sub-pixel ``point``."""
    n = max(1, int(round(size)))
    patch = cv2.getRectSubPix(bgr, (n, n), (float(point[0]), float(point[1])))
    return np.array(cv2.mean(patch)[:3])


def luma(bgr: np.ndarray) -> float:
    """The luminance (Rec. 601) of a BGR colour."""
    return float(bgr @ _LUMA_BGR)


def classify_one(colour: np.ndarray, black: np.ndarray, white: np.ndarray) -> tuple[str, float]:
    """The coded colour name of one circle and a margin in 0..1 (0 = on a decision boundary)."""
    span = np.maximum(white - black, 8.0)
    n = (colour - black) / span
    chroma = n - n.mean()
    mag = float(np.linalg.norm(chroma))
    if mag < GRAY_CHROMA:
        return "gray", min(1.0, (GRAY_CHROMA - mag) / GRAY_CHROMA * 2)
    unit = chroma / mag
    sims = sorted(((float(unit @ d), name) for name, d in _DIRS.items()), reverse=True)
    best, name = sims[0]
    angle_margin = (best - sims[1][0]) / 1.5
    mag_margin = min(1.0, (mag - GRAY_CHROMA) / GRAY_CHROMA)
    return name, max(0.0, min(1.0, angle_margin, mag_margin))


def classify(black: np.ndarray, white: np.ndarray, coded: list[np.ndarray],
             lum_sorted: list[float]) -> tuple[tuple[str, str, str], float] | None:
    """Names of the three coded circles (B, C, D) and a confidence, or None if not a tag."""
    contrast = luma(white) - luma(black)
    if contrast < MIN_CONTRAST:
        return None
    if lum_sorted[1] - lum_sorted[0] < 0.05 * contrast:
        return None                                  # no clearly darkest circle
    for c in coded:
        ln = (luma(c) - luma(black)) / contrast
        if ln > 0.85:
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

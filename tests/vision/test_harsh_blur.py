"""The harsh set's long exposure (session 11): a side of the square that the blur filled.

Pictures from ``benchmarks/tag_detect.py``'s harsh set (tests/fixtures/harsh/README.md), each
the case of one rule of ``vision/detector.py``: a side of the square whose gap the blur filled
(``PAPER_RATIO_BLURRED``, ``SMEAR_MIN``), and a square where that rule must not read.
"""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np

from ardrone_gcs.vision import detector
from ardrone_gcs.vision.detector import SMEAR_MIN, detect_tags

FIX = Path(__file__).resolve().parents[1] / "fixtures" / "harsh"


def _found(name: str) -> list[tuple[int, tuple[float, float]]]:
    img = cv2.imread(str(FIX / name))
    assert img is not None, name
    return [(s.value, s.center) for s in detect_tags(img)]


def _read_at(found: list[tuple[int, tuple[float, float]]], value: int, at: tuple[float, float]) -> bool:
    return any(v == value and math.dist(c, at) < 3.0 for v, c in found)


def test_a_side_the_blur_filled_is_still_a_tag():
    """blurred_side_1679mm.png: tag 48 at 1.68 m, 30 ms at 1 m/s and 120 deg/s; the gap of
    one pair of sides reads 0.67 / 0.71 of black..white (under PAPER_RATIO), the other pair's
    1.06 / 1.01, and its black circle is smeared along the darkened sides. Before: not read."""
    found = _found("blurred_side_1679mm.png")
    assert _read_at(found, 48, (108.8, 61.5))
    assert {49, 56, 57} <= {v for v, _ in found}


def test_a_darkened_side_without_a_smeared_black_circle_is_no_tag():
    """darkened_side_unsmeared.png: two circles of tag 17 (its fourth in a glare spot) and two
    points of the brick floor beside them make a square with one darkened side, but the black
    circle is round (smear -0.08): no tag there (without the smear test: 17, a wrong value)."""
    assert _found("darkened_side_unsmeared.png") == []


def _disc(elongation: float) -> tuple[np.ndarray, np.ndarray]:
    """A dark disc of radius 4 on white paper, box-blurred along x by ``elongation`` px."""
    img = np.full((40, 40, 3), 230, np.uint8)
    cv2.circle(img, (20, 20), 4, (30, 30, 30), -1, lineType=cv2.LINE_AA)
    if elongation > 1:
        img = cv2.blur(img, (int(elongation), 1))
    bg = np.full((40, 40), 230, np.uint8)
    return img, bg


def test_the_smear_is_along_the_blur_only():
    """A round circle reads no smear in any direction; one blurred 12 px along x reads it
    along x (above SMEAR_MIN) and not along y."""
    img, bg = _disc(1)
    rel = float(img[20, 20, 0]) / 230.0
    for along in ((1.0, 0.0), (0.0, 1.0), (1.0, 1.0)):
        assert abs(detector._smear(img, bg, (20.0, 20.0), along, 4.0, rel)) < 0.1
    img, bg = _disc(12)
    rel = float(img[20, 20, 0]) / 230.0
    assert detector._smear(img, bg, (20.0, 20.0), (1.0, 0.0), 4.0, rel) > SMEAR_MIN
    assert detector._smear(img, bg, (20.0, 20.0), (0.0, 1.0), 4.0, rel) < 0.0

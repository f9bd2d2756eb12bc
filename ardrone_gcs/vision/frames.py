"""A decoded picture to the BGR image the detector reads, with OpenCV (``protocol/`` is numpy only).

The same bytes as ``protocol.uvlc.to_bgr`` (spec 5.12, tests/vision/test_frames.py checks every
chroma pair and odd sizes against it) in a third of its time (0.27 -> 0.09 ms a QCIF picture,
hot; the station's detector thread converts every bottom picture, 15 a second):
``(y << 8 + t) >> 8`` is ``y + (t >> 8)``, so each chroma term is shifted once per 2x2 block
(int16: the terms are within +-227), upsampled by OpenCV's nearest-neighbour resize (an exact
copy at twice the size) and added to Y by OpenCV's saturating add (the clip to 0..255).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import cv2
import numpy as np

if TYPE_CHECKING:
    from ardrone_gcs.protocol.uvlc import Picture


def ycbcr_to_bgr(y: np.ndarray, cb: np.ndarray, cr: np.ndarray) -> np.ndarray:
    """Full-range planes (chroma at half size, rounded up) to an H x W x 3 uint8 BGR image."""
    h, w = y.shape
    u = cb.astype(np.int32) - 128
    v = cr.astype(np.int32) - 128
    b, g, r = (454 * u) >> 8, (-88 * u - 183 * v) >> 8, (359 * v) >> 8
    d = cv2.merge([b.astype(np.int16), g.astype(np.int16), r.astype(np.int16)])
    up = cv2.resize(d, (2 * d.shape[1], 2 * d.shape[0]), interpolation=cv2.INTER_NEAREST)
    if up.shape[:2] != (h, w):
        up = up[:h, :w]
    return cv2.add(up, cv2.cvtColor(y, cv2.COLOR_GRAY2BGR).astype(np.int16), dtype=cv2.CV_8U)


def to_bgr(picture: Picture) -> np.ndarray:
    """A decoded picture as the H x W x 3 uint8 BGR image of ``protocol.uvlc.to_bgr``."""
    return ycbcr_to_bgr(picture.y, picture.cb, picture.cr)

"""The simulator's OpenCV colour conversion gives the encoder's planes (bgr_to_ycbcr) to within 1."""

from __future__ import annotations

import cv2
import numpy as np

from ardrone_gcs.protocol.uvlc import bgr_to_ycbcr, decode_picture
from ardrone_gcs.sim.camera import encode, ycbcr


def test_ycbcr_matches_the_encoders_conversion():
    """Smooth and noisy pictures: every sample within 1 of bgr_to_ycbcr, almost all equal."""
    rng = np.random.default_rng(3)
    for sigma in (0.0, 1.5, 4.0):
        img = rng.integers(0, 256, (144, 176, 3), dtype=np.uint8)
        if sigma:
            img = cv2.GaussianBlur(img, (0, 0), sigma)
        for got, want in zip(ycbcr(img), bgr_to_ycbcr(img)):
            assert got.shape == want.shape and got.dtype == np.uint8
            diff = np.abs(got.astype(int) - want)
            assert diff.max() <= 1 and (diff > 0).mean() < 0.01


def test_simulator_encode_decodes_to_its_picture():
    """encode() (OpenCV conversion, then the UVLC encoder) decodes close to the picture."""
    rng = np.random.default_rng(4)
    img = cv2.GaussianBlur(rng.integers(0, 256, (144, 176, 3), dtype=np.uint8), (0, 0), 2.0)
    pic = decode_picture(encode(img, 9))
    y, _, _ = bgr_to_ycbcr(img)
    assert pic.complete and pic.frame_number == 9
    assert np.abs(pic.y.astype(int) - y).mean() < 2.0

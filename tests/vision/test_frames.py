"""vision/frames.py: the OpenCV conversion gives the protocol's (spec 5.12) bytes exactly."""

from __future__ import annotations

import numpy as np

from ardrone_gcs.protocol.uvlc import decode_picture, encode_picture
from ardrone_gcs.protocol.uvlc import to_bgr as protocol_to_bgr
from ardrone_gcs.protocol.uvlc import ycbcr_to_bgr as protocol_ycbcr_to_bgr
from ardrone_gcs.vision.frames import to_bgr, ycbcr_to_bgr


def test_every_chroma_pair_under_dark_light_and_random_luma_and_odd_sizes():
    cb, cr = np.meshgrid(np.arange(256, dtype=np.uint8), np.arange(256, dtype=np.uint8))
    rng = np.random.default_rng(9)
    y = rng.integers(0, 256, (512, 512)).astype(np.uint8)
    y[0::2, 0::2], y[1::2, 1::2] = 0, 255                 # the extremes under every pair
    got = ycbcr_to_bgr(y, cb, cr)
    assert got.dtype == np.uint8 and got.shape == (512, 512, 3)
    assert np.array_equal(got, protocol_ycbcr_to_bgr(y, cb, cr))
    for h, w in ((7, 9), (1, 1), (2, 3), (144, 176)):   # odd sizes: chroma planes rounded up
        yo = rng.integers(0, 256, (h, w)).astype(np.uint8)
        co = rng.integers(0, 256, ((h + 1) // 2, (w + 1) // 2)).astype(np.uint8)
        cr_o = co[::-1].copy()
        assert np.array_equal(ycbcr_to_bgr(yo, co, cr_o), protocol_ycbcr_to_bgr(yo, co, cr_o))


def test_a_decoded_picture_converts_as_the_protocol_converts_it():
    rng = np.random.default_rng(4)
    y = rng.integers(0, 256, (144, 176)).astype(np.uint8)
    cb = rng.integers(0, 256, (72, 88)).astype(np.uint8)
    cr = rng.integers(0, 256, (72, 88)).astype(np.uint8)
    pic = decode_picture(encode_picture(y, cb, cr, 0))
    assert np.array_equal(to_bgr(pic), protocol_to_bgr(pic))

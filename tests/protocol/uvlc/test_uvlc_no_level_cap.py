"""The encoder is SDK-faithful: no AC level cap (python-ardrone's +-127 is a compatibility option).

The SDK 1.8 encoder is not available here, so the reference is the quantiser itself: the levels
our stream carries must be exactly the quantiser's (F / Q truncated, no clipping), and the
decoded picture's PSNR must be that of the quantiser's theoretical reconstruction -- computed
independently with OpenCV's floating-point DCT -- within 0.1 dB, on pictures whose coefficients
go far beyond +-127 (vertical stripes, a checkerboard: the issue's 44.2 -> 18.7 dB and
41.3 -> 28.1 dB cases).
"""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from ardrone_gcs.protocol.uvlc import decode_picture
from ardrone_gcs.protocol.uvlc.decoder import decode_levels
from ardrone_gcs.protocol.uvlc.encoder import (
    PYTHON_ARDRONE_MAX_LEVEL, _blocks, encode_picture, quantise)
from ardrone_gcs.protocol.uvlc.idct import idct_blocks
from ardrone_gcs.protocol.uvlc.tables import ZIGZAG, layout, quant_factors


def stripes(w: int = 176, h: int = 144) -> np.ndarray:
    """Vertical stripes 4 px wide (one dark, one bright per block: AC levels up to 259)."""
    xx = np.arange(w)
    y = np.zeros((h, w), np.uint8)
    y[:, (xx // 4) % 2 == 0] = 235
    y[:, (xx // 4) % 2 == 1] = 20
    return y


def checkerboard(w: int = 176, h: int = 144) -> np.ndarray:
    """A checkerboard of 4 px squares."""
    yy, xx = np.mgrid[0:h, 0:w]
    return np.where((xx // 4 + yy // 4) % 2 == 0, 230, 25).astype(np.uint8)


def psnr(a: np.ndarray, b: np.ndarray) -> float:
    mse = float(np.mean((a.astype(float) - b.astype(float)) ** 2))
    return 99.0 if mse == 0 else 10 * np.log10(255.0 ** 2 / mse)


def theoretical(y: np.ndarray, quant: int) -> np.ndarray:
    """The quantiser's reconstruction of the luma plane, no level cap: OpenCV's float forward
    DCT, F / Q truncated (spec 5.14), dequantised and put back by the SDK's own integer IDCT
    (``idct_blocks``, checked against the SDK vectors: the decoder the drone's stream meets)."""
    q = quant_factors(quant).reshape(8, 8).astype(np.float64)
    out = np.empty_like(y)
    for r in range(0, y.shape[0], 8):
        for c in range(0, y.shape[1], 8):
            f = np.rint(cv2.dct(y[r:r + 8, c:c + 8].astype(np.float64)))
            lev = np.sign(f) * (np.abs(f) // q)
            lev[0, 0] = min(max(lev[0, 0], 1), 1023)
            block = idct_blocks((lev * q).reshape(1, 64).astype(np.int32)).reshape(8, 8)
            out[r:r + 8, c:c + 8] = np.clip(block, 0, 255)
    return out


@pytest.mark.parametrize("make, quant", [(stripes, 1), (stripes, 31), (checkerboard, 1)])
def test_psnr_matches_the_quantisers_theoretical_error(make, quant):
    """Decoded luma PSNR within 0.1 dB of the quantiser's own reconstruction, levels > 127 kept."""
    y = make()
    c = np.full((72, 88), 128, np.uint8)
    data = encode_picture(y, c, c, 1, quant=quant)
    levels, done = decode_levels(data)
    gobs, mbs = layout(176, 144)
    expected = quantise(_blocks(y, c, c, gobs, mbs), [quant] * gobs)
    assert all(done)
    assert np.array_equal(levels, expected)
    assert np.abs(levels[:, 1:]).max() > 127
    decoded = decode_picture(data).y
    assert psnr(decoded, y) == pytest.approx(psnr(theoretical(y, quant), y), abs=0.1)


@pytest.mark.parametrize("make", [stripes, checkerboard])
def test_the_python_ardrone_cap_costs_psnr_on_strong_patterns(make):
    """With levels capped at +-127 (the compatibility mode) the same patterns lose > 5 dB at
    the finest quantiser; without the cap nothing is clipped."""
    y = make()
    c = np.full((72, 88), 128, np.uint8)
    free = decode_picture(encode_picture(y, c, c, 1, quant=1)).y
    capped_data = encode_picture(y, c, c, 1, quant=1, max_level=PYTHON_ARDRONE_MAX_LEVEL)
    capped = decode_picture(capped_data).y
    assert np.abs(decode_levels(capped_data)[0][:, 1:]).max() <= 127
    assert psnr(free, y) > psnr(capped, y) + 5.0


def test_zigzag_is_a_permutation():
    """(Sanity of the comparison above: the level order is a permutation of 64.)"""
    assert sorted(ZIGZAG.tolist()) == list(range(64))

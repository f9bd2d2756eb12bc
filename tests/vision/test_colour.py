"""Colour classification relative to the tag's own black and white, and bilinear sampling."""

from __future__ import annotations

import numpy as np
import pytest

from ardrone_gcs.vision.colour import bilinear, classify, classify_one, patch_offsets
from ardrone_gcs.vision.tagcode import CODED_COLOURS, PALETTE


def _bgr(name: str) -> list[float]:
    r, g, b = PALETTE[name]
    return [float(b), float(g), float(r)]


@pytest.mark.parametrize("name", CODED_COLOURS)
def test_palette_colours_classify_as_themselves(name):
    """Each palette colour, seen against palette black and white, is classified as itself."""
    got, margin = classify_one(_bgr(name), _bgr("black"), _bgr("white"))
    assert got == name and margin > 0.3


@pytest.mark.parametrize("name", CODED_COLOURS)
def test_faded_and_tinted_colours(name):
    """Mixed 40 % with the paper (blur) and under a warm tint, the colour still reads right."""
    tint = np.array([0.75, 0.95, 1.15])                   # BGR gains: warm light
    black = np.array(_bgr("black")) * tint + 20
    white = np.array(_bgr("white")) * tint
    colour = (0.6 * np.array(_bgr(name)) + 0.4 * 255.0) * tint
    got, _ = classify_one(colour.tolist(), black.tolist(), white.tolist())
    assert got == name


def test_low_contrast_or_no_dark_reference_is_no_tag():
    """Too little black-to-white contrast, or coded circles as light as paper, give None."""
    black, white = [100.0] * 3, [130.0] * 3
    assert classify(black, white, [_bgr("blue")] * 3, [100.0, 120.0, 120.0, 120.0]) is None
    black, white = _bgr("black"), _bgr("white")
    light = [240.0, 240.0, 240.0]
    assert classify(black, white, [light, _bgr("red"), _bgr("red")], [0.0, 80.0, 80.0, 240.0]) is None


def test_bilinear_sampling():
    """bilinear() interpolates between pixel centres and clamps at the picture's edge."""
    img = np.zeros((4, 4, 3), np.uint8)
    img[:, 2:] = 200
    got = bilinear(img, np.array([1.5, 0.0, 10.0]), np.array([1.0, 0.0, 1.0]))
    assert got[:, 0].tolist() == pytest.approx([100.0, 0.0, 200.0], abs=0.5)
    assert patch_offsets(1).tolist() == [[0.0, 0.0]]
    assert sorted(map(tuple, patch_offsets(2).tolist())) == [(-0.5, -0.5), (-0.5, 0.5), (0.5, -0.5), (0.5, 0.5)]


def test_gray_darker_than_printed_gray_is_no_tag():
    """A "gray" circle much darker than half way from black to white is a floor's dark spot."""
    black, white = _bgr("black"), _bgr("white")
    dark_gray = [40.0, 40.0, 40.0]                      # 0.16 of the way: not a printed gray
    assert classify(black, white, [dark_gray, _bgr("red"), _bgr("blue")], [0.0, 40.0, 70.0, 80.0]) is None
    mid_gray = [128.0, 128.0, 128.0]
    got = classify(black, white, [mid_gray, _bgr("red"), _bgr("blue")], [0.0, 70.0, 80.0, 128.0])
    assert got is not None and got[0] == ("gray", "red", "blue")


def test_gray_under_clipped_paper_keeps_its_margin():
    """Paper clipped in one channel (a warm cast saturating blue): a gray reads gray with a
    confident margin (that channel's normalised value is only an upper bound)."""
    black, white = [0.0, 0.0, 0.0], [255.0, 255.0, 191.0]
    got, margin = classify_one([153.0, 128.0, 96.0], black, white)
    assert got == "gray" and margin > 0.5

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


def _bilinear_reference(img: np.ndarray, x: float, y: float) -> list[float]:
    """One point, step by step: clamp, the four neighbours, interpolate (float32 samples times
    float64 weights, as numpy promotes them)."""
    h, w = img.shape[:2]
    x = min(max(x, 0.0), w - 1.001)
    y = min(max(y, 0.0), h - 1.001)
    x0, y0 = int(x), int(y)
    fx, fy = x - x0, y - y0
    out = []
    for c in range(3):
        p00, p01 = float(img[y0, x0, c]), float(img[y0, x0 + 1, c])
        p10, p11 = float(img[y0 + 1, x0, c]), float(img[y0 + 1, x0 + 1, c])
        top = p00 + (p01 - p00) * fx
        bot = p10 + (p11 - p10) * fx
        out.append(top + (bot - top) * fy)
    return out


def test_bilinear_equals_the_point_by_point_reference():
    """The one-gather bilinear (``take`` of the four neighbours) gives, value for value, the
    step-by-step interpolation of each point, inside, on the edges and clamped beyond them."""
    rng = np.random.default_rng(8)
    for shape in ((144, 176, 3), (9, 7, 3)):
        img = rng.integers(0, 256, shape, dtype=np.uint8)
        xs = np.concatenate([rng.uniform(-4, shape[1] + 4, 300), [0.0, shape[1] - 1.0, 0.5]])
        ys = np.concatenate([rng.uniform(-4, shape[0] + 4, 300), [shape[0] - 1.0, 0.0, 0.5]])
        got = bilinear(img, xs, ys)
        assert got.shape == (xs.size, 3)
        assert got.tolist() == [_bilinear_reference(img, x, y) for x, y in zip(xs.tolist(), ys.tolist())]


def test_a_glare_lifted_black_as_dark_as_a_colour_reads_when_alone_colourless():
    """A glare spot lifts the black circle to a blue circle's lightness: no clearly darkest
    circle, which on a floor means no tag; but when the black is the tag's only colourless
    circle (``lone_black``, the detector's colour-spread test) it is still the reference."""
    black, white = (150.0, 150.0, 150.0), (250.0, 250.0, 250.0)
    blue, red, green = (230.0, 150.0, 110.0), (150.0, 140.0, 235.0), (150.0, 215.0, 140.0)
    lums = sorted([150.0, 0.114 * 230 + 0.587 * 150 + 0.299 * 110, 0.114 * 150 + 0.587 * 140 + 0.299 * 235,
                   0.114 * 150 + 0.587 * 215 + 0.299 * 140])
    assert lums[1] - lums[0] < 0.05 * 100                  # the blue as dark as the lifted black
    assert classify(black, white, [blue, red, green], lum_sorted=lums) is None
    got = classify(black, white, [blue, red, green], lum_sorted=lums, lone_black=True)
    assert got is not None and got[0] == ("blue", "red", "green"), got

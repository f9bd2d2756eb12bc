"""Encoder then decoder on natural-looking pictures: quality, sizes, stream rules, colour."""

from __future__ import annotations

import numpy as np
import pytest

from ardrone_gcs.errors import VideoError
from ardrone_gcs.protocol.uvlc import (
    bgr_to_ycbcr, decode_picture, encode_bgr, encode_picture, to_bgr, to_rgb)
from ardrone_gcs.protocol.uvlc.decoder import decode_levels
from uvlc_images import busy_scene, floor_with_tags, gradient, psnr, texture, to_bits

SIZES = {"qcif": (176, 144), "qvga": (320, 240)}
IMAGES = {"gradient": gradient, "texture": texture, "floor": floor_with_tags, "busy": busy_scene}


@pytest.mark.parametrize("size", SIZES)
@pytest.mark.parametrize("image", IMAGES)
def test_luma_psnr_at_the_drone_quantiser(size, image):
    """Encode/decode at PQUANT 31 keeps luma PSNR >= 30 dB (chroma >= 30 dB too)."""
    w, h = SIZES[size]
    bgr = IMAGES[image](w, h)
    data = encode_bgr(bgr, frame_number=9)
    pic = decode_picture(data)
    y, cb, cr = bgr_to_ycbcr(bgr)
    assert pic.complete and (pic.width, pic.height, pic.frame_number, pic.quant) == (w, h, 9, 31)
    assert psnr(y, pic.y) >= 30.0
    assert psnr(cb, pic.cb) >= 30.0 and psnr(cr, pic.cr) >= 30.0


def test_picture_sizes_are_like_the_drones():
    """A busy QVGA scene takes 12-25 kB, QCIF pictures a few kB; flat content is smaller."""
    qvga = [len(encode_bgr(busy_scene(320, 240, s), 1)) for s in range(3)]
    assert all(12_000 <= n <= 25_000 for n in qvga), qvga
    qcif = [len(encode_bgr(f(176, 144), 1)) for f in IMAGES.values()]
    assert all(1_000 <= n <= 8_000 for n in qcif), qcif
    assert len(encode_bgr(gradient(320, 240), 1)) < min(qvga)


def test_stream_follows_the_encoder_rules():
    """Spec 5.14: PSC at byte 0, MBC 0 and MBDESC bit 7 set, never MBDIFF, DC >= 1, end code, 4-byte padding."""
    data = encode_bgr(floor_with_tags(176, 144), 77)
    assert len(data) % 4 == 0
    bits = to_bits(data)
    assert bits[:22] == "0" * 16 + "100000" and bits[22:24] == "01" and bits[24:27] == "010"
    assert int(bits[35:67], 2) == 77
    end = bits.rindex("0" * 16 + "111111")
    assert end % 8 == 0 and set(bits[end + 22:]) <= {"0"} and len(bits) - end - 22 < 32
    levels, done = decode_levels(data)
    assert all(done) and levels[:, 0].min() >= 1 and np.abs(levels[:, 1:]).max() <= 127
    assert bits[67] == "0" and bits[68] == "1" and bits[69] == "0"   # MBC, bit 7, no MBDIFF


def test_uniform_black_picture_forces_dc_to_one():
    """A black picture has DC 0 everywhere, which the encoder raises to level 1 (spec 5.14)."""
    y = np.zeros((144, 176), np.uint8)
    c = np.full((72, 88), 128, np.uint8)
    levels, _ = decode_levels(encode_picture(y, c, c, 0))
    assert (levels[0::6, 0] == 1).all()
    assert not levels[0::6, 1:].any()


def test_frame_number_is_stored_modulo_2_32():
    """PFRAME is a 32-bit counter."""
    y = np.full((144, 176), 90, np.uint8)
    c = np.full((72, 88), 128, np.uint8)
    assert decode_picture(encode_picture(y, c, c, 2**32 + 5)).frame_number == 5


def test_per_gob_quantisers_round_trip():
    """GQUANT per GOB (bit-rate control) is written and used; coarser quantisers cost quality."""
    bgr = texture(176, 144)
    y, cb, cr = bgr_to_ycbcr(bgr)
    quants = [31, 2, 4, 8, 12, 16, 20, 25, 30]
    pic = decode_picture(encode_picture(y, cb, cr, 1, 31, quants))
    assert pic.gob_quants == tuple(quants) and pic.complete
    fine = psnr(y[16:32], pic.y[16:32])
    coarse = psnr(y[128:144], pic.y[128:144])
    assert fine > coarse + 3


@pytest.mark.parametrize("bad", [(100, 80), (176, 145), (1408, 1152)])
def test_encoder_refuses_sizes_uvlc_cannot_carry(bad):
    """Sizes that are no UVLC picture size (or have more than 31 GOBs) raise VideoError."""
    w, h = bad
    with pytest.raises(VideoError):
        encode_picture(np.zeros((h, w), np.uint8), np.zeros((h // 2, w // 2), np.uint8),
                       np.zeros((h // 2, w // 2), np.uint8), 0)


def test_encoder_refuses_mismatched_planes_and_images():
    """Chroma of the wrong size, or a non-BGR image, raise VideoError."""
    with pytest.raises(VideoError):
        encode_picture(np.zeros((144, 176), np.uint8), np.zeros((70, 88), np.uint8),
                       np.zeros((72, 88), np.uint8), 0)
    with pytest.raises(VideoError):
        encode_bgr(np.zeros((144, 176), np.uint8), 0)


def test_qqcif_size_is_encoded_on_its_macroblock_area():
    """88x72 (4 x 5 macroblocks) encodes and decodes; the uncovered border is black."""
    bgr = gradient(88, 72)
    pic = decode_picture(encode_bgr(bgr, 3))
    y, _, _ = bgr_to_ycbcr(bgr)
    assert pic.y.shape == (72, 88) and pic.complete
    assert psnr(y[:64, :80], pic.y[:64, :80]) > 30
    assert (pic.y[64:] == 0).all() and (pic.cb[32:] == 128).all()


def _reference_rgb(y: int, cb: int, cr: int) -> tuple[int, int, int]:
    def lim(t: int) -> int:
        return 0 if t <= 0 else min(t >> 8, 255)
    u, v = cb - 128, cr - 128
    return lim(256 * y + 359 * v), lim(256 * y - 88 * u - 183 * v), lim(256 * y + 454 * u)


def test_colour_conversion_is_the_sdk_formula():
    """to_rgb/to_bgr follow spec 5.12 exactly, chroma shared by each 2x2 luma square."""
    rng = np.random.default_rng(4)
    y = rng.integers(0, 256, (144, 176)).astype(np.uint8)
    y[0, :4] = [0, 255, 16, 235]
    cb = rng.integers(0, 256, (72, 88)).astype(np.uint8)
    cr = rng.integers(0, 256, (72, 88)).astype(np.uint8)
    cb[0, 0], cr[0, 0] = 0, 255
    pic = decode_picture(encode_picture(y, cb, cr, 0))
    rgb, bgr = to_rgb(pic), to_bgr(pic)
    assert rgb.shape == (144, 176, 3) and rgb.dtype == np.uint8
    assert (bgr[..., ::-1] == rgb).all()
    for r, c in list(zip(rng.integers(0, 144, 300), rng.integers(0, 176, 300))) + [(0, 0), (1, 1)]:
        want = _reference_rgb(int(pic.y[r, c]), int(pic.cb[r // 2, c // 2]),
                              int(pic.cr[r // 2, c // 2]))
        assert tuple(int(v) for v in rgb[r, c]) == want


def test_colour_conversion_is_exact_for_every_chroma_pair_and_odd_sizes():
    """Every (Cb, Cr) pair under each of four luma values, every pixel, against spec 5.12
    written out on upsampled planes (the conversion shifts each chroma term per 2x2 block)."""
    from ardrone_gcs.protocol.uvlc.color import ycbcr_to_bgr

    def spec(y, cb, cr):
        h, w = y.shape
        u = np.repeat(np.repeat(cb.astype(np.int64) - 128, 2, 0), 2, 1)[:h, :w]
        v = np.repeat(np.repeat(cr.astype(np.int64) - 128, 2, 0), 2, 1)[:h, :w]
        yy = y.astype(np.int64) * 256
        lim = lambda t: np.clip(t >> 8, 0, 255).astype(np.uint8)   # noqa: E731
        return np.stack((lim(yy + 454 * u), lim(yy - 88 * u - 183 * v), lim(yy + 359 * v)), -1)

    cb, cr = np.meshgrid(np.arange(256, dtype=np.uint8), np.arange(256, dtype=np.uint8))
    rng = np.random.default_rng(9)
    y = rng.integers(0, 256, (512, 512)).astype(np.uint8)
    y[0::2, 0::2], y[1::2, 1::2] = 0, 255                 # the extremes under every pair
    assert (ycbcr_to_bgr(y, cb, cr) == spec(y, cb, cr)).all()
    for h, w in ((7, 9), (1, 1), (2, 3)):                 # odd sizes: chroma planes rounded up
        yo = rng.integers(0, 256, (h, w)).astype(np.uint8)
        co = rng.integers(0, 256, ((h + 1) // 2, (w + 1) // 2)).astype(np.uint8)
        assert (ycbcr_to_bgr(yo, co, co[::-1].copy()) == spec(yo, co, co[::-1].copy())).all()


def test_bgr_round_trip_keeps_colours():
    """A BGR image survives encode_bgr -> decode -> to_bgr within a few levels on flat areas."""
    bgr = np.zeros((144, 176, 3), np.uint8)
    bgr[:, :88] = (200, 60, 30)
    bgr[:, 88:] = (30, 180, 220)
    out = to_bgr(decode_picture(encode_bgr(bgr, 0)))
    assert np.abs(out[10:-10, 10:78].astype(int) - (200, 60, 30)).max() <= 6
    assert np.abs(out[10:-10, 98:-10].astype(int) - (30, 180, 220)).max() <= 6

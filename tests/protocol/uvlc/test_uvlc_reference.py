"""The decoder against the SDK's own decodes of the synthetic vectors, and the encoder against them."""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

from ardrone_gcs.protocol.uvlc import decode_picture
from ardrone_gcs.protocol.uvlc.decoder import decode_levels
from ardrone_gcs.protocol.uvlc.encoder import encode_levels

NAMES = ["uvlc_qcif_q31_random", "uvlc_qvga_gobquant_random", "uvlc_qvga_q31_pattern",
         "uvlc_qvga_q31_random"]

HEADERS = {   # from tests/fixtures/video/README.md
    "uvlc_qcif_q31_random": (176, 144, 1003, (31,) * 9),
    "uvlc_qvga_gobquant_random": (320, 240, 1002,
                                  (31, 1, 2, 3, 5, 7, 10, 13, 16, 19, 22, 25, 28, 30, 31)),
    "uvlc_qvga_q31_pattern": (320, 240, 1004, (31,) * 15),
    "uvlc_qvga_q31_random": (320, 240, 1001, (31,) * 15),
}


@pytest.mark.parametrize("name", NAMES)
def test_decode_matches_sdk_reference_byte_for_byte(vectors, name):
    """Each synthetic vector decodes to exactly the SDK 1.8 decoder's I420 output."""
    data, ref = vectors[name]
    pic = decode_picture(data)
    assert pic.complete
    out = pic.i420()
    assert len(out) == len(ref)
    if out != ref:
        diff = np.flatnonzero(np.frombuffer(out, np.uint8) != np.frombuffer(ref, np.uint8))
        pytest.fail(f"{diff.size} samples differ, first at byte {diff[0]}")
    assert hashlib.sha256(out).digest() == hashlib.sha256(ref).digest()


@pytest.mark.parametrize("name", NAMES)
def test_header_fields(vectors, name):
    """Size, PFRAME as stored, PQUANT and every GOB's quantiser are reported as in the README."""
    pic = decode_picture(vectors[name][0])
    w, h, frame, quants = HEADERS[name]
    assert (pic.width, pic.height, pic.frame_number, pic.quant) == (w, h, frame, 31)
    assert pic.gob_quants == quants
    assert pic.y.shape == (h, w) and pic.cb.shape == pic.cr.shape == (h // 2, w // 2)
    assert pic.y.dtype == pic.cb.dtype == pic.cr.dtype == np.uint8
    assert pic.gobs == (True,) * (h // 16)


@pytest.mark.parametrize("name", NAMES)
def test_reencoding_the_levels_reproduces_the_vector(vectors, name):
    """The encoder's bitstream builder writes exactly the reference encoder's bytes (spec 5.14 layout)."""
    data = vectors[name][0]
    pic = decode_picture(data)
    levels, done = decode_levels(data)
    assert all(done)
    assert np.abs(levels[:, 1:]).max() <= 158 and levels[:, 0].min() >= 1
    again = encode_levels(levels, pic.width, pic.height, pic.frame_number, pic.quant,
                          pic.gob_quants)
    assert again == data


def test_pattern_vector_keeps_levels_above_127(vectors):
    """Levels beyond python-ardrone's 127 limit (the pattern vector has 158) are decoded."""
    levels, _ = decode_levels(vectors["uvlc_qvga_q31_pattern"][0])
    assert np.abs(levels).max() >= 128

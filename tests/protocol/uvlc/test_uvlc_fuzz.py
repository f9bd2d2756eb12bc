"""Fuzz: 20,000+ damaged datagrams give a Picture or VideoError, never another exception or a hang."""

from __future__ import annotations

import numpy as np
import pytest

from ardrone_gcs.errors import VideoError
from ardrone_gcs.protocol.uvlc import decode_picture, encode_bgr
from uvlc_images import busy_scene, floor_with_tags, gradient, texture

CASES = 20_000                 #: in all, of which
VECTOR_CASES = 500             #: mutations of the (large, slow to decode) reference vectors


def _mutate(rng: np.random.Generator, data: bytes, other: bytes) -> bytes:
    """One random damage of ``data`` (flips, cuts, insertions, garbage, header fields, splices)."""
    buf = bytearray(data)
    kind = int(rng.integers(0, 10))
    n = len(buf)
    if kind <= 2:                                         # a few flipped bits anywhere
        for _ in range(int(rng.integers(1, 9))):
            i = int(rng.integers(0, n))
            buf[i] ^= 1 << int(rng.integers(0, 8))
    elif kind == 3:                                       # truncation
        del buf[int(rng.integers(0, n)):]
    elif kind == 4:                                       # bytes inserted or deleted
        i = int(rng.integers(0, n))
        if rng.random() < 0.5:
            buf[i:i] = rng.integers(0, 256, int(rng.integers(1, 9)), dtype=np.uint8).tobytes()
        else:
            del buf[i:i + int(rng.integers(1, 9))]
    elif kind == 5:                                       # a span of garbage
        i = int(rng.integers(4, n))
        k = int(rng.integers(1, 200))
        buf[i:i + k] = rng.integers(0, 256, k, dtype=np.uint8).tobytes()
    elif kind == 6:                                       # a span of zeros or ones
        i = int(rng.integers(0, n))
        k = int(rng.integers(1, 64))
        buf[i:i + k] = (b"\xff" if rng.random() < 0.5 else b"\x00") * k
    elif kind == 7:                                       # header fields (first word)
        buf[int(rng.integers(0, 8))] = int(rng.integers(0, 256))
    elif kind == 8:                                       # splice with another picture
        i, j = int(rng.integers(0, n)), int(rng.integers(0, len(other)))
        buf = buf[:i] + bytearray(other[j:])
    else:                                                 # pure garbage, half with a PSC
        k = int(rng.integers(0, 600))
        buf = bytearray(rng.integers(0, 256, k, dtype=np.uint8).tobytes())
        if rng.random() < 0.5:
            buf[:4] = bytes([0x43, int(rng.choice([0x81, 0x82, 0x41, 0x42, 0x61])), 0, 0])
    return bytes(buf)


@pytest.fixture(scope="module")
def encoder_output() -> list[bytes]:
    """Encoder pictures: 88x72 (most of the work: cheap to decode) and QCIF."""
    small = [encode_bgr(f(88, 72), i) for i, f in enumerate((gradient, texture, busy_scene))]
    qcif = [encode_bgr(floor_with_tags(176, 144), 7), encode_bgr(busy_scene(176, 144), 8)]
    return small * 8 + qcif


def _fuzz(sources: list[bytes], cases: int, seed: int) -> dict[str, int]:
    """Decode ``cases`` mutations of ``sources``; fail on anything but a Picture or VideoError."""
    rng = np.random.default_rng(seed)
    outcomes = {"complete": 0, "partial": 0, "error": 0}
    for case in range(cases):
        src = sources[int(rng.integers(0, len(sources)))]
        data = _mutate(rng, src, sources[int(rng.integers(0, len(sources)))])
        try:
            pic = decode_picture(data)
        except VideoError:
            outcomes["error"] += 1
            continue
        except Exception as exc:                          # pragma: no cover - the failure
            pytest.fail(f"case {case}: {type(exc).__name__}: {exc} on {data[:16].hex()}...")
        h, w = pic.height, pic.width
        assert pic.y.shape == (h, w) and pic.cb.shape == pic.cr.shape == (h // 2, w // 2)
        assert pic.y.dtype == np.uint8 and pic.cb.dtype == np.uint8
        assert len(pic.gobs) == h // 16
        assert not pic.complete or all(pic.gobs)
        outcomes["complete" if pic.complete else "partial"] += 1
    return outcomes


def test_fuzz_encoder_output(encoder_output):
    """19,500 mutations of encoder pictures: a well-formed Picture or VideoError, all outcomes seen."""
    outcomes = _fuzz(encoder_output, CASES - VECTOR_CASES, seed=20240613)
    assert min(outcomes.values()) > (CASES - VECTOR_CASES) // 20, outcomes


def test_fuzz_reference_vectors(vectors):
    """500 mutations of the four SDK reference vectors (QVGA and QCIF, levels up to 158)."""
    outcomes = _fuzz([v[0] for v in vectors.values()], VECTOR_CASES, seed=1306)
    assert min(outcomes.values()) > VECTOR_CASES // 20, outcomes

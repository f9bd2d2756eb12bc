"""Level-domain round trips: any levels the syntax allows survive encode_levels -> decode_levels."""

from __future__ import annotations

import numpy as np
import pytest

from ardrone_gcs.protocol.uvlc import decode_picture
from ardrone_gcs.protocol.uvlc.decoder import decode_levels
from ardrone_gcs.protocol.uvlc.encoder import encode_levels


def _random_levels(rng: np.random.Generator, nblocks: int, max_ac: int) -> np.ndarray:
    """Sparse zig-zag levels: DC 1..1023, a random number of AC anywhere, |AC| <= max_ac."""
    lev = np.zeros((nblocks, 64), dtype=np.int64)
    lev[:, 0] = rng.integers(1, 1024, nblocks)
    density = rng.choice([0.0, 0.05, 0.3, 1.0], nblocks)
    mask = rng.random((nblocks, 63)) < density[:, None]
    mags = np.where(rng.random((nblocks, 63)) < 0.7, rng.integers(1, 4, (nblocks, 63)),
                    rng.integers(1, max_ac + 1, (nblocks, 63)))
    signs = np.where(rng.random((nblocks, 63)) < 0.5, -1, 1)
    lev[:, 1:] = np.where(mask, mags * signs, 0)
    return lev


@pytest.mark.parametrize("seed", range(12))
def test_levels_round_trip(seed):
    """Random levels (runs 0-62, |AC| up to 1023, DC 1-1023, per-GOB quantisers) decode unchanged."""
    rng = np.random.default_rng(seed)
    w, h = [(88, 72), (176, 144), (320, 240), (160, 120)][seed % 4]
    gobs, mbs = h // 16, w // 16
    levels = _random_levels(rng, gobs * mbs * 6, max_ac=[127, 511, 1023][seed % 3])
    quants = [31] + [int(q) for q in rng.integers(1, 32, gobs - 1)]
    data = encode_levels(levels, w, h, seed, 31, quants)
    got, done = decode_levels(data)
    assert all(done)
    assert np.array_equal(got, levels)
    pic = decode_picture(data)
    assert pic.complete and pic.gob_quants == tuple(quants) and pic.frame_number == seed


def test_full_blocks_and_the_longest_run():
    """A block with all 63 AC coefficients, and one whose only AC is at index 63 (run 62)."""
    levels = np.zeros((9 * 11 * 6, 64), dtype=np.int64)
    levels[:, 0] = 50
    levels[0, 1:] = np.arange(1, 64) * np.where(np.arange(63) % 2, -1, 1)
    levels[7, 63] = -5                                     # run 62: the longest run
    data = encode_levels(levels, 176, 144, 0)
    got, done = decode_levels(data)
    assert all(done) and np.array_equal(got, levels)


def test_levels_beyond_the_code_range_are_refused():
    """|AC| > 1023 or a DC outside 0..1023 cannot be written: VideoError, not a wrong stream."""
    from ardrone_gcs.errors import VideoError

    levels = np.zeros((4 * 5 * 6, 64), dtype=np.int64)
    levels[:, 0] = 10
    levels[3, 5] = 1024
    with pytest.raises(VideoError):
        encode_levels(levels, 88, 72, 0)
    levels[3, 5] = 0
    levels[2, 0] = 1024
    with pytest.raises(VideoError):
        encode_levels(levels, 88, 72, 0)

"""The fast path's pairs longer than 16 bits: decoded only where the walk meets one, then the
tables mended around it (``fast.long_pair``, ``fast._Tables.fix_long``). Equal to the careful
path (which decodes every such position up front, ``bits._long_pairs``) in every case."""

from __future__ import annotations

import numpy as np
import pytest

from ardrone_gcs.protocol.uvlc import fast
from ardrone_gcs.protocol.uvlc.bits import PAIR16, UNKNOWN, _long_pairs, windows
from ardrone_gcs.protocol.uvlc.decoder import decode_careful
from ardrone_gcs.protocol.uvlc.encoder import encode_levels
from ardrone_gcs.protocol.uvlc.walk import _header

QCIF_BLOCKS = 9 * 11 * 6


def _same(a, b) -> bool:
    return (np.array_equal(a.y, b.y) and np.array_equal(a.cb, b.cb)
            and np.array_equal(a.cr, b.cr) and a.header() == b.header())


@pytest.fixture
def fixes(monkeypatch):
    """The positions ``fix_long`` was called for, decode by decode."""
    seen: list[int] = []
    real = fast._Tables.fix_long

    def counting(self, q):
        seen.append(q)
        return real(self, q)

    monkeypatch.setattr(fast._Tables, "fix_long", counting)
    return seen


def test_long_pair_is_the_vector_decoders_pair():
    """Every position whose pair does not fit in 16 bits, in random streams rich in zero bits
    (long run codes, long level codes, invalid codes): the scalar decoder gives the record and
    validity ``bits._long_pairs`` gives."""
    rng = np.random.default_rng(23)
    checked = invalid = 0
    for density in (0.5, 0.25, 0.12, 0.06):
        data = (rng.random(4000 * 8) < density).astype(np.uint8)
        raw = np.packbits(data).tobytes()
        win, nbits = windows(raw)
        h = (win >> 16).astype(np.intp)
        where = np.flatnonzero(PAIR16.take(h[:nbits - 48]) == UNKNOWN)
        rec, ok = _long_pairs(win, h, where)
        for q, r, good in zip(where.tolist(), rec.tolist(), ok.tolist()):
            got = fast.long_pair(h.data, q)
            if not good:
                assert got is None, q
                invalid += 1
                continue
            length, run, level = got
            assert (length, run + 1, level) == (r & 0xFF, (r >> 8) & 0xFF, r >> 24), q
            checked += 1
    assert checked > 1000 and invalid > 1000


def _levels_with_longs(rng: np.random.Generator, share: float) -> np.ndarray:
    """QCIF levels where about ``share`` of the coded ACs make pairs longer than 16 bits: levels
    of 128..1023 (17+ bit level codes), or runs of 32+ before a level of 4+ (12-bit run code).
    Lists of every length, up to all 63 coefficients."""
    lv = np.zeros((QCIF_BLOCKS, 64), dtype=np.int64)
    lv[:, 0] = rng.integers(1, 1024, QCIF_BLOCKS)
    for b in range(QCIF_BLOCKS):
        n = int(rng.choice([0, 1, 3, 7, 8, 9, 15, 16, 17, 30, 63]))
        pos = np.sort(rng.choice(np.arange(1, 64), n, replace=False))
        vals = rng.integers(1, 6, n) * rng.choice([-1, 1], n)
        big = rng.random(n) < share
        vals[big] = rng.integers(128, 1024, int(big.sum())) * rng.choice([-1, 1], int(big.sum()))
        lv[b, pos] = vals
        if b % 7 == 0:                                  # a long run then a middling level
            lv[b, 1:] = 0
            lv[b, 40] = int(rng.integers(4, 60))
            lv[b, 41] = 300
    return lv


@pytest.mark.parametrize("share", [0.02, 0.2, 1.0])
def test_longer_pairs_anywhere_in_a_list(share, fixes):
    """Longer pairs first in a list, at the 8-pair hop boundaries, several in a row, in lists of
    up to 63 pairs, in consecutive blocks: taken by the fast path (fixed where met) and equal to
    the careful path sample for sample."""
    rng = np.random.default_rng(int(share * 100))
    for quant in (31, 5):
        data = encode_levels(_levels_with_longs(rng, share), 176, 144, 3, quant=quant,
                             gob_quants=[quant] * 9)
        fixes.clear()
        pic = fast.decode_fast(data, _header(data))
        assert pic is not None
        assert len(fixes) > 20                          # the mending path did the work
        assert _same(pic, decode_careful(data))


def test_longer_pairs_at_every_offset_of_an_eight_pair_hop(fixes):
    """One longer pair at AC index k = 1..40 of a list of 40 (k sweeps the hop and segment
    boundaries of ``fast``'s 8-pair tables), in every block: equal to the careful path."""
    for k in range(1, 41):
        lv = np.zeros((QCIF_BLOCKS, 64), dtype=np.int64)
        lv[:, 0] = 100
        lv[:, 1:41] = 1
        lv[:, k] = -700 if k % 2 else 511
        data = encode_levels(lv, 176, 144, k, quant=31)
        fixes.clear()
        pic = fast.decode_fast(data, _header(data))
        assert pic is not None and len(fixes) >= QCIF_BLOCKS
        assert _same(pic, decode_careful(data)), k


@pytest.mark.parametrize("longs", [False, True])
def test_macroblocks_with_luma_lists_only(longs, fixes):
    """Every macroblock with AC in its four Y blocks and none in Cb, Cr (MBDESC 0x0F, the walk's
    own case; 40 % of a QCIF photograph's), with and without longer pairs in the lists."""
    rng = np.random.default_rng(31 + longs)
    if longs:
        lv = _levels_with_longs(rng, 0.2).reshape(-1, 6, 64)
    else:                                               # small levels, runs below 32: 16 bits
        shape = (QCIF_BLOCKS // 6, 6, 64)
        lv = rng.integers(-3, 4, shape) * (rng.random(shape) < 0.3)
        lv[:, :, 0] = rng.integers(1, 1024, lv.shape[:2])
    lv[:, 4:, 1:] = 0                                   # flat chroma: DC only
    lv[:, :4, 63] = rng.integers(1, 3, (lv.shape[0], 4))  # no empty Y list
    data = encode_levels(lv.reshape(QCIF_BLOCKS, 64), 176, 144, 7, quant=31)
    fixes.clear()
    pic = fast.decode_fast(data, _header(data))
    assert pic is not None
    assert (len(fixes) > 20) if longs else not fixes
    assert _same(pic, decode_careful(data))

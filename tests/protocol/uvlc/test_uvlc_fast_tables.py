"""The fast path's 16-bit prefix table and its start-code scan, against ``bits.windows`` and
``walk.start_code`` (the careful path's), on zero-rich random bytes of every length modulo 4."""

from __future__ import annotations

import numpy as np

from ardrone_gcs.protocol.uvlc import fast
from ardrone_gcs.protocol.uvlc.bits import PAIR16, UNKNOWN, windows
from ardrone_gcs.protocol.uvlc.walk import start_code


def _zero_rich(rng: np.random.Generator, n: int) -> bytes:
    """Bytes that are mostly 0 (start codes and their near misses: 16 zeros, then a 1; bytes
    whose only 1 is in their low bits)."""
    b = rng.integers(0, 256, n, dtype=np.uint8)
    b[rng.random(n) < 0.6] = 0
    b[rng.random(n) < 0.1] = 0x80
    small = rng.random(n) < 0.1                 # a 1 in the low bits of a byte
    b[small] = rng.integers(1, 4, int(small.sum()))
    return b.tobytes()


def test_prefixes_are_the_top_16_bits_of_every_window():
    """``_Tables.h`` at every position (the data, the 64 positions past it and the reads 16
    further) equals the top half of the careful path's 32-bit window there."""
    rng = np.random.default_rng(23)
    for n in list(range(1, 41)) + [997, 1000, 6001]:
        data = rng.integers(0, 256, n, dtype=np.uint8).tobytes()
        t = fast._Tables(data, fast._Scratch())
        win, nbits = windows(data)
        upto = nbits + 64 + 16
        assert t.h.size >= upto
        assert np.array_equal(t.h[:upto], (win[:upto] >> 16).astype(np.uint16))


def test_start_code_scan_equals_the_careful_walks():
    """``fast._start_code`` on the prefixes gives what ``walk.start_code`` gives on the windows,
    from every byte-aligned position, up to the end of the data."""
    rng = np.random.default_rng(5)
    found = nones = 0
    for trial in range(60):
        data = _zero_rich(rng, int(rng.integers(4, 80)))
        win, nbits = windows(data)
        t = fast._Tables(data, fast._Scratch())
        for p in range(0, nbits + 8, 8):
            want = start_code(win.data, p, nbits)
            assert fast._start_code(t.h.data, p, nbits) == want, (trial, p)
            found += want is not None
            nones += want is None
    assert found > 200 and nones > 200


def test_a_chain_stops_exactly_where_the_pair_length_is_zero():
    """The walk stops a chain where ``end[e] == e``: that is where the pair length is 0 (an EOB,
    a longer pair not yet fixed, past the data), and nowhere else, before and after
    ``fix_long`` mends the tables around longer pairs (random bytes, zero-rich ones: long
    codes)."""
    rng = np.random.default_rng(41)
    fixed = 0
    for trial in range(12):
        n = int(rng.integers(200, 3000))
        data = (_zero_rich(rng, n) if trial % 2 else
                rng.integers(0, 256, n, dtype=np.uint8).tobytes())
        t = fast._Tables(data, fast._Scratch())
        m = t.end.size
        here = np.arange(m)
        assert np.array_equal(t.end == here, t.jl[:m] == 0), trial
        longs = [q for q in range(t.nbits) if PAIR16[t.h[q]] == UNKNOWN
                 and fast.long_pair(t.h.data, q) is not None]
        for q in longs[:5]:
            t.fix_long(q)
            fixed += 1
        assert np.array_equal(t.end == here, t.jl[:m] == 0), trial
    assert fixed > 10

"""Bit-level view of a UVLC datagram, with every variable-length code decoded at every position.

The datagram is read as little-endian 32-bit words, each MSB first (spec 5.3). Instead of a
bit reader, ``Bitstream`` computes with numpy, for every bit position p at once: the 32-bit
window starting at p, the run code and the level code starting there (spec 5.7), and the
position of the next (run, level) pair, ``jump[p]`` (``jump[p] == p`` when the pair at p is an
EOB; ``sentinel`` when the codes at p are invalid). Pointer doubling then gives ``chain_end[p]``:
the EOB pair reached after at most 64 pairs, so that the macroblock walk can skip a block's
whole AC list in one lookup.
"""

from __future__ import annotations

import numpy as np

PAD_WORDS = 8        #: zero words appended, so that every read near the end stays in range
INVALID_LEN = 33     #: code length marking an invalid code: a pair is then > 32 bits


def _build_tables() -> tuple[np.ndarray, ...]:
    """Tables indexed by the 16 bits at a position: run code and level code (if <= 16 bits)."""
    h = np.arange(1 << 16, dtype=np.int64)
    z = np.full(h.shape, 16, dtype=np.int64)
    for bit in range(16):                           # leading-zero count of a 16-bit value
        z = np.where((h >> (15 - bit)) & 1 & (z == 16), bit, z)
    clz = z.astype(np.uint8)
    # run code: z zeros, a 1, z-1 bits -> run = the 2z-bit value; z = 0: run 0 in 1 bit
    zr = np.clip(z, 1, 7)
    run = np.where(z == 0, 0, (h >> np.clip(16 - 2 * zr, 0, 15)) & ((1 << zr) - 1))
    run_len = np.where(z == 0, 1, 2 * z)
    run_len = np.where(z <= 6, run_len, INVALID_LEN)
    run = np.where(z <= 6, run, 0)
    # level code: z = 0: '1s'; z = 1: EOB '01'; 2 <= z <= 7: z zeros, 1, z-1 bits, sign
    lev_len = np.where(z <= 1, 2, 2 * z + 1)
    mag = np.where(z == 0, 1, (h >> np.clip(16 - 2 * zr, 0, 15)) & ((1 << zr) - 1))
    sign = (h >> np.clip(16 - lev_len, 0, 15)) & 1
    lev = np.where(sign == 1, -mag, mag)
    lev = np.where(z == 1, 0, lev)
    lev_len = np.where(z <= 7, lev_len, 0)       # 0: longer than 16 bits, see _long_levels
    lev = np.where(z <= 7, lev, 0)
    return (clz, run.astype(np.int16), run_len.astype(np.int32),
            lev.astype(np.int32), lev_len.astype(np.int32))


CLZ16, RUN16, RUN_LEN16, LEV16, LEV_LEN16 = _build_tables()

#: per-pair-index stride table for the 32-bit windows (shift of the 64-bit word pair)
_SHIFTS = (32 - np.arange(32, dtype=np.uint64)).astype(np.uint64)


def windows(data: bytes) -> tuple[np.ndarray, int]:
    """The 32-bit window at every bit position (uint32) and the number of data bits.

    A datagram whose length is not a multiple of 4 is read as if zero-padded.
    """
    n = len(data)
    nwords = (n + 3) // 4
    buf = bytearray(data)
    buf.extend(bytes(4 * (nwords + PAD_WORDS) - n))
    words = np.frombuffer(bytes(buf), dtype="<u4").astype(np.uint64)
    pairs = (words[:-1] << np.uint64(32)) | words[1:]
    win = (pairs[:, None] >> _SHIFTS[None, :]).astype(np.uint32).reshape(-1)
    return win, 8 * n


def _long_levels(win: np.ndarray, where: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Level and length of the level codes longer than 16 bits (z >= 8) at positions ``where``."""
    w = win[where].astype(np.int64)
    hi = CLZ16[w >> 16].astype(np.int64)
    lo = CLZ16[w & 0xFFFF].astype(np.int64)
    z = np.where(hi == 16, 16 + lo, hi)
    ok = (z >= 2) & (z <= 15)                      # 2z + 1 <= 31 bits; longer is invalid
    zc = np.clip(z, 2, 15)
    length = 2 * zc + 1
    mag = (w >> (32 - 2 * zc)) & ((1 << zc) - 1)
    sign = (w >> (32 - length)) & 1
    lev = np.where(sign == 1, -mag, mag)
    return np.where(ok, lev, 0).astype(np.int32), np.where(ok, length, INVALID_LEN).astype(np.int32)


class Bitstream:
    """Every code of a datagram decoded at every bit position (see the module docstring)."""

    def __init__(self, data: bytes) -> None:
        win, nbits = windows(data)
        self.nbits = nbits
        self.win = win
        npos = nbits + 64                           # pair starts considered (tail is padding)
        self.sentinel = npos
        h = win >> 16
        run_len = RUN_LEN16[h]
        lev_len = LEV_LEN16[h]
        lev = LEV16[h]
        longs = np.flatnonzero(lev_len == 0)
        if longs.size:
            lev[longs], lev_len[longs] = _long_levels(win, longs)
        pos = np.arange(npos, dtype=np.int32)
        rl = run_len[:npos]
        q = pos + rl
        pair_len = rl + lev_len[q]
        pair_lev = lev[q]
        jump = np.empty(npos + 1, dtype=np.int32)
        jump[:npos] = np.where(pair_lev == 0, pos, pos + pair_len)
        jump[:npos][pair_len > 32] = npos
        jump[npos] = npos
        self.run = RUN16[h[:npos]]
        self.run_len = rl
        self.pair_lev = pair_lev
        self.jump = jump
        end = jump
        for _ in range(6):                           # 64 pairs: more than a block can hold
            end = end[end]
        self.chain_end = end

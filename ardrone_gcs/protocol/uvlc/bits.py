"""Bit-level view of a UVLC datagram, with the (run, level) pair decoded at every bit position.

The datagram is read as little-endian 32-bit words, each MSB first (spec 5.3). Instead of a
bit reader, ``Bitstream`` computes with numpy, for every bit position p at once, the pair
(run code + level code, spec 5.7) that would start there: ``packed[p]`` holds its length, run
and level, and ``jump[p]`` the position of the next pair (``jump[p] == p`` when the pair at p
is an EOB, ``sentinel`` when the codes at p are invalid). Most pairs fit in 16 bits and come
from one table lookup on the 16 bits at p; the few longer ones are decoded separately. Pointer
doubling then gives ``chain_end[p]``, the position reached after 16 pairs (an EOB absorbs), so
that the macroblock walk skips a block's whole AC list in one or two lookups.
"""

from __future__ import annotations

import numpy as np

PAD_WORDS = 8        #: zero words appended, so that every read near the end stays in range
ROUNDS = 4           #: pointer-doubling rounds: ``chain_end`` skips up to 2**4 pairs
UNKNOWN = 255        #: ``packed`` value of a position whose pair is not in the 16-bit table
TAIL = 64            #: extra jump entries past the sentinel (pairs are at most 43 bits)


def pack(length: np.ndarray, run: np.ndarray, level: np.ndarray) -> np.ndarray:
    """Pair records (int64): bits 0-7 the pair length (its jump), 8-15 run + 1, 24+ the level.

    An EOB record (``eob_record``) has jump 0, run + 1 = 0 and level 0, so that it absorbs:
    a chain stays on it and adds nothing; its bits 16-23 give the EOB's own length.
    """
    return length | ((run + 1) << 8) | (level << 24)


def eob_record(eob_len: np.ndarray) -> np.ndarray:
    """The record of an EOB whose run code plus '01' is ``eob_len`` bits."""
    return eob_len << 16


def _clz16_slow(h: np.ndarray) -> np.ndarray:
    """Leading zeros of 16-bit values, bit by bit (builds the table once)."""
    z = np.full(h.shape, 16, dtype=np.intp)
    for bit in range(16):                      # the highest set bit is written last
        z = np.where((h >> bit) & 1, 15 - bit, z)
    return z


CLZ16 = _clz16_slow(np.arange(1 << 16))       #: leading zeros of every 16-bit value


def _clz16(h: np.ndarray) -> np.ndarray:
    """Leading zeros of 16-bit values (16 for 0)."""
    return CLZ16.take(h)


def _level_code(w: np.ndarray, bits: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Level codes at the top of ``bits``-bit values w: (length, level, ok); level 0 = EOB."""
    z = _clz16(w >> (bits - 16)) if bits == 16 else _clz32(w)
    zc = np.minimum(np.maximum(z, 2), 15)
    length = np.where(z <= 1, 2, 2 * zc + 1)
    mag = np.where(z == 0, 1, (w >> np.maximum(bits - 2 * zc, 0)) & ((1 << zc) - 1))
    sign = (w >> np.maximum(bits - length, 0)) & 1
    level = np.where(z == 1, 0, np.where(sign == 1, -mag, mag))
    return length, level, (z <= 15) & (length <= bits)


def _run_code(w: np.ndarray, bits: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Run codes at the top of ``bits``-bit values w: (length, run, ok); run <= 63 is valid."""
    z = _clz16(w >> (bits - 16))
    zc = np.minimum(np.maximum(z, 1), 6)
    length = np.where(z == 0, 1, 2 * zc)
    run = np.where(z == 0, 0, (w >> (bits - 2 * zc)) & ((1 << zc) - 1))
    return length, run, z <= 6


def _clz32(w: np.ndarray) -> np.ndarray:
    hi = _clz16(w >> 16)
    return np.where(hi == 16, 16 + _clz16(w & 0xFFFF), hi)


def _build_pair_table() -> np.ndarray:
    """``packed`` for every 16-bit prefix whose whole pair fits in it, else UNKNOWN."""
    h = np.arange(1 << 16, dtype=np.int64)
    rl, run, ok_r = _run_code(h, 16)
    rest = (h << rl) & 0xFFFF
    ll, lev, ok_l = _level_code(rest, 16)
    fits = ok_r & ok_l & (rl + ll <= 16) & (_clz16(rest) < 16 - rl)
    eob = lev == 0
    rec = np.where(eob, eob_record(rl + 2), pack(rl + ll, run, lev))
    return np.where(fits, rec, UNKNOWN).astype(np.intp)


PAIR16 = _build_pair_table()

_SHIFTS = (32 - np.arange(32, dtype=np.uint64)).astype(np.uint64)


def windows(data: bytes) -> tuple[np.ndarray, int]:
    """The 32-bit window at every bit position (uint32) and the number of data bits.

    A datagram whose length is not a multiple of 4 is read as if zero-padded.
    """
    n = len(data)
    nwords = (n + 3) // 4
    buf = bytes(data) + bytes(4 * (nwords + PAD_WORDS) - n)
    words = np.frombuffer(buf, dtype="<u4").astype(np.uint64)
    pairs = (words[:-1] << np.uint64(32)) | words[1:]
    win = (pairs[:, None] >> _SHIFTS[None, :]).astype(np.uint32).reshape(-1)
    return win, 8 * n


def _long_pairs(win: np.ndarray, h: np.ndarray,
                where: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(record, valid) of the pairs at positions ``where`` that the 16-bit table cannot give.

    The run code (<= 12 bits) comes from the 16 bits at p, the level code from the 16 bits
    after it when it fits there (|level| <= 127), else from the 32 bits after it.
    """
    hw = h.take(where)
    rl = RUN_LEN16.take(hw)
    q = where + rl
    hq = h.take(q, mode="clip")
    ll = LEV_LEN16.take(hq)
    lev = LEV16.take(hq)
    longer = np.flatnonzero(ll == 0)
    if longer.size:
        ll2, lev2, ok2 = _level_code(win.take(q.take(longer), mode="clip").astype(np.int64), 32)
        ll[longer] = np.where(ok2, ll2, INVALID)
        lev[longer] = np.where(ok2, lev2, 1)
    ok = (rl < INVALID) & (ll < INVALID)
    rec = np.where(lev == 0, eob_record(rl + 2), pack(rl + ll, RUN16.take(hw), lev))
    return rec, ok


def _level_table() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Run code (length, run) and level code (length, level) of every 16-bit prefix.

    Invalid run codes (run > 63) have length INVALID; level codes longer than 16 bits have
    length 0 (decoded from 32 bits instead).
    """
    h = np.arange(1 << 16, dtype=np.int64)
    rl, run, ok_r = _run_code(h, 16)
    ll, lev, ok_l = _level_code(h, 16)
    return (np.where(ok_r, rl, INVALID).astype(np.intp), np.where(ok_r, run, 0).astype(np.intp),
            np.where(ok_l, ll, 0).astype(np.intp), np.where(ok_l, lev, 0).astype(np.intp))


INVALID = 1 << 12    #: length of an invalid code (the position is then refused)
RUN_LEN16, RUN16, LEV_LEN16, LEV16 = _level_table()


class Bitstream:
    """Every pair of a datagram decoded at every bit position (see the module docstring)."""

    def __init__(self, data: bytes, rounds: int = ROUNDS) -> None:
        win, nbits = windows(data)
        self.nbits = nbits
        self.win = win
        npos = nbits + 64                           # pair starts considered (tail is padding)
        self.sentinel = npos
        # ``take`` with intp indexes and same-dtype intp arithmetic are numpy's fast paths
        h = win[:npos].view(np.uint16)[1::2].astype(np.intp)
        packed = PAIR16.take(h)
        jump = np.empty(npos + TAIL, dtype=np.intp)
        jump[npos:] = npos
        np.add(np.arange(npos, dtype=np.intp), packed & 0xFF, out=jump[:npos])
        longs = np.flatnonzero(packed == UNKNOWN)
        if longs.size:
            rec, ok = _long_pairs(win, h, longs)
            packed[longs] = rec
            jump[longs] = np.where(ok, longs + (rec & 0xFF), npos)
        self.packed = packed
        self.jump = jump
        end = jump
        for _ in range(rounds):
            end = end.take(end)
        self.chain_end = end

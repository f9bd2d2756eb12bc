"""The decoder's fast path for undamaged pictures: same result as the careful walk, fewer steps.

``decode_fast(data)`` returns the ``Picture`` that ``walk.Parsed`` + ``decoder._reconstruct``
give, or ``None`` when the datagram is anything but a clean picture (a GOB out of order, a bad
code, a list past coefficient 63, an MBDIFF, no end code ...): the
caller then takes the careful path, which handles damage. What makes it faster:

- the per-bit-position tables (``bits.Bitstream``'s) are computed into scratch buffers reused
  from picture to picture (a pool: concurrent decodes never share one): a fresh
  megabyte-sized numpy array costs its page faults every time, and on a virtual machine those
  cost more than the arithmetic;
- pairs longer than 16 bits are not decoded up front (a few hundred positions of a QVGA
  picture have one, and the real stream reaches almost none of them): such a position absorbs
  a chain, as an EOB does; when the walk's chain stops on one, it decodes that one pair
  (``long_pair``), mends the tables around it (``_Tables.fix_long``) and walks that
  macroblock again;
- the macroblock walk only hops (position after the DC, after the AC list and its EOB) and
  records where each block starts; DCs, validity and the AC lists are then read for all blocks
  at once (the pairs in stream order, so that the reads sweep the tables once);
- dequantisation happens per decoded pair, and the coefficients are scattered straight into the
  layout the two IDCT passes want, so that each pass is one matrix product over all blocks;
- the IDCT runs in float64 (exact: every value is an integer below 2**53, and scaling by 2**-12
  or 2**-17 then flooring is the arithmetic shift); the 32-bit wrap of the SDK's second pass is
  applied only when a bound says it could happen (pass one cannot wrap on int16 inputs); its
  matrix products run in pieces small enough for OpenBLAS to keep them on one thread
  (``_GEMM_COLS``: a second thread's spinning cost more CPU than it saved).
"""

from __future__ import annotations

import numpy as np

from ardrone_gcs.protocol.uvlc.bits import (INVALID, LEV16, LEV_LEN16, PAD_WORDS, PAIR16, RUN16,
                                            RUN_LEN16, TAIL, UNKNOWN)
from ardrone_gcs.protocol.uvlc.idct import _K, _KT
from ardrone_gcs.protocol.uvlc.picture import Picture
from ardrone_gcs.protocol.uvlc.tables import END_GOB, ZIGZAG, effective_quant, layout

ROUNDS = 3                      #: doubling rounds: a hop skips 8 pairs (the walk hops on; 4 rounds
#: cost more than the extra hops save on photographs: 1-3 % slower, measured back to back)
#: shifts that bring the 16 bits at offset k of a 64-bit word pair to its low 16 bits
_SHIFTS16 = (48 - np.arange(32, dtype=np.uint64)).astype(np.uint64)
#: the pair length of every 16-bit prefix (``PAIR16``'s low byte); 0 where the pair is longer
#: than 16 bits (or invalid): such a position absorbs a chain, as an EOB does, until the walk
#: reaches it and decodes it (``_Tables.fix_long``): most of them are never reached
_JUMP16 = np.where(PAIR16 == UNKNOWN, 0, PAIR16 & 0xFF).astype(np.uint8)
#: run + 1 (0: an EOB; UNKNOWN: a longer pair) and level of the pair at every 16-bit prefix
_STEP16 = np.where(PAIR16 == UNKNOWN, UNKNOWN, (PAIR16 >> 8) & 0xFF).astype(np.uint8)
_LEVEL16 = np.where(PAIR16 == UNKNOWN, 0, PAIR16 >> 24).astype(np.int16)
#: a position past any datagram: what the walk adds after a chain that stopped on a longer pair
_LONG = 1 << 40
#: the length of the EOB that starts a 16-bit prefix (an EOB always fits in 16 bits); 0 for
#: another pair that fits; _LONG where the pair is longer (the walk then fixes it and re-hops)
_EOB16_A = np.where(PAIR16 == UNKNOWN, _LONG, (PAIR16 >> 16) & 0xFF).astype(np.intp)
_EOB16 = _EOB16_A.tolist()
#: a pair is at most 12 + 31 bits (spec 5.7): how far back a chain can pass through a position
_PAIR_MAX_BITS = 43
_BLOCK_BITS = (1, 2, 4, 8, 16, 32)
#: zig-zag index -> 1 + row + column (the dequantisation factor is 1 + this x q)
_RC1_ZZ = (1 + ZIGZAG // 8 + ZIGZAG % 8).astype(np.intp)
_K12 = _K / 4096.0              #: pass one's K with its >> 12 (its + 2048: see _idct)
_KT17 = _KT / float(1 << 17)    #: pass two's K^T with its >> 17
_K_ROW_ABS = float(np.abs(_K).sum(axis=1).max())   #: 61214: |K x| <= this x max |x|
_INT32 = float(1 << 31)
#: the largest second-pass input for which K never leaves int32 (else the wrap is applied)
_PASS2_SAFE = (_INT32 - 1) / _K_ROW_ABS
#: columns (pass one) or rows (pass two) of 8 per matrix product: the IDCT's products are cut
#: into pieces of at most 8 x 8 x this multiply-adds (2**18), below the size from which numpy's
#: OpenBLAS computes a product on several threads (2**18 in its default build; 2**19 measured
#: here): on 2 threads the product of a QVGA picture (8 x 8 x 14,400) cost 0.36 ms of process CPU
#: against 0.15 ms on one, the other thread's wake-up and spinning being most of it, and
#: in a ground station every core is busy (tests: test_uvlc_fast.py's IDCT at the piece edges)
_GEMM_COLS = 4096


class _Scratch:
    """Buffers grown on demand and reused by every picture (one decode uses one at a time)."""

    def __init__(self) -> None:
        self.bufs: dict[str, np.ndarray] = {}

    def get(self, name: str, n: int, dtype: type) -> np.ndarray:
        a = self.bufs.get(name)
        if a is None or a.size < n:
            a = np.empty(max(n, 2 * (0 if a is None else a.size)), dtype=dtype)
            self.bufs[name] = a
        return a[:n]

    def arange(self, n: int) -> np.ndarray:
        a = self.bufs.get("arange")
        if a is None or a.size < n:
            a = np.arange(max(n, 2 * (0 if a is None else a.size)), dtype=np.intp)
            self.bufs["arange"] = a
        return a[:n]


_SCRATCH = _Scratch()          #: for tests
#: free scratch sets: a decode pops one (or makes one) and gives it back, so that decodes in
#: several threads never share buffers (list pop and append are atomic; no lock needed)
_POOL: list[_Scratch] = [_SCRATCH]
_POOL_MAX = 4


class _NotClean(Exception):
    """The datagram is not a clean picture: take the careful path."""


class _Long(Exception):
    """A chain of the walk stopped on a pair longer than 16 bits: walk the GOB again, fixing."""


def _clz32(w: int) -> int:
    """Leading zeros of a 32-bit value (32 for 0)."""
    return 32 - w.bit_length()


def long_pair(h: memoryview, q: int) -> tuple[int, int, int] | None:
    """(length, run, level) of the pair at bit ``q`` from the 16-bit prefixes ``h``; None when
    its codes are invalid. The same decoding as ``bits._long_pairs`` (and the SDK's: a run code
    of up to 12 bits, then a level code from the 16 or 32 bits after it), one pair at a time.
    """
    hw = h[q]
    rl = int(RUN_LEN16[hw])
    if rl >= INVALID:
        return None
    run = int(RUN16[hw])
    hq = h[q + rl]
    ll = int(LEV_LEN16[hq])
    if ll:
        return rl + ll, run, int(LEV16[hq])
    w = (hq << 16) | h[q + rl + 16]           # the 32 bits after the run code
    z = _clz32(w)
    if z > 15:
        return None
    zc = max(z, 2)
    length = 2 if z <= 1 else 2 * zc + 1
    mag = 1 if z == 0 else (w >> (32 - 2 * zc)) & ((1 << zc) - 1)
    sign = (w >> (32 - length)) & 1
    level = 0 if z == 1 else (-mag if sign else mag)
    return rl + length, run, level


class _Tables:
    """``bits.Bitstream``'s tables in scratch buffers: ``h`` (the 16 bits at every position),
    ``jl`` (pair lengths), ``jump`` and the doubling tables ``powers`` (``end`` the last)."""

    def __init__(self, data: bytes, s: _Scratch) -> None:
        n = len(data)
        nwords = (n + 3) // 4
        buf = bytes(data) + bytes(4 * (nwords + PAD_WORDS) - n)
        words = np.frombuffer(buf, dtype="<u4").astype(np.uint64)
        pairs = (words[:-1] << np.uint64(32)) | words[1:]
        # the 16 bits at every position, straight from the 64-bit pairs of words (the uint16
        # cast keeps the low 16 bits of each shift; no 32-bit window table: one pass, 2 bytes a
        # position); 16 + 31 bits of padding words past the data keep h[p + 16] in range
        h = s.get("h", pairs.size * 32, np.uint16)
        np.right_shift(pairs[:, None], _SHIFTS16[None, :], out=h.reshape(-1, 32), casting="unsafe")
        self.nbits = nbits = 8 * n
        npos = nbits + 64
        self.sentinel = npos
        hi = s.get("hi", npos, np.intp)             # (take wants intp indexes: one cast pass)
        np.copyto(hi, h[:npos])
        jl = s.get("jl", npos, np.uint8)            # pair lengths (0: longer than 16 bits)
        _JUMP16.take(hi, out=jl, mode="clip")
        jump = s.get("jump", npos + TAIL, np.intp)
        np.add(s.arange(npos), jl, out=jump[:npos])
        jump[npos:] = npos
        self.jl = jl                           # (200 kB for QVGA: stays in cache, unlike jump)
        #: the longer pairs the walk reached and fixed: position -> pair record (bits.pack)
        self.longs: dict[int, int] = {}
        powers = [jump]                        # powers[r][p]: the position 2**r pairs after p
        for r in range(1, ROUNDS + 1):
            prev = powers[-1]
            nxt = s.get(f"jump{r}", npos + TAIL, np.intp)
            prev.take(prev, out=nxt, mode="clip")
            powers.append(nxt)
        self.h, self.jump, self.end = h, jump, powers[-1]
        self.powers = powers

    def fix_long(self, q: int) -> None:
        """Decode the pair longer than 16 bits at ``q`` (a chain reached it) and mend the tables.

        ``jump`` and ``jl`` get its length; every doubling table is recomputed over the
        positions whose chains can pass through ``q`` (at most 2**r - 1 pairs of at most 43 bits
        before it): the rest of each table cannot have gone through ``q``. Raises _NotClean for
        invalid codes.
        """
        if q >= self.nbits:
            raise _NotClean
        pair = long_pair(self.h.data, q)
        if pair is None:
            raise _NotClean
        length, run, level = pair
        self.longs[q] = length | ((run + 1) << 8) | (level << 24)     # bits.pack's record
        self.jump[q] = q + length
        self.jl[q] = length
        for r in range(1, ROUNDS + 1):
            lo = max(q - _PAIR_MAX_BITS * ((1 << r) - 1), 0)
            prev = self.powers[r - 1]
            self.powers[r][lo:q + 1] = prev.take(prev[lo:q + 1])

    def pairs(self, pos: np.ndarray, s: _Scratch) -> tuple[np.ndarray, np.ndarray]:
        """(run + 1, level) of the pair at each of ``pos`` (sorted); an EOB gives (0, 0).

        From two small tables on the 16 bits at each position (64 and 128 kB: they stay in the
        cache, where ``PAIR16``'s 512 kB of records would not), the longer pairs from
        ``longs`` (the walk fixed every one its lists reach).
        """
        n = pos.size
        hp = s.get("hp", n, np.intp)
        np.copyto(hp, self.h.take(pos, mode="clip"))
        step = _STEP16.take(hp, out=s.get("step", n, np.uint8), mode="clip")
        level = _LEVEL16.take(hp, out=s.get("level", n, np.int16), mode="clip")
        odd = np.flatnonzero(step == UNKNOWN)
        if odd.size:
            longs = self.longs
            try:
                rec = np.array([longs[q] for q in pos.take(odd).tolist()], dtype=np.intp)
            except KeyError:                   # (a list the walk did not follow: cannot be)
                raise _NotClean from None
            step[odd] = (rec >> 8) & 0xFF
            level[odd] = rec >> 24
        return step, level


def _start_code(h: memoryview, p: int, nbits: int) -> tuple[int, int] | None:
    """``walk.start_code`` on the 16-bit prefixes ``h``: at byte-aligned ``p``, skip zero bytes
    to a start code (16 zeros, a 1, the 5-bit GOB number): (gob number, position after it);
    None when none follows."""
    while p + 22 <= nbits:
        x = h[p]
        if x >> 8:                        # a non-zero byte that does not start a start code
            return None
        if not x:
            y = h[p + 16]
            if y >> 15:
                return (y >> 10) & 0x1F, p + 22
        p += 8
    return None


def _walk(t: _Tables, p: int, pquant: int, gobs: int, mbs: int
          ) -> tuple[list[int], list[int], list[int], list[int], list[int]]:
    """Hop over every macroblock of a clean picture.

    Returns the DC positions of the blocks of coded macroblocks (6 per macroblock), those
    macroblocks' indexes, MBDESCs and effective quantisers, and the GQUANT field of each GOB.
    A macroblock whose walk met a pair longer than 16 bits is walked again by ``_walk_mb_longs``.
    """
    h = t.h.data
    nbits = t.nbits
    starts: list[int] = []
    coded: list[int] = []
    descs: list[int] = []
    quants: list[int] = []
    gob_quants: list[int] = []
    quant = pquant
    for gob in range(gobs):
        if gob:
            found = _start_code(h, (p + 7) & ~7, nbits)
            if found is None or found[0] != gob or found[1] + 5 > nbits:
                raise _NotClean
            p = found[1]
            quant = h[p] >> 11
            p += 5
        gob_quants.append(quant)
        q = effective_quant(quant)
        p = _walk_gob(t, p, gob * mbs, mbs, q, starts, coded, descs, quants)
        if p > nbits:
            raise _NotClean
    found = _start_code(h, (p + 7) & ~7, nbits)
    if found is None or found[0] != END_GOB:
        raise _NotClean
    return starts, coded, descs, quants, gob_quants


def _walk_gob(t: _Tables, p: int, mb: int, mbs: int, q: int, starts: list[int],
              coded: list[int], descs: list[int], quants: list[int]) -> int:
    """The macroblocks of one GOB from ``p`` (its first macroblock ``mb``); the position after.

    ``starts`` gets 6 entries per entry of ``coded`` (which is appended when its macroblock is
    done). A chain that stopped on a longer pair gives a position of _LONG or more (or a table
    read beyond its end: IndexError): the macroblock is then walked again by ``_walk_mb_longs``.
    """
    end, jl, h = (a.data for a in (t.end, t.jl, t.h))    # memoryviews
    eob = _EOB16
    nbits = t.nbits
    add_coded, add_desc, add_quant = coded.append, descs.append, quants.append
    add_start, add_starts = starts.append, starts.extend
    for _ in range(mbs):
        if p >= nbits:
            raise _NotClean
        w = h[p]
        if w >> 15:                       # MBC = 1: not coded, all-zero macroblock
            p += 1
            mb += 1
            continue
        desc = (w >> 7) & 0xFF
        if desc & 0x40:                   # MBDIFF (the SDK's broken delta): careful path
            raise _NotClean
        p0 = p
        p += 9
        try:
            if desc & 0x3F == 0x3F:       # all six blocks with AC (most of a photograph)
                s0 = p
                e = end[p + 10]
                while jl[e]:              # more hops, to an EOB or a longer pair (pair
                    e = end[e]            # length 0: it absorbs; positions only grow)
                s1 = e + eob[h[e]]
                e = end[s1 + 10]
                while jl[e]:
                    e = end[e]
                s2 = e + eob[h[e]]
                e = end[s2 + 10]
                while jl[e]:
                    e = end[e]
                s3 = e + eob[h[e]]
                e = end[s3 + 10]
                while jl[e]:
                    e = end[e]
                s4 = e + eob[h[e]]
                e = end[s4 + 10]
                while jl[e]:
                    e = end[e]
                s5 = e + eob[h[e]]
                e = end[s5 + 10]
                while jl[e]:
                    e = end[e]
                p = e + eob[h[e]]
                if p >= _LONG:
                    raise _Long
                add_starts((s0, s1, s2, s3, s4, s5))
            elif desc & 0x3F == 0x0F:     # AC in the four Y blocks only (chroma flat)
                s0 = p
                e = end[p + 10]
                while jl[e]:
                    e = end[e]
                s1 = e + eob[h[e]]
                e = end[s1 + 10]
                while jl[e]:
                    e = end[e]
                s2 = e + eob[h[e]]
                e = end[s2 + 10]
                while jl[e]:
                    e = end[e]
                s3 = e + eob[h[e]]
                e = end[s3 + 10]
                while jl[e]:
                    e = end[e]
                s4 = e + eob[h[e]]
                if s4 >= _LONG:
                    raise _Long
                p = s4 + 20
                add_starts((s0, s1, s2, s3, s4, s4 + 10))
            else:
                for mask in _BLOCK_BITS:
                    add_start(p)
                    p += 10
                    if desc & mask:
                        e = end[p]
                        while jl[e]:
                            e = end[e]
                        p = e + eob[h[e]]
                if p >= _LONG:
                    raise _Long
        except (_Long, IndexError):
            del starts[6 * len(coded):]
            p = _walk_mb_longs(t, p0 + 9, desc, starts)
        add_coded(mb)
        add_desc(desc)
        add_quant(q)
        mb += 1
    return p


def _walk_mb_longs(t: _Tables, p: int, desc: int, starts: list[int]) -> int:
    """The blocks of one macroblock from ``p``, fixing each longer pair its chains stop on."""
    end, jump, h = t.end.data, t.jump.data, t.h.data
    eob = _EOB16
    for mask in _BLOCK_BITS:
        starts.append(p)
        p += 10
        if desc & mask:
            while True:
                e = end[p]
                while jump[e] != e:
                    e = end[e]
                n = eob[h[e]]
                if n < _LONG:
                    break
                t.fix_long(e)             # then hop again from the list's start
            p = e + n
    return p


SEGMENT = 8                     #: pairs per segment of a list in ``_scatter`` (8 x 8 = 64)
EOB_STEP = 1 << 16              #: what an EOB adds to the zig-zag count: beyond any real index
#: run + 1 of a record's byte 1 -> the step of the zig-zag count (an EOB: EOB_STEP)
_ZZ_STEP = np.arange(256, dtype=np.intp)
_ZZ_STEP[0] = EOB_STEP
_JUNK = 64                      #: zig-zag index given to the EOB entries (scattered to a junk row)
#: zig-zag index -> row and column; the junk index -> row 8 (past the 8 rows of pass one)
_ROW_J = np.append(ZIGZAG // 8, 8).astype(np.intp)
_COL_J = np.append(ZIGZAG % 8, 0).astype(np.intp)
_RC1_J = np.append(_RC1_ZZ, 0).astype(np.int16)   #: (factors fit: q <= 30, 1 + 15 q <= 451)


_OFFSETS: dict[int, np.ndarray] = {}


def _offsets(nb: int) -> np.ndarray:
    """Zig-zag index (or the junk index) -> its offset in pass one's (row, block, column)
    layout of ``nb`` blocks, block 0: row x 8 nb + column (a few sizes: cached)."""
    table = _OFFSETS.get(nb)
    if table is None:
        table = _ROW_J * (8 * nb) + _COL_J
        if len(_OFFSETS) < 8:
            _OFFSETS[nb] = table
    return table


_FACTORS: dict[int, np.ndarray] = {}


def _factors(q: int) -> np.ndarray:
    """Zig-zag index (or the junk index: 1) -> the dequantisation factor 1 + (1 + row + column) q
    (int16; at most 1 + 15 x 30), for one quantiser (cached)."""
    table = _FACTORS.get(q)
    if table is None:
        table = (1 + _RC1_J * q).astype(np.int16)
        _FACTORS[q] = table
    return table


def _scatter(t: _Tables, coef: np.ndarray, nb: int, ac: np.ndarray, slot: np.ndarray,
             q: np.ndarray | int, s: _Scratch) -> float:
    """Dequantise every AC pair of the lists at ``ac`` (in block ``slot``, quantiser ``q``: one
    per list, or one int for all) into ``coef`` (pass one's layout); return the largest |value|.
    Raises _NotClean when a list runs past coefficient 63 (64 pairs without an EOB do).

    Each list is cut into segments of 8 pairs (their starts 8 pairs apart, from the doubling
    table); the segments that start before their list's EOB are walked 8 steps at once, one
    step for all segments at a time, with the pair lengths ``jl`` (uint8: a small table, where
    the positions of ``jump`` would miss the cache). Steps past an EOB stay on it (EOBs absorb);
    each adds EOB_STEP to the zig-zag count, so that those entries land in a junk row instead of
    being filtered out. The pairs are then read and counted in stream order (segments of a list
    in a row, lists in stream order): the reads sweep the tables once, and one cumulative sum
    over everything, less each list's start, is every list's zig-zag count. Arrays of the size
    of the pair count live in scratch buffers (see the module docstring).
    """
    j8, jl = t.powers[3], t.jl
    nac = ac.size
    seg = s.get("seg", SEGMENT * nac, np.intp).reshape(SEGMENT, nac)   # (segment, list) starts
    seg[0] = ac
    for i in range(1, SEGMENT):
        j8.take(seg[i - 1], out=seg[i], mode="clip")    # (clip: unbuffered; all in range)
    # a segment is live when it starts on a pair, not on its list's EOB: a pair length other
    # than 0 (the walk fixed every longer pair of these lists: none absorbs); read from the
    # uint8 lengths, which stay in the cache where ``jump`` would not
    live = jl.take(seg, mode="clip") != 0
    live[0] = True                              # (an empty list keeps one, all EOB)
    flat = np.flatnonzero(live.T)               # list-major: list x 8 + segment
    lst = flat >> 3                             # (SEGMENT == 8)
    nseg = lst.size
    n = SEGMENT * nseg
    steps = s.get("steps", n, np.intp).reshape(SEGMENT, nseg)
    seg.reshape(-1).take((flat & 7) * nac + lst, out=steps[0], mode="clip")
    lengths = s.get("lengths", nseg, np.uint8)
    for i in range(1, SEGMENT):
        jl.take(steps[i - 1], out=lengths, mode="clip")
        np.add(steps[i - 1], lengths, out=steps[i])
    pos = s.get("pos", n, np.intp).reshape(nseg, SEGMENT)
    np.copyto(pos, steps.T)                     # stream order
    step, level = t.pairs(pos.reshape(-1), s)
    zz = s.get("zz", n, np.intp)
    _ZZ_STEP.take(step, out=zz, mode="clip")
    np.cumsum(zz, out=zz)
    # each list's count before its first pair: the sum up to its first segment
    first = np.flatnonzero((flat & 7) == 0)    # first segment of each list (live[0] is True)
    base = np.zeros(nac, dtype=np.intp)
    base[1:] = zz.take(first[1:] * SEGMENT - 1)
    zz2 = zz.reshape(nseg, SEGMENT)
    zz2 -= base.take(lst)[:, None]
    if int((zz2[:, -1] & (EOB_STEP - 1)).max()) > 63:   # a list runs past coefficient 63
        raise _NotClean
    np.minimum(zz, _JUNK, out=zz)
    # level x (1 + (1 + row + column) q) in int16 arithmetic: its wrap is the SDK's int16 store
    w = s.get("w", n, np.int16).reshape(nseg, SEGMENT)
    if isinstance(q, int):                      # (one quantiser: the factors in one table)
        _factors(q).take(zz2, out=w, mode="clip")
    else:
        _RC1_J.take(zz2, out=w, mode="clip")
        w *= q.astype(np.int16).take(lst)[:, None]
        w += 1
    w *= level.reshape(nseg, SEGMENT)
    hi, lo = int(w.max()), int(w.min())
    idx = s.get("idx", n, np.intp).reshape(nseg, SEGMENT)
    _offsets(nb).take(zz2, out=idx, mode="clip")
    idx += (slot * 8).take(lst)[:, None]
    coef[idx] = w.astype(np.float64)            # (a float source: half the time of int16's)
    return float(max(hi, -lo))


def decode_fast(data: bytes, header: tuple[int, int, int, int, int]) -> Picture | None:
    """The picture of a clean datagram, or None (see the module docstring)."""
    try:
        scratch = _POOL.pop()
    except IndexError:
        scratch = _Scratch()
    try:
        return _decode(data, header, scratch)
    except (_NotClean, IndexError):
        return None
    finally:
        if len(_POOL) < _POOL_MAX:
            _POOL.append(scratch)


def _decode(data: bytes, header: tuple[int, int, int, int, int], s: _Scratch) -> Picture:
    p, width, height, pquant, frame = header
    gobs, mbs = layout(width, height)
    t = _Tables(data, s)
    starts, coded, descs, quants, gob_quants = _walk(t, p, pquant, gobs, mbs)
    nb = gobs * mbs * 6
    coef = s.get("coef", 72 * nb, np.float64)   # 64 per block, then the junk row (8 per block)
    coef.fill(0.0)
    biggest = 0.0
    if coded:
        st = np.array(starts, dtype=np.intp)
        dsc = np.array(descs, dtype=np.intp)
        every = len(coded) == gobs * mbs        # (a photograph: every macroblock coded ...)
        qblk: np.ndarray | int
        if gob_quants.count(gob_quants[0]) == gobs:    # (... most often at one quantiser)
            qblk = effective_quant(gob_quants[0])
        elif every:
            qblk = np.repeat(np.array([effective_quant(g) for g in gob_quants], dtype=np.intp),
                             6 * mbs)
        else:
            qblk = np.repeat(np.array(quants, dtype=np.intp), 6)
        if every:
            slot = s.arange(nb)
        else:
            mbi = np.array(coded, dtype=np.intp)
            slot = (mbi[:, None] * 6 + np.arange(6, dtype=np.intp)[None, :]).reshape(-1)
        if (dsc & 0x3F == 0x3F).all():           # (... and every block with AC)
            if st.size:
                biggest = _scatter(t, coef, nb, st + 10, slot, qblk, s)
        else:
            has_ac = ((dsc[:, None] >> np.arange(6)) & 1).reshape(-1) == 1
            ac = st[has_ac] + 10
            if ac.size:                         # (the walk found every list's EOB)
                biggest = _scatter(t, coef, nb, ac, slot[has_ac],
                                   qblk if isinstance(qblk, int) else qblk[has_ac], s)
        # DC: the 10 bits at each block's start, times the factor of raster (0, 0): 1 + q
        dcw = _int16((t.h.take(st) >> 6).astype(np.intp) * (1 + qblk))
        if every:
            coef[0:8 * nb:8] = dcw
        else:
            coef[slot * 8] = dcw
        biggest = max(biggest, float(np.abs(dcw).max()))
    pix = _idct(coef[:64 * nb], nb, biggest, s)
    return _picture(pix, gobs, mbs, width, height, frame, pquant, gob_quants)


def _int16(v: np.ndarray) -> np.ndarray:
    """The SDK stores dequantised coefficients as int16: wrap (only unrealistic levels need it)."""
    if v.size and (int(v.max()) > 32767 or int(v.min()) < -32768):
        return ((v + 32768) & 0xFFFF) - 32768
    return v


def _idct(coef: np.ndarray, nb: int, biggest: float, s: _Scratch) -> np.ndarray:
    """Spec 5.10 on all blocks: (8 rows, nb blocks, 8 columns) uint8 samples, clamped.

    ``coef`` (float64, contiguous) is overwritten by the second pass.

    The shifts are folded into the matrices: K / 2**12 and K / 2**17 are exact in float64, and
    so are the products and sums (integers times powers of two, far below 2**53).
    """
    y1 = s.get("y1", 64 * nb, np.float64)
    # pass one's + 2048 (a + 0.5 after the 2**-12): K's column 0 is 8192 on every row (K12's
    # 2), so a quarter added to the coefficients of row u = 0 adds exactly 0.5 to every output
    # (dyadic values far below 2**53: exact), an eighth of the pass it replaces
    coef[:8 * nb] += 0.25
    c2, y2d = coef.reshape(8, 8 * nb), y1.reshape(8, 8 * nb)
    for c in range(0, 8 * nb, _GEMM_COLS):           # columns: K over u (one thread: _GEMM_COLS)
        np.matmul(_K12, c2[:, c:c + _GEMM_COLS], out=y2d[:, c:c + _GEMM_COLS])
    np.floor(y1, out=y1)                                 # (y + 2048) >> 12
    y2 = coef                                            # (coef is read: one buffer less)
    r1, r2 = y1.reshape(8 * nb, 8), y2.reshape(8 * nb, 8)
    for r in range(0, 8 * nb, _GEMM_COLS):           # rows: K over v, / 2**17
        np.matmul(r1[r:r + _GEMM_COLS], _KT17, out=r2[r:r + _GEMM_COLS])
    if biggest * _K_ROW_ABS / 4096.0 + 1.0 >= _PASS2_SAFE:
        if max(float(y1.max()), -float(y1.min())) >= _PASS2_SAFE:   # the SDK's int32 wrap
            wide = np.rint(y2 * float(1 << 17)).astype(np.int64)
            y2[:] = wide.astype(np.int32) * (1.0 / (1 << 17))
    pix = s.get("pix", 64 * nb, np.uint8)
    np.clip(y2, 0.0, 255.0, out=y2)                      # >> 17 and clamp: the cast floors
    np.copyto(pix, y2, casting="unsafe")
    return pix


def _picture(pix: np.ndarray, gobs: int, mbs: int, width: int, height: int, frame: int,
             pquant: int, gob_quants: list[int]) -> Picture:
    from ardrone_gcs.protocol.uvlc.decoder import _embed

    p = pix.reshape(8, gobs, mbs, 6, 8)
    y = p[:, :, :, :4].reshape(8, gobs, mbs, 2, 2, 8).transpose(1, 3, 0, 2, 4, 5)
    y = y.reshape(gobs * 16, mbs * 16)
    cb = p[:, :, :, 4].transpose(1, 0, 2, 3).reshape(gobs * 8, mbs * 8)
    cr = p[:, :, :, 5].transpose(1, 0, 2, 3).reshape(gobs * 8, mbs * 8)
    if (width, height) != (mbs * 16, gobs * 16):
        y, cb, cr = (_embed(y, width, height, 0), _embed(cb, width // 2, height // 2, 128),
                     _embed(cr, width // 2, height // 2, 128))
    return Picture(y=y, cb=cb, cr=cr, width=width, height=height, frame_number=frame,
                   quant=pquant, complete=True, gobs=(True,) * gobs,
                   gob_quants=tuple(gob_quants))

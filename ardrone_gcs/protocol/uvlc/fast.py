"""The decoder's fast path for undamaged pictures: same result as the careful walk, fewer steps.

``decode_fast(data)`` returns the ``Picture`` that ``walk.Parsed`` + ``decoder._reconstruct``
give, or ``None`` when the datagram is anything but a clean picture (a GOB out of order, a bad
code, a list past coefficient 63, an MBDIFF, no end code ...): the
caller then takes the careful path, which handles damage. The per-bit-position tables are
``fast_tables``', the AC pairs ``fast_scatter``'s; this module walks the macroblocks, places the
DCs and runs the IDCT. What makes it faster:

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

from ardrone_gcs.protocol.uvlc.fast_scatter import _scatter
from ardrone_gcs.protocol.uvlc.fast_tables import (_EOB16, _LONG, _POOL, _POOL_MAX, _Long,
                                                   _NotClean, _Scratch, _Tables)
from ardrone_gcs.protocol.uvlc.fast_tables import _SCRATCH, long_pair  # noqa: F401 (tests: fast.X)
from ardrone_gcs.protocol.uvlc.idct import _K, _KT
from ardrone_gcs.protocol.uvlc.picture import Picture, _embed
from ardrone_gcs.protocol.uvlc.tables import END_GOB, effective_quant, layout

_BLOCK_BITS = (1, 2, 4, 8, 16, 32)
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
#: at most this fraction of a picture's blocks with AC, the IDCT runs on those only (see
#: ``_decode``). Measured per picture against the IDCT over every block (in-process, hot): the
#: station's pictures x1.05-1.10 below 0.45, x1.03 at 0.5-0.7; QCIF photographs x1.04-1.2
#: below 0.5 but x0.97-0.98 at 0.65-0.75 (there the copies cost what the smaller products save)
SPARSE_MAX = 0.65
#: MBDESC -> which of its six blocks have AC coefficients (its bits 0-5)
_BLOCKS_WITH_AC = ((np.arange(256)[:, None] >> np.arange(6)[None, :]) & 1).astype(bool)
#: one sample value in each byte of a uint64 (a block's row of 8 samples)
_BYTES8 = np.uint64(0x0101010101010101)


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
    views = (t.end.data, h)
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
        p = _walk_gob(t, views, p, gob * mbs, mbs, q, starts, coded, descs, quants)
        if p > nbits:
            raise _NotClean
    found = _start_code(h, (p + 7) & ~7, nbits)
    if found is None or found[0] != END_GOB:
        raise _NotClean
    return starts, coded, descs, quants, gob_quants


def _walk_gob(t: _Tables, views: tuple[memoryview, memoryview], p: int, mb: int,
              mbs: int, q: int, starts: list[int], coded: list[int], descs: list[int],
              quants: list[int]) -> int:
    """The macroblocks of one GOB from ``p`` (its first macroblock ``mb``); the position after.

    ``starts`` gets 6 entries per entry of ``coded`` (which is appended when its macroblock is
    done). A chain that stopped on a longer pair gives a position of _LONG or more (or a table
    read beyond its end: IndexError): the macroblock is then walked again by ``_walk_mb_longs``.
    A chain has stopped where ``end[e] == e`` (a pair length 0 there: an EOB, a longer pair
    or past the data, which absorb; anywhere else ``end`` is further on): the test is the next
    hop's own read, where a test on the pair lengths ``jl`` was a read more each hop.
    """
    end, h = views                        # memoryviews of t.end, t.h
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
            ac = desc & 0x3F
            if ac == 0x3F or ac == 0x0F:  # AC in all six blocks (most of a photograph), or in
                s0 = p                    # the four Y blocks only (chroma flat: ~40 % more)
                e = end[p + 10]
                while (f := end[e]) != e:  # more hops, to an EOB or a longer pair (pair
                    e = f                 # length 0: it absorbs, end[e] == e; positions grow)
                s1 = e + eob[h[e]]
                e = end[s1 + 10]
                while (f := end[e]) != e:
                    e = f
                s2 = e + eob[h[e]]
                e = end[s2 + 10]
                while (f := end[e]) != e:
                    e = f
                s3 = e + eob[h[e]]
                e = end[s3 + 10]
                while (f := end[e]) != e:
                    e = f
                s4 = e + eob[h[e]]
                if ac == 0x3F:
                    e = end[s4 + 10]
                    while (f := end[e]) != e:
                        e = f
                    s5 = e + eob[h[e]]
                    e = end[s5 + 10]
                    while (f := end[e]) != e:
                        e = f
                    p = e + eob[h[e]]
                    if p >= _LONG:
                        raise _Long
                    add_starts((s0, s1, s2, s3, s4, s5))
                else:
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
                        while (f := end[e]) != e:
                            e = f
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
    end, h = t.end.data, t.h.data
    eob = _EOB16
    for mask in _BLOCK_BITS:
        starts.append(p)
        p += 10
        if desc & mask:
            while True:
                e = end[p]
                while (f := end[e]) != e:
                    e = f
                n = eob[h[e]]
                if n < _LONG:
                    break
                t.fix_long(e)             # then hop again from the list's start
            p = e + n
    return p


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
    t = _Tables(data, s, 72 * gobs * mbs * 6)
    starts, coded, descs, quants, gob_quants = _walk(t, p, pquant, gobs, mbs)
    nb = gobs * mbs * 6
    if not coded:                               # (no macroblock coded: every sample 0)
        pix = s.get("pix", 64 * nb, np.uint8)
        pix.fill(0)
        return _picture(pix, gobs, mbs, width, height, frame, pquant, gob_quants)
    st = np.fromiter(starts, dtype=np.intp, count=len(starts))
    dsc = np.frombuffer(bytes(descs), dtype=np.uint8)      # (MBDESCs are bytes)
    every = len(coded) == gobs * mbs            # (a photograph: every macroblock coded ...)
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
    # DC: the 10 bits at each block's start, times the factor of raster (0, 0): 1 + q (at most
    # 1023 x 31: never beyond int16, never negative)
    dcw = (t.h.take(st) >> 6).astype(np.intp) * (1 + qblk)
    biggest = float(dcw.max())
    ac_blocks = _BLOCKS_WITH_AC.take(dsc, axis=0).reshape(-1)
    nac = int(np.count_nonzero(ac_blocks))
    has_ac = None if nac == st.size else ac_blocks      # (... and every block with AC)
    if nac > SPARSE_MAX * nb:                   # the IDCT over every block
        coef = s.spare("jump", 72 * nb)   # 64 per block, then the junk row (8 per block)
        coef.fill(0.0)
        if has_ac is None:
            biggest = max(biggest, _scatter(t, coef, nb, st + 10, slot, qblk, s))
        else:
            biggest = max(biggest, _scatter(t, coef, nb, st[has_ac] + 10, slot[has_ac],
                                            qblk if isinstance(qblk, int) else qblk[has_ac], s))
        if every:
            coef[0:8 * nb:8] = dcw
        else:
            coef[slot * 8] = dcw
        pix = _idct(coef[:64 * nb], nb, biggest, s, s.spare("tx", 64 * nb))
        return _picture(pix, gobs, mbs, width, height, frame, pquant, gob_quants)
    if has_ac is None:
        has_ac = np.ones(st.size, dtype=bool)
    # only the blocks with AC go through the IDCT (in the order of their slots: ``ids``); a
    # block without AC (DC only, or of a macroblock not coded: DC 0) is one sample,
    # clamp(DC >> 3), everywhere (K's column 0 is 8192 on every row: pass one gives 2 DC + 0.5
    # floored in column 0 and 0.5 floored elsewhere, pass two 2 DC x 8192 / 2**17): half the
    # blocks of a simulator picture, a sixth of a QCIF photograph's (tests: test_uvlc_fast.py)
    coef = s.spare("jump", 72 * nac)
    coef.fill(0.0)
    ids = s.arange(nac)
    if nac:
        biggest = max(biggest, _scatter(t, coef, nac, st[has_ac] + 10, ids,
                                        qblk if isinstance(qblk, int) else qblk[has_ac], s))
        coef[0:8 * nac:8] = dcw[has_ac]
    # (a block's row of 8 samples is one uint64: the copies move 8 bytes at a time)
    flat = s.get("flat", nb, np.uint64)
    if not every:
        flat.fill(0)
    np.clip(dcw >> 3, 0, 255, out=dcw)
    flat[slot] = dcw.astype(np.uint64) * _BYTES8
    pix8 = s.get("pixall", 64 * nb, np.uint8)
    pix = pix8.view(np.uint64).reshape(8, nb)
    np.copyto(pix, flat[None, :])
    if nac:
        pix[:, slot[has_ac]] = _idct(coef[:64 * nac], nac, biggest, s,
                                     s.spare("tx", 64 * nac)).view(np.uint64).reshape(8, nac)
    return _picture(pix8, gobs, mbs, width, height, frame, pquant, gob_quants)


def _idct(coef: np.ndarray, nb: int, biggest: float, s: _Scratch,
          y1: np.ndarray | None = None) -> np.ndarray:
    """Spec 5.10 on all blocks: (8 rows, nb blocks, 8 columns) uint8 samples, clamped.

    ``coef`` (float64, contiguous) is overwritten by the second pass.

    The shifts are folded into the matrices: K / 2**12 and K / 2**17 are exact in float64, and
    so are the products and sums (integers times powers of two, far below 2**53).
    """
    if y1 is None:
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


_PLANE_ORDER: dict[tuple[int, int], np.ndarray] = {}


def _plane_order(gobs: int, mbs: int) -> np.ndarray:
    """The uint64 (a block's row of 8 samples) of the IDCT's (row, block, column) layout that
    goes at each uint64 of the Y, Cb and Cr planes, in that order (a few sizes: cached)."""
    order = _PLANE_ORDER.get((gobs, mbs))
    if order is None:
        a = np.arange(8 * gobs * mbs * 6, dtype=np.intp).reshape(8, gobs, mbs, 6)
        y = a[:, :, :, :4].reshape(8, gobs, mbs, 2, 2).transpose(1, 3, 0, 2, 4)
        order = np.concatenate([y.reshape(-1), a[:, :, :, 4].transpose(1, 0, 2).reshape(-1),
                                a[:, :, :, 5].transpose(1, 0, 2).reshape(-1)])
        if len(_PLANE_ORDER) < 8:
            _PLANE_ORDER[(gobs, mbs)] = order
    return order


def _picture(pix: np.ndarray, gobs: int, mbs: int, width: int, height: int, frame: int,
             pquant: int, gob_quants: list[int]) -> Picture:
    # a block's row of 8 samples is one uint64: the three planes are one gather of them into a
    # fresh array (not the scratch), in plane order (numpy copies the 6-axis views of bytes the
    # planes are, a few bytes at a time: 45 against 13 us for QCIF)
    ny, nc = gobs * mbs * 32, gobs * mbs * 8
    out = pix.view(np.uint64).take(_plane_order(gobs, mbs))
    y = out[:ny].view(np.uint8).reshape(gobs * 16, mbs * 16)
    cb = out[ny:ny + nc].view(np.uint8).reshape(gobs * 8, mbs * 8)
    cr = out[ny + nc:].view(np.uint8).reshape(gobs * 8, mbs * 8)
    if (width, height) != (mbs * 16, gobs * 16):
        y, cb, cr = (_embed(y, width, height, 0), _embed(cb, width // 2, height // 2, 128),
                     _embed(cr, width // 2, height // 2, 128))
    return Picture(y=y, cb=cb, cr=cr, width=width, height=height, frame_number=frame,
                   quant=pquant, complete=True, gobs=(True,) * gobs,
                   gob_quants=tuple(gob_quants))

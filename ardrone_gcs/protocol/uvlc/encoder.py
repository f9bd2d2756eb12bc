"""The UVLC picture encoder (spec 5.14): planes or a BGR image in, one datagram out.

Batched: the forward DCT and quantisation run over all blocks at once; every code's length
and value is computed with numpy, bit offsets come from cumulative sums, and the codes are
packed into 32-bit words with two ``bincount`` calls (codes never overlap, so sums are ORs).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ardrone_gcs.errors import VideoError
from ardrone_gcs.protocol.uvlc.color import bgr_to_ycbcr
from ardrone_gcs.protocol.uvlc.idct import fdct_rows_into
from ardrone_gcs.protocol.uvlc.tables import (
    END_GOB, START_CODE, ZIGZAG, format_of_size, layout, quant_factors)

#: python-ardrone's decoder cannot read AC levels beyond +-127 (its limit, not the drone's): the
#: ``max_level`` to pass (the simulator's ``python_ardrone_video`` scenario key) for it
PYTHON_ARDRONE_MAX_LEVEL = 127
#: the largest AC level the UVLC code carries here (10 magnitude bits); the SDK 1.8 encoder
#: applies no cap below it, and no 8-bit picture quantised at Q >= 1 comes near it
MAX_AC_LEVEL = 1023
MAX_LEVEL = MAX_AC_LEVEL  # the default cap (was python-ardrone's 127 up to issue 17)
MAX_DC = 1023
EOB_CODE, EOB_LEN = 0b101, 3

#: number of bits of 0..1023
_BITLEN = np.array([int(v).bit_length() for v in range(1024)], dtype=np.int64)


def _blocks(y: np.ndarray, cb: np.ndarray, cr: np.ndarray, gobs: int, mbs: int) -> np.ndarray:
    """(gobs * mbs * 6, 8, 8) blocks in stream order: per macroblock Y0, Y1, Y2, Y3, Cb, Cr."""
    ys = y[:gobs * 16, :mbs * 16].reshape(gobs, 2, 8, mbs, 2, 8).transpose(0, 3, 1, 4, 2, 5)
    ys = ys.reshape(gobs, mbs, 4, 8, 8)
    cbs = cb[:gobs * 8, :mbs * 8].reshape(gobs, 8, mbs, 8).transpose(0, 2, 1, 3)
    crs = cr[:gobs * 8, :mbs * 8].reshape(gobs, 8, mbs, 8).transpose(0, 2, 1, 3)
    out = np.concatenate((ys, cbs[:, :, None], crs[:, :, None]), axis=2)
    return out.reshape(gobs * mbs * 6, 8, 8)


def _block_rows(y: np.ndarray, cb: np.ndarray, cr: np.ndarray, gobs: int, mbs: int) -> np.ndarray:
    """The blocks of ``_blocks`` side by side as ``fdct_rows`` takes them: (8, 8 n) float32,
    [k, 8 b + c] = row k, column c of block b (three strided copies, no block array)."""
    x = np.empty((8, gobs, mbs, 6, 8), np.float32)
    luma = x[:, :, :, :4]
    luma.shape = (8, gobs, mbs, 2, 2, 8)         # (row in block, gob, mb, block row, block col, col)
    luma[...] = y[:gobs * 16, :mbs * 16].reshape(gobs, 2, 8, mbs, 2, 8).transpose(2, 0, 3, 1, 4, 5)
    x[:, :, :, 4] = cb[:gobs * 8, :mbs * 8].reshape(gobs, 8, mbs, 8).transpose(1, 0, 2, 3)
    x[:, :, :, 5] = cr[:gobs * 8, :mbs * 8].reshape(gobs, 8, mbs, 8).transpose(1, 0, 2, 3)
    return x.reshape(8, -1)


#: zig-zag index -> (row, column) in the block
_ZZ_U, _ZZ_V = ZIGZAG // 8, ZIGZAG % 8


def quantise(blocks: np.ndarray, quants: Sequence[int], max_level: int = MAX_LEVEL) -> np.ndarray:
    """Intra quantisation of spec 5.14: zig-zag ordered int64 levels, shape (n, 64).

    ``quants`` holds the quantiser field of each GOB (blocks split evenly between GOBs).
    level = F / Q truncated toward zero (C division) on the rounded coefficient; DC forced
    to 1..1023; AC clipped to +-``max_level`` (1023: no cap in practice, as the SDK's encoder;
    127 for python-ardrone).
    """
    b = np.asarray(blocks)
    x = np.empty((8, b.shape[0], 8), np.float32)
    x[...] = b.transpose(1, 0, 2)
    return _quantise(x.reshape(8, -1), tuple(int(q) for q in quants), max_level).astype(np.int64)


#: the largest |AC level| of 8-bit samples: an AC coefficient of the orthonormal DCT is the
#: block less its mean (each sample within 127.5 of it) against a unit basis vector, so at
#: most 8 x 127.5 = 1020, rounded 1020 (float32's error is below 0.01 here), and every
#: quantisation factor is at least 2 (1 + (1 + u + v) q, q >= 1): 510 (an AC's factor is at
#: least 3, so 340 in fact: the bound kept has a margin)
AC_BOUND_8BIT = 510


def _quantise(x: np.ndarray, quants: tuple[int, ...], max_level: int,
              eight_bit: bool = False) -> np.ndarray:
    """``quantise``'s levels as int16 (the same values: |level| <= 1023) of the blocks laid
    side by side in ``x`` (``fdct_rows``'s layout; ``x`` is overwritten by its DCT).

    Every step works in place on the DCT's own (u, block, v) layout, with the divisors laid
    out alike (``_factors``): rint, F / Q, trunc and the clips are element by element. The
    zig-zag order is taken last, on the int16 levels (the same values as permuting the float
    coefficients first: a gather of half the bytes; 150 against 200 us a QCIF picture's
    quantisation, tight loop, session 9). ``eight_bit``: the blocks are 8-bit samples (the
    planes of ``encode_picture``), whose AC levels stay within ``AC_BOUND_8BIT``: no AC clip
    for a cap at or above it (one pass over the picture's coefficients fewer, the same levels).
    """
    if not 1 <= max_level <= MAX_AC_LEVEL:
        raise VideoError(f"max_level must be 1..{MAX_AC_LEVEL}, got {max_level}")
    # (the DCT over x itself: its samples are not needed after; a new first-pass buffer per
    # call, as two simulators in one process may encode at once)
    f = fdct_rows_into(x, np.empty_like(x))              # (8, n, 8): [u, block, v]
    np.rint(f, out=f)
    # C division in floats: F and Q are small integers, so F / Q is exact when Q divides F and
    # at least 1 / 451 away from an integer otherwise; truncation is then the C quotient. The
    # truncation is the cast to int16 at the end (a float to int conversion truncates toward
    # zero): the clips before it have integer bounds, so clipping then truncating is
    # truncating then clipping
    np.divide(f, _factors(quants, f.shape[1]), out=f)
    # (np.minimum / np.maximum: np.clip's Python layers cost more than its pass here)
    dc = f[0, :, 0]
    if eight_bit and max_level >= AC_BOUND_8BIT:      # no AC clip (it would change nothing)
        np.maximum(dc, 1, out=dc)                     # DC to 1..1023, in place
        np.minimum(dc, MAX_DC, out=dc)
    else:
        dc = np.maximum(dc, 1)
        np.minimum(dc, MAX_DC, out=dc)
        np.clip(f, -max_level, max_level, out=f)  # AC to +-max_level (scalar bounds: the fast clip)
        f[0, :, 0] = dc
    return f.astype(np.int16).transpose(1, 0, 2)[:, _ZZ_U, _ZZ_V]     # (n, 64), zig-zag


_FACTORS: dict[tuple[tuple[int, ...], int], np.ndarray] = {}


def _factors(quants: tuple[int, ...], nblk: int) -> np.ndarray:
    """The float32 divisor of every coefficient of ``nblk`` blocks in the DCT's layout
    (8, nblk, 8), [u, block, v] = the factor of (u, v) in the block's GOB (blocks split evenly
    between GOBs): one flat division instead of a broadcast one, which numpy runs as a loop of
    short rows (14 against 36 us a QCIF picture, tight loop). Built once per list and size (a
    simulator encodes every picture with the same one), at most 8 kept (QCIF 152 kB)."""
    got = _FACTORS.get((quants, nblk))
    if got is None:
        per = np.stack([quant_factors(q) for q in quants]).astype(np.float32)   # (gobs, 64)
        rows = np.repeat(per, nblk // len(quants), axis=0)                      # (nblk, 64)
        got = np.ascontiguousarray(rows.reshape(nblk, 8, 8).transpose(1, 0, 2))
        got.flags.writeable = False
        if len(_FACTORS) >= 8:
            _FACTORS.clear()
        _FACTORS[(quants, nblk)] = got
    return got


_CHECKED: dict[tuple[int, int, int], tuple[tuple[int, int], list[int]]] = {}


def _check(width: int, height: int, quant: int,
           gob_quants: Sequence[int] | None) -> tuple[tuple[int, int], list[int]]:
    """(PFORMAT, PRESOLUTION) and the quantiser of every GOB; VideoError if not encodable.
    (One quantiser for all: the answer kept per size and quantiser, a copy of its list
    returned: a simulator encodes every picture alike.)"""
    if gob_quants is None:
        got = _CHECKED.get((width, height, quant))
        if got is None:
            got = _CHECKED[(width, height, quant)] = _check_once(width, height, quant, None)
        return got[0], list(got[1])
    return _check_once(width, height, quant, gob_quants)


def _check_once(width: int, height: int, quant: int,
                gob_quants: Sequence[int] | None) -> tuple[tuple[int, int], list[int]]:
    fmt_res = format_of_size(width, height)
    gobs, mbs = layout(width, height)
    if fmt_res is None or not 0 < gobs <= END_GOB:
        raise VideoError(f"cannot encode a {width}x{height} picture: not a UVLC picture size "
                         "(176x144, 320x240, ...)")
    quants = [quant] * gobs if gob_quants is None else [int(q) for q in gob_quants]
    if len(quants) != gobs:
        raise VideoError(f"{len(quants)} GOB quantisers for {gobs} GOBs")
    if quants[0] != quant:
        raise VideoError("GOB 0 uses PQUANT: gob_quants[0] must equal quant")
    if not all(1 <= q <= 31 for q in quants):
        raise VideoError(f"quantisers must be 1..31, got {quants}")
    return fmt_res, quants


def encode_levels(levels: np.ndarray, width: int, height: int, frame_number: int,
                  quant: int = 31, gob_quants: Sequence[int] | None = None) -> bytes:
    """Build the datagram from zig-zag levels (n_blocks, 64) in stream order (spec 5.14).

    ``gob_quants`` (one per GOB, the first equal to ``quant``) are written as GQUANT; by
    default every GOB uses ``quant``.
    """
    fmt_res, quants = _check(width, height, quant, gob_quants)
    gobs, mbs = layout(width, height)
    nblk = gobs * mbs * 6
    if levels.shape != (nblk, 64):
        raise VideoError(f"levels of shape {levels.shape} for {nblk} blocks")
    if levels[:, 0].min() < 0 or levels[:, 0].max() > MAX_DC or np.abs(levels[:, 1:]).max() > 1023:
        raise VideoError("levels outside the codable range (DC 0..1023, |AC| <= 1023)")
    return _encode_levels(levels, width, height, frame_number, quant, quants, fmt_res)


def _code_tables() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The UVLC code of every zero run and of every signed level, spec 5.9: lengths and
    values. A run r > 0 is r with as many zeros before it as it has bits (r = 0: the single bit
    1); a level is its magnitude m (m = 1: the bit 1) the same way, its last bit shifted out
    for the sign. The run tables are indexed by r + 1 (the gap between two nonzero positions,
    1..64; index 0 unused), the level tables by the level itself, -1023..1023, a negative
    level at the end (numpy's indexing from the end: no offset to add)."""
    runs = np.arange(64)
    run_len = np.where(runs == 0, 1, 2 * _BITLEN[:64])
    run_val = np.where(runs == 0, 1, runs)
    level = np.arange(2048)
    level = np.where(level > MAX_AC_LEVEL, level - 2048, level)    # index -> its level
    mag, sign = np.abs(level), (level < 0).astype(np.int64)
    lev_len = np.where(mag == 1, 2, 2 * _BITLEN[np.minimum(mag, MAX_AC_LEVEL)] + 1)
    lev_val = np.where(mag == 1, 2, mag << 1) | sign
    return (np.concatenate(([0], run_len)), np.concatenate(([0], run_val)), lev_len, lev_val)


_GAP_LEN, _GAP_VAL, _LEV_LEN, _LEV_VAL = _code_tables()
#: the DC token's length without its prefix bits: 10, and 9 more (the macroblock header) on
#: each macroblock's first block; one (n_mb, 6) table per size, read-only
_DC_BASE: dict[int, np.ndarray] = {}


def _dc_base(n_mb: int) -> np.ndarray:
    got = _DC_BASE.get(n_mb)
    if got is None:
        got = np.full((n_mb, 6), 10, np.int64)
        got[:, 0] += 9
        got.flags.writeable = False
        _DC_BASE[n_mb] = got
    return got


def _encode_levels(levels: np.ndarray, width: int, height: int, frame_number: int, quant: int,
                   quants: list[int], fmt_res: tuple[int, int]) -> bytes:
    """``encode_levels`` once its arguments are checked (``quantise``'s levels are in range).

    The picture's nonzero levels, every DC among them, are one stream of tokens in stream
    order (the nonzero positions of the levels: block by block, zig-zag order within each): an AC is its
    (run, level) pair, the run being the gap since the token before it (which is in its own
    block: each block starts with its DC token); a DC token carries the bits that come before
    the DC in the stream, the EOB of the block before it (when that block has AC and is in the
    same GOB) and the macroblock header (on each macroblock's first block). A block's tokens
    are then its whole code but for its EOB, so one cumulative sum gives every bit offset
    within a GOB; the GOB headers, their byte alignment and each GOB's last EOB are placed in
    Python. ``_pack`` writes the codes (equal bytes to the coder of sessions 1-10, which gave
    each kind of code its own offsets: tests/protocol/uvlc/test_uvlc_entropy.py).
    """
    gobs, mbs = layout(width, height)
    n_mb = gobs * mbs
    nblk = n_mb * 6
    per_gob = mbs * 6
    lv = np.ascontiguousarray(levels).reshape(-1)
    # (nonzero on a bool array: ~7x faster than on the levels; the methods, not np.flatnonzero's
    # Python layer, here and for cumsum and repeat below: ~4 us each fewer in a flight)
    flat = (lv != 0).nonzero()[0]
    dc_at = ((flat & 63) == 0).nonzero()[0]
    if dc_at.size != nblk:                  # a DC of 0 (encode_levels allows it): still a token
        nz = levels != 0
        nz[:, 0] = True
        flat = nz.reshape(-1).nonzero()[0]
        dc_at = ((flat & 63) == 0).nonzero()[0]
    ntok = flat.size
    level = lv[flat].astype(np.intp)
    gap = np.empty_like(flat)
    gap[0] = 1                              # (a DC's gap is junk, 1..64: replaced below)
    np.subtract(flat[1:], flat[:-1], out=gap[1:])
    lev_len = _LEV_LEN[level]
    length = _GAP_LEN[gap]
    length += lev_len
    value = _GAP_VAL[gap]
    value <<= lev_len
    value |= _LEV_VAL[level]
    # the DC tokens
    tokens = np.empty(nblk, np.int64)        # tokens per block
    tokens[:-1] = dc_at[1:]
    tokens[-1] = ntok
    tokens -= dc_at
    has_ac = tokens > 1
    eob = np.empty(nblk, bool)               # an EOB before the DC: the block before has AC
    eob[0] = False
    eob[1:] = has_ac[:-1]
    eob[::per_gob] = False                   # (a GOB's last EOB comes before its end)
    dc_len = _dc_base(n_mb).reshape(-1) + 3 * eob
    dc_val = levels[:, 0].astype(np.int64)
    cbp = np.packbits(has_ac.reshape(n_mb, 6), axis=1, bitorder="little")
    dc_val[::6] |= (cbp[:, 0].astype(np.int64) | 0x80) << 10        # MBC 0, MBDESC 0x80 | cbp
    dc_val |= (eob * EOB_CODE) << (dc_len - EOB_LEN)
    length[dc_at] = dc_len
    value[dc_at] = dc_val
    # bit offsets: a cumulative sum within each GOB from its start
    ends = length.cumsum()
    first = dc_at[::per_gob]                 # each GOB's first token
    last = np.empty(gobs, np.int64)
    last[:-1] = first[1:]
    last[-1] = ntok
    before = ends[first] - length[first]     # the bits before each GOB's first token
    body = (ends[last - 1] - before).tolist()
    last_eob = has_ac[per_gob - 1::per_gob].tolist()
    head = START_CODE << 8 | fmt_res[0] << 6 | fmt_res[1] << 3       # PSC, format, res, PTYPE 0
    heads = [(0, 30, head), (30, 5, quant), (35, 32, frame_number & 0xFFFFFFFF)]
    pos_bits = 67
    start = []
    for g in range(gobs):
        if g:
            pos_bits = (pos_bits + 7) & ~7
            heads.append((pos_bits, 27, (START_CODE | g) << 5 | quants[g]))
            pos_bits += 27
        start.append(pos_bits)
        pos_bits += body[g]
        if last_eob[g]:
            heads.append((pos_bits, EOB_LEN, EOB_CODE))
            pos_bits += EOB_LEN
    pos_bits = (pos_bits + 7) & ~7
    heads.append((pos_bits, 22, START_CODE | END_GOB))
    total = ((pos_bits + 22 + 31) // 32) * 32
    k = len(heads)
    off = np.empty(k + ntok, np.int64)
    lengths = np.empty(k + ntok, np.int64)
    values = np.empty(k + ntok, np.int64)
    off[:k], lengths[:k], values[:k] = zip(*heads)
    shift = np.array(start, np.int64)
    shift -= before
    tok_off = off[k:]
    np.subtract(ends, length, out=tok_off)
    tok_off += shift.repeat(last - first)
    lengths[k:] = length
    values[k:] = value
    return _pack(off, lengths, values, total)


def _pack(off: np.ndarray, length: np.ndarray, value: np.ndarray, nbits: int) -> bytes:
    """Codes (bit offset, length <= 33, value) that never overlap, as LE 32-bit words: each
    code shifted into the 64 bits of its first word and the next, the halves summed per word
    with ``bincount`` (no two codes share a bit, so the sums are ORs)."""
    nwords = (nbits + 31) // 32
    word = off >> 5
    shift = 64 - (off & 31)
    shift -= length
    # (the values and shifts are >= 0: their int64 bits read as uint64, no copies)
    v = (value.view(np.uint64) << shift.view(np.uint64)).astype("<u8", copy=False)
    halves = v.view("<u4").reshape(-1, 2)          # (its low 32 bits, its high 32 bits)
    words = np.bincount(word, weights=halves[:, 1], minlength=nwords + 1)
    word += 1
    words += np.bincount(word, weights=halves[:, 0], minlength=nwords + 1)
    return words[:nwords].astype("<u4").tobytes()


def encode_picture(y: np.ndarray, cb: np.ndarray, cr: np.ndarray, frame_number: int,
                   quant: int = 31, gob_quants: Sequence[int] | None = None,
                   max_level: int = MAX_LEVEL) -> bytes:
    """Encode YCbCr 4:2:0 planes (uint8; chroma half size) as one UVLC datagram.

    PQUANT = GQUANT = ``quant`` (31: the drone's table mode), unless ``gob_quants`` gives
    one quantiser per GOB (bit-rate control emulation; the first must equal ``quant``).
    """
    y, cb, cr = np.asarray(y), np.asarray(cb), np.asarray(cr)
    height, width = y.shape
    if cb.shape != (height // 2, width // 2) or cr.shape != cb.shape:
        raise VideoError(f"chroma planes {cb.shape}/{cr.shape} do not match luma {y.shape}")
    fmt_res, quants = _check(width, height, quant, gob_quants)
    gobs, mbs = layout(width, height)
    eight_bit = y.dtype == cb.dtype == cr.dtype == np.uint8
    levels = _quantise(_block_rows(y, cb, cr, gobs, mbs), tuple(quants), max_level, eight_bit)
    return _encode_levels(levels, width, height, frame_number, quant, quants, fmt_res)


def encode_bgr(bgr: np.ndarray, frame_number: int, quant: int = 31,
               max_level: int = MAX_LEVEL) -> bytes:
    """Encode a BGR image (H x W x 3 uint8, OpenCV order) as one UVLC datagram."""
    try:
        y, cb, cr = bgr_to_ycbcr(bgr)
    except ValueError as exc:
        raise VideoError(str(exc)) from None
    return encode_picture(y, cb, cr, frame_number, quant, max_level=max_level)

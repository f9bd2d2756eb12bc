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
from ardrone_gcs.protocol.uvlc.idct import fdct_blocks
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


def quantise(blocks: np.ndarray, quants: Sequence[int], max_level: int = MAX_LEVEL) -> np.ndarray:
    """Intra quantisation of spec 5.14: zig-zag ordered int64 levels, shape (n, 64).

    ``quants`` holds the quantiser field of each GOB (blocks split evenly between GOBs).
    level = F / Q truncated toward zero (C division) on the rounded coefficient; DC forced
    to 1..1023; AC clipped to +-``max_level`` (1023: no cap in practice, as the SDK's encoder;
    127 for python-ardrone).
    """
    if not 1 <= max_level <= MAX_AC_LEVEL:
        raise VideoError(f"max_level must be 1..{MAX_AC_LEVEL}, got {max_level}")
    f = np.rint(fdct_blocks(blocks)).reshape(len(quants), -1, 64)
    per_gob = _per_gob(tuple(int(q) for q in quants))
    # C division in floats: F and Q are small integers, so F / Q is exact when Q divides F and
    # at least 1 / 451 away from an integer otherwise; truncation is then the C quotient
    lev = np.trunc(f / per_gob).reshape(-1, 64)[:, ZIGZAG]
    np.clip(lev[:, 0], 1, MAX_DC, out=lev[:, 0])
    np.clip(lev[:, 1:], -max_level, max_level, out=lev[:, 1:])
    return lev.astype(np.int64)


_PER_GOB: dict[tuple[int, ...], np.ndarray] = {}


def _per_gob(quants: tuple[int, ...]) -> np.ndarray:
    """The float32 factors (gobs, 1, 64) of a GOB quantiser list (built once per list: a
    simulator encodes every picture with the same one; at most 64 lists are kept)."""
    got = _PER_GOB.get(quants)
    if got is None:
        got = np.stack([quant_factors(q) for q in quants]).astype(np.float32)[:, None, :]
        got.flags.writeable = False
        if len(_PER_GOB) >= 64:
            _PER_GOB.clear()
        _PER_GOB[quants] = got
    return got


class _Packer:
    """Collects (bit offset, length, value) codes and packs them into LE 32-bit words."""

    def __init__(self) -> None:
        self.offsets: list[np.ndarray] = []
        self.lengths: list[np.ndarray] = []
        self.values: list[np.ndarray] = []

    def add(self, offsets: object, lengths: object, values: object) -> None:
        self.offsets.append(np.atleast_1d(np.asarray(offsets, dtype=np.int64)))
        self.lengths.append(np.atleast_1d(np.asarray(lengths, dtype=np.int64)))
        self.values.append(np.atleast_1d(np.asarray(values, dtype=np.int64)))

    def pack(self, nbits: int) -> bytes:
        off = np.concatenate(self.offsets)
        length = np.concatenate(self.lengths)
        val = np.concatenate(self.values).astype(np.uint64)
        nwords = (nbits + 31) // 32
        word = off >> 5
        shift = (64 - (off & 31) - length).astype(np.uint64)
        v = val << shift
        hi = (v >> np.uint64(32)).astype(np.float64)
        lo = (v & np.uint64(0xFFFFFFFF)).astype(np.float64)
        words = np.bincount(word, weights=hi, minlength=nwords + 1)
        words += np.bincount(word + 1, weights=lo, minlength=nwords + 1)
        return words[:nwords].astype(np.uint32).astype("<u4").tobytes()


def _check(width: int, height: int, quant: int,
           gob_quants: Sequence[int] | None) -> tuple[tuple[int, int], list[int]]:
    """(PFORMAT, PRESOLUTION) and the quantiser of every GOB; VideoError if not encodable."""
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


def _encode_levels(levels: np.ndarray, width: int, height: int, frame_number: int, quant: int,
                   quants: list[int], fmt_res: tuple[int, int]) -> bytes:
    """``encode_levels`` once its arguments are checked (``quantise``'s levels are in range)."""
    gobs, mbs = layout(width, height)
    nblk = gobs * mbs * 6
    ac = levels[:, 1:]
    flat = np.flatnonzero(ac != 0)                 # (np.nonzero on the strided view is slow)
    rows, cols = flat // 63, flat % 63
    pos = cols + 1                                 # zig-zag position of each coded AC
    mag = np.abs(ac[rows, cols])
    sign = (ac[rows, cols] < 0).astype(np.int64)
    count = np.bincount(rows, minlength=nblk)
    first = np.cumsum(count) - count
    prev = np.empty_like(pos)
    if pos.size:
        prev[0] = 0
        prev[1:] = pos[:-1]
        prev[first[count > 0]] = 0
    run = pos - prev - 1
    zr = _BITLEN[run]
    run_len = np.where(run == 0, 1, 2 * zr)
    zl = _BITLEN[mag]
    lev_len = np.where(mag == 1, 2, 2 * zl + 1)
    lev_val = np.where(mag == 1, 2, mag << 1) | sign
    pair_len = run_len + lev_len
    pair_val = (np.where(run == 0, 1, run) << lev_len) | lev_val
    has_ac = count > 0
    pair_bits = np.bincount(rows, weights=pair_len, minlength=nblk).astype(np.int64)
    block_len = 10 + pair_bits + EOB_LEN * has_ac
    # per macroblock: 9 header bits then its six blocks
    units = np.empty((gobs * mbs, 7), dtype=np.int64)
    units[:, 0] = 9
    units[:, 1:] = block_len.reshape(-1, 6)
    units = units.reshape(gobs, mbs * 7)
    body = units.sum(axis=1)
    gob_start = np.empty(gobs, dtype=np.int64)
    pk = _Packer()
    head = START_CODE << 8 | fmt_res[0] << 6 | fmt_res[1] << 3       # PSC, format, res, PTYPE 0
    pk.add([0, 30, 35], [30, 5, 32], [head, quant, frame_number & 0xFFFFFFFF])
    pos_bits = 67
    head_at, head_val = [], []
    for g, bits in enumerate(body.tolist()):
        if g:
            pos_bits = (pos_bits + 7) & ~7
            head_at.append(pos_bits)
            head_val.append((START_CODE | g) << 5 | quants[g])
            pos_bits += 27
        gob_start[g] = pos_bits
        pos_bits += bits
    pk.add(head_at, [27] * len(head_at), head_val)
    pos_bits = (pos_bits + 7) & ~7
    pk.add(pos_bits, 22, START_CODE | END_GOB)
    total = ((pos_bits + 22 + 31) // 32) * 32
    unit_off = (np.cumsum(units, axis=1) - units) + gob_start[:, None]
    unit_off = unit_off.reshape(gobs * mbs, 7)
    mb_off = unit_off[:, 0]
    blk_off = unit_off[:, 1:].reshape(-1)
    desc = 0x80 | (has_ac.reshape(-1, 6) << np.arange(6)).sum(axis=1)
    pk.add(mb_off, np.full(mb_off.size, 9), desc)
    pk.add(blk_off, np.full(nblk, 10), levels[:, 0])
    if pos.size:
        cs = np.cumsum(pair_len) - pair_len
        pk.add(blk_off[rows] + 10 + cs - cs[first[rows]], pair_len, pair_val)
        ends = np.flatnonzero(has_ac)
        pk.add(blk_off[ends] + 10 + pair_bits[ends], np.full(ends.size, EOB_LEN),
               np.full(ends.size, EOB_CODE))
    return pk.pack(total)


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
    levels = quantise(_blocks(y, cb, cr, gobs, mbs), quants, max_level)
    return _encode_levels(levels, width, height, frame_number, quant, quants, fmt_res)


def encode_bgr(bgr: np.ndarray, frame_number: int, quant: int = 31,
               max_level: int = MAX_LEVEL) -> bytes:
    """Encode a BGR image (H x W x 3 uint8, OpenCV order) as one UVLC datagram."""
    try:
        y, cb, cr = bgr_to_ycbcr(bgr)
    except ValueError as exc:
        raise VideoError(str(exc)) from None
    return encode_picture(y, cb, cr, frame_number, quant, max_level=max_level)

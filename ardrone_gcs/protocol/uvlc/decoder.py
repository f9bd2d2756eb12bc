"""The UVLC picture decoder: one datagram in, one ``Picture`` out (spec 5.2-5.11), SDK-exact.

Design: ``Bitstream`` decodes the (run, level) pair at every bit position with numpy; a short
Python walk over macroblocks (``walk.Parsed``) then only jumps (one lookup skips a block's
whole AC list); the coefficients of all blocks are gathered pair index by pair index for all
blocks at once; dequantisation and the integer IDCT run as one batched numpy computation over
every block of the picture. Clean pictures (every GOB in order, every code valid, an end code:
what the drone sends) take ``fast.decode_fast`` instead, which gives the same picture with
fewer steps and reused buffers; any other datagram takes this careful path.
"""

from __future__ import annotations

import numpy as np

from ardrone_gcs.errors import VideoError
from ardrone_gcs.protocol.uvlc.fast import decode_fast
from ardrone_gcs.protocol.uvlc.idct import idct_blocks
from ardrone_gcs.protocol.uvlc.picture import Picture, _embed
from ardrone_gcs.protocol.uvlc.tables import ZIGZAG, quant_factor_rows
from ardrone_gcs.protocol.uvlc.walk import MAX_DATAGRAM, Parsed, Walk, _header

_RASTER_TO_ZZ = np.argsort(ZIGZAG)        #: raster index -> zig-zag index


def decode_picture(data: bytes) -> Picture:
    """Decode one UVLC datagram; raise ``VideoError`` when no GOB of it can be decoded.

    Damaged GOBs are skipped (the walk resynchronises at the next byte-aligned start code)
    and the picture is then returned with ``complete=False``. A clean picture takes the fast
    path (``fast.decode_fast``), anything else the careful one (``decode_careful``): both give
    the same picture for a clean datagram.
    """
    if len(data) > MAX_DATAGRAM:
        raise VideoError(f"datagram of {len(data)} bytes: larger than any UDP payload")
    picture = decode_fast(data, _header(data))
    return picture if picture is not None else decode_careful(data)


def decode_careful(data: bytes) -> Picture:
    """``decode_picture`` by the careful path only: the macroblock walk that resynchronises."""
    parsed = Parsed(data)
    done = parsed.done
    planes, bad_gobs = _reconstruct(parsed.walk, done)
    for g in bad_gobs:
        done[g] = False
    complete = parsed.ended and not parsed.damaged and all(done)
    y, cb, cr = planes
    return Picture(y=y, cb=cb, cr=cr, width=parsed.width, height=parsed.height,
                   frame_number=parsed.frame, quant=parsed.pquant, complete=complete,
                   gobs=tuple(done), gob_quants=tuple(parsed.quants))


def decode_levels(data: bytes) -> tuple[np.ndarray, list[bool]]:
    """The quantised levels of a datagram before dequantisation: (n_blocks, 64) zig-zag order.

    Blocks in stream order (per macroblock Y0..Y3, Cb, Cr), DC at index 0; and which GOBs
    were decoded. For tests and tools; ``decode_picture`` is the fast path.
    """
    parsed = Parsed(data)
    nslots = parsed.walk.gobs * parsed.walk.mbs * 6
    coef, bad = _gather(parsed.walk, nslots)
    coef = coef.reshape(nslots, 64)
    coef[:, 0] = parsed.walk.dc
    done = list(parsed.done)
    for s in bad:
        done[int(s) // (parsed.walk.mbs * 6)] = False
    return coef[:, ZIGZAG].astype(np.int64), done


def _gather(walk: Walk, nslots: int) -> tuple[np.ndarray, np.ndarray]:
    """All AC levels into (nslots * 64) raster-order int32; and the slots whose list overflowed.

    Pair index by pair index, for every AC block at once. EOB records absorb (the chain stays
    on them, adding nothing), so blocks that ended need no removal at every step; every 8
    steps the finished ones are dropped. Levels are summed into place with ``bincount``.
    """
    bs = walk.bs
    if not walk.ac_starts:
        return np.zeros(nslots * 64, dtype=np.float64), np.zeros(0, dtype=np.intp)
    jump, packed = bs.jump, bs.packed
    cur = np.array(walk.ac_starts, dtype=np.intp)
    base = np.array(walk.ac_slots, dtype=np.intp) * 64
    key = base
    keys, recs = [], []
    for _ in range(9):                          # 9 x 8 steps > 63 pairs + EOB
        for _ in range(8):
            rec = packed.take(cur)
            key = key + ((rec >> 8) & 0xFF)
            keys.append(key)
            recs.append(rec)
            cur = jump.take(cur)
        if int((key - base).max()) > 63:        # a list runs past coefficient 63
            return _gather_checked(walk, nslots)
        live = jump.take(cur) != cur
        if not live.any():
            break
        cur, key, base = cur[live], key[live], base[live]
    k = np.concatenate(keys)
    lev = np.concatenate(recs) >> 24
    zz = np.bincount(k, weights=lev, minlength=nslots * 64)
    coef = zz.reshape(nslots, 64).take(_RASTER_TO_ZZ, axis=1)
    return coef.reshape(-1), np.zeros(0, dtype=np.intp)


def _gather_checked(walk: Walk, nslots: int) -> tuple[np.ndarray, np.ndarray]:
    """The slow path of ``_gather`` for damaged streams: drops the blocks that overflow."""
    bs = walk.bs
    coef = np.zeros(nslots * 64, dtype=np.float64)
    jump, packed = bs.jump, bs.packed
    cur = np.array(walk.ac_starts, dtype=np.intp)
    slot = np.array(walk.ac_slots, dtype=np.intp)
    zz = np.zeros(cur.size, dtype=np.intp)
    got_slot, got_zz, got_rec = [], [], []
    while cur.size:
        nxt = jump.take(cur)
        live = nxt != cur
        cur, slot, zz, nxt = cur[live], slot[live], zz[live], nxt[live]
        rec = packed.take(cur)
        zz = zz + ((rec >> 8) & 0xFF)
        got_slot.append(slot)
        got_zz.append(zz)
        got_rec.append(rec)
        cur = nxt
    s = np.concatenate(got_slot)
    z = np.concatenate(got_zz)
    lev = np.concatenate(got_rec) >> 24
    over = z > 63
    bad = np.unique(s[over])
    ok = ~np.isin(s, bad)
    coef[s[ok] * 64 + ZIGZAG[z[ok]]] = lev[ok]
    return coef, bad


def _reconstruct(walk: Walk, done: list[bool]) -> tuple[tuple[np.ndarray, ...], list[int]]:
    """Dequantise, IDCT, clamp and place every block; return the planes and overflowed GOBs."""
    gobs, mbs = walk.gobs, walk.mbs
    nslots = gobs * mbs * 6
    coef, bad_slots = _gather(walk, nslots)
    coef = coef.reshape(nslots, 64)
    coef[:, 0] = walk.dc
    coef = _dequantise(coef, walk)
    pix = np.minimum(np.maximum(idct_blocks(coef), 0), 255).astype(np.uint8).reshape(gobs, mbs, 6, 8, 8)
    bad_gobs = sorted({int(s) // (mbs * 6) for s in bad_slots})
    y = pix[:, :, :4].reshape(gobs, mbs, 2, 2, 8, 8).transpose(0, 2, 4, 1, 3, 5)
    y = y.reshape(gobs * 16, mbs * 16)
    cb = pix[:, :, 4].transpose(0, 2, 1, 3).reshape(gobs * 8, mbs * 8)
    cr = pix[:, :, 5].transpose(0, 2, 1, 3).reshape(gobs * 8, mbs * 8)
    for g, ok in enumerate(done):
        if not ok or g in bad_gobs:
            y[g * 16:(g + 1) * 16] = 0
            cb[g * 8:(g + 1) * 8] = 128
            cr[g * 8:(g + 1) * 8] = 128
    if (walk.width, walk.height) != (mbs * 16, gobs * 16):
        y, cb, cr = _embed(y, walk.width, walk.height, 0), _embed(cb, walk.width // 2,
                           walk.height // 2, 128), _embed(cr, walk.width // 2, walk.height // 2, 128)
    return (y, cb, cr), bad_gobs


def _dequantise(coef: np.ndarray, walk: Walk) -> np.ndarray:
    """Levels (float64, exact integers) times the factors of spec 5.9, wrapped to int16."""
    gobs = walk.gobs
    mbq = walk.mb_quant
    gq = mbq.reshape(gobs, walk.mbs)[:, 0]
    if (mbq.reshape(gobs, walk.mbs) == gq[:, None]).all():      # no MBDIFF: one row per GOB
        factors = quant_factor_rows(gq).astype(np.float64)
        out = (coef.reshape(gobs, -1, 64) * factors[:, None, :]).reshape(coef.shape)
    else:
        out = coef * quant_factor_rows(np.repeat(mbq, 6)).astype(np.float64)
    if np.abs(out).max() > 32767:              # the SDK stores int16: wrap (unrealistic levels)
        out = out.astype(np.int64).astype(np.int16).astype(np.float64)
    return out

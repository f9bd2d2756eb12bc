"""The UVLC picture decoder: one datagram in, one ``Picture`` out (spec 5.2-5.11), SDK-exact.

Design: ``Bitstream`` decodes every code at every bit position with numpy; a short Python walk
over macroblocks then only jumps (one lookup skips a block's whole AC list); the coefficients
of all blocks are gathered pair index by pair index for all blocks at once; dequantisation and
the integer IDCT run as one batched numpy computation over every block of the picture.
"""

from __future__ import annotations

from bisect import bisect_right

import numpy as np

from ardrone_gcs.errors import VideoError
from ardrone_gcs.protocol.uvlc.bits import Bitstream
from ardrone_gcs.protocol.uvlc.idct import idct_blocks
from ardrone_gcs.protocol.uvlc.picture import Picture
from ardrone_gcs.protocol.uvlc.tables import (
    END_GOB, START_CODE, ZIGZAG, effective_quant, layout, picture_size, quant_factor_rows)

HEADER_BITS = 67
_RASTER_TO_ZZ = np.argsort(ZIGZAG)        #: raster index -> zig-zag index


class _GobError(Exception):
    """A GOB that cannot be decoded (internal: the walk resynchronises on the next GOB)."""


class _Walk:
    """The sequential part: picture header, GOB headers, macroblock headers and block bounds."""

    def __init__(self, bs: Bitstream, width: int, height: int) -> None:
        gobs, mbs = layout(width, height)
        self.width, self.height = width, height
        self.bs = bs
        self.win = memoryview(bs.win)
        self.end = memoryview(bs.chain_end)
        self.jump = memoryview(bs.jump)
        self.packed = memoryview(bs.packed)
        self.gobs, self.mbs = gobs, mbs
        self.dc = np.zeros(gobs * mbs * 6, dtype=np.int32)
        self.mb_quant = np.zeros(gobs * mbs, dtype=np.int32)
        self.ac_starts: list[int] = []
        self.ac_slots: list[int] = []
        self._starts: list[int] | None = None

    def gob(self, gob: int, p: int, quant: int) -> int:
        """Decode the macroblocks of GOB ``gob`` starting at bit ``p``; return the end position."""
        win, end, jump, packed = self.win, self.end, self.jump, self.packed
        nbits = self.bs.nbits
        starts, slots = self.ac_starts, self.ac_slots
        n_ac = len(starts)
        dcs: list[int] = []
        q = effective_quant(quant)
        qs: list[int] = []
        slot = gob * self.mbs * 6
        try:
            for _mb in range(self.mbs):
                if p >= nbits:
                    raise _GobError("datagram ends inside a GOB")
                w = win[p]
                if w >> 31:                       # MBC = 1: not coded, all-zero macroblock
                    p += 1
                    dcs.extend((0, 0, 0, 0, 0, 0))
                    qs.append(q)
                    slot += 6
                    continue
                desc = (w >> 23) & 0xFF
                p += 9
                if desc & 0x40:                   # MBDIFF: the SDK's broken delta (spec 5.15)
                    q += (desc << 2) | ((w >> 21) & 3)
                    p += 2
                qs.append(q)
                for blk in range(6):
                    dcs.append(win[p] >> 22)
                    p += 10
                    if (desc >> blk) & 1:
                        t = end[p]
                        if jump[t] != t:          # more than 16 pairs: jump again
                            t = end[t]
                            if jump[t] != t:
                                t = end[end[t]]
                        if t >= nbits or jump[t] != t:
                            raise _GobError("AC list without a valid end of block")
                        starts.append(p)
                        slots.append(slot)
                        p = t + ((packed[t] >> 16) & 0xFF)
                    slot += 1
            if p > nbits:
                raise _GobError("datagram ends inside a GOB")
        except _GobError:
            del starts[n_ac:], slots[n_ac:]
            raise
        first = gob * self.mbs
        self.dc[first * 6:first * 6 + len(dcs)] = dcs
        self.mb_quant[first:first + len(qs)] = qs
        return p

    def start_code(self, p: int) -> tuple[int, int] | None:
        """At byte-aligned ``p``, skip zero bytes to a start code: (gob number, position after)."""
        win, nbits = self.win, self.bs.nbits
        while p + 22 <= nbits:
            w = win[p]
            if (w >> 15) == 1:
                return (w >> 10) & 0x1F, p + 22
            if w >> 24:
                return None
            p += 8
        return None

    def resync(self, p: int) -> int | None:
        """The first byte-aligned start-code prefix after bit ``p`` (for damaged GOBs)."""
        if self._starts is None:
            w = np.asarray(self.bs.win[0:self.bs.nbits:8])
            self._starts = (np.flatnonzero((w >> 15) == 1) * 8).tolist()
        i = bisect_right(self._starts, p)
        return self._starts[i] if i < len(self._starts) else None


def _reading_order(data: bytes, nbytes: int) -> bytes:
    """The first ``nbytes`` bytes in bit-reading order (each 32-bit LE word byte-reversed)."""
    head = bytes(data[:nbytes + 3]).ljust(((min(len(data), nbytes) + 3) // 4) * 4, b"\0")
    return b"".join(head[i:i + 4][::-1] for i in range(0, len(head) - 3, 4))[:nbytes]


def _header(data: bytes) -> tuple[int, int, int, int, int]:
    """(bit position after it, width, height, PQUANT, PFRAME) of the picture layer (spec 5.4).

    Read from the raw bytes before any numpy work, so that garbage is refused cheaply.
    Stray zero bytes before the picture start code are skipped.
    """
    order = _reading_order(data, 64)
    skip = 0
    while order[skip:skip + 1] == b"\0" and not (order[skip + 1:skip + 2] == b"\0"
                                                and order[skip + 2:skip + 3] >= b"\x80"):
        skip += 1
    if 8 * (len(data) - skip) < HEADER_BITS:
        raise VideoError(f"datagram too short for a UVLC picture header ({len(data)} bytes)")
    bits = int.from_bytes(order[skip:skip + 9].ljust(9, b"\0"), "big")   # 72 bits
    if bits >> 50 != START_CODE:
        raise VideoError(f"no UVLC picture start code (first bytes {bytes(data[:4]).hex()})")
    fmt, res = (bits >> 48) & 3, (bits >> 45) & 7
    quant, frame = (bits >> 37) & 0x1F, (bits >> 5) & 0xFFFFFFFF
    size = picture_size(fmt, res)
    if size is None:
        raise VideoError(f"undefined picture format {fmt} / resolution {res}")
    gobs = layout(*size)[0]
    if gobs > END_GOB:
        raise VideoError(f"picture size {size[0]}x{size[1]} has {gobs} GOBs: not representable")
    return 8 * skip + HEADER_BITS, size[0], size[1], quant, frame


class _Parsed:
    """The result of the sequential walk over one datagram."""

    def __init__(self, data: bytes) -> None:
        p, self.width, self.height, self.pquant, self.frame = _header(data)
        bs = Bitstream(bytes(data))
        gobs, mbs = layout(self.width, self.height)
        walk = self.walk = _Walk(bs, self.width, self.height)
        self.done = done = [False] * gobs
        self.quants = quants = [0] * gobs
        self.damaged = False
        self.ended = False
        gob, quant = 0, self.pquant
        while True:
            try:
                gob_start = p
                p = walk.gob(gob, p, quant)
                done[gob], quants[gob] = True, quant
                found = walk.start_code((p + 7) & ~7)
                if found is None:
                    raise _GobError("no start code after a GOB")
            except _GobError:
                self.damaged = True
                found = self._resync(gob_start)
                if found is None:
                    break
            gob, p = found
            if gob == END_GOB:
                self.ended = True
                break
            if gob == 0 or gob >= gobs or p + 5 > bs.nbits:
                self.damaged = True              # a new picture, or a GOB that cannot exist
                break
            quant = int(bs.win[p]) >> 27
            p += 5
        if not any(done):
            raise VideoError("no GOB of the picture could be decoded")

    def _resync(self, after: int) -> tuple[int, int] | None:
        nxt = self.walk.resync(after)
        while nxt is not None:
            found = self.walk.start_code(nxt)
            if found is not None:
                return found
            nxt = self.walk.resync(nxt)
        return None


def decode_picture(data: bytes) -> Picture:
    """Decode one UVLC datagram; raise ``VideoError`` when no GOB of it can be decoded.

    Damaged GOBs are skipped (the walk resynchronises at the next byte-aligned start code)
    and the picture is then returned with ``complete=False``.
    """
    parsed = _Parsed(data)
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
    parsed = _Parsed(data)
    nslots = parsed.walk.gobs * parsed.walk.mbs * 6
    coef, bad = _gather(parsed.walk, nslots)
    coef = coef.reshape(nslots, 64)
    coef[:, 0] = parsed.walk.dc
    done = list(parsed.done)
    for s in bad:
        done[int(s) // (parsed.walk.mbs * 6)] = False
    return coef[:, ZIGZAG], done


def _gather(walk: _Walk, nslots: int) -> tuple[np.ndarray, np.ndarray]:
    """All AC levels into (nslots * 64) raster-order int32; and the slots whose list overflowed.

    Pair index by pair index, for every AC block at once. EOB records absorb (the chain stays
    on them, adding nothing), so blocks that ended need no removal at every step; every 8
    steps the finished ones are dropped. Levels are summed into place with ``bincount``.
    """
    bs = walk.bs
    if not walk.ac_starts:
        return np.zeros(nslots * 64, dtype=np.int32), np.zeros(0, dtype=np.intp)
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
    coef = zz.reshape(nslots, 64).take(_RASTER_TO_ZZ, axis=1).astype(np.int32)
    return coef.reshape(-1), np.zeros(0, dtype=np.intp)


def _gather_checked(walk: _Walk, nslots: int) -> tuple[np.ndarray, np.ndarray]:
    """The slow path of ``_gather`` for damaged streams: drops the blocks that overflow."""
    bs = walk.bs
    coef = np.zeros(nslots * 64, dtype=np.int32)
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


def _reconstruct(walk: _Walk, done: list[bool]) -> tuple[tuple[np.ndarray, ...], list[int]]:
    """Dequantise, IDCT, clamp and place every block; return the planes and overflowed GOBs."""
    gobs, mbs = walk.gobs, walk.mbs
    nslots = gobs * mbs * 6
    coef, bad_slots = _gather(walk, nslots)
    coef = coef.reshape(nslots, 64)
    coef[:, 0] = walk.dc
    factors = quant_factor_rows(np.repeat(walk.mb_quant, 6))
    coef = (coef * factors).astype(np.int16).astype(np.int32)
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


def _embed(plane: np.ndarray, width: int, height: int, fill: int) -> np.ndarray:
    """A width x height plane with ``plane`` at its top left; the uncovered border black."""
    out = np.full((height, width), fill, dtype=np.uint8)
    out[:plane.shape[0], :plane.shape[1]] = plane
    return out

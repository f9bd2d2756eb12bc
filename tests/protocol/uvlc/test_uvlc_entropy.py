"""The entropy coder (``encoder._encode_levels``, one token stream since session 11) gives the
bytes of the coder it replaced (kept here as the reference: each kind of code given its own bit
offsets), on quantised pictures and on any levels the syntax allows; the quantiser's AC clip,
skipped for 8-bit planes under a cap of ``AC_BOUND_8BIT`` or more, never bites there."""

from __future__ import annotations

import numpy as np
import pytest

from ardrone_gcs.protocol.uvlc import encoder as enc
from ardrone_gcs.protocol.uvlc.decoder import decode_levels

# ---- the coder of sessions 1-10, verbatim but for the module prefixes ----------------------

def _old_tables() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The UVLC code of every zero run (0..63) and of every signed level (-1023..1023, at
    index level + 1023): lengths and values, spec 5.9. A run r > 0 is r with as many zeros
    before it as it has bits (r = 0: the single bit 1); a level is its magnitude m (m = 1: the
    bit 1) the same way, its last bit shifted out for the sign."""
    runs = np.arange(64)
    run_len = np.where(runs == 0, 1, 2 * enc._BITLEN[:64])
    run_val = np.where(runs == 0, 1, runs)
    level = np.arange(-enc.MAX_AC_LEVEL, enc.MAX_AC_LEVEL + 1)
    mag, sign = np.abs(level), (level < 0).astype(np.int64)
    lev_len = np.where(mag == 1, 2, 2 * enc._BITLEN[mag] + 1)
    lev_val = np.where(mag == 1, 2, mag << 1) | sign
    return run_len, run_val, lev_len, lev_val


_RUN_LEN, _RUN_VAL, _LEV_LEN, _LEV_VAL = _old_tables()
#: a macroblock's six "block has AC" flags -> its coded-block bits (bit i = block i)
_CBP_WEIGHTS = np.array([1, 2, 4, 8, 16, 32], np.int64)


def _reference_encode_levels(levels: np.ndarray, width: int, height: int, frame_number: int, quant: int,
                   quants: list[int], fmt_res: tuple[int, int]) -> bytes:
    """``encode_levels`` once its arguments are checked (``quantise``'s levels are in range).

    Every code of the picture gets its bit offset, length and value in one set of arrays
    (filled in place, stream order within each kind of code), then ``_pack`` writes them.
    """
    gobs, mbs = enc.layout(width, height)
    nblk = gobs * mbs * 6
    levels = np.ascontiguousarray(levels)
    nz = levels != 0
    nz[:, 0] = False                               # the DC is coded apart
    flat = np.flatnonzero(nz)                      # block * 64 + zig-zag position of each AC
    rows = flat >> 6
    # the zero run before each AC: since the previous AC of its block, or since the DC
    prev = np.empty_like(flat)
    prev[:1] = -1
    prev[1:] = flat[:-1]
    np.maximum(prev, flat & ~63, out=prev)
    run = flat - prev
    run -= 1
    # (four lookups in small tables, 16 kB at most: one (run, level) table of 1 MB was faster
    # in a tight loop but its scattered rows are cold in flight: session 8, docs/STATUS.md)
    level = levels.ravel()[flat].astype(np.intp)
    level += enc.MAX_AC_LEVEL
    lev_len = _LEV_LEN[level]
    pair_len = _RUN_LEN[run] + lev_len
    pair_val = _RUN_VAL[run] << lev_len
    pair_val |= _LEV_VAL[level]
    pair_bits = np.bincount(rows, weights=pair_len, minlength=nblk).astype(np.int64)
    has_ac = pair_bits > 0
    block_len = pair_bits + 10
    np.add(block_len, enc.EOB_LEN, out=block_len, where=has_ac)
    # per macroblock: 9 header bits then its six blocks
    units = np.empty((gobs * mbs, 7), dtype=np.int64)
    units[:, 0] = 9
    units[:, 1:] = block_len.reshape(-1, 6)
    units = units.reshape(gobs, mbs * 7)
    ends = np.cumsum(units, axis=1)
    body = ends[:, -1].tolist()
    gob_start = np.empty(gobs, dtype=np.int64)
    n_pairs, n_eob = flat.size, int(np.count_nonzero(has_ac))
    n_mb = gobs * mbs
    # code slots: picture header (3), GOB headers (gobs - 1), end code, MB headers, DCs, pairs, EOBs
    n_codes = 3 + (gobs - 1) + 1 + n_mb + nblk + n_pairs + n_eob
    off = np.empty(n_codes, np.int64)
    length = np.empty(n_codes, np.int64)
    value = np.empty(n_codes, np.int64)
    head = enc.START_CODE << 8 | fmt_res[0] << 6 | fmt_res[1] << 3       # PSC, format, res, PTYPE 0
    heads = [(0, 30, head), (30, 5, quant), (35, 32, frame_number & 0xFFFFFFFF)]
    pos_bits = 67
    for g, bits in enumerate(body):
        if g:
            pos_bits = (pos_bits + 7) & ~7
            heads.append((pos_bits, 27, (enc.START_CODE | g) << 5 | quants[g]))
            pos_bits += 27
        gob_start[g] = pos_bits
        pos_bits += bits
    pos_bits = (pos_bits + 7) & ~7
    heads.append((pos_bits, 22, enc.START_CODE | enc.END_GOB))
    total = ((pos_bits + 22 + 31) // 32) * 32
    k = len(heads)
    off[:k], length[:k], value[:k] = zip(*heads)
    ends -= units
    ends += gob_start[:, None]
    unit_off = ends.reshape(n_mb, 7)
    off[k:k + n_mb] = unit_off[:, 0]
    length[k:k + n_mb] = 9
    np.add(has_ac.reshape(-1, 6) @ _CBP_WEIGHTS, 0x80, out=value[k:k + n_mb])
    k += n_mb
    blk_off = unit_off[:, 1:].reshape(-1)
    off[k:k + nblk] = blk_off
    length[k:k + nblk] = 10
    value[k:k + nblk] = levels[:, 0]
    k += nblk
    if n_pairs:
        # a pair's offset: its block's first pair bit + the pairs before it in its block
        first = blk_off + 10
        first -= np.cumsum(pair_bits) - pair_bits
        cs = np.cumsum(pair_len)
        cs -= pair_len
        cs += first[rows]
        off[k:k + n_pairs] = cs
        length[k:k + n_pairs] = pair_len
        value[k:k + n_pairs] = pair_val
        k += n_pairs
        coded = np.flatnonzero(has_ac)
        off[k:] = blk_off[coded] + 10 + pair_bits[coded]
        length[k:] = enc.EOB_LEN
        value[k:] = enc.EOB_CODE
    return enc._pack(off, length, value, total)



# ---- the tests ------------------------------------------------------------------------------

SIZES = [(176, 144), (320, 240), (88, 72), (640, 480)]


def _levels(rng: np.random.Generator, nblk: int, kind: int) -> np.ndarray:
    """Zig-zag levels: sparse or dense, small or up to +-1023, DCs 0..1023, some blocks empty,
    some full (run 0 pairs to the last position), some with a single AC at position 63."""
    lv = np.zeros((nblk, 64), np.int64)
    density = [0.0, 0.02, 0.3, 1.0][kind % 4]
    mask = rng.random((nblk, 63)) < density
    big = rng.integers(-1023, 1024, (nblk, 63))
    small = rng.integers(-3, 4, (nblk, 63))
    lv[:, 1:] = np.where(mask, np.where(rng.random((nblk, 63)) < 0.8, small, big), 0)
    lv[:, 0] = rng.integers(0 if kind % 3 == 0 else 1, 1024, nblk)
    lv[rng.random(nblk) < 0.1, 63] = -1023
    lv[rng.random(nblk) < 0.1, 1:] = 0
    return lv


@pytest.mark.parametrize("seed", range(24))
def test_the_token_stream_coder_gives_the_reference_bytes(seed):
    rng = np.random.default_rng(seed)
    w, h = SIZES[seed % len(SIZES)]
    gobs, mbs = enc.layout(w, h)
    levels = _levels(rng, gobs * mbs * 6, seed)
    quants = [int(q) for q in rng.integers(1, 32, gobs)]
    fmt_res = enc.format_of_size(w, h)
    for frame in (seed, 2**32 + seed):
        got = enc._encode_levels(levels, w, h, frame, quants[0], quants, fmt_res)
        want = _reference_encode_levels(levels, w, h, frame, quants[0], quants, fmt_res)
        assert got == want
    if len(got) < 65_000:                   # (dense VGA levels: beyond any UDP payload)
        back, done = decode_levels(got)
        assert all(done) and np.array_equal(back, levels)


def test_the_coder_on_quantised_pictures_gives_the_reference_bytes():
    """Planes as the cameras give them (smooth, noisy, flat, saturated) through the quantiser."""
    rng = np.random.default_rng(99)
    for i in range(16):
        w, h = SIZES[i % 3]
        gobs, mbs = enc.layout(w, h)
        y = rng.integers(0, 256, (h, w), dtype=np.uint8)
        if i % 4 == 1:
            y = np.full((h, w), 255 * (i % 2), np.uint8)
        elif i % 4 == 2:
            y = (np.add.outer(np.arange(h), np.arange(w)) % 256).astype(np.uint8)
        cb = y[::2, ::2].copy()
        cr = 255 - cb
        q = int(rng.integers(1, 32))
        levels = enc._quantise(enc._block_rows(y, cb, cr, gobs, mbs), (q,) * gobs, 1023, True)
        fmt_res = enc.format_of_size(w, h)
        assert (enc._encode_levels(levels, w, h, i, q, [q] * gobs, fmt_res)
                == _reference_encode_levels(levels, w, h, i, q, [q] * gobs, fmt_res))


def test_eight_bit_blocks_never_reach_the_ac_bound():
    """The worst 8-bit blocks (checkerboards and edges of 0 and 255 in every phase, noise) at
    the smallest factor (q = 1 and the table mode's 2): |AC| <= AC_BOUND_8BIT, so skipping the
    clip for a cap at or above it changes no level; below it the clip still applies."""
    rng = np.random.default_rng(3)
    u, v = np.meshgrid(np.arange(8), np.arange(8), indexing="ij")
    pats = [((u + v) % 2) * 255, (u % 2) * 255, (v % 2) * 255, (u < 4) * 255, (v < 4) * 255,
            ((u // 2 + v // 2) % 2) * 255]
    blocks = [p for p in pats] + [255 - p for p in pats]
    blocks += list(rng.integers(0, 2, (200, 8, 8)) * 255) + list(rng.integers(0, 256, (200, 8, 8)))
    x = np.array(blocks, np.float64)
    n = len(x)
    worst = 0
    for q in (1, 31):
        lv = enc.quantise(x[:n], [q], max_level=1023)       # the clip applied
        worst = max(worst, int(np.abs(lv[:, 1:]).max()))
        x32 = np.empty((8, n, 8), np.float32)
        x32[...] = x[:n].transpose(1, 0, 2)
        fast = enc._quantise(x32.reshape(8, -1), (q,), enc.AC_BOUND_8BIT, True)
        assert np.array_equal(fast, enc.quantise(x[:n], [q], max_level=enc.AC_BOUND_8BIT))
    assert 250 <= worst <= enc.AC_BOUND_8BIT       # (the AC factors are >= 3: at most 340)
    x32 = np.empty((8, n, 8), np.float32)
    x32[...] = x[:n].transpose(1, 0, 2)
    capped = enc._quantise(x32.reshape(8, -1), (1,), 127, True)
    assert int(np.abs(capped[:, 1:]).max()) == 127

"""The decoder's fast path gives exactly the careful path's picture, and declines what it cannot."""

from __future__ import annotations

import numpy as np
import pytest

from ardrone_gcs.errors import VideoError
from ardrone_gcs.protocol.uvlc import decode_picture, encode_bgr
from ardrone_gcs.protocol.uvlc import fast
from ardrone_gcs.protocol.uvlc.decoder import decode_careful
from ardrone_gcs.protocol.uvlc.encoder import encode_levels
from ardrone_gcs.protocol.uvlc.idct import idct_blocks_reference
from ardrone_gcs.protocol.uvlc.walk import _header
from test_uvlc_fuzz import _mutate
from uvlc_images import busy_scene, floor_with_tags, from_bits, gob_segments, gradient, texture


def _fast(data: bytes):
    return fast.decode_fast(data, _header(data))


def _assert_same(a, b) -> None:
    assert np.array_equal(a.y, b.y) and np.array_equal(a.cb, b.cb) and np.array_equal(a.cr, b.cr)
    assert a.header() == b.header() and a.gobs == b.gobs


@pytest.mark.parametrize("quant", [31, 1, 2, 8, 20, 30])
def test_fast_path_equals_careful_path_on_encoded_pictures(quant):
    """Natural-looking QCIF and QVGA pictures at the drone's quantisers: taken by the fast path,
    identical to the careful path sample for sample."""
    for w, h in ((176, 144), (320, 240)):
        for make in (gradient, texture, floor_with_tags, busy_scene):
            data = encode_bgr(make(w, h), 3, quant=quant)
            pic = _fast(data)
            assert pic is not None and pic.complete
            _assert_same(pic, decode_careful(data))


def test_fast_path_equals_careful_path_on_the_reference_vectors(vectors):
    """The SDK reference vectors (per-GOB quantisers, levels beyond 127) take the fast path."""
    for data, _ref in vectors.values():
        pic = _fast(data)
        assert pic is not None
        _assert_same(pic, decode_careful(data))


def test_extreme_levels_wrap_like_the_careful_path():
    """Levels up to 1023 at quantiser 30: int16 wrap of the coefficients and the IDCT's 32-bit
    wrap in its second pass, as the careful path (and the SDK) do."""
    rng = np.random.default_rng(9)
    nblk = 9 * 11 * 6
    for density in (0.05, 0.5, 1.0):
        levels = rng.integers(-1023, 1024, (nblk, 64))
        levels[rng.random((nblk, 64)) > density] = 0
        levels[:, 0] = rng.integers(1, 1024, nblk)
        data = encode_levels(levels, 176, 144, 5, quant=30, gob_quants=[30] * 9)
        pic = _fast(data)
        assert pic is not None
        _assert_same(pic, decode_careful(data))


def test_second_pass_wrap_of_the_float_idct():
    """Blocks whose first pass exceeds the 32-bit-safe bound: ``fast._idct`` equals the step-by-step
    integer IDCT (which wraps)."""
    rng = np.random.default_rng(4)
    nb = 60
    raster = rng.integers(-32768, 32768, (nb, 64))
    raster[: nb // 2] = 32767                          # all-maximum blocks: the largest sums
    coef = raster.reshape(nb, 8, 8).transpose(1, 0, 2).reshape(-1).astype(np.float64)
    got = fast._idct(coef, nb, 32767.0, fast._SCRATCH).reshape(8, nb, 8).transpose(1, 0, 2)
    want = np.clip(idct_blocks_reference(raster), 0, 255)
    assert np.array_equal(got, want)


@pytest.mark.parametrize("nb", [1, fast._GEMM_COLS // 8 - 1, fast._GEMM_COLS // 8,
                                fast._GEMM_COLS // 8 + 1, 2 * fast._GEMM_COLS // 8 + 37])
def test_idct_in_pieces_equals_the_reference(nb):
    """The IDCT's matrix products cut into pieces of _GEMM_COLS columns (one BLAS thread): every
    block, on either side of a piece edge and in a last partial piece, equals the integer IDCT."""
    rng = np.random.default_rng(nb)
    raster = rng.integers(-2048, 2048, (nb, 64))
    raster[rng.random((nb, 64)) < 0.6] = 0
    coef = raster.reshape(nb, 8, 8).transpose(1, 0, 2).reshape(-1).astype(np.float64)
    got = fast._idct(coef, nb, 2048.0, fast._Scratch()).reshape(8, nb, 8).transpose(1, 0, 2)
    assert np.array_equal(got, np.clip(idct_blocks_reference(raster), 0, 255))


def test_uncoded_macroblocks_on_the_fast_path():
    """A GOB of MBC = 1 macroblocks (all-zero samples) is clean: the fast path takes it too."""
    qcif = encode_bgr(floor_with_tags(176, 144), 42)
    head, segs, end = gob_segments(qcif, 9)
    gob2 = segs[1][:27] + "1" * 11 + "00"            # start code, GQUANT, 11 uncoded MBs, pad
    data = from_bits(head + segs[0] + gob2 + "".join(segs[2:]) + end)
    pic = _fast(data)
    assert pic is not None and (pic.y[32:48] == 0).all()
    _assert_same(pic, decode_careful(data))


def test_coded_and_uncoded_macroblocks_mixed_in_a_gob():
    """GOBs where coded macroblocks alternate with MBC = 1 ones, at GQUANTs of their own (the
    walk lists the coded ones and their quantisers once a GOB): the fast path takes it and
    equals the careful path."""
    qcif = encode_bgr(busy_scene(176, 144), 43)
    head, segs, end = gob_segments(qcif, 9)
    p, width, height, pquant, _frame = _header(qcif)
    t = fast._Tables(qcif, fast._Scratch())
    starts = fast._walk(t, p, pquant, 9, 11)[0]
    bits = head + "".join(segs) + end
    out = head + segs[0]                          # (head: the header and GOB 0; segs[0]: GOB 1)
    for g in (2, 3):
        at = len(head) + sum(len(x) for x in segs[:g - 1])
        mb_at = [starts[6 * (11 * g + i)] - 9 for i in range(11)] + [at + len(segs[g - 1])]
        gob = segs[g - 1][:22] + f"{4 * g:05b}"   # start code, a GQUANT of its own
        for i in range(11):
            gob += "1" if (i + g) % 3 == 0 else bits[mb_at[i]:mb_at[i + 1]]
        out += gob + "0" * (-len(gob) % 8)
    data = from_bits(out + "".join(segs[3:]) + end)
    pic = _fast(data)
    assert pic is not None
    _assert_same(pic, decode_careful(data))
    assert (pic.y[32:48, 16:32] == 0).all() and (pic.y[48:64, 0:16] == 0).all()   # MBC = 1
    assert not (pic.y[32:48, 0:16] == 0).all() and not (pic.y[48:64, 16:32] == 0).all()


def test_damaged_datagrams_are_declined_or_identical():
    """Mutated datagrams: the fast path returns None, or a complete picture equal to the careful
    path's; decode_picture equals the careful path either way."""
    sources = [encode_bgr(floor_with_tags(176, 144), 1), encode_bgr(busy_scene(320, 240), 2)]
    rng = np.random.default_rng(17)
    declined = 0
    for _ in range(400):
        data = _mutate(rng, sources[int(rng.integers(0, 2))], sources[0])
        try:
            careful = decode_careful(data)
        except VideoError:
            with pytest.raises(VideoError):
                decode_picture(data)
            continue
        got = _fast(data)
        if got is None:
            declined += 1
        else:
            assert careful.complete
            _assert_same(got, careful)
        _assert_same(decode_picture(data), careful)
    assert declined > 50


@pytest.mark.parametrize("share", [0.0, 0.1, 0.5, fast.SPARSE_MAX, 0.9])
def test_blocks_without_ac_skip_the_idct(share, monkeypatch):
    """Pictures where only ``share`` of the blocks have AC (the rest DC only, DCs over the whole
    0..1023 range, so that clamp(DC >> 3) meets both ends; per-GOB quantisers too): the IDCT
    runs on the blocks with AC only (up to ``SPARSE_MAX`` of them) and the picture equals the
    careful path's."""
    rng = np.random.default_rng(int(share * 100) + 5)
    for w, h in ((176, 144), (320, 240)):
        gobs, mbs = h // 16, w // 16
        nblk = gobs * mbs * 6
        levels = np.zeros((nblk, 64), dtype=np.int64)
        levels[:, 0] = rng.integers(0, 1024, nblk)
        ac = rng.permutation(nblk)[:int(round(share * nblk))]
        levels[ac, 1:12] = rng.integers(-40, 41, (ac.size, 11))
        levels[ac, 1] = rng.choice([-3, 3], ac.size)          # (each has AC)
        for gq in ([8] * gobs, [int(q) for q in rng.integers(2, 31, gobs)]):
            data = encode_levels(levels, w, h, 7, quant=gq[0], gob_quants=gq)
            sizes: list[int] = []
            real = fast._idct
            monkeypatch.setattr(fast, "_idct", lambda c, nb, *a: sizes.append(nb) or real(c, nb, *a))
            pic = _fast(data)
            monkeypatch.setattr(fast, "_idct", real)
            assert pic is not None
            want = [ac.size] if ac.size <= fast.SPARSE_MAX * nblk else [nblk]
            assert sizes == (want if ac.size else [])
            _assert_same(pic, decode_careful(data))

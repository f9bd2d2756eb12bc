"""Damaged and unusual datagrams: GOB order, stray zero bytes, truncation, garbage, bad fields."""

from __future__ import annotations

import numpy as np
import pytest

from ardrone_gcs.errors import VideoError
from ardrone_gcs.protocol.uvlc import decode_picture, encode_bgr
from uvlc_images import busy_scene, floor_with_tags, from_bits, gob_segments, to_bits

QCIF_GOBS = 9


@pytest.fixture(scope="module")
def qcif() -> bytes:
    return encode_bgr(floor_with_tags(176, 144), 42)


def _same(a, b) -> bool:
    return (a.y == b.y).all() and (a.cb == b.cb).all() and (a.cr == b.cr).all()


def test_gobs_in_any_order_give_the_same_picture(qcif):
    """GOBs are placed by the number in their start code, not by their order (spec 5.5)."""
    head, segs, end = gob_segments(qcif, QCIF_GOBS)
    rng = np.random.default_rng(1)
    shuffled = [segs[i] for i in rng.permutation(len(segs))]
    pic = decode_picture(from_bits(head + "".join(shuffled) + end))
    ref = decode_picture(qcif)
    assert pic.complete and _same(pic, ref)


def test_stray_zero_bytes_before_gob_start_codes_are_skipped(qcif):
    """Whole zero bytes before a start code (as some firmware may send) are tolerated."""
    head, segs, end = gob_segments(qcif, QCIF_GOBS)
    padded = head + "".join("0" * 8 * (i % 4) + s for i, s in enumerate(segs)) + "0" * 24 + end
    pic = decode_picture(from_bits(padded))
    assert pic.complete and _same(pic, decode_picture(qcif))


def test_zero_bytes_before_the_picture_start_code_are_skipped(qcif):
    """A datagram starting with zero words still finds its picture start code."""
    pic = decode_picture(bytes(8) + qcif)
    assert pic.complete and _same(pic, decode_picture(qcif))


def test_missing_end_code_gives_all_gobs_but_incomplete(qcif):
    """Without the end code every GOB decodes, but the picture is not marked complete."""
    head, segs, _end = gob_segments(qcif, QCIF_GOBS)
    pic = decode_picture(from_bits(head + "".join(segs)))
    assert not pic.complete and all(pic.gobs)
    assert _same(pic, decode_picture(qcif))


def test_truncated_datagram_keeps_the_gobs_before_the_cut(qcif):
    """A datagram cut in GOB 5 returns GOBs 0-4 exactly, the rest black, complete=False."""
    head, segs, _end = gob_segments(qcif, QCIF_GOBS)
    cut = len(head) + sum(len(s) for s in segs[:4]) + len(segs[4]) // 2
    data = from_bits(to_bits(qcif)[:cut])
    pic = decode_picture(data)
    ref = decode_picture(qcif)
    assert not pic.complete
    assert pic.gobs == (True,) * 5 + (False,) * 4
    assert (pic.y[:80] == ref.y[:80]).all() and (pic.cb[:40] == ref.cb[:40]).all()
    assert (pic.y[80:] == 0).all() and (pic.cb[40:] == 128).all() and (pic.cr[40:] == 128).all()


def test_garbage_inside_a_gob_loses_only_that_gob(qcif):
    """Random bits replacing the middle of GOB 3: the decoder resynchronises on GOB 4."""
    head, segs, end = gob_segments(qcif, QCIF_GOBS)
    rng = np.random.default_rng(7)
    seg = segs[2]                                    # GOB 3
    noise = "".join(rng.choice(["0", "1"], 200))
    broken = seg[:40] + noise + seg[240:]
    pic = decode_picture(from_bits(head + "".join(segs[:2]) + broken + "".join(segs[3:]) + end))
    ref = decode_picture(qcif)
    assert not pic.complete
    assert pic.gobs[3] is False and all(pic.gobs[g] for g in range(9) if g != 3)
    keep = np.r_[0:48, 64:144]
    assert (pic.y[keep] == ref.y[keep]).all()


def test_uncoded_macroblocks_decode_to_zero_samples(qcif):
    """MBC = 1 means all-zero coefficients: Y = Cb = Cr = 0 for that macroblock (spec 5.6)."""
    head, segs, end = gob_segments(qcif, QCIF_GOBS)
    gob2 = segs[1][:27] + "1" * 11 + "00"            # start code, GQUANT, 11 uncoded MBs, pad
    pic = decode_picture(from_bits(head + segs[0] + gob2 + "".join(segs[2:]) + end))
    assert pic.complete
    assert (pic.y[32:48] == 0).all() and (pic.cb[16:24] == 0).all() and (pic.cr[16:24] == 0).all()


def _header_bits(fmt: int, res: int) -> str:
    return "0" * 16 + "100000" + f"{fmt:02b}{res:03b}000{31:05b}" + "0" * 32


@pytest.mark.parametrize("fmt,res", [(0, 2), (3, 2), (1, 0), (1, 6), (1, 4), (2, 5)])
def test_undefined_or_unrepresentable_sizes_raise(fmt, res):
    """PFORMAT 0/3, PRESOLUTION outside 1-5, or more than 31 GOBs: VideoError."""
    with pytest.raises(VideoError):
        decode_picture(from_bits(_header_bits(fmt, res) + "0" * 200))


def test_wrong_size_field_gives_a_typed_error_or_partial_picture(qcif):
    """A QCIF stream whose header claims QVGA decodes (partially) as QVGA or raises VideoError."""
    bits = to_bits(qcif)
    bits = bits[:22] + "10" + bits[24:]
    try:
        pic = decode_picture(from_bits(bits))
    except VideoError:
        return
    assert (pic.width, pic.height) == (320, 240) and not pic.complete


@pytest.mark.parametrize("data", [b"", b"\x00", bytes(64), b"\xff" * 100, b"GARBAGE!" * 50,
                                  bytes([0x43, 0x82, 0, 0])])
def test_garbage_raises_video_error(data):
    """Empty, zero, 0xFF and text datagrams, or a bare start code, raise VideoError."""
    with pytest.raises(VideoError):
        decode_picture(data)


def test_a_second_picture_start_ends_the_picture(qcif):
    """A picture start code (GOB 0) in the middle stops decoding: incomplete, earlier GOBs kept."""
    head, segs, end = gob_segments(qcif, QCIF_GOBS)
    bits = head + "".join(segs[:3]) + to_bits(qcif)
    pic = decode_picture(from_bits(bits))
    assert not pic.complete and pic.gobs[:4] == (True,) * 4


def _handmade_qqcif(first_mb: str) -> bytes:
    """An 88x72 picture whose first macroblock is ``first_mb`` and every other one is DC-only."""
    flat = "0" + "10000000" + f"{100:010b}" * 6
    bits = "0" * 16 + "100000" + "01" + "001" + "000" + f"{31:05b}" + "0" * 32
    for g in range(4):
        if g:
            bits += "0" * (-len(bits) % 8) + "0" * 16 + "1" + f"{g:05b}" + f"{31:05b}"
        bits += (first_mb if g == 0 else flat) + flat * 4
    bits += "0" * (-len(bits) % 8) + "0" * 16 + "1" + "11111"
    return from_bits(bits)


def test_handmade_stream_decodes():
    """The hand-made stream of the next tests is valid as it is (its first MB with one AC)."""
    mb = "0" + "10000001" + f"{100:010b}" + "1" + "00100" + "101" + f"{100:010b}" * 5
    pic = decode_picture(_handmade_qqcif(mb))   # Y0: run 0, level +2 ('1', '00100'), EOB
    assert pic.complete and pic.y[:8, :8].std() > 0


@pytest.mark.parametrize("ac,why", [
    ("000000111111" + "11" + "101", "run 63 places the first AC past index 63"),
    ("110" * 64 + "101", "64 AC coefficients"),
    ("0000000100000" + "11" + "101", "run code with 7 leading zeros"),
    ("1" + "0" * 17 + "1" + "0" * 16 + "0" + "101", "level code longer than 32 bits"),
])
def test_out_of_range_runs_and_levels_lose_the_gob(ac, why):
    """An AC list that overflows the block or uses impossible codes marks GOB 0 as damaged."""
    mb = "0" + "10000001" + f"{100:010b}" + ac + f"{100:010b}" * 5
    try:
        pic = decode_picture(_handmade_qqcif(mb))
    except VideoError:
        return
    assert not pic.complete and not pic.gobs[0], why
    assert (pic.y[:16] == 0).all()


def test_long_levels_beyond_127_decode():
    """Levels up to 1023 decode (the SDK accepts any pair that fits its 32-bit window)."""
    for level in (128, 300, 1023):
        z = level.bit_length()
        code = "0" * z + f"{level:b}" + "0"            # positive
        mb = "0" + "10000001" + f"{1:010b}" + "1" + code + "101" + f"{100:010b}" * 5
        pic = decode_picture(_handmade_qqcif(mb))
        assert pic.complete
        assert pic.y[:8, :8].std() > 0


def test_busy_qvga_truncated_everywhere_never_crashes():
    """Cutting a QVGA picture at every 97th byte gives a Picture or VideoError, never another error."""
    data = encode_bgr(busy_scene(320, 240), 5)
    for cut in range(0, len(data), 97):
        try:
            pic = decode_picture(data[:cut])
        except VideoError:
            continue
        assert pic.y.shape == (240, 320) and not pic.complete


def test_a_gob_sent_twice_keeps_the_first(qcif):
    """A repeated GOB (here GOB 2 again, from another picture) is ignored: incomplete, GOB 2 intact."""
    other = encode_bgr(busy_scene(176, 144), 43)
    head, segs, end = gob_segments(qcif, QCIF_GOBS)
    _, osegs, _ = gob_segments(other, QCIF_GOBS)
    pic = decode_picture(from_bits(head + "".join(segs[:2]) + osegs[1] + "".join(segs[2:]) + end))
    ref = decode_picture(qcif)
    assert not pic.complete and all(pic.gobs)
    assert _same(pic, ref)


def test_oversized_datagram_is_refused():
    """More bytes than any UDP payload can carry: VideoError before any work."""
    with pytest.raises(VideoError, match="larger"):
        decode_picture(bytes([0x43, 0x81, 0, 0]) + bytes(200_000))


def test_mbdiff_follows_the_sdks_broken_delta():
    """MBDESC bit 6: 2 more bits, and the quantiser jumps by (MBDESC << 2 | code) (spec 5.15).

    The SDK's bug saturates the rest of the GOB; the next GOB header restores the quantiser.
    """
    dc100 = f"{100:010b}"
    mb = "0" + "11000000" + "00" + dc100 * 6          # no AC, MBDIFF code 00
    pic = decode_picture(_handmade_qqcif(mb))
    assert pic.complete
    # 31 + 0xC0 << 2 = 799: DC factor 800, 100 * 800 wraps in int16 to 14464 -> 1808 -> 255
    assert (pic.y[:16, :80] == 255).all()
    assert (pic.y[16:32, :80] == 100 * 3 // 8).all()   # GOB 1: back to table mode (factor 3)

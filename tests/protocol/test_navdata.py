"""Navdata structure rules on synthetic datagrams: options by size, typed errors, encoder limits."""

from __future__ import annotations

import struct

import pytest

from ardrone_gcs.errors import NavdataError
from ardrone_gcs.protocol.navdata import (
    ControlState, Demo, NavdataState, STATE_FLAGS, checksum, decode_navdata, encode_navdata,
    join_time, split_time,
)
from ardrone_gcs.protocol.navdata_options import decode_option, encode_option, layout_size

HEAD = struct.pack("<IIIi", 0x55667788, 0x10, 7, 0)


def with_checksum(body: bytes) -> bytes:
    return body + struct.pack("<HHI", 0xFFFF, 8, checksum(body))


def test_state_flag_names_follow_the_sdk():
    """The 32 flags are bits 0..31 with the SDK 1.8 names of DESIGN.md."""
    assert [f.value for f in STATE_FLAGS] == [1 << n for n in range(32)]
    assert NavdataState.FLY == 1 and NavdataState.NAVDATA_BOOTSTRAP == 1 << 11
    assert NavdataState.COM_WATCHDOG == 1 << 30 and NavdataState.EMERGENCY == 1 << 31
    assert [f.name for f in STATE_FLAGS][14:21] == ["BIT14", "VBAT_LOW", "USER_EL", "TIMER_ELAPSED",
                                                    "BIT18", "ANGLES_OUT_OF_RANGE", "BIT20"]


def test_demo_states():
    """control_state is the high half of ctrl_state (ControlState when known), fly_state the low half."""
    assert Demo(ctrl_state=(4 << 16) | 8).control_state is ControlState.HOVERING
    assert Demo(ctrl_state=(4 << 16) | 8).fly_state == 8
    assert Demo(ctrl_state=42 << 16).control_state == 42


def test_unknown_and_long_options_are_skipped_by_size():
    """An unknown tag and a longer-than-1.8 block are kept raw; the next option is still found."""
    body = HEAD + struct.pack("<HH", 900, 9) + b"abcde" + struct.pack("<HH", 17, 12) + \
        struct.pack("<iI", 4822, 99) + struct.pack("<HHI", 1, 8, 5)
    n = decode_navdata(with_checksum(body))
    assert n.options == {900: b"abcde", 17: struct.pack("<iI", 4822, 99), 1: struct.pack("<I", 5)}
    assert decode_option(17, n.options[17]) == {"watchdog": 4822}
    assert n.time_us == 5 and n.checksum_ok and n.demo is None


def test_short_blocks_give_only_whole_fields():
    """A block shorter than its 1.8 layout decodes to the fields it holds; a short demo is None."""
    assert decode_option(19, b"\x05" + struct.pack("<I", 1000) + b"\x01\x02") == \
        {"quant": 5, "frame_size": 1000}
    assert decode_option(1, b"") == {}
    n = decode_navdata(with_checksum(HEAD + struct.pack("<HH", 0, 12) + bytes(8)))
    assert n.demo is None and n.options[0] == bytes(8)
    assert decode_option(99, b"xx") is None


def test_repeated_tag_keeps_the_first_block():
    """Two blocks with one tag: the first is kept (the drone never repeats one)."""
    body = HEAD + struct.pack("<HHI", 17, 8, 1) + struct.pack("<HHI", 17, 8, 2)
    assert decode_option(17, decode_navdata(with_checksum(body)).options[17]) == {"watchdog": 1}


@pytest.mark.parametrize("body, fragment", [
    (HEAD + struct.pack("<HH", 5, 0) + bytes(20), "invalid size 0"),
    (HEAD + struct.pack("<HH", 5, 3) + bytes(20), "invalid size 3"),
    (HEAD + struct.pack("<HH", 5, 400) + bytes(20), "beyond"),
    (HEAD + struct.pack("<HHI", 0xFFFF, 12, 0) + bytes(4), "size 12"),
    (HEAD, "without a checksum"),
    (HEAD + b"\x01\x00", "beyond"),
    (struct.pack("<IIIi", 0x12345678, 0, 0, 0) + bytes(8), "header"),
    (b"\x88\x77\x66\x55", "shorter than its 16-byte header"),
])
def test_broken_structure_is_a_navdata_error(body, fragment):
    """Zero/tiny/overrunning sizes, a bad checksum block, no checksum, a bad magic: NavdataError."""
    with pytest.raises(NavdataError, match=fragment):
        decode_navdata(body)


def test_non_bytes_and_alternate_header():
    """A str is refused; the 0x55667789 magic (accepted by node-ar-drone) decodes."""
    with pytest.raises(NavdataError):
        decode_navdata("navdata")  # type: ignore[arg-type]
    alt = with_checksum(struct.pack("<IIIi", 0x55667789, 0, 1, 0))
    assert decode_navdata(alt).header == 0x55667789


def test_bit_flip_in_payload_is_reported_not_raised():
    """A changed payload byte leaves the structure intact: checksum_ok=False, values still decoded."""
    data = bytearray(encode_navdata(0x10, 3, 0, Demo(battery_pct=80), 42))
    data[24] ^= 0x01                                 # battery byte of the demo block
    n = decode_navdata(bytes(data))
    assert not n.checksum_ok and n.demo.battery_pct == 81


def test_time_word():
    """Time option: top 11 bits seconds, low 21 bits microseconds; out-of-range parts are refused."""
    assert split_time(join_time(362, 979125)) == (362, 979125)
    assert join_time(362, 979125) == 760148149
    for s, us in ((2048, 0), (0, 1 << 21), (-1, 0)):
        with pytest.raises(NavdataError):
            join_time(s, us)


def test_encoder_limits():
    """The encoder refuses the checksum tag as an option, oversize payloads and unpackable values."""
    with pytest.raises(NavdataError):
        encode_navdata(0, 0, options=[(0xFFFF, b"")])
    with pytest.raises(NavdataError):
        encode_navdata(0, 0, options=[(30, bytes(70000))])
    with pytest.raises(NavdataError):
        encode_navdata(0, 0, demo=Demo(battery_pct=-1))
    with pytest.raises(NavdataError):
        encode_navdata(1 << 32, 0)


def test_encode_option_round_trip():
    """encode_option writes an SDK 1.8 payload that decode_option reads back (missing fields zero)."""
    payload = encode_option(19, {"quant": 31, "frame_size": 4000, "frame_number": 12})
    assert len(payload) == layout_size(19) == 25
    assert decode_option(19, payload) == {"quant": 31, "frame_size": 4000, "frame_number": 12,
                                          "atcmd_ref_seq": 0, "atcmd_mean_ref_gap": 0,
                                          "atcmd_var_ref_gap": 0.0, "atcmd_ref_quality": 0}

"""AT command encoding and the simulator's lenient decoding (spec section 4)."""

from __future__ import annotations

import pytest

from ardrone_gcs.errors import ATError, ProtocolError
from ardrone_gcs.messages import Motion
from ardrone_gcs.protocol import at


@pytest.mark.parametrize("value, expected", [
    (0.0, 0), (1.0, 1065353216), (-1.0, -1082130432), (0.5, 1056964608), (0.1, 1036831949),
    (-0.1, -1110651699), (0.2, 1045220557), (-0.8, -1085485875),
])
def test_float_to_int_matches_spec_examples(value, expected):
    """Floats travel as their single-precision bit pattern read as int32 (spec 4.1 examples)."""
    assert at.float_to_int(value) == expected
    assert at.int_to_float(expected) == pytest.approx(value, abs=1e-7)


def test_int_to_float_accepts_unsigned_patterns_and_rejects_wider():
    """A pattern may be written signed or unsigned; anything wider than 32 bits is an ATError."""
    assert at.int_to_float(0xBF800000) == -1.0
    with pytest.raises(ATError):
        at.int_to_float(1 << 32)


def test_ref_worked_values():
    """REF: landed 290717696, take-off 290718208, emergency 290717952 (constant bits 18..28)."""
    assert at.ref(1) == b"AT*REF=1,290717696\r"
    assert at.ref(101, takeoff=True) == b"AT*REF=101,290718208\r"
    assert at.ref(7, emergency=True) == b"AT*REF=7,290717952\r"
    assert at.REF_CONSTANT == 0x11540000


def test_pcmd_hover_and_progressive():
    """PCMD: None is hover (flag 0, zeros); a Motion uses flag 1 and clips to -1..1."""
    assert at.pcmd(5, None) == b"AT*PCMD=5,0,0,0,0,0\r"
    assert at.pcmd(6, Motion(pitch=-0.8)) == b"AT*PCMD=6,1,0,-1085485875,0,0\r"
    assert at.pcmd(7, Motion(roll=3.0, yaw=-2.0)) == b"AT*PCMD=7,1,1065353216,0,0,-1082130432\r"
    assert at.pcmd(8, Motion(gaz=0.5), combined_yaw=True) == b"AT*PCMD=8,3,0,0,1056964608,0\r"


def test_other_commands_exact_bytes():
    """FTRIM, CONFIG, CONFIG_IDS, CTRL, COMWDG, LED, ANIM, ZAP, PMODE, MISC as the SDK writes them."""
    assert at.ftrim(3) == b"AT*FTRIM=3\r"
    assert at.config(4, "general:navdata_demo", True) == b'AT*CONFIG=4,"general:navdata_demo","TRUE"\r'
    assert at.config(5, "control:euler_angle_max", 0.2094395) == \
        b'AT*CONFIG=5,"control:euler_angle_max","0.209440"\r'
    assert at.config(6, "control:altitude_max", 3000) == b'AT*CONFIG=6,"control:altitude_max","3000"\r'
    assert at.config_ids(7, "00000000", "00000000", "00000000") == \
        b'AT*CONFIG_IDS=7,"00000000","00000000","00000000"\r'
    assert at.ctrl(8, at.CTRL_ACK) == b"AT*CTRL=8,5,0\r"
    assert at.comwdg(9) == b"AT*COMWDG=9\r"
    assert at.led(10, 1, 2.0, 3) == b"AT*LED=10,1,1073741824,3\r"
    assert at.anim(11, 6, 5000) == b"AT*ANIM=11,6,5000\r"
    assert at.zap(12, 1) == b"AT*ZAP=12,1\r"
    assert at.pmode(13, 2) == b"AT*PMODE=13,2\r"
    assert at.misc(14, 2, 20, 2000, 3000) == b"AT*MISC=14,2,20,2000,3000\r"


@pytest.mark.parametrize("call", [
    lambda: at.ref(-1), lambda: at.ref(True), lambda: at.ref(1 << 32),
    lambda: at.config(1, "no_colon", "x"), lambda: at.config(1, "a:b", 'quo"te'),
    lambda: at.config(1, "a:b", "x" * 129), lambda: at.config(1, "a:b", "cr\r"),
    lambda: at.config(1, "a:b", [1]), lambda: at.ctrl(1, 1.5), lambda: at.led(1, 0, 1e40, 1),
])
def test_bad_encoder_input_is_an_at_error(call):
    """Values the drone cannot take (negative seq, quotes, long strings, wrong types) raise ATError."""
    with pytest.raises(ATError):
        call()


def test_pack_keeps_order_and_stays_below_1024_bytes():
    """pack() joins commands in order into datagrams of < 1024 bytes, splitting only between commands."""
    commands = [at.config(i, "control:altitude_max", 3000 + i) for i in range(1, 101)]
    datagrams = at.pack(commands)
    assert len(datagrams) > 1
    assert all(len(d) < 1024 for d in datagrams)
    assert b"".join(datagrams) == b"".join(commands)
    for d in datagrams:
        assert d.endswith(b"\r") and at.decode_datagram(d).malformed == 0
    assert at.pack([]) == []
    with pytest.raises(ATError):
        at.pack([b"AT*X=1," + b"1" * 1020 + b"\r"])


def test_pack_exact_boundary():
    """A datagram of exactly 1023 bytes is allowed; one more byte starts a new datagram."""
    a = b"A" * 1000
    b = b"B" * 23
    assert at.pack([a, b]) == [a + b]
    assert at.pack([a, b + b"C"]) == [a, b + b"C"]


def test_decode_accepts_cr_lf_and_trailing_commas():
    """The decoder takes CR or LF terminators, a missing last terminator and trailing commas."""
    batch = at.decode_datagram(b"AT*REF=1,290718208\nAT*PCMD=2,1,0,-1085485875,0,0,\rAT*COMWDG=3")
    assert [c.name for c in batch.commands] == ["REF", "PCMD", "COMWDG"]
    assert [c.seq for c in batch.commands] == [1, 2, 3]
    assert batch.commands[0].takeoff and not batch.commands[0].emergency
    assert batch.commands[1].motion == Motion(0.0, at.int_to_float(-1085485875), 0.0, 0.0)
    assert (batch.unknown, batch.malformed) == (0, 0)


def test_decode_ctrl_without_its_argument():
    """AT*CTRL=seq,mode (argument left out, as some clients send it) reads as argument 0."""
    (c,) = at.decode_datagram(b"AT*CTRL=4,5\r").commands
    assert (c.name, c.int_arg(0), c.int_arg(1)) == ("CTRL", 5, 0)
    assert at.decode_datagram(b"AT*CTRL=4\r").malformed == 1


def test_decode_ref_with_or_without_constant_bits():
    """REF is read from bits 8 and 9 alone: 512 means take-off, 256 emergency, 0 land."""
    batch = at.decode_datagram(b"AT*REF=1,512\rAT*REF=2,256\rAT*REF=3,0\rAT*REF=4,290717696\r")
    assert [(c.takeoff, c.emergency) for c in batch.commands] == \
        [(True, False), (False, True), (False, False), (False, False)]


def test_decode_typed_accessors():
    """Strings lose their quotes (commas inside quotes kept), floats come from their bit pattern."""
    batch = at.decode_datagram(b'AT*CONFIG=9,"leds:leds_anim","3,1073741824,2"\rAT*LED=10,1,1073741824,3\r')
    cfg, led = batch.commands
    assert (cfg.str_arg(0), cfg.str_arg(1)) == ("leds:leds_anim", "3,1073741824,2")
    assert (led.int_arg(0), led.float_arg(1), led.int_arg(2)) == (1, 2.0, 3)
    assert at.decode_datagram(at.pcmd(1, None)).commands[0].motion is None


def test_decode_counts_unknown_and_malformed():
    """Unknown commands are counted and skipped; broken ones are counted as malformed; none raise."""
    data = (b"AT*FOO=1,2\r"                     # unknown
            b"AT*REF=2\r"                       # missing argument
            b"AT*REF=x,1\r"                     # bad sequence number
            b'AT*CONFIG=3,"a:b,"c"\r'           # quote left open
            b"AT*PCMD=4,1,0.5,0,0,0\r"          # float written as text
            b"hello\r"                          # not an AT command
            b"AT*REF=5,290718208\r")            # good
    batch = at.decode_datagram(data)
    assert [c.seq for c in batch.commands] == [5]
    assert batch.unknown == 1
    assert batch.malformed == 5


def test_decode_rejects_non_bytes():
    """Only bytes are decoded; anything else is a typed protocol error."""
    with pytest.raises(ProtocolError):
        at.decode_datagram("AT*REF=1,0\r")  # type: ignore[arg-type]


def test_sequence_filter_rules():
    """4.2: only increasing numbers are accepted, an equal or older one is refused, 1 resets, 0 never."""
    f = at.ATSequenceFilter()
    assert [f.accept(s) for s in (0, 5, 5, 4, 6, 1, 2, 100, 50)] == \
        [False, True, False, False, True, True, True, True, False]
    assert (f.accepted, f.rejected) == (5, 4)
    batch = at.decode_datagram(at.ref(101) + at.ref(102) + at.ref(99))
    assert [c.seq for c in f.filter(batch.commands)] == [101, 102]
    f.reset()
    assert f.accept(3)

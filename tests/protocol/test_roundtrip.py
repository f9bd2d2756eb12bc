"""Property tests: what the AT and navdata encoders write, their decoders read back unchanged."""

from __future__ import annotations

import struct

from hypothesis import given, settings, strategies as st

from ardrone_gcs.messages import Motion
from ardrone_gcs.protocol import at
from ardrone_gcs.protocol.navdata import Demo, decode_navdata, encode_demo, encode_navdata

SEQ = st.integers(0, 2**32 - 1)
I32 = st.integers(-(2**31), 2**31 - 1)
U32 = st.integers(0, 2**32 - 1)
F32 = st.floats(width=32, allow_nan=False)
UNIT = st.floats(-1.0, 1.0, width=32)
TEXT = st.text(st.characters(min_codepoint=32, max_codepoint=126, blacklist_characters='"'),
               max_size=40)
KEY = st.builds(lambda a, b: f"{a}:{b}", st.from_regex(r"[a-z_]{1,20}", fullmatch=True),
                st.from_regex(r"[a-z_0-9]{1,30}", fullmatch=True))


def f32(x: float) -> float:
    return struct.unpack("<f", struct.pack("<f", x))[0]


def _command():
    """(encoded bytes, checker of the decoded ATCommand)."""
    def ref_case(seq, takeoff, emergency):
        return at.ref(seq, takeoff=takeoff, emergency=emergency), \
            lambda c: (c.name, c.seq, c.takeoff, c.emergency) == ("REF", seq, takeoff, emergency)

    def pcmd_case(seq, m):
        def check(c):
            return c.name == "PCMD" and c.seq == seq and c.motion == (
                None if m is None else Motion(*(f32(v) for v in (m.roll, m.pitch, m.gaz, m.yaw))))
        return at.pcmd(seq, m), check

    def config_case(seq, key, value):
        return at.config(seq, key, value), \
            lambda c: (c.name, c.seq, c.str_arg(0), c.str_arg(1)) == ("CONFIG", seq, key, value)

    def ids_case(seq, a, b, c):
        return at.config_ids(seq, a, b, c), lambda cmd: (cmd.name, cmd.seq, cmd.str_arg(0), cmd.str_arg(1),
                                                         cmd.str_arg(2)) == ("CONFIG_IDS", seq, a, b, c)

    def led_case(seq, a, freq, d):
        return at.led(seq, a, freq, d), lambda c: (c.name, c.int_arg(0), c.float_arg(1), c.int_arg(2)) == \
            ("LED", a, freq, d)

    def simple_case(seq, which):
        enc = {"FTRIM": at.ftrim, "COMWDG": at.comwdg}[which](seq)
        return enc, lambda c: (c.name, c.seq, c.args) == (which, seq, ())

    def ints_case(seq, name, values):
        fn, n = {"CTRL": (at.ctrl, 2), "ANIM": (at.anim, 2), "MISC": (at.misc, 4),
                 "PMODE": (at.pmode, 1), "ZAP": (at.zap, 1)}[name]
        vals = values[:n]
        return fn(seq, *vals), lambda c: (c.name, c.seq, tuple(c.int_arg(i) for i in range(n))) == \
            (name, seq, tuple(vals))

    motion = st.none() | st.builds(Motion, UNIT, UNIT, UNIT, UNIT)
    return st.one_of(
        st.builds(ref_case, SEQ, st.booleans(), st.booleans()),
        st.builds(pcmd_case, SEQ, motion),
        st.builds(config_case, SEQ, KEY, TEXT),
        st.builds(ids_case, SEQ, TEXT, TEXT, TEXT),
        st.builds(led_case, SEQ, st.integers(0, 20), F32, st.integers(0, 100)),
        st.builds(simple_case, SEQ, st.sampled_from(["FTRIM", "COMWDG"])),
        st.builds(ints_case, SEQ, st.sampled_from(["CTRL", "ANIM", "MISC", "PMODE", "ZAP"]),
                  st.lists(I32, min_size=4, max_size=4)),
    )


@settings(max_examples=200, deadline=None)
@given(st.lists(_command(), max_size=60))
def test_at_commands_round_trip_through_pack_and_decode(cases):
    """Any list of encoded commands, packed into datagrams, decodes to the same commands in order."""
    datagrams = at.pack([enc for enc, _ in cases])
    assert all(len(d) < 1024 for d in datagrams)
    decoded = []
    for d in datagrams:
        batch = at.decode_datagram(d)
        assert (batch.unknown, batch.malformed) == (0, 0)
        decoded.extend(batch.commands)
    assert len(decoded) == len(cases)
    for (_, check), command in zip(cases, decoded):
        assert check(command), command


@settings(max_examples=200, deadline=None)
@given(F32)
def test_float_bit_pattern_round_trip(x):
    """float_to_int then int_to_float returns the same single-precision value."""
    assert at.int_to_float(at.float_to_int(x)) == x


DEMO = st.builds(
    Demo, ctrl_state=U32, battery_pct=U32, theta_mdeg=F32, phi_mdeg=F32, psi_mdeg=F32,
    altitude_mm=I32, vx_mm_s=F32, vy_mm_s=F32, vz_mm_s=F32, num_frames=U32,
    detection_camera_type=U32, detection_camera_rot=st.tuples(*[F32] * 9),
    detection_camera_trans=st.tuples(F32, F32, F32), detection_tag_index=U32,
    drone_camera_rot=st.tuples(*[F32] * 9), drone_camera_trans=st.tuples(F32, F32, F32))
OPTIONS = st.dictionaries(st.integers(2, 0xFFFE), st.binary(max_size=120), max_size=12)


@settings(max_examples=300, deadline=None)
@given(U32, U32, I32, st.none() | DEMO, st.none() | U32, OPTIONS)
def test_navdata_round_trip(state, seq, vision, demo, time_us, options):
    """encode_navdata -> decode_navdata gives back every field, the raw options and a valid checksum."""
    data = encode_navdata(state, seq, vision, demo, time_us, list(options.items()))
    n = decode_navdata(data)
    assert (n.state, n.sequence, n.vision_defined) == (state, seq, vision)
    assert n.demo == demo
    assert n.time_us == time_us
    assert n.checksum_ok and n.checksum == sum(data[:-8]) & 0xFFFFFFFF
    expected = dict(options)
    if demo is not None:
        expected[0] = encode_demo(demo)
    if time_us is not None:
        expected[1] = struct.pack("<I", time_us)
    assert n.options == expected
    again = encode_navdata(n.state, n.sequence, n.vision_defined, n.demo, n.time_us,
                           [(t, p) for t, p in n.options.items() if t > 1])
    assert again == data

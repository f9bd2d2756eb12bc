"""What real clients send is accepted, as the drone does; sensors report the drone's faults."""

from __future__ import annotations

import math

import pytest

from ardrone_gcs.messages import Motion
from ardrone_gcs.protocol import at
from ardrone_gcs.protocol.navdata import ControlState, NavdataState as S

HOVER = (lambda s: at.ref(s, takeoff=True), lambda s: at.pcmd(s, None))


def major(nav) -> int:
    return nav.demo.ctrl_state >> 16


def test_lf_terminators_trailing_commas_and_bare_ref_bits(make_client):
    """LF-terminated commands, trailing commas and REF=512 (no constant bits) take off and land."""
    c = make_client()
    c.boot()
    for i in range(200):
        s = 100 + 2 * i
        c.raw_at(f"AT*REF={s},512,\nAT*PCMD={s + 1},0,0,0,0,0\n".encode())
        c.wait(0.03)
    assert major(c.last) == ControlState.HOVERING
    for i in range(200):
        s = 600 + i
        c.raw_at(f"AT*REF={s},0\r".encode())
        c.wait(0.03)
    assert major(c.last) == ControlState.LANDED


def test_sequence_numbers_old_ones_ignored_one_resets(make_client):
    """A command numbered below the last one is ignored; number 1 restarts the count."""
    c = make_client()
    c.boot()
    c.raw_at(b"AT*REF=500,290717696\r")
    c.raw_at(b"AT*REF=20,290718208\r")               # older: ignored
    c.wait(0.5)
    assert major(c.last) == ControlState.LANDED
    c.raw_at(b"AT*REF=1,290718208\r")                # 1 resets the counter: taken
    c.wait(0.2)
    assert major(c.last) == ControlState.TRANS_TAKEOFF
    assert c.drone.counters["at_rejected_seq"] >= 1


def test_garbage_and_unknown_commands_are_counted_not_fatal(make_client):
    """Unknown commands, malformed ones and binary junk are counted; the next command still works."""
    c = make_client()
    c.boot()
    c.raw_at(b"AT*FOO=5,1\rAT*PCMD=6,1,x\r\xff\xfe\x00junk")
    c.raw_at(b"AT*REF=7,290718208\r")
    c.wait(0.2)
    assert c.drone.counters["at_unknown"] >= 1 and c.drone.counters["at_malformed"] >= 2
    assert major(c.last) == ControlState.TRANS_TAKEOFF


def test_sdk_start_up_sequence_with_pmode_misc_and_config_ids(make_client):
    """PMODE, MISC, CONFIG_IDS + CONFIG in one datagram as the SDK sends them are accepted."""
    c = make_client()
    c.trigger()
    c.wait(0.2)
    c.send(lambda s: at.pmode(s, 2), lambda s: at.misc(s, 2, 20, 2000, 3000),
           lambda s: at.config_ids(s, "00000000", "00000000", "00000000"),
           lambda s: at.config(s, "general:navdata_demo", True))
    nav = c.wait_until(lambda n: n.has(S.COMMAND), 0.5)
    assert nav.vision_defined == 1 and nav.has(S.NAVDATA_DEMO)


def test_several_clients_each_get_navdata_at_their_own_port(make_client):
    """Every address that triggers 5554 receives the stream at its own address and port."""
    c = make_client()
    c.drone.on_datagram(5554, b"\x01", ("127.0.0.1", 40001), 0.0)
    c.drone.on_datagram(5554, b"\x01\x00\x00\x00", ("127.0.0.5", 40002), 0.0)
    c.drone.advance(0.5)
    dsts = {dst for port, _, dst in c.drone.outgoing() if port == 5554}
    assert dsts == {("127.0.0.1", 40001), ("127.0.0.5", 40002)}


def test_psi_drifts_slowly(make_client):
    """The heading read drifts at yaw_drift_deg_s while the true heading does not move."""
    c = make_client(yaw_drift_deg_s=0.05, start_yaw=30.0)
    c.boot()
    c.every = HOVER
    c.wait(100.0, period=0.1)
    assert c.drone.truth().yaw_deg == pytest.approx(30.0, abs=1e-6)
    assert c.last.demo.psi_mdeg / 1000 == pytest.approx(30.0 + 0.05 * c.t, abs=0.3)


def test_odometry_reads_a_flown_distance_short(make_client):
    """Integrating navdata vx over a flight of ~1.5 m gives ~1.3 m (odometry_scale 0.87; the
    flow bias off, so that the scale alone is measured)."""
    c = make_client(seed=9, hover_drift_mm_s=0.0)
    c.boot()
    c.every = HOVER
    c.wait(6.0)
    y0, n0 = c.drone.truth().y, len(c.navdata)
    c.every = (lambda s: at.ref(s, takeoff=True), lambda s: at.pcmd(s, Motion(pitch=-0.3)))
    while c.drone.truth().y - y0 < 1200:
        c.wait(0.03)
    c.every = HOVER
    c.wait(4.0)
    flown = c.drone.truth().y - y0
    samples = c.navdata[n0:]
    read = sum(n.demo.vx_mm_s * (t1 - t0) for (t0, n), (t1, _) in zip(samples, samples[1:]))
    assert 1400 < flown < 1700
    assert read / flown == pytest.approx(0.87, abs=0.03)


def test_body_frame_velocities(make_client):
    """Heading 90 (nose to +X), flying forward: vx (forward) > 0, vy (right) ~ 0; roll right: vy > 0."""
    c = make_client(start_yaw=90.0)
    c.boot()
    c.every = HOVER
    c.wait(6.0)
    c.every = (lambda s: at.ref(s, takeoff=True), lambda s: at.pcmd(s, Motion(pitch=-0.5)))
    c.wait(2.0)
    t = c.drone.truth()
    assert t.vx > 500 and abs(t.vy) < 50
    assert c.last.demo.vx_mm_s > 400 and abs(c.last.demo.vy_mm_s) < 80
    c.every = (lambda s: at.ref(s, takeoff=True), lambda s: at.pcmd(s, Motion(roll=0.5)))
    c.wait(4.0)
    assert c.last.demo.vy_mm_s > 400 and c.drone.truth().vy < -400   # right of +X is -Y


def test_yaw_command_turns_clockwise(make_client):
    """PCMD yaw +0.5 turns at ~45 deg/s clockwise (psi increases): half of control_yaw's
    100 deg/s times the identified yaw gain 0.9 (tum_ardrone c6 = 90 deg/s per unit command;
    the first builds assumed the full 50 deg/s)."""
    c = make_client()
    c.boot()
    c.every = HOVER
    c.wait(6.0)
    c.every = (lambda s: at.ref(s, takeoff=True), lambda s: at.pcmd(s, Motion(yaw=0.5)))
    c.wait(1.0)
    a = c.drone.truth().yaw_deg
    c.wait(1.0)
    assert (c.drone.truth().yaw_deg - a) == pytest.approx(45.0, abs=2.0)


def test_wind_pushes_a_hovering_drone_only_a_little(make_client):
    """Hovering in a 300 mm/s wind the firmware leans into it; the drift stays well below the wind."""
    c = make_client(wind_x=300.0)
    c.boot()
    c.every = HOVER
    c.wait(10.0, period=0.1)
    t = c.drone.truth()
    assert 0 < t.vx < 120 and t.roll_deg < -0.5                   # leaning left, into the wind
    assert math.isfinite(t.x)


from hypothesis import given, settings, strategies as st  # noqa: E402


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.sampled_from([5554, 5555, 5556, 5557]),
                          st.one_of(st.binary(max_size=200),
                                    st.text(alphabet="AT*REFPCMD=0123456789,-\r\n\"",
                                            max_size=120).map(str.encode))),
                max_size=12))
def test_no_datagram_breaks_the_drone(datagrams):
    """Whatever arrives on any port, the core keeps running and keeps sending valid navdata."""
    from ardrone_gcs.protocol.navdata import decode_navdata
    from ardrone_gcs.sim import Scenario, SimDrone

    drone = SimDrone(Scenario(tags={}))
    drone.on_datagram(5554, b"\x01", ("127.0.0.1", 9), 0.0)
    for i, (port, data) in enumerate(datagrams):
        drone.on_datagram(port, data, ("127.0.0.1", 10 + i % 3), 0.01 * i)
        drone.advance(0.01 * (i + 1))
    drone.advance(0.01 * len(datagrams) + 0.1)
    sent = [d for p, d, _ in drone.outgoing() if p == 5554]
    assert sent and all(decode_navdata(d).checksum_ok for d in sent)


def test_gusts_make_a_hovering_drone_wander_a_little(make_client):
    """gusts 150 mm/s: the hovering drone (velocity hold, no position hold) wanders by some
    decimetres in 20 s; without gusts (and without the optical flow's bias) it stays put."""
    calm = make_client(seed=4, hover_drift_mm_s=0.0)
    calm.boot()
    calm.every = HOVER
    calm.wait(20.0, period=0.1)
    assert (calm.drone.truth().x, calm.drone.truth().y) == (0.0, 0.0)
    gusty = make_client(seed=4, gusts=150.0, hover_drift_mm_s=0.0)
    gusty.boot()
    gusty.every = HOVER
    spread = []
    for _ in range(40):
        gusty.wait(0.5, period=0.1)
        t = gusty.drone.truth()
        spread.append(math.hypot(t.x, t.y))
    assert 20 < max(spread) < 1000

"""Firmware behaviour seen from the client's side: only bytes in and navdata bytes out."""

from __future__ import annotations

import pytest

from ardrone_gcs.messages import Motion
from ardrone_gcs.protocol import at
from ardrone_gcs.protocol.navdata import ControlState, NavdataState as S

TAKEOFF = (lambda s: at.ref(s, takeoff=True), lambda s: at.pcmd(s, None))
LAND = (lambda s: at.ref(s), lambda s: at.pcmd(s, None))


def major(nav) -> int:
    return nav.demo.ctrl_state >> 16


def test_bootstrap_until_navdata_demo_then_ack_handshake(make_client):
    """24-byte bootstrap packets (bit 11) until navdata_demo; then bit 6 set until AT*CTRL=5."""
    c = make_client()
    c.trigger(data=b"\x01")                            # a 1-byte trigger works too
    c.wait(0.5)
    assert c.navdata and all(len(raw) == 24 for raw in c.raw_navdata)
    assert c.last.has(S.NAVDATA_BOOTSTRAP) and c.last.demo is None and c.last.checksum_ok
    c.send(lambda s: at.config(s, "general:navdata_demo", True))
    nav = c.wait_until(lambda n: n.has(S.COMMAND), 0.5)
    assert not nav.has(S.NAVDATA_BOOTSTRAP) and nav.has(S.NAVDATA_DEMO) and nav.demo is not None
    c.wait(0.3)
    assert c.last.has(S.COMMAND)                       # stays set until acknowledged
    c.send(lambda s: at.ctrl(s, at.CTRL_ACK))
    c.wait(0.2)
    assert not c.last.has(S.COMMAND)
    assert major(c.last) == ControlState.LANDED


def test_demo_and_full_navdata_rates(make_client):
    """Demo mode streams at ~15 Hz with demo only; full mode at 200 Hz with time and more options."""
    c = make_client()
    c.boot(demo=True)
    n0 = len(c.navdata)
    c.wait(2.0)
    assert (len(c.navdata) - n0) / 2.0 == pytest.approx(15.0, abs=0.6)
    assert set(c.last.options) == {0, 16}             # navdata_options default: demo + vision_detect
    c.send(lambda s: at.config(s, "general:navdata_demo", False))
    c.wait(0.1)
    n0 = len(c.navdata)
    c.wait(1.0)
    assert len(c.navdata) - n0 == pytest.approx(200, abs=2)
    assert not c.last.has(S.NAVDATA_DEMO) and c.last.time_us is not None
    assert {0, 1, 2, 5, 6, 10, 16, 17, 19} <= set(c.last.options)
    seqs = [n.sequence for _, n in c.navdata]
    assert seqs == sorted(seqs) and len(set(seqs)) == len(seqs)


def test_takeoff_hover_fly_and_land(make_client):
    """REF take-off climbs to ~1 m and hovers; PCMD pitch flies forward; REF 0 lands, motors off."""
    c = make_client()
    c.boot()
    c.every = TAKEOFF
    nav = c.wait_until(lambda n: major(n) == ControlState.TRANS_TAKEOFF, 0.5)
    assert nav.has(S.FLY)
    c.wait(6.0)
    assert major(c.last) == ControlState.HOVERING
    assert c.last.demo.altitude_mm == pytest.approx(1000, abs=80)
    y0 = c.drone.truth().y
    c.every = (lambda s: at.ref(s, takeoff=True), lambda s: at.pcmd(s, Motion(pitch=-0.5)))
    c.wait(2.0)
    assert major(c.last) == ControlState.FLYING
    assert c.drone.truth().y > y0 + 500                # nose along +Y: forward is +Y
    assert c.last.demo.vx_mm_s > 300
    c.every = LAND
    nav = c.wait_until(lambda n: major(n) == ControlState.LANDED, 8.0)
    assert not nav.has(S.FLY) and c.drone.truth().z == 0.0


def test_hover_flag_zero_brakes_to_a_stop(make_client):
    """PCMD flag 0 after fast flight: the firmware leans back and the drone stops within ~2 s."""
    c = make_client()
    c.boot()
    c.take_off()
    c.every = (lambda s: at.ref(s, takeoff=True), lambda s: at.pcmd(s, Motion(pitch=-1.0)))
    c.wait(3.0)
    fast = c.drone.truth()
    assert fast.vy > 1200
    c.every = TAKEOFF                                  # flag 0
    c.wait(0.3)
    assert c.drone.truth().pitch_deg > 3               # nose up: braking
    c.wait(2.2)
    t = c.drone.truth()
    assert abs(t.vx) < 80 and abs(t.vy) < 80
    assert major(c.last) == ControlState.HOVERING


def test_emergency_cuts_motors_and_a_second_edge_resets(make_client):
    """REF bit 8 rising edge in flight: motors off, the drone falls, EMERGENCY bit; edge again resets."""
    c = make_client()
    c.boot()
    c.take_off()
    c.every = (lambda s: at.ref(s, takeoff=True, emergency=True),)
    c.wait(0.1)
    assert c.last.has(S.EMERGENCY) and not c.last.has(S.FLY)
    c.every = (lambda s: at.ref(s, takeoff=False),)   # holding the bit is one edge only
    c.wait(0.8)
    assert c.drone.truth().z == 0.0 and c.drone.truth().on_ground
    assert c.last.has(S.EMERGENCY) and major(c.last) == ControlState.LANDED
    c.every = TAKEOFF
    c.wait(1.0)
    assert c.drone.truth().z == 0.0                     # no take-off while in emergency
    c.every = (lambda s: at.ref(s, emergency=True),)
    c.wait(0.1)
    c.every = LAND
    c.wait(0.1)
    assert not c.last.has(S.EMERGENCY)
    c.every = TAKEOFF
    c.wait(3.0)
    assert c.drone.truth().z > 500


def test_com_watchdog_bit_and_comwdg(make_client):
    """Bit 30 after more than 50 ms without AT; AT*COMWDG clears it; commands keep working with it."""
    c = make_client()
    c.boot()
    c.every = LAND
    c.wait(0.5)
    c.send(lambda s: at.comwdg(s))
    c.wait(0.2)
    assert not c.last.has(S.COM_WATCHDOG)
    c.every = ()
    c.wait(0.2)
    assert c.last.has(S.COM_WATCHDOG)
    c.every = TAKEOFF                                  # a client that never sends COMWDG
    c.wait(5.0)
    assert c.last.has(S.COM_WATCHDOG) and c.last.has(S.FLY)
    assert c.drone.truth().z > 800


def test_lost_input_hovers_then_lands(make_client):
    """No AT for com_watchdog (2 s) in flight: hover with COM_LOST, then land by itself."""
    c = make_client()
    c.boot()
    c.take_off()
    c.every = (lambda s: at.ref(s, takeoff=True), lambda s: at.pcmd(s, Motion(roll=0.5)))
    c.wait(1.0)
    c.every = ()
    c.wait(1.9)
    assert major(c.last) == ControlState.FLYING and not c.last.has(S.COM_LOST)
    c.wait(0.3)
    assert c.last.has(S.COM_LOST)
    assert major(c.last) == ControlState.HOVERING and c.last.demo.fly_state == 8
    c.wait(2.0)
    assert abs(c.drone.truth().vx) < 150              # braked
    nav = c.wait_until(lambda n: major(n) == ControlState.LANDED, 6.0)
    assert c.drone.truth().on_ground and not nav.has(S.FLY)


def test_input_back_before_landing_restores_control(make_client):
    """Input returning during the lost-com hover clears COM_LOST and the drone obeys again."""
    c = make_client()
    c.boot()
    c.take_off()
    c.every = ()
    c.wait(2.5)
    assert c.last.has(S.COM_LOST)
    c.every = (lambda s: at.ref(s, takeoff=True), lambda s: at.pcmd(s, Motion(roll=0.5)))
    c.wait(0.5)
    assert not c.last.has(S.COM_LOST) and major(c.last) == ControlState.FLYING


def test_no_takeoff_below_the_battery_floor(make_client):
    """At 15 % the VBAT_LOW bit is set and REF take-off is refused; at 25 % it flies."""
    low = make_client(battery=15.0)
    low.boot()
    assert low.last.has(S.VBAT_LOW) and low.last.demo.battery_pct == 15
    low.take_off()
    assert low.drone.truth().z == 0.0 and major(low.last) == ControlState.LANDED
    ok = make_client(battery=25.0)
    ok.boot()
    assert not ok.last.has(S.VBAT_LOW)
    ok.take_off()
    assert ok.drone.truth().z > 800


def test_battery_drains_in_about_twelve_minutes_of_flight(make_client):
    """Flying 60 s costs 100/12 % of the charge; at 10 % the drone lands by itself."""
    c = make_client(battery=100.0)
    c.boot()
    c.take_off()
    start = c.drone.truth().battery_pct
    c.wait(60.0, period=0.1)
    assert start - c.drone.truth().battery_pct == pytest.approx(100 / 12, rel=0.03)
    low = make_client(battery=11.0)
    low.drone.firmware.battery_pct = 21.0             # charge it just above the floor
    low.boot()
    low.take_off()
    low.wait(90.0, period=0.1)
    assert low.drone.truth().on_ground and major(low.last) == ControlState.LANDED
    assert low.last.demo.battery_pct <= 10


def test_altitude_max_bounds_the_climb(make_client):
    """control:altitude_max = 1500: full climb for 8 s stays below 1.5 m (+5 %) and settles there."""
    c = make_client()
    c.boot()
    c.send(lambda s: at.config(s, "control:altitude_max", 1500))
    c.wait(0.1)
    assert c.last.has(S.COMMAND)
    c.send(lambda s: at.ctrl(s, at.CTRL_ACK))
    c.take_off()
    c.every = (lambda s: at.ref(s, takeoff=True), lambda s: at.pcmd(s, Motion(gaz=1.0)))
    peak = 0.0
    for _ in range(80):
        c.wait(0.1)
        peak = max(peak, c.drone.truth().z)
    assert 1400 < peak <= 1575
    assert c.last.demo.altitude_mm == pytest.approx(1500, abs=60)


def test_config_written_changes_the_limits(make_client):
    """euler_angle_max written by AT*CONFIG sets the tilt of a full command; bad keys get no ACK."""
    c = make_client()
    c.boot()
    c.send(lambda s: at.config(s, "control:euler_angle_max", 0.1))
    c.wait(0.1)
    assert c.last.has(S.COMMAND)
    c.send(lambda s: at.ctrl(s, at.CTRL_ACK))
    c.wait(0.1)
    c.send(lambda s: at.config(s, "control:no_such_key", 1))
    c.wait(0.1)
    assert not c.last.has(S.COMMAND)
    c.send(lambda s: at.config(s, "control:altitude_max", "high"))
    c.wait(0.1)
    assert not c.last.has(S.COMMAND)
    assert "control:euler_angle_max = 0.100000" in c.drone.config_dump()
    c.take_off()
    c.every = (lambda s: at.ref(s, takeoff=True), lambda s: at.pcmd(s, Motion(roll=1.0)))
    c.wait(1.0)
    assert c.drone.truth().roll_deg == pytest.approx(5.73, abs=0.1)
    assert c.last.demo.phi_mdeg == pytest.approx(5730, abs=1200)    # + the untrimmed bias


def test_flat_trim_removes_the_attitude_bias_when_landed(make_client):
    """Landed, theta/phi read a small bias; AT*FTRIM zeroes it (and is ignored in flight)."""
    c = make_client(seed=3)
    c.boot()
    biased = c.last.demo
    assert abs(biased.theta_mdeg) + abs(biased.phi_mdeg) > 50
    c.send(lambda s: at.ftrim(s))
    c.wait(0.2)
    assert c.last.demo.theta_mdeg == 0.0 and c.last.demo.phi_mdeg == 0.0
    assert c.drone.firmware.flat_trims == 1
    c.take_off()
    c.send(lambda s: at.ftrim(s))
    c.wait(0.1)
    assert c.drone.firmware.flat_trims == 1


def test_navdata_options_select_the_demo_mode_options(make_client):
    """general:navdata_options picks the demo-mode options; video_stream repeats num_frames."""
    from ardrone_gcs.protocol.navdata_options import decode_option

    c = make_client()
    c.boot(video=True)
    c.send(lambda s: at.config(s, "general:navdata_options", (1 << 0) | (1 << 1) | (1 << 19)))
    c.wait(0.5)
    assert set(c.last.options) == {0, 1, 19} and c.last.has(S.NAVDATA_DEMO)
    video = decode_option(19, c.last.options[19])
    assert video["frame_number"] == c.last.demo.num_frames and video["quant"] == 31
    assert video["frame_size"] == len(c.video[-1][1])
    seconds = c.last.time_us >> 21
    assert seconds == int(c.t) or seconds == int(c.t) - 1


def test_first_bootstrap_packet_matches_the_real_drone_byte_for_byte(make_client, fixtures_dir):
    """Cold boot, one trigger: the first datagram is the fw 1.7.11 capture (0x4F800C10, seq 1)."""
    real = (fixtures_dir / "navdata" / "ardrone1-fw1.7.11-bootstrap.bin").read_bytes()
    c = make_client()
    c.trigger()
    c.wait(0.03)
    assert c.raw_navdata[0] == real

"""The two real navdata captures decode to every value listed in tests/fixtures/navdata/README.md.

Values in the SDK 1.8 layouts come from ``decode_option``; values that exist only in the longer
AR.Drone 2.0 layouts (the capture is from a 2.0) are decoded here from the raw option bytes with
the 2.0 field order (SDK 2.0.1 ``navdata_common.h``, as node-ar-drone reads them).
"""

from __future__ import annotations

import struct

import pytest

from ardrone_gcs.errors import NavdataError
from ardrone_gcs.protocol.navdata import ControlState, NavdataState, decode_navdata, split_time
from ardrone_gcs.protocol.navdata_options import decode_option, layout_size

F32 = pytest.approx


@pytest.fixture(scope="module")
def node_bytes(fixtures_dir):
    return (fixtures_dir / "navdata/node-ar-drone-navdata.bin").read_bytes()


@pytest.fixture(scope="module")
def node(node_bytes):
    return decode_navdata(node_bytes)


@pytest.fixture(scope="module")
def boot_bytes(fixtures_dir):
    return (fixtures_dir / "navdata/ardrone1-fw1.7.11-bootstrap.bin").read_bytes()


def opt(nav, tag):
    return decode_option(tag, nav.options[tag])


def test_header_state_sequence_vision(node, node_bytes):
    """Header 0x55667788, state 0x4F8000D0 (bits 4, 6, 7, 23-27, 30), sequence 300711, vision 1."""
    assert len(node_bytes) == 2120
    assert node.header == 0x55667788
    assert node.state == 0x4F8000D0
    assert sorted(n for n in range(32) if node.state >> n & 1) == [4, 6, 7, 23, 24, 25, 26, 27, 30]
    assert (node.sequence, node.vision_defined) == (300711, 1)


def test_state_flags_by_name(node):
    """The 32 flags by name: exactly the README's set bits are true."""
    flags = node.flag_dict()
    assert len(flags) == 32
    on = {name for name, v in flags.items() if v}
    assert on == {"ALTITUDE", "COMMAND", "FW_FILE", "PIC_VERSION", "ATCODEC_THREAD_ON",
                  "NAVDATA_THREAD_ON", "VIDEO_THREAD_ON", "ACQ_THREAD_ON", "COM_WATCHDOG"}
    assert node.has(NavdataState.COM_WATCHDOG) and not node.has(NavdataState.FLY)
    assert not node.has(NavdataState.EMERGENCY | NavdataState.ALTITUDE)


def test_option_directory_and_checksum(node, node_bytes):
    """Every option of the directory (tags 0..27) is kept raw with its size; checksum 46179 valid."""
    sizes = {0: 148, 1: 8, 2: 52, 3: 46, 4: 16, 5: 12, 6: 88, 7: 16, 8: 24, 9: 76, 10: 56,
             11: 16, 12: 44, 13: 92, 14: 108, 15: 364, 16: 328, 17: 8, 18: 40, 19: 65, 20: 12,
             21: 18, 22: 75, 23: 56, 24: 72, 25: 32, 26: 8, 27: 216}
    assert {t: len(p) + 4 for t, p in node.options.items()} == sizes
    assert node.checksum == 46179 and node.checksum_ok
    assert sum(node_bytes[:2112]) == 46179


def test_demo_option(node):
    """Demo: LANDED/0, battery 50 %, theta/phi/psi 2974/550/1933 mdeg, alt 0, vx/vy/vz, camera type 3."""
    d = node.demo
    assert d.ctrl_state == 0x00020000
    assert d.control_state is ControlState.LANDED and d.fly_state == 0
    assert d.battery_pct == 50
    assert (d.theta_mdeg, d.phi_mdeg, d.psi_mdeg) == (2974.0, 550.0, 1933.0)
    assert d.altitude_mm == 0
    assert d.vx_mm_s == F32(0.0585307739675045, rel=1e-7)
    assert d.vy_mm_s == F32(-0.8817979097366333, rel=1e-7)
    assert d.vz_mm_s == 0.0
    assert d.num_frames == 0 and d.detection_camera_type == 3
    assert d.drone_camera_trans[2] == -243.0


def test_time_option(node):
    """Time: raw 760148149 = 362 s + 979125 us (362979.125 ms)."""
    assert node.time_us == 760148149
    assert split_time(node.time_us) == (362, 979125)
    s, us = split_time(node.time_us)
    assert s * 1000 + us / 1000 == 362979.125


def test_raw_measures(node):
    """raw_measures: accs, gyros (-23 as int16), battery 11686 mV, echo fields, 2.0-only tail."""
    r = opt(node, 2)
    assert r["raw_accs"] == (2040, 2036, 2528)
    assert struct.unpack("<3h", struct.pack("<3H", *r["raw_gyros"])) == (-23, 15, 0)
    assert r["raw_gyros_110"] == (0, 0)
    assert r["vbat_raw"] == 11686
    assert (r["us_debut_echo"], r["us_fin_echo"], r["us_association_echo"], r["us_distance_echo"]) == \
        (0, 0, 3758, 0)
    assert (r["us_courbe_temps"], r["us_courbe_valeur"], r["us_courbe_ref"]) == (21423, 0, 120)
    assert r["flag_echo_ini"] == 1
    # 2.0 tail after the 36 bytes of 1.8: uint16 nb_echo, uint32 sum_echo, int32 alt_temp_raw
    nb_echo, sum_echo, alt_temp_raw = struct.unpack_from("<HIi", node.options[2], layout_size(2))
    assert (nb_echo, sum_echo, alt_temp_raw) == (1, 3539193, 243)


def test_phys_measures_offsets_euler(node):
    """phys_measures, gyros_offsets and euler_angles match node-ar-drone's values."""
    p = opt(node, 3)
    assert p["accs_temp"] == F32(45.309303283691406, rel=1e-7)
    assert p["gyro_temp"] == 55738
    assert p["phys_accs"] == F32((80.2970962524414, -33.318603515625, -942.5283203125), rel=1e-7)
    assert p["phys_gyros"] == F32((-0.11236488074064255, 0.06872134655714035, 0.06200997903943062),
                                  rel=1e-7)
    assert (p["alim3V3"], p["vrefEpson"], p["vrefIDG"]) == (0, 0, 0)
    assert opt(node, 4)["offset_g"] == F32((-0.5329172611236572, 0.1788240224123001, 0.0), rel=1e-7)
    e = opt(node, 5)
    assert (e["theta_a"], e["phi_a"]) == (4866.0, 2024.0)


def test_references_trims_rc(node):
    """references all zero (1.8 fields and the 2.0 tail), trims 0/3028.916/1544.318, rc refs zero."""
    assert set(opt(node, 6).values()) == {0}
    tail = node.options[6][layout_size(6):]
    assert len(tail) == 52 and all(v == 0 for v in struct.unpack("<13f", tail))
    t = opt(node, 7)
    assert (t["angular_rates_trim_r"], t["euler_angles_trim_theta"], t["euler_angles_trim_phi"]) == \
        (0.0, 3028.916015625, 1544.318359375)
    assert set(opt(node, 8).values()) == {0}


def test_pwm(node):
    """pwm: motors 0, sat motors 255, every other field zero (2.0 altitude_prop/der too)."""
    p = opt(node, 9)
    assert p["motor"] == (0, 0, 0, 0) and p["sat_motor"] == (255, 255, 255, 255)
    others = [v for k, v in p.items() if k not in ("motor", "sat_motor", "current_motor")]
    assert all(v == 0 for v in others) and p["current_motor"] == (0, 0, 0, 0)
    assert struct.unpack_from("<2f", node.options[9], layout_size(9)) == (0.0, 0.0)


def test_altitude_vision_raw_of(node):
    """altitude 243/0/0/243 with observer and estimator zero; vision_raw tx/ty/tz; vision_of zero."""
    a = opt(node, 10)
    assert (a["altitude_vision"], a["altitude_vz"], a["altitude_ref"], a["altitude_raw"]) == (243, 0, 0, 243)
    assert (a["obs_accZ"], a["obs_alt"], a["obs_x"], a["obs_state"], a["est_vb"], a["est_state"]) == \
        (0, 0, (0, 0, 0), 0, (0, 0), 0)
    v = opt(node, 11)
    assert (v["vision_tx_raw"], v["vision_ty_raw"], v["vision_tz_raw"]) == \
        F32((1.3266397714614868, -0.7230937480926514, 0.0), rel=1e-7)
    o = opt(node, 12)
    assert o["of_dx"] == (0,) * 5 and o["of_dy"] == (0,) * 5


def test_vision(node):
    """vision: state 2, captures, altitude 243, time_capture 362969 us, body_v, the rest zero."""
    v = opt(node, 13)
    assert (v["vision_state"], v["vision_misc"]) == (2, 0)
    for k in ("vision_phi_trim", "vision_phi_ref_prop", "vision_theta_trim", "vision_theta_ref_prop",
              "new_raw_picture", "delta_phi", "delta_theta", "delta_psi", "gold_defined",
              "gold_reset", "gold_x", "gold_y"):
        assert v[k] == 0, k
    assert (v["theta_capture"], v["phi_capture"], v["psi_capture"]) == \
        F32((0.05190306529402733, 0.009620788507163525, 0.033727407455444336), rel=1e-7)
    assert v["altitude_capture"] == 243
    assert v["time_capture"] == 362969
    assert split_time(v["time_capture"]) == (0, 362969)
    assert v["body_v"] == F32((0.05845191329717636, -0.8817280530929565, 0.011505687609314919), rel=1e-7)


def test_perf_trackers_detect_watchdog_adc(node):
    """vision_perf, trackers_send, vision_detect (2.0 tail too), adc all zero; watchdog 4822."""
    assert all(v == 0 or v == (0,) * len(v) if isinstance(v, tuple) else v == 0
               for v in opt(node, 14).values())
    t = opt(node, 15)
    assert t["locked"] == (0,) * 30 and t["point"] == (0,) * 60
    d = opt(node, 16)
    assert d["nb_detected"] == 0
    for k in ("type", "xc", "yc", "width", "height", "dist", "orientation_angle"):
        assert d[k] == (0, 0, 0, 0), k
    tail = node.options[16][layout_size(16):]     # 4 x matrix33, 4 x vector31, 4 x camera_source
    assert len(tail) == 4 * 36 + 4 * 12 + 4 * 4
    assert all(v == 0 for v in struct.unpack("<48f4I", tail))
    assert opt(node, 17) == {"watchdog": 4822}
    a = opt(node, 18)
    assert a["version"] == 0 and a["data_frame"] == (0,) * 32


def test_video_stream_and_games(node):
    """video_stream: quant 0, frame 4597 bytes number 46105, atcmd zero, 2.0 tail zero; games zero."""
    v = opt(node, 19)
    assert (v["quant"], v["frame_size"], v["frame_number"]) == (0, 4597, 46105)
    assert (v["atcmd_ref_seq"], v["atcmd_mean_ref_gap"], v["atcmd_var_ref_gap"], v["atcmd_ref_quality"]) == \
        (0, 0, 0, 0)
    # 2.0 tail: uint32 out_bitrate, desired_bitrate; int32 data1..5; uint32 tcp_queue, fifo_queue
    assert struct.unpack_from("<2I5i2I", node.options[19], layout_size(19)) == (0,) * 9
    assert opt(node, 20) == {"double_tap_counter": 0, "finish_line_counter": 0}


def test_bootstrap_capture(boot_bytes):
    """The AR.Drone 1.0 fw 1.7.11 bootstrap packet: state 0x4F800C10, seq 1, vision 0, checksum 678."""
    n = decode_navdata(boot_bytes)
    assert len(boot_bytes) == 24
    assert n.state == 0x4F800C10
    assert sorted(b for b in range(32) if n.state >> b & 1) == [4, 10, 11, 23, 24, 25, 26, 27, 30]
    assert n.has(NavdataState.NAVDATA_BOOTSTRAP) and n.has(NavdataState.NAVDATA_DEMO)
    assert (n.sequence, n.vision_defined) == (1, 0)
    assert n.options == {} and n.demo is None and n.time_us is None
    assert n.checksum == 678 and n.checksum_ok


def test_error_bad_header():
    """Bytes 01 02 03 04 are not navdata: NavdataError."""
    with pytest.raises(NavdataError):
        decode_navdata(bytes([1, 2, 3, 4]))
    with pytest.raises(NavdataError, match="header"):
        decode_navdata(bytes([1, 2, 3, 4]) + bytes(20))


def test_error_checksum(node_bytes):
    """Byte 23 incremented: decoded but reported as checksum_ok=False (the link drops it)."""
    bad = bytearray(node_bytes)
    bad[23] += 1
    n = decode_navdata(bytes(bad))
    assert not n.checksum_ok and n.checksum == 46179


def test_error_truncated(node_bytes):
    """Without its last 8 bytes (the checksum option) the datagram is a NavdataError 'beyond'."""
    with pytest.raises(NavdataError, match="beyond"):
        decode_navdata(node_bytes[:-8])

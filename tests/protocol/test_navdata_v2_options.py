"""The AR.Drone 2.0-only options of the node-ar-drone capture (tags 21..27) hold the README's values.

The decoder keeps these options as raw bytes (they are not part of SDK 1.8); this test decodes
them with the 2.0 layouts below (SDK 2.0.1 ``navdata_common.h`` field order; GPS is the
firmware 2.4.8 layout node-ar-drone parses), to pin that the raw bytes are exactly the block
payloads, and to check every value the README lists for them.
"""

from __future__ import annotations

import struct

import pytest

from ardrone_gcs.protocol.navdata import decode_navdata, split_time
from ardrone_gcs.protocol.navdata_options import decode_option

#: tag -> little-endian struct of the payload (block minus its 4-byte tag/size)
V2_LAYOUTS = {
    21: "<ihii",          # pressure_raw: up, ut, temperature_meas, pressure_meas
    22: "<3h9f3fBI3f",    # magneto: mx,my,mz; raw[3], rectified[3], offset[3]; heading unwrapped,
                          # gyro_unwrapped, fusion_unwrapped; calibration_ok; state; radius; error mean, var
    23: "<13f",           # wind_speed: speed, angle, compensation theta, phi; state_x1..6; debug1..3
    24: "<10fifi2f2i",    # kalman_pressure: offset_pressure, est_z, est_zdot, est_bias_pwm,
                          # est_bias_pressure, offset_us, prediction_us, cov_alt, cov_pwm, cov_vz,
                          # ground_effect, sum_inno, reject_us, u_multisinus, gaz_altitude, flags x2
    25: "<7I",            # hdvideo_stream: state, fifo nb_packets, fifo size, usbkey size,
                          # usbkey freespace, frame_number, usbkey remaining_time
    26: "<f",             # wifi: float link_quality; node-ar-drone reports 1 - value
    27: "<4d3i4dI10f2dfI5fI24BiI2fI",   # gps (fw 2.4.8), see test_gps
}

F = pytest.approx


@pytest.fixture(scope="module")
def v2(fixtures_dir):
    nav = decode_navdata((fixtures_dir / "navdata/node-ar-drone-navdata.bin").read_bytes())
    return {tag: struct.unpack(fmt, nav.options[tag]) for tag, fmt in V2_LAYOUTS.items()}, nav


def test_v2_options_are_kept_raw_with_their_exact_size(v2):
    """Tags 21..27 are not decoded (decode_option is None) and their raw payload fills the block."""
    _, nav = v2
    for tag, fmt in V2_LAYOUTS.items():
        assert decode_option(tag, nav.options[tag]) is None
        assert struct.calcsize(fmt) == len(nav.options[tag]), tag


def test_pressure_raw_and_wifi(v2):
    """pressure_raw up/ut/temperature/pressure 39148/32556/435/101586; wifi link quality 1."""
    o, _ = v2
    assert o[21] == (39148, 32556, 435, 101586)
    assert 1 - o[26][0] == 1                            # README: linkQuality 1


def test_magneto(v2):
    """magneto: mx/my/mz, raw, rectified, offset, headings, ok/state/radius, error mean/variance."""
    m, _ = v2
    m = m[22]
    assert m[0:3] == (30, -56, 80)
    assert m[3:6] == F((189, -100.8984375, -278.4375))
    assert m[6:9] == F((145.08058166503906, -84.93736267089844, -287.18157958984375), rel=1e-7)
    assert m[9:12] == F((29.21237564086914, -13.282999038696289, 0), rel=1e-7)
    assert m[12:15] == F((0, 0.00041322660399600863, 1.933355689048767), rel=1e-7)
    assert m[15:18] == (1, 2, F(387.31146240234375))
    assert m[18:20] == F((-211.51361083984375, 79.3671875))


def test_wind_and_kalman_pressure(v2):
    """wind_speed state_x and zeros; kalman_pressure offset 101580, covariances, ground effect true."""
    o, _ = v2
    w = o[23]
    assert w[0:4] == (0, 0, 0, 0) and w[10:13] == (0, 0, 0)
    assert w[4:10] == F((0.05845191329717636, -0.8817280530929565, 0, 0, 305.5962829589844,
                         -236.80516052246094), rel=1e-7)
    k = o[24]
    assert k[0] == 101580
    assert k[1:7] == (0,) * 6
    assert k[7:10] == F((0.0005193915567360818, 0.6806257367134094, 0.025059189647436142), rel=1e-7)
    assert (k[10], k[11], k[12], k[13], k[14], k[15], k[16]) == (1, 0, 0, 0, 0, 0, 0)


def test_hdvideo_stream(v2):
    """hdvideo_stream: every field zero."""
    assert v2[0][25] == (0,) * 7


def test_gps(v2):
    """GPS: position, fused position, state, speed, timestamp 2409.591 ms, satellites and channels."""
    g = v2[0][27]
    lat, lon, elevation, hdop, available, zero_ok, wpt_ok, lat0, lon0, lat_fuse, lon_fuse, state = g[:12]
    assert (lat, lon, elevation, hdop) == F((34.0905016, -118.2766877, 122.64, 1))
    assert (available, zero_ok, wpt_ok) == (7, 1, 0)
    assert (lat0, lon0, lat_fuse, lon_fuse) == F((34.0905016, -118.2766877, 34.0904833, -118.2766982))
    assert state == 1
    assert g[12:22] == (0,) * 10                        # x/y traj and ref, theta/phi P, I, D
    assert g[22:24] == (0, 0)                           # vdop, pdop
    speed, timestamp, degree, degree_mag, ehpe, ehve, c_n0, nb_sat = g[24:32]
    assert speed == F(0.10000000149011612)
    s, us = split_time(timestamp)                       # node-ar-drone: s * 1000 + us / 1000 ms
    assert s * 1000 + us / 1000 == F(2409.591)
    assert (degree, degree_mag, ehpe, ehve, c_n0, nb_sat) == \
        F((141.00999450683594, 0, 8.260000228881836, 0.429999977350235, 28, 9))
    channels = list(zip(g[32:56:2], g[33:56:2]))
    assert channels == [(10, 26), (5, 21), (8, 27), (3, 17), (13, 18), (7, 32), (9, 23), (27, 9),
                        (19, 19), (28, 29), (30, 26), (138, 0)]
    assert g[56:61] == (1, 73, 0, 0, 1)                 # plugged, ephemeris, vx/vy traj, firmware


def test_v2_table_agrees_with_the_hand_layouts(v2):
    """navdata_options_v2 (used by inspect) reads the same values as the struct strings above."""
    from ardrone_gcs.protocol.navdata_options_v2 import decode_option_v2

    o, nav = v2
    for tag in V2_LAYOUTS:
        flat = []
        for value in decode_option_v2(tag, nav.options[tag]).values():
            flat.extend(value if isinstance(value, tuple) else (value,))
        assert tuple(flat) == o[tag], tag
    assert decode_option_v2(2, nav.options[2])["sum_echo"] == 3539193
    assert decode_option_v2(17, nav.options[17]) is None
    assert decode_option_v2(19, nav.options[19][:25]) is None        # a 1.0-sized block

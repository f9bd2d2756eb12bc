"""AR.Drone 2.0 navdata layouts, for reading captures from a 2.0 (inspection only).

The AR.Drone 1.0 pipeline never needs these: ``decode_navdata`` keeps 2.0-only options as
raw bytes and ``decode_option`` reads the SDK 1.8 fields of longer blocks. This table adds,
for ``ardrone-gcs inspect navdata``, the fields SDK 2.0.1 appends to five 1.8 options
(``TAILS``: they start right after the 1.8 layout) and the options 21..27 (``OPTIONS``;
GPS is the firmware 2.4.8 layout). Same format as ``navdata_options.LAYOUTS``.
"""

from __future__ import annotations

from typing import Any

from ardrone_gcs.protocol.navdata_options import Field, decode_fields, layout_size

#: tag -> fields appended by SDK 2.0 after the SDK 1.8 layout
TAILS: dict[int, list[Field]] = {
    2: [("nb_echo", "H", 1), ("sum_echo", "I", 1), ("alt_temp_raw", "i", 1), ("gradient", "h", 1)],
    6: [("vx_ref", "f", 1), ("vy_ref", "f", 1), ("theta_mod", "f", 1), ("phi_mod", "f", 1),
        ("k_v_x", "f", 1), ("k_v_y", "f", 1), ("k_mode", "I", 1), ("ui_time", "f", 1),
        ("ui_theta", "f", 1), ("ui_phi", "f", 1), ("ui_psi", "f", 1), ("ui_psi_accuracy", "f", 1),
        ("ui_seq", "i", 1)],
    9: [("altitude_prop", "f", 1), ("altitude_der", "f", 1)],
    16: [("rotation", "f", 36), ("translation", "f", 12), ("camera_source", "I", 4)],
    19: [("out_bitrate", "I", 1), ("desired_bitrate", "I", 1), ("data", "i", 5),
         ("tcp_queue_level", "I", 1), ("fifo_queue_level", "I", 1)],
}

#: tag -> (option name, fields) of the options only AR.Drone 2.0 firmware sends
OPTIONS: dict[int, tuple[str, list[Field]]] = {
    21: ("pressure_raw", [("up", "i", 1), ("ut", "h", 1), ("temperature_meas", "i", 1),
                          ("pressure_meas", "i", 1)]),
    22: ("magneto", [
        ("mx", "h", 1), ("my", "h", 1), ("mz", "h", 1), ("magneto_raw", "f", 3),
        ("magneto_rectified", "f", 3), ("magneto_offset", "f", 3), ("heading_unwrapped", "f", 1),
        ("heading_gyro_unwrapped", "f", 1), ("heading_fusion_unwrapped", "f", 1),
        ("magneto_calibration_ok", "B", 1), ("magneto_state", "I", 1), ("magneto_radius", "f", 1),
        ("error_mean", "f", 1), ("error_var", "f", 1)]),
    23: ("wind_speed", [
        ("wind_speed", "f", 1), ("wind_angle", "f", 1), ("wind_compensation_theta", "f", 1),
        ("wind_compensation_phi", "f", 1), ("state_x", "f", 6), ("magneto_debug", "f", 3)]),
    24: ("kalman_pressure", [
        ("offset_pressure", "f", 1), ("est_z", "f", 1), ("est_zdot", "f", 1),
        ("est_bias_pwm", "f", 1), ("est_bias_pressure", "f", 1), ("offset_us", "f", 1),
        ("prediction_us", "f", 1), ("cov_alt", "f", 1), ("cov_pwm", "f", 1), ("cov_vz", "f", 1),
        ("ground_effect", "i", 1), ("sum_inno", "f", 1), ("reject_us", "i", 1),
        ("u_multisinus", "f", 1), ("gaz_altitude", "f", 1), ("flag_multisinus", "i", 1),
        ("flag_multisinus_start", "i", 1)]),
    25: ("hdvideo_stream", [
        ("hdvideo_state", "I", 1), ("storage_fifo_nb_packets", "I", 1),
        ("storage_fifo_size", "I", 1), ("usbkey_size", "I", 1), ("usbkey_freespace", "I", 1),
        ("frame_number", "I", 1), ("usbkey_remaining_time", "I", 1)]),
    26: ("wifi", [("link_quality", "f", 1)]),
    27: ("gps", [
        ("latitude", "d", 1), ("longitude", "d", 1), ("elevation", "d", 1), ("hdop", "d", 1),
        ("data_available", "i", 1), ("zero_validated", "i", 1), ("wpt_validated", "i", 1),
        ("lat0", "d", 1), ("lon0", "d", 1), ("lat_fuse", "d", 1), ("lon_fuse", "d", 1),
        ("gps_state", "I", 1), ("x_traj", "f", 1), ("x_ref", "f", 1), ("y_traj", "f", 1),
        ("y_ref", "f", 1), ("theta_p", "f", 1), ("phi_p", "f", 1), ("theta_i", "f", 1),
        ("phi_i", "f", 1), ("theta_d", "f", 1), ("phi_d", "f", 1), ("vdop", "d", 1),
        ("pdop", "d", 1), ("speed", "f", 1), ("last_frame_timestamp", "I", 1), ("degree", "f", 1),
        ("degree_mag", "f", 1), ("ehpe", "f", 1), ("ehve", "f", 1), ("c_n0", "f", 1),
        ("nb_satellites", "I", 1), ("channels", "B", 24), ("gps_plugged", "i", 1),
        ("ephemeris_status", "I", 1), ("vx_traj", "f", 1), ("vy_traj", "f", 1),
        ("firmware_status", "I", 1)]),
}


def option_name_v2(tag: int) -> str | None:
    """The SDK 2.0 name of a 2.0-only tag, or None."""
    return OPTIONS[tag][0] if tag in OPTIONS else None


def decode_option_v2(tag: int, payload: bytes) -> dict[str, Any] | None:
    """The 2.0 fields of a block: the tail after the 1.8 layout, or a 2.0-only option's fields.

    None when the tag has no 2.0 addition or the block holds none of it (an AR.Drone 1.0 block).
    """
    if tag in TAILS:
        start = layout_size(tag)
        if len(payload) <= start:
            return None
        return decode_fields(TAILS[tag], payload[start:]) or None
    if tag in OPTIONS:
        return decode_fields(OPTIONS[tag][1], payload)
    return None

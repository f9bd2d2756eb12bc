"""The SDK 1.8 navdata option layouts (tags 0..20) as data, and a decoder that reads them.

Each layout is a list of ``(field, struct code, count)`` in the SDK 1.8 field order (spec 3.5,
packed, little-endian). ``decode_option`` reads only the fields a block holds: the first
``min(len(payload), layout size)`` bytes, whole fields only, so that a shorter block gives
fewer fields and a longer (AR.Drone 2.0) block gives the 1.8 fields and ignores the rest.
Tags the table does not know (2.0-only 21..27) decode to ``None``: they stay raw bytes.
"""

from __future__ import annotations

import struct
from typing import Any

Field = tuple[str, str, int]

#: tag -> (option name, fields); sizes exclude the 4-byte tag/size header
LAYOUTS: dict[int, tuple[str, list[Field]]] = {
    0: ("demo", [
        ("ctrl_state", "I", 1), ("vbat_flying_percentage", "I", 1), ("theta", "f", 1),
        ("phi", "f", 1), ("psi", "f", 1), ("altitude", "i", 1), ("vx", "f", 1), ("vy", "f", 1),
        ("vz", "f", 1), ("num_frames", "I", 1), ("detection_camera_rot", "f", 9),
        ("detection_camera_trans", "f", 3), ("detection_tag_index", "I", 1),
        ("detection_camera_type", "I", 1), ("drone_camera_rot", "f", 9),
        ("drone_camera_trans", "f", 3)]),
    1: ("time", [("time", "I", 1)]),
    2: ("raw_measures", [
        ("raw_accs", "H", 3), ("raw_gyros", "H", 3), ("raw_gyros_110", "H", 2),
        ("vbat_raw", "I", 1), ("us_debut_echo", "H", 1), ("us_fin_echo", "H", 1),
        ("us_association_echo", "H", 1), ("us_distance_echo", "H", 1),
        ("us_courbe_temps", "H", 1), ("us_courbe_valeur", "H", 1), ("us_courbe_ref", "H", 1),
        ("flag_echo_ini", "H", 1)]),
    3: ("phys_measures", [
        ("accs_temp", "f", 1), ("gyro_temp", "H", 1), ("phys_accs", "f", 3),
        ("phys_gyros", "f", 3), ("alim3V3", "I", 1), ("vrefEpson", "I", 1),
        ("vrefIDG", "I", 1)]),
    4: ("gyros_offsets", [("offset_g", "f", 3)]),
    5: ("euler_angles", [("theta_a", "f", 1), ("phi_a", "f", 1)]),
    6: ("references", [
        ("ref_theta", "i", 1), ("ref_phi", "i", 1), ("ref_theta_I", "i", 1),
        ("ref_phi_I", "i", 1), ("ref_pitch", "i", 1), ("ref_roll", "i", 1),
        ("ref_yaw", "i", 1), ("ref_psi", "i", 1)]),
    7: ("trims", [
        ("angular_rates_trim_r", "f", 1), ("euler_angles_trim_theta", "f", 1),
        ("euler_angles_trim_phi", "f", 1)]),
    8: ("rc_references", [
        ("rc_ref_pitch", "i", 1), ("rc_ref_roll", "i", 1), ("rc_ref_yaw", "i", 1),
        ("rc_ref_gaz", "i", 1), ("rc_ref_ag", "i", 1)]),
    9: ("pwm", [
        ("motor", "B", 4), ("sat_motor", "B", 4), ("gaz_feed_forward", "i", 1),
        ("gaz_altitude", "i", 1), ("altitude_integral", "f", 1), ("vz_ref", "f", 1),
        ("u_pitch", "i", 1), ("u_roll", "i", 1), ("u_yaw", "i", 1), ("yaw_u_I", "f", 1),
        ("u_pitch_planif", "i", 1), ("u_roll_planif", "i", 1), ("u_yaw_planif", "i", 1),
        ("u_gaz_planif", "f", 1), ("current_motor", "H", 4)]),
    10: ("altitude", [
        ("altitude_vision", "i", 1), ("altitude_vz", "f", 1), ("altitude_ref", "i", 1),
        ("altitude_raw", "i", 1), ("obs_accZ", "f", 1), ("obs_alt", "f", 1),
        ("obs_x", "f", 3), ("obs_state", "I", 1), ("est_vb", "f", 2), ("est_state", "I", 1)]),
    11: ("vision_raw", [("vision_tx_raw", "f", 1), ("vision_ty_raw", "f", 1),
                        ("vision_tz_raw", "f", 1)]),
    12: ("vision_of", [("of_dx", "f", 5), ("of_dy", "f", 5)]),
    13: ("vision", [
        ("vision_state", "I", 1), ("vision_misc", "i", 1), ("vision_phi_trim", "f", 1),
        ("vision_phi_ref_prop", "f", 1), ("vision_theta_trim", "f", 1),
        ("vision_theta_ref_prop", "f", 1), ("new_raw_picture", "i", 1),
        ("theta_capture", "f", 1), ("phi_capture", "f", 1), ("psi_capture", "f", 1),
        ("altitude_capture", "i", 1), ("time_capture", "I", 1), ("body_v", "f", 3),
        ("delta_phi", "f", 1), ("delta_theta", "f", 1), ("delta_psi", "f", 1),
        ("gold_defined", "I", 1), ("gold_reset", "I", 1), ("gold_x", "f", 1),
        ("gold_y", "f", 1)]),
    14: ("vision_perf", [
        ("time_szo", "f", 1), ("time_corners", "f", 1), ("time_compute", "f", 1),
        ("time_tracking", "f", 1), ("time_trans", "f", 1), ("time_update", "f", 1),
        ("time_custom", "f", 20)]),
    15: ("trackers_send", [("locked", "i", 30), ("point", "i", 60)]),
    16: ("vision_detect", [
        ("nb_detected", "I", 1), ("type", "I", 4), ("xc", "I", 4), ("yc", "I", 4),
        ("width", "I", 4), ("height", "I", 4), ("dist", "I", 4),
        ("orientation_angle", "f", 4)]),
    17: ("watchdog", [("watchdog", "i", 1)]),
    18: ("adc_data_frame", [("version", "I", 1), ("data_frame", "B", 32)]),
    19: ("video_stream", [
        ("quant", "B", 1), ("frame_size", "I", 1), ("frame_number", "I", 1),
        ("atcmd_ref_seq", "I", 1), ("atcmd_mean_ref_gap", "I", 1),
        ("atcmd_var_ref_gap", "f", 1), ("atcmd_ref_quality", "I", 1)]),
    20: ("games", [("double_tap_counter", "I", 1), ("finish_line_counter", "I", 1)]),
}

#: option name -> tag
TAGS: dict[str, int] = {name: tag for tag, (name, _) in LAYOUTS.items()}


Compiled = list[tuple[str, struct.Struct, int, int]]      # (name, Struct, count, offset)


def _compile(fields: list[Field]) -> Compiled:
    out: Compiled = []
    offset = 0
    for name, code, count in fields:
        s = struct.Struct(f"<{count}{code}")
        out.append((name, s, count, offset))
        offset += s.size
    return out


_COMPILED = {tag: _compile(fields) for tag, (_, fields) in LAYOUTS.items()}


def layout_size(tag: int) -> int:
    """The SDK 1.8 payload size of option ``tag`` (block size minus 4)."""
    name, s, _, offset = _COMPILED[tag][-1]
    return offset + s.size


def option_name(tag: int) -> str:
    """The SDK name of a tag ('demo', 'time', ...), or 'tag_N' for one the table lacks."""
    return LAYOUTS[tag][0] if tag in LAYOUTS else ("checksum" if tag == 0xFFFF else f"tag_{tag}")


def _decode(compiled: Compiled, payload: bytes) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for name, s, count, offset in compiled:
        if offset + s.size > len(payload):
            break
        values = s.unpack_from(payload, offset)
        out[name] = values[0] if count == 1 else tuple(values)
    return out


def decode_fields(fields: list[Field], payload: bytes) -> dict[str, Any]:
    """The whole fields of a layout ``fields`` that ``payload`` holds, in order."""
    return _decode(_compile(fields), payload)


def decode_option(tag: int, payload: bytes) -> dict[str, Any] | None:
    """The fields of an SDK 1.8 option held by ``payload``; None for a tag the table lacks.

    Arrays come out as tuples, scalars as numbers; a field cut short by the block's end is
    left out, never padded.
    """
    fields = _COMPILED.get(tag)
    return None if fields is None else _decode(fields, payload)


def encode_option(tag: int, values: dict[str, Any]) -> bytes:
    """The SDK 1.8 payload of option ``tag`` from field values (missing fields are zero)."""
    fields = _COMPILED[tag]
    parts = []
    for name, s, count, _ in fields:
        v = values.get(name, 0 if count == 1 else (0,) * count)
        parts.append(s.pack(v) if count == 1 else s.pack(*v))
    return b"".join(parts)


def decode_options(options: dict[int, bytes]) -> dict[str, dict[str, Any]]:
    """Every known option of a decoded datagram by name (unknown tags are left out)."""
    out = {}
    for tag, payload in options.items():
        decoded = decode_option(tag, payload)
        if decoded is not None:
            out[option_name(tag)] = decoded
    return out

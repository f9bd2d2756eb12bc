"""``ardrone-gcs inspect navdata FILE``: decode one captured navdata datagram and print JSON.

The output names every state flag, gives the demo fields with their units in the key names
(``_mdeg`` milli-degrees, ``_deg`` degrees, ``_mm`` millimetres, ``_mm_s`` mm/s, ``_pct``
percent), splits the time option into seconds and microseconds, lists every option with
its tag, name and size (SDK 1.8 fields under ``fields``, other options as ``raw_hex``; what an
AR.Drone 2.0 adds, under ``fields_2_0``), and says whether the checksum is valid.
"""

from __future__ import annotations

import argparse
import math
from typing import Any

from ardrone_gcs.cli._files import print_json, read_input
from ardrone_gcs.protocol.navdata import (
    ControlState, Navdata, checksum, decode_navdata, split_time,
)
from ardrone_gcs.protocol.navdata_options import decode_option, option_name
from ardrone_gcs.protocol.navdata_options_v2 import decode_option_v2, option_name_v2

HELP = "decode a captured navdata datagram (UDP 5554 payload) and print it as JSON"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", metavar="FILE", help="the raw datagram (e.g. a capture's UDP payload)")
    parser.add_argument("--hex", action="store_true",
                        help="FILE is a hex dump (spaces, colons and line breaks ignored), not raw bytes")
    parser.add_argument("--no-options", action="store_true",
                        help="leave out the option list (header, flags, demo, time, checksum only)")


def _clean(value: Any) -> Any:
    """JSON-safe: tuples as lists, non-finite floats as strings."""
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    return value


def _demo(nav: Navdata) -> dict[str, Any] | None:
    d = nav.demo
    if d is None:
        return None
    major = d.control_state
    return {
        "control_state": major.name if isinstance(major, ControlState) else major,
        "fly_state": d.fly_state,
        "ctrl_state_raw": f"0x{d.ctrl_state:08X}",
        "battery_pct": d.battery_pct,
        "theta_mdeg": d.theta_mdeg, "phi_mdeg": d.phi_mdeg, "psi_mdeg": d.psi_mdeg,
        "theta_deg": d.theta_mdeg / 1000, "phi_deg": d.phi_mdeg / 1000, "psi_deg": d.psi_mdeg / 1000,
        "altitude_mm": d.altitude_mm,
        "vx_mm_s": d.vx_mm_s, "vy_mm_s": d.vy_mm_s, "vz_mm_s": d.vz_mm_s,
        "num_frames": d.num_frames,
        "detection_camera_type": d.detection_camera_type,
        "drone_camera_trans": list(d.drone_camera_trans),
    }


def describe(nav: Navdata, data: bytes, *, options: bool = True) -> dict[str, Any]:
    """The JSON-ready description of a decoded datagram."""
    out: dict[str, Any] = {
        "bytes": len(data),
        "header": f"0x{nav.header:08X}",
        "state": f"0x{nav.state:08X}",
        "state_flags": nav.flag_dict(),
        "sequence": nav.sequence,
        "vision_defined": nav.vision_defined,
        "demo": _demo(nav),
        "time": None,
    }
    if nav.time_us is not None:
        s, us = split_time(nav.time_us)
        out["time"] = {"raw": nav.time_us, "seconds": s, "microseconds": us, "time_s": s + us / 1e6}
    if options:
        listed = []
        for tag, payload in nav.options.items():
            name = option_name_v2(tag) or option_name(tag)
            item: dict[str, Any] = {"tag": tag, "name": name, "size": len(payload) + 4}
            fields = decode_option(tag, payload)
            if fields is None:
                item["raw_hex"] = payload.hex()
            else:
                item["fields"] = fields
            v2 = decode_option_v2(tag, payload)
            if v2 is not None:
                item["fields_2_0"] = v2
            listed.append(item)
        out["options"] = listed
    block = len(data) - 8
    # "computed" is the SDK's sum over all bytes but the last 8 (where the checksum block sits)
    out["checksum"] = {"stored": nav.checksum, "valid": nav.checksum_ok,
                       "computed": checksum(data[:block]) if block >= 0 else None}
    return _clean(out)


def run(args: argparse.Namespace) -> int:
    path, data = read_input(args.file, hex_dump=args.hex)
    nav = decode_navdata(data)
    print_json({"file": str(path), **describe(nav, data, options=not args.no_options)})
    return 0

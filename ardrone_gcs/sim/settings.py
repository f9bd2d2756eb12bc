"""The simulated drone's configuration store: the keys of spec 4.8, typed, with their defaults.

Values travel as strings (AT*CONFIG and the TCP 5559 dump); here they are parsed once when
written, so the firmware reads typed values. Floats are formatted as the drone does (C ``%f``),
booleans as ``TRUE``/``FALSE``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

FIRMWARE_VERSION = "1.7.11"      # the firmware of the captures in tests/fixtures/navdata
#: the motherboard version the dump reports (general:num_version_mb). No published value for an
#: AR.Drone 1.0 was found: a stated plausible one (the SDK prints it in hexadecimal)
HARDWARE_VERSION = "0x11"


@dataclass(frozen=True, slots=True)
class Key:
    """One configuration key: its type ("bool", "int", "float", "str"), default, writability."""

    kind: str
    default: object
    writable: bool = True


#: spec 4.8 (SDK 1.8 config_keys.h), with the drone's defaults
KEYS: dict[str, Key] = {
    "general:num_version_config": Key("int", 1, writable=False),
    "general:num_version_mb": Key("str", HARDWARE_VERSION, writable=False),
    "general:num_version_soft": Key("str", FIRMWARE_VERSION, writable=False),
    "general:soft_build_date": Key("str", "simulated", writable=False),
    "general:ardrone_name": Key("str", "My ARDrone"),          # the SDK's default name
    "general:navdata_demo": Key("bool", False),
    "general:navdata_options": Key("int", (1 << 0) | (1 << 16)),
    "general:com_watchdog": Key("int", 2),
    "general:video_enable": Key("bool", True),
    "general:vision_enable": Key("bool", True),
    "general:vbat_min": Key("int", 9000, writable=False),
    "control:euler_angle_max": Key("float", 0.2094395),
    "control:control_vz_max": Key("float", 700.0),
    "control:control_yaw": Key("float", 1.7453293),
    "control:altitude_max": Key("int", 3000),
    "control:altitude_min": Key("int", 50),
    "control:outdoor": Key("bool", False),
    "control:flight_without_shell": Key("bool", False),
    "control:control_iphone_tilt": Key("float", 0.3490659),
    "control:indoor_euler_angle_max": Key("float", 0.2094395),
    "control:indoor_control_vz_max": Key("float", 700.0),
    "control:indoor_control_yaw": Key("float", 1.7453293),
    "control:outdoor_euler_angle_max": Key("float", 0.3490659),
    "control:outdoor_control_vz_max": Key("float", 1000.0),
    "control:outdoor_control_yaw": Key("float", 3.4906585),
    "control:flight_anim": Key("str", "0,0"),
    "control:flying_mode": Key("int", 0),
    "network:ssid_single_player": Key("str", "ardrone_sim"),
    "video:video_codec": Key("int", 32),
    "video:video_channel": Key("int", 0),
    "video:bitrate_ctrl_mode": Key("int", 0),
    "video:bitrate": Key("int", 0),
    "video:camif_fps": Key("int", 15, writable=False),
    "leds:leds_anim": Key("str", "0,0,0"),
    "detect:detect_type": Key("int", 3),
    "pic:ultrasound_freq": Key("int", 8),
    "custom:application_id": Key("str", "00000000"),
    "custom:profile_id": Key("str", "00000000"),
    "custom:session_id": Key("str", "00000000"),
}


def parse_value(kind: str, text: str) -> object:
    """The typed value of ``text`` for a key of type ``kind``; ValueError if it does not parse."""
    text = text.strip()
    if kind == "bool":
        if text.upper() in ("TRUE", "1"):
            return True
        if text.upper() in ("FALSE", "0"):
            return False
        raise ValueError(f"not a boolean: {text!r}")
    if kind == "int":
        return int(text, 10)
    if kind == "float":
        value = float(text)
        if not math.isfinite(value):
            raise ValueError(f"not a finite number: {text!r}")
        return value
    if len(text) > 128:
        raise ValueError("string longer than 128 characters")
    return text


def format_value(kind: str, value: object) -> str:
    """``value`` as the drone writes it in its configuration dump."""
    if kind == "bool":
        return "TRUE" if value else "FALSE"
    if kind == "float":
        return f"{float(value):f}"  # type: ignore[arg-type]
    return str(value)


class Settings:
    """The drone's configuration: typed values for every known key, written by AT*CONFIG."""

    def __init__(self) -> None:
        self._values: dict[str, object] = {k: spec.default for k, spec in KEYS.items()}
        self.writes = 0
        self.rejected = 0

    def get(self, key: str) -> object:
        """The current typed value of ``key`` (KeyError for an unknown key)."""
        return self._values[key]

    def number(self, key: str) -> float:
        """The current value of a numeric key (int or float; KeyError for an unknown key)."""
        value = self._values[key]
        if not isinstance(value, (int, float)):
            raise TypeError(f"{key} holds {value!r}, not a number")
        return value

    def write(self, key: str, text: str) -> bool:
        """Apply AT*CONFIG ``key`` = ``text``; False (and nothing changed) if refused."""
        spec = KEYS.get(key.strip().lower())
        if spec is None or not spec.writable:
            self.rejected += 1
            return False
        try:
            value = parse_value(spec.kind, text)
        except ValueError:
            self.rejected += 1
            return False
        key = key.strip().lower()
        self._values[key] = value
        self.writes += 1
        if key == "control:outdoor":
            prefix = "control:outdoor_" if value else "control:indoor_"
            for name in ("euler_angle_max", "control_vz_max", "control_yaw"):
                self._values[f"control:{name}"] = self._values[prefix + name]
        return True

    def dump(self) -> str:
        """The configuration as the drone sends it on TCP 5559: ``key = value`` lines, NUL-ended."""
        lines = [f"{k} = {format_value(KEYS[k].kind, v)}" for k, v in self._values.items()]
        return "\n".join(lines) + "\n\0"

    # typed shortcuts the firmware reads every step
    @property
    def euler_angle_max_deg(self) -> float:
        return math.degrees(float(self._values["control:euler_angle_max"]))  # type: ignore[arg-type]

    @property
    def control_yaw_deg_s(self) -> float:
        return math.degrees(float(self._values["control:control_yaw"]))  # type: ignore[arg-type]

    @property
    def control_vz_max(self) -> float:
        return float(self._values["control:control_vz_max"])  # type: ignore[arg-type]

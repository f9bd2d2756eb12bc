"""Configuration: the drone's settings (spec 4.8 defaults) and our own, loaded from YAML.

``DroneConfig`` holds values of the drone's configuration store; its defaults are the
firmware's (SDK 1.8 ``config_keys.h``), each field knows its key ``section:name`` and
formats its value as the drone expects (``%f`` floats, ``%d`` ints, ``TRUE``/``FALSE``).
The simulator starts from ``DroneConfig()`` and applies AT*CONFIG with ``apply``.

``GcsConfig`` is the ground station's own configuration (address, ports, cadence,
timeouts) plus ``drone``, the settings sent to the drone at start-up. ``load_gcs_config``
reads it from YAML; every problem is reported as ``path:line: message``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from ardrone_gcs.errors import ATError, UserFileError
from ardrone_gcs.yamlfile import YamlDoc, load_yaml, parse_yaml

#: navdata option bits for general:navdata_options (bit n = option tag n)
NAVDATA_OPTION_DEMO = 1 << 0
NAVDATA_OPTION_TIME = 1 << 1
NAVDATA_OPTION_VISION_DETECT = 1 << 16


def _key(key: str, default: Any, *, read_only: bool = False, check: Callable[[Any], str | None]
         | None = None) -> Any:
    return field(default=default, metadata={"key": key, "read_only": read_only, "check": check})


def _positive_max(limit: float) -> Callable[[Any], str | None]:
    return lambda v: None if 0 < v <= limit else f"must be > 0 and <= {limit}"


def _between(lo: int, hi: int) -> Callable[[Any], str | None]:
    return lambda v: None if lo <= v <= hi else f"must be {lo}..{hi}"


@dataclass(frozen=True)
class DroneConfig:
    """The drone's configuration values; defaults are the firmware's (spec 4.8)."""

    navdata_demo: bool = _key("general:navdata_demo", False)
    navdata_options: int = _key("general:navdata_options", NAVDATA_OPTION_DEMO | NAVDATA_OPTION_VISION_DETECT,
                                check=_between(0, 2**32 - 1))
    com_watchdog: int = _key("general:com_watchdog", 2, check=_between(1, 60))
    video_enable: bool = _key("general:video_enable", True)
    vision_enable: bool = _key("general:vision_enable", True)
    vbat_min: int = _key("general:vbat_min", 9000, read_only=True)
    euler_angle_max: float = _key("control:euler_angle_max", 0.2094395, check=_positive_max(0.52))
    control_vz_max: float = _key("control:control_vz_max", 700.0, check=_positive_max(2000.0))
    control_yaw: float = _key("control:control_yaw", 1.7453293, check=_positive_max(6.11))
    altitude_max: int = _key("control:altitude_max", 3000, check=_between(100, 100_000))
    altitude_min: int = _key("control:altitude_min", 50, check=_between(0, 100_000))
    outdoor: bool = _key("control:outdoor", False)
    flight_without_shell: bool = _key("control:flight_without_shell", False)
    control_iphone_tilt: float = _key("control:control_iphone_tilt", 0.3490659)
    indoor_euler_angle_max: float = _key("control:indoor_euler_angle_max", 0.2094395,
                                         check=_positive_max(0.52))
    indoor_control_vz_max: float = _key("control:indoor_control_vz_max", 700.0,
                                        check=_positive_max(2000.0))
    indoor_control_yaw: float = _key("control:indoor_control_yaw", 1.7453293, check=_positive_max(6.11))
    outdoor_euler_angle_max: float = _key("control:outdoor_euler_angle_max", 0.3490659,
                                          check=_positive_max(0.52))
    outdoor_control_vz_max: float = _key("control:outdoor_control_vz_max", 1000.0,
                                         check=_positive_max(2000.0))
    outdoor_control_yaw: float = _key("control:outdoor_control_yaw", 3.4906585,
                                      check=_positive_max(6.11))
    flight_anim: str = _key("control:flight_anim", "0,0")
    flying_mode: int = _key("control:flying_mode", 0, check=_between(0, 1))
    video_codec: int = _key("video:video_codec", 32)
    video_channel: int = _key("video:video_channel", 0, check=_between(0, 3))
    bitrate_ctrl_mode: int = _key("video:bitrate_ctrl_mode", 0, check=_between(0, 2))
    bitrate: int = _key("video:bitrate", 0)
    camif_fps: int = _key("video:camif_fps", 15, read_only=True)
    leds_anim: str = _key("leds:leds_anim", "0,0,0")
    detect_type: int = _key("detect:detect_type", 3)
    ultrasound_freq: int = _key("pic:ultrasound_freq", 8)
    application_id: str = _key("custom:application_id", "00000000")
    profile_id: str = _key("custom:profile_id", "00000000")
    session_id: str = _key("custom:session_id", "00000000")

    @staticmethod
    def key_of(name: str) -> str:
        """The drone's key ``section:name`` of field ``name``."""
        return _FIELDS[name].metadata["key"]

    def value_text(self, name: str) -> str:
        """Field ``name`` as the drone writes it: TRUE/FALSE, %d, %f or the string."""
        return format_value(getattr(self, name))

    def items(self) -> list[tuple[str, str]]:
        """Every (key, value text) pair, in field order."""
        return [(f.metadata["key"], self.value_text(f.name)) for f in dataclasses.fields(self)]

    def changes(self, base: "DroneConfig | None" = None) -> list[tuple[str, str]]:
        """(key, value text) of the writable fields that differ from ``base`` (the defaults)."""
        base = base or DroneConfig()
        return [(f.metadata["key"], self.value_text(f.name)) for f in dataclasses.fields(self)
                if not f.metadata["read_only"] and getattr(self, f.name) != getattr(base, f.name)]

    def apply(self, key: str, text: str) -> "DroneConfig":
        """The configuration after an AT*CONFIG of ``key`` to ``text`` (ATError if refused)."""
        name = _BY_KEY.get(key)
        if name is None:
            raise ATError(f"unknown configuration key {key!r}")
        f = _FIELDS[name]
        if f.metadata["read_only"]:
            raise ATError(f"configuration key {key!r} is read-only")
        value = parse_value(text, type(f.default))
        check = f.metadata["check"]
        if check is not None and (problem := check(value)) is not None:
            raise ATError(f"{key} = {text!r}: {problem}")
        return dataclasses.replace(self, **{name: value})

    def dump(self) -> str:
        """The configuration dump of the control port: ``section:name = value`` lines."""
        return "".join(f"{k} = {v}\n" for k, v in self.items())


_FIELDS = {f.name: f for f in dataclasses.fields(DroneConfig)}
_BY_KEY = {f.metadata["key"]: f.name for f in _FIELDS.values()}


def format_value(value: Any) -> str:
    """A config value as the drone's text: TRUE/FALSE, %d, %f, or the string itself."""
    if isinstance(value, bool):
        return "TRUE" if value else "FALSE"
    if isinstance(value, int):
        return "%d" % value
    if isinstance(value, float):
        return "%f" % value
    return str(value)


def parse_value(text: str, kind: type) -> Any:
    """The drone's reading of a config text as ``kind`` (bool, int, float, str); ATError if not."""
    try:
        if kind is bool:
            if text.upper() not in ("TRUE", "FALSE"):
                raise ValueError(text)
            return text.upper() == "TRUE"
        if kind is int:
            return int(text, 10)
        if kind is float:
            value = float(text)
            if value != value or value in (float("inf"), float("-inf")):
                raise ValueError(text)
            return value
    except ValueError:
        raise ATError(f"{text!r} is not a valid {kind.__name__} configuration value") from None
    return text


@dataclass(frozen=True)
class GcsConfig:
    """The ground station's own settings and the drone settings it sends at start-up."""

    drone_address: str = "192.168.1.1"       # the AR.Drone's own Wi-Fi address
    bind_address: str = "0.0.0.0"            # local address the link binds
    navdata_port: int = 5554
    video_port: int = 5555
    at_port: int = 5556
    control_port: int = 5559
    bind_equal_ports: bool = True            # bind 5554/5555/5556 locally, as the SDK does
    command_period_s: float = 0.030          # AT*REF + AT*PCMD cadence (20-30 ms)
    navdata_trigger_s: float = 1.0           # resend the navdata trigger after this silence
    video_trigger_s: float = 1.0             # resend the video trigger after this silence
    navdata_silence_s: float = 1.0           # no valid navdata this long: link reported lost
    config_ack_timeout_s: float = 1.0        # wait for the ACK bit per AT*CONFIG attempt
    config_retries: int = 10                 # attempts per AT*CONFIG (SDK: 10)
    session_id: str = "00000000"             # AT*CONFIG_IDS
    user_id: str = "00000000"
    application_id: str = "00000000"
    drone: DroneConfig = field(default_factory=lambda: DroneConfig(
        navdata_demo=True,
        navdata_options=NAVDATA_OPTION_DEMO | NAVDATA_OPTION_TIME | NAVDATA_OPTION_VISION_DETECT,
        video_channel=1))                    # bottom camera: it sees the floor tags

    def startup_settings(self) -> list[tuple[str, str]]:
        """(key, value) to send after bootstrap: navdata_demo first, then every other change."""
        first = ("general:navdata_demo", self.drone.value_text("navdata_demo"))
        return [first] + [kv for kv in self.drone.changes() if kv[0] != first[0]]


_GCS_CHECKS: dict[str, Callable[[Any], str | None]] = {
    "navdata_port": _between(1, 65535), "video_port": _between(1, 65535),
    "at_port": _between(1, 65535), "control_port": _between(1, 65535),
    "command_period_s": lambda v: None if 0.02 <= v <= 0.03 else "must be 0.02..0.03 s (the AT cadence)",
    "navdata_trigger_s": _positive_max(10.0), "video_trigger_s": _positive_max(10.0),
    "navdata_silence_s": _positive_max(10.0), "config_ack_timeout_s": _positive_max(10.0),
    "config_retries": _between(1, 100),
}


def _type_problem(value: Any, kind: type) -> str | None:
    if kind is bool:
        return None if isinstance(value, bool) else "must be true or false"
    if kind is int:
        return None if isinstance(value, int) and not isinstance(value, bool) else "must be an integer"
    if kind is float:
        ok = isinstance(value, (int, float)) and not isinstance(value, bool)
        return None if ok and value == value and abs(value) != float("inf") else "must be a number"
    if kind is str:
        if not isinstance(value, str):
            return "must be a string"
        if len(value) > 128 or any(c in value for c in '"\r\n') or not value.isascii():
            return "must be ASCII, at most 128 characters, without quotes or line breaks"
    return None


def _load_section(doc: YamlDoc, defaults: Any, where: tuple[Any, ...], checks: dict[str, Any],
                  problems: list[tuple[int | None, str]]) -> Any:
    """``defaults`` with the values of the mapping at ``where``; problems are collected."""
    cls = type(defaults)
    data = doc.data
    for k in where:
        data = data[k]
    prefix = ".".join(str(k) for k in where)
    if not isinstance(data, dict):
        problems.append((doc.line(*where), f"{prefix or 'the file'} must be a mapping of settings"))
        return defaults
    fields = {f.name: f for f in dataclasses.fields(cls)}
    values: dict[str, Any] = {}
    for key, value in data.items():
        label = f"{prefix}.{key}" if prefix else str(key)
        line = doc.line(*where, key)
        f = fields.get(key) if isinstance(key, str) else None
        if f is None:
            problems.append((line, f"unknown key '{label}' (known: {', '.join(fields)})"))
            continue
        if f.name == "drone" and cls is GcsConfig:
            values["drone"] = _load_section(doc, defaults.drone, where + (key,), {}, problems)
            continue
        kind = type(getattr(defaults, f.name))
        problem = _type_problem(value, kind)
        check = checks.get(f.name) or f.metadata.get("check")
        if problem is None and check is not None:
            problem = check(value)
        if problem is None and f.metadata.get("read_only"):
            problem = "is read-only on the drone"
        if problem is not None:
            problems.append((line, f"'{label}' {problem} (got {value!r})"))
            continue
        values[f.name] = float(value) if kind is float else value
    return dataclasses.replace(defaults, **values)


def gcs_config_from_doc(doc: YamlDoc) -> GcsConfig:
    """A GcsConfig from a parsed YAML document; UserFileError listing every problem."""
    if doc.data is None:
        return GcsConfig()
    problems: list[tuple[int | None, str]] = []
    config = _load_section(doc, GcsConfig(), (), _GCS_CHECKS, problems)
    if not problems and config.drone.altitude_min >= config.drone.altitude_max:
        problems.append((doc.line("drone", "altitude_min"),
                         "'drone.altitude_min' must be below 'drone.altitude_max'"))
    if problems:
        raise UserFileError(doc.path, problems)
    return config


def load_gcs_config(path: str | Path) -> GcsConfig:
    """Read the ground station's configuration YAML (unknown keys and wrong types are errors)."""
    return gcs_config_from_doc(load_yaml(path))


def parse_gcs_config(text: str, path: str = "<string>") -> GcsConfig:
    """The same as ``load_gcs_config`` from YAML text."""
    return gcs_config_from_doc(parse_yaml(text, path))

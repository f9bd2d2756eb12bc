"""The station's one configuration: ``StationConfig`` and its typed sections, loaded once from YAML.

``DroneConfig`` holds values of the drone's configuration store; its defaults are the
firmware's (SDK 1.8 ``config_keys.h``), each field knows its key ``section:name`` and
formats its value as the drone expects (``%f`` floats, ``%d`` ints, ``TRUE``/``FALSE``).
The simulator starts from ``DroneConfig()`` and applies AT*CONFIG with ``apply``.

``StationConfig`` is the whole station: ``drone`` (the settings sent at bring-up with the ACK
handshake), ``link``, ``estimator``, ``autopilot`` (a preset plus overrides), ``failsafes``,
``camera`` and ``ui``. It is read once (``resolve_station_config``: ``--config FILE``, else
``$ARDRONE_GCS_CONFIG``, else the per-user file, else the defaults) and passed down;
``default_text()`` is the whole default file with one comment per key. Every problem of a file is
reported as ``path:line: message``, all at once.
"""

from __future__ import annotations

import ast
import dataclasses
import inspect
import io
import math
import os
import textwrap
import tokenize
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from ardrone_gcs.autopilot.config import FAILSAFE_ACTIONS, AutopilotConfig
from ardrone_gcs.errors import ATError, UserFileError
from ardrone_gcs.protocol.wire import AT_PORT, CONTROL_PORT, DRONE_ADDRESS, NAVDATA_PORT, VIDEO_PORT
from ardrone_gcs.yamlfile import YamlDoc, load_yaml, parse_yaml

#: navdata option bits for general:navdata_options (bit n = option tag n)
NAVDATA_OPTION_DEMO = 1 << 0
NAVDATA_OPTION_TIME = 1 << 1
NAVDATA_OPTION_VISION_DETECT = 1 << 16


def _key(key: str, default: Any, *, read_only: bool = False, check: Callable[[Any], str | None]
         | None = None, doc: str = "") -> Any:
    return field(default=default, metadata={"key": key, "read_only": read_only, "check": check,
                                            "doc": doc})


def _positive_max(limit: float) -> Callable[[Any], str | None]:
    return lambda v: None if 0 < v <= limit else f"must be > 0 and <= {limit}"


def _between(lo: int, hi: int) -> Callable[[Any], str | None]:
    return lambda v: None if lo <= v <= hi else f"must be {lo}..{hi}"


@dataclass(frozen=True)
class DroneConfig:
    """The drone's configuration values; defaults are the firmware's (spec 4.8)."""

    navdata_demo: bool = _key("general:navdata_demo", False,
                              doc="TRUE: the reduced navdata (demo option, 15 Hz) instead of the full set")
    navdata_options: int = _key("general:navdata_options", NAVDATA_OPTION_DEMO | NAVDATA_OPTION_VISION_DETECT,
                                check=_between(0, 2**32 - 1),
                                doc="bit mask: navdata option n is sent when bit n is set")
    com_watchdog: int = _key("general:com_watchdog", 2, check=_between(1, 60),
                             doc="s: the drone's watchdog when no AT command arrives")
    video_enable: bool = _key("general:video_enable", True, doc="the video stream on or off")
    vision_enable: bool = _key("general:vision_enable", True,
                               doc="the drone's own vision (optical flow) on or off")
    vbat_min: int = _key("general:vbat_min", 9000, read_only=True,
                         doc="mV: the battery voltage at which the drone lands (read-only)")
    euler_angle_max: float = _key("control:euler_angle_max", 0.2094395, check=_positive_max(0.52),
                                  doc="rad: the largest tilt (roll, pitch) at command 1.0")
    control_vz_max: float = _key("control:control_vz_max", 700.0, check=_positive_max(2000.0),
                                 doc="mm/s: the climb rate at gaz 1.0")
    control_yaw: float = _key("control:control_yaw", 1.7453293, check=_positive_max(6.11),
                              doc="rad/s: the yaw rate at yaw command 1.0")
    altitude_max: int = _key("control:altitude_max", 3000, check=_between(100, 100_000),
                             doc="mm: the drone climbs no higher")
    altitude_min: int = _key("control:altitude_min", 50, check=_between(0, 100_000),
                             doc="mm: the drone descends no lower")
    outdoor: bool = _key("control:outdoor", False,
                         doc="TRUE: the outdoor settings (faster, stronger)")
    flight_without_shell: bool = _key("control:flight_without_shell", False,
                                      doc="TRUE: flying with the outdoor hull (no indoor shell)")
    control_iphone_tilt: float = _key("control:control_iphone_tilt", 0.3490659,
                                      doc="rad: the iPhone tilt at full command (unused here)")
    indoor_euler_angle_max: float = _key("control:indoor_euler_angle_max", 0.2094395,
                                         check=_positive_max(0.52),
                                         doc="rad: euler_angle_max while indoor")
    indoor_control_vz_max: float = _key("control:indoor_control_vz_max", 700.0,
                                        check=_positive_max(2000.0),
                                        doc="mm/s: control_vz_max while indoor")
    indoor_control_yaw: float = _key("control:indoor_control_yaw", 1.7453293, check=_positive_max(6.11),
                                     doc="rad/s: control_yaw while indoor")
    outdoor_euler_angle_max: float = _key("control:outdoor_euler_angle_max", 0.3490659,
                                          check=_positive_max(0.52),
                                          doc="rad: euler_angle_max while outdoor")
    outdoor_control_vz_max: float = _key("control:outdoor_control_vz_max", 1000.0,
                                         check=_positive_max(2000.0),
                                         doc="mm/s: control_vz_max while outdoor")
    outdoor_control_yaw: float = _key("control:outdoor_control_yaw", 3.4906585,
                                      check=_positive_max(6.11),
                                      doc="rad/s: control_yaw while outdoor")
    flight_anim: str = _key("control:flight_anim", "0,0", doc="animation number,duration ms")
    flying_mode: int = _key("control:flying_mode", 0, check=_between(0, 1),
                            doc="0: free flight, 1: hover on a roundel")
    video_codec: int = _key("video:video_codec", 32, doc="the video codec number (32: UVLC)")
    video_channel: int = _key("video:video_channel", 0, check=_between(0, 3),
                              doc="0: front camera, 1: bottom camera (it sees the floor tags), 2, 3: both")
    bitrate_ctrl_mode: int = _key("video:bitrate_ctrl_mode", 0, check=_between(0, 2),
                                  doc="0: the drone's bit rate control, 1: none, 2: manual")
    bitrate: int = _key("video:bitrate", 0, doc="kbit/s with the manual bit rate control")
    camif_fps: int = _key("video:camif_fps", 15, read_only=True,
                          doc="pictures per second of the camera (read-only)")
    leds_anim: str = _key("leds:leds_anim", "0,0,0",
                          doc="animation number,frequency Hz as float bits,duration s")
    detect_type: int = _key("detect:detect_type", 3,
                            doc="the drone's own tag detection type (3: none)")
    ultrasound_freq: int = _key("pic:ultrasound_freq", 8,
                                doc="the ultrasound frequency (7: 22.22 Hz, 8: 25 Hz)")
    application_id: str = _key("custom:application_id", "00000000",
                               doc="the application id (8 hex digits)")
    profile_id: str = _key("custom:profile_id", "00000000",
                           doc="the user profile id (8 hex digits)")
    session_id: str = _key("custom:session_id", "00000000", doc="the session id (8 hex digits)")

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




# ---- the station's configuration --------------------------------------------------------------

#: navdata silent this long = the link is lost: the sender stops repeating motions (hover), the
#: estimator's fix says link_ok False (the navdata_lost failsafe), the pre-flight checklist and
#: the status line say so. One value, used everywhere (``link.navdata_silence_s`` sets it).
LINK_LOST_S = 0.5
#: the presets of the autopilot section: the station's tuned numbers, or the seed's own (chapter 5)
AUTOPILOT_PRESETS = ("default", "seed")
#: where a per-user configuration is looked for (``$XDG_CONFIG_HOME`` or ~/.config)
USER_CONFIG_NAME = "ardrone-gcs/config.yaml"
#: the environment variable naming a configuration file ("" = the built-in defaults)
CONFIG_ENV = "ARDRONE_GCS_CONFIG"


#: the drone settings that bound a flight, always sent at bring-up and read back (spec 4.8)
ENVELOPE_KEYS = ("outdoor", "flight_without_shell", "euler_angle_max", "control_vz_max",
                 "control_yaw", "altitude_max")


def station_drone() -> DroneConfig:
    """The drone settings the station sends at bring-up (the firmware's, where not listed)."""
    return DroneConfig(
        navdata_demo=True,
        navdata_options=NAVDATA_OPTION_DEMO | NAVDATA_OPTION_TIME | NAVDATA_OPTION_VISION_DETECT,
        video_channel=1)                    # bottom camera: it sees the floor tags


def _ports(v: Any) -> str | None:
    return None if 1 <= v <= 65535 else "must be 1..65535"


def _range(lo: float, hi: float, unit: str = "") -> Callable[[Any], str | None]:
    return lambda v: None if lo <= v <= hi else f"must be {lo}..{hi}{unit}"


def _check(fn: Callable[[Any], str | None], doc: str, default: Any) -> Any:
    return field(default=default, metadata={"check": fn, "doc": doc})


@dataclass(frozen=True)
class LinkConfig:
    """The link to the drone: where it is, the ports, the command cadence, the timeouts."""

    address: str = DRONE_ADDRESS             # the drone's address (the AR.Drone's own Wi-Fi address)
    bind_address: str = "0.0.0.0"            # local address the link binds
    navdata_port: int = _check(_ports, "UDP port of the navdata", NAVDATA_PORT)
    video_port: int = _check(_ports, "UDP port of the video", VIDEO_PORT)
    at_port: int = _check(_ports, "UDP port of the AT commands", AT_PORT)
    control_port: int = _check(_ports, "TCP port of the configuration dump", CONTROL_PORT)
    bind_equal_ports: bool = True            # bind the same port numbers locally, as the SDK does
    command_period_s: float = _check(
        lambda v: None if 0.02 <= v <= 0.03 else "must be 0.02..0.03 s (the AT cadence)",
        "s: AT*REF + AT*PCMD cadence (20-30 ms)", 0.030)
    navdata_trigger_s: float = _check(_positive_max(10.0), "s: resend the navdata trigger after "
                                      "this silence", 1.0)
    video_trigger_s: float = _check(_positive_max(10.0), "s: resend the video trigger after this "
                                    "silence", 1.0)
    navdata_silence_s: float = _check(_positive_max(10.0), "s: no valid navdata this long = the "
                                      "link is lost (hover, navdata_lost failsafe, checklist)",
                                      LINK_LOST_S)
    bringup_s: float = _check(_positive_max(600.0), "s: no navdata at all this long after "
                              "start: the status says 'no answer' (the drone is given its time)",
                              5.0)
    config_ack_timeout_s: float = _check(_positive_max(10.0), "s: wait this long for the ACK "
                                         "bit of an AT*CONFIG before sending it again", 0.5)
    config_retries: int = _check(_between(1, 100), "attempts per AT*CONFIG (SDK: 10)", 10)
    emergency_hold_s: float = _check(_positive_max(10.0), "s: keep the emergency bit at most "
                                     "this long while the drone does not confirm it", 2.0)
    session_id: str = "00000000"             # AT*CONFIG_IDS session id (8 hex digits)
    user_id: str = "00000000"                # AT*CONFIG_IDS user id (8 hex digits)
    application_id: str = "00000000"         # AT*CONFIG_IDS application id (8 hex digits)


@dataclass(frozen=True, slots=True)
class EstimatorConfig:
    """Noise model and limits of the position filter (defaults suit the AR.Drone 1.0)."""

    velocity_sigma_mm_s: float = 25.0      # odometry velocity noise (white)
    heading_walk_deg_sqrt_s: float = 0.6   # random walk of the heading offset b
    scale_walk_per_sqrt_s: float = 0.002   # random walk of the odometry scale k
    initial_scale: float = 1.15            # the odometry scale k before any fix: the seed saw
                                           # 1.5 m read as 1.3 m (thesis 2.2), 1/0.87 (1.0 up to
                                           # issue 17, the scale then learnt from nothing)
    initial_scale_sigma: float = 0.10      # its one-sigma uncertainty
    fix_xy_floor_mm: float = 8.0           # tilt/altitude errors the pixel noise does not show
    fix_yaw_floor_deg: float = 0.4         # deg: the same for the fix's heading
    pixel_sigma: float = 0.5               # px: noise of a circle centre in the picture
    gate: float = 30.0                     # Mahalanobis d^2 above which a fix is refused
    reanchor_after: int = 8                # consecutive refusals that re-anchor on the tags
    history_s: float = 2.0                 # s: how late a picture may be
    max_step_s: float = 0.5                # s: longer navdata gaps: integrated, but with ...
    gap_velocity_sigma_mm_s: float = 400.0  # ... this velocity noise
    link_timeout_s: float = LINK_LOST_S    # s: set from link.navdata_silence_s (not a file key)
    extrapolate_s: float = 0.2             # s: current(now) predicts this far past the last navdata
    navdata_latency_s: float = 0.0         # s: a navdata received at t was measured at t - this
    moved_after: int = 4                   # disagreeing sightings in a row that make a tag "moved"
    moved_window_s: float = 15.0           # s: ... while another tag agreed this recently
    moved_agree_mm: float = 60.0           # a fix "agrees" when it moves the estimate less than this
    moved_spread_mm: float = 80.0          # the disagreeing sightings must agree with each other
    map_sigma_mm: float = 40.0             # survey flights map new tags only while this sure of x, y
    map_sigma_deg: float = 2.0             # deg: ... and of the heading
    #: the drone's optical flow has a slowly wandering bias (sim/sensors.py; the real drone's
    #: hover drifts): two more states, the bias (forward, right) of the reported velocity
    initial_bias_sigma_mm_s: float = 20.0  # mm/s: its one-sigma before any fix
    bias_walk_mm_s_sqrt_s: float = 5.0     # mm/s/sqrt(s): its random walk


@dataclass(frozen=True)
class AutopilotSection:
    """The autopilot: a preset (``default`` or ``seed``) and overrides of its numbers."""

    preset: str = _check(lambda v: None if v in AUTOPILOT_PRESETS else
                         f"must be one of {', '.join(AUTOPILOT_PRESETS)}",
                         "default: the station's tuned numbers; seed: the seed's own (chapter 5)",
                         "default")
    overrides: tuple[tuple[str, Any], ...] = ()     # (AutopilotConfig field, value), in file order

    def resolve(self) -> AutopilotConfig:
        """The AutopilotConfig of the preset with the overrides applied (failsafes not yet)."""
        base = AutopilotConfig().seed() if self.preset == "seed" else AutopilotConfig()
        return dataclasses.replace(base, **dict(self.overrides))


def _action(default: str) -> Any:
    return _check(lambda v: None if v in FAILSAFE_ACTIONS else
                  f"must be one of {', '.join(FAILSAFE_ACTIONS)}",
                  "land | hover_land (hover, then land after land_after_s) | return", default)


_AP = AutopilotConfig()


@dataclass(frozen=True)
class BatteryLowFailsafe:
    """battery_low: the battery is below ``below_pct`` (no take-off either)."""

    action: str = _action(_AP.battery_low_action)
    below_pct: int = _check(_between(0, 100), "%: the battery level that counts as low",
                            _AP.battery_low_pct)
    land_after_s: float = _check(_range(0.0, 600.0, " s"), "s: with hover_land, hover this long",
                                 _AP.battery_land_s)


@dataclass(frozen=True)
class NavdataLostFailsafe:
    """navdata_lost: no navdata for link.navdata_silence_s."""

    action: str = _action(_AP.navdata_lost_action)
    land_after_s: float = _check(_range(0.0, 600.0, " s"), "s: still lost this long: land",
                                 _AP.link_land_s)


@dataclass(frozen=True)
class NoFixFailsafe:
    """no_fix: flying and no tag fix yet."""

    action: str = _action(_AP.no_fix_action)
    land_after_s: float = _check(_range(0.0, 600.0, " s"), "s: in the air this long without a "
                                 "fix: land", _AP.no_fix_land_s)


@dataclass(frozen=True)
class FixStaleFailsafe:
    """fix_stale: the last tag fix is older than ``stale_s``."""

    action: str = _action(_AP.fix_stale_action)
    stale_s: float = _check(_range(0.0, 600.0, " s"), "s: a fix older than this is stale",
                            _AP.fix_stale_s)
    fresh_s: float = _check(_range(0.0, 600.0, " s"), "s: resume once a fix is this recent",
                            _AP.fix_fresh_s)
    land_after_s: float = _check(_range(0.0, 600.0, " s"), "s: stale this long: land",
                                 _AP.stale_land_s)


@dataclass(frozen=True)
class GeofenceFailsafe:
    """geofence: the position is outside the tag table's area by more than ``margin_mm``."""

    action: str = _action(_AP.geofence_action)
    margin_mm: float = _check(_range(0.0, 100_000.0, " mm"), "mm: allowed outside the tag "
                              "table's area", _AP.geofence_margin_mm)
    land_after_s: float = _check(_range(0.0, 600.0, " s"), "s: outside this long: land",
                                 _AP.geofence_land_s)


@dataclass(frozen=True)
class FailsafesConfig:
    """One entry per failsafe: its ``action`` and its thresholds (emergency is not configurable)."""

    battery_low: BatteryLowFailsafe = field(default_factory=BatteryLowFailsafe)
    navdata_lost: NavdataLostFailsafe = field(default_factory=NavdataLostFailsafe)
    no_fix: NoFixFailsafe = field(default_factory=NoFixFailsafe)
    fix_stale: FixStaleFailsafe = field(default_factory=FixStaleFailsafe)
    geofence: GeofenceFailsafe = field(default_factory=GeofenceFailsafe)

    def autopilot_fields(self) -> dict[str, Any]:
        """The AutopilotConfig fields these entries set."""
        b, n, f, s, g = self.battery_low, self.navdata_lost, self.no_fix, self.fix_stale, self.geofence
        return dict(battery_low_action=b.action, battery_low_pct=b.below_pct,
                    battery_land_s=b.land_after_s, navdata_lost_action=n.action,
                    link_land_s=n.land_after_s, no_fix_action=f.action,
                    no_fix_land_s=f.land_after_s, fix_stale_action=s.action,
                    fix_stale_s=s.stale_s, fix_fresh_s=s.fresh_s, stale_land_s=s.land_after_s,
                    geofence_action=g.action, geofence_margin_mm=g.margin_mm,
                    geofence_land_s=g.land_after_s)


#: AutopilotConfig fields set by the failsafes section (not keys of the autopilot section)
FAILSAFE_FIELDS = frozenset(FailsafesConfig().autopilot_fields())

# the bottom camera's pinhole (the numbers of cameramodel.py): 176x144 pixels, 51.62 x 43.18 deg
# field of view. cameramodel.CameraModel.from_config reads this section; views 0 (no calibration)
# gives cameramodel.NOMINAL, the lens the simulator flies by default (k1 -0.10 ...)
_CAM_W, _CAM_H = 176, 144
_CAM_FX = (_CAM_W / 2) / math.tan(math.radians(51.62) / 2)
_CAM_FY = (_CAM_H / 2) / math.tan(math.radians(43.18) / 2)


@dataclass(frozen=True)
class CameraConfig:
    """The bottom camera model the tag fix uses (plain data; views 0 = the default model,
    ``cameramodel.NOMINAL``; a calibration's values otherwise)."""

    width: int = _check(_between(16, 4096), "px: picture width", _CAM_W)
    height: int = _check(_between(16, 4096), "px: picture height", _CAM_H)
    fx: float = _check(_positive_max(100_000.0), "px: focal length along x", _CAM_FX)
    fy: float = _check(_positive_max(100_000.0), "px: focal length along y", _CAM_FY)
    cx: float = (_CAM_W - 1) / 2             # px: optical centre, x (OpenCV pixel centres)
    cy: float = (_CAM_H - 1) / 2             # px: optical centre, y
    k1: float = 0.0                          # radial distortion, r^2 term (OpenCV model)
    k2: float = 0.0                          # radial distortion, r^4 term
    p1: float = 0.0                          # tangential distortion
    p2: float = 0.0                          # tangential distortion
    k3: float = 0.0                          # radial distortion, r^6 term
    rms_px: float = 0.0                      # px: reprojection RMS of the calibration (0: none)
    views: int = _check(_between(0, 100_000), "pictures the calibration used (0: the default, "
                        "uncalibrated model)", 0)


@dataclass(frozen=True)
class UiConfig:
    """The pilot's station: the pre-flight checklist, the manual dead-man, what the screens keep."""

    takeoff_battery_pct: int = _check(_between(0, 100), "%: no autopilot start below this", 30)
    video_silence_s: float = _check(_positive_max(60.0), "s: no picture this long: video "
                                    "stopped", 1.5)
    tag_recent_s: float = _check(_positive_max(60.0), "s: 'a tag in view' = a sighting this "
                                 "recent", 1.0)
    deadman_s: float = _check(_positive_max(10.0), "s: a manual motion not renewed in time "
                              "falls back to hover", 0.35)
    poll_s: float = _check(_range(0.02, 1.0, " s"), "s: the TUI reads a snapshot this often", 0.2)
    trail_len: int = _check(_between(1, 100_000), "points of the map's trails", 600)
    trail_every_s: float = _check(_positive_max(60.0), "s: one trail point this often", 0.2)
    event_len: int = _check(_between(1, 100_000), "events kept in the log panel", 200)
    sightings_len: int = _check(_between(1, 1000), "sightings kept in the tags panel", 6)


@dataclass(frozen=True)
class StationConfig:
    """The whole station's configuration: one typed section per part."""

    drone: DroneConfig = field(default_factory=station_drone)
    link: LinkConfig = field(default_factory=LinkConfig)
    estimator: EstimatorConfig = field(default_factory=EstimatorConfig)
    autopilot: AutopilotSection = field(default_factory=AutopilotSection)
    failsafes: FailsafesConfig = field(default_factory=FailsafesConfig)
    camera: CameraConfig = field(default_factory=CameraConfig)
    ui: UiConfig = field(default_factory=UiConfig)
    source: str | None = field(default=None, compare=False)   # the file it came from, if any

    def autopilot_config(self) -> AutopilotConfig:
        """The autopilot's numbers: the preset, its overrides, then the failsafes' settings."""
        return dataclasses.replace(self.autopilot.resolve(), **self.failsafes.autopilot_fields())

    def estimator_config(self) -> EstimatorConfig:
        """The estimator's numbers, with the link-lost threshold of the link section."""
        return dataclasses.replace(self.estimator, link_timeout_s=self.link.navdata_silence_s)

    def startup_settings(self) -> list[tuple[str, str]]:
        """(key, value) to send after bootstrap: navdata_demo first, then every other change
        (``control:outdoor`` before the limits it selects)."""
        first = ("general:navdata_demo", self.drone.value_text("navdata_demo"))
        out = [first] + [kv for kv in self.drone.changes() if kv[0] != first[0]]
        # control:outdoor selects the indoor_/outdoor_ limits on the drone: it goes before them
        out.sort(key=lambda kv: 0 if kv[0] in (first[0], "control:outdoor") else 1)
        return out

    def expected_settings(self) -> list[tuple[str, str]]:
        """(key, value) the drone's dump must show: the start-up settings, then the flight
        envelope (``ENVELOPE_KEYS``) even where it is the firmware's default and so not sent
        (a drone keeps its settings across power cycles: another application's limits may
        still be set; the link then sends the ones that differ and reads the dump again)."""
        out = self.startup_settings()
        sent = {k for k, _ in out}
        out += [(DroneConfig.key_of(n), self.drone.value_text(n)) for n in ENVELOPE_KEYS
                if DroneConfig.key_of(n) not in sent]
        return out

    def with_address(self, address: str | None) -> "StationConfig":
        """The same configuration with the drone at ``address`` (None: unchanged)."""
        if address is None:
            return self
        return dataclasses.replace(self, link=dataclasses.replace(self.link, address=address))

    def with_preset(self, preset: str | None) -> "StationConfig":
        """The same configuration with the autopilot preset ``preset`` (None: unchanged)."""
        if preset is None:
            return self
        if preset not in AUTOPILOT_PRESETS:
            raise UserFileError.single("--autopilot", None, f"unknown preset {preset!r} "
                                       f"(known: {', '.join(AUTOPILOT_PRESETS)})")
        return dataclasses.replace(self, autopilot=dataclasses.replace(self.autopilot,
                                                                       preset=preset))


#: section name -> the fields a file may not set there, and why
_NOT_KEYS: dict[str, dict[str, str]] = {
    "estimator": {"link_timeout_s": "set link.navdata_silence_s (one link-lost threshold)"},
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


Problems = list[tuple[int | None, str]]
#: the bound of every number in a configuration file that has no range of its own (issue 15:
#: every numeric field is range-checked; 1e300 was accepted where a field's own check is missing)
NUMBER_LIMIT = 1e6


def _mapping_at(doc: YamlDoc, where: tuple[Any, ...], problems: Problems) -> dict[Any, Any] | None:
    data = doc.data
    for k in where:
        data = data[k]
    if data is None:
        return {}
    if not isinstance(data, dict):
        label = ".".join(str(k) for k in where) or "the file"
        problems.append((doc.line(*where), f"{label} must be a mapping of settings"))
        return None
    return data


def _value(doc: YamlDoc, where: tuple[Any, ...], key: str, value: Any, f: dataclasses.Field[Any],
           kind: type, problems: Problems) -> tuple[bool, Any]:
    """(ok, value) of one key: its type, its range check, read-only drone keys."""
    label = ".".join(str(k) for k in where + (key,))
    problem = _type_problem(value, kind)
    check = f.metadata.get("check")
    if problem is None and check is not None:
        problem = check(value)
    elif problem is None and kind in (int, float) and abs(value) > NUMBER_LIMIT:
        problem = f"must be within -{NUMBER_LIMIT:g}..{NUMBER_LIMIT:g}"   # no field means more
    if problem is None and f.metadata.get("read_only"):
        problem = "is read-only on the drone"
    if problem is not None:
        problems.append((doc.line(*where, key), f"'{label}' {problem} (got {value!r})"))
        return False, None
    return True, float(value) if kind is float else value


def _load_section(doc: YamlDoc, defaults: Any, where: tuple[Any, ...], problems: Problems) -> Any:
    """``defaults`` (a dataclass) with the values of the mapping at ``where``; nested sections
    recurse; every problem is collected."""
    data = _mapping_at(doc, where, problems)
    if data is None:
        return defaults
    fields = {f.name: f for f in dataclasses.fields(defaults) if f.name != "source"}
    refused = _NOT_KEYS.get(".".join(map(str, where)), {})
    values: dict[str, Any] = {}
    for key, value in data.items():
        label = ".".join(str(k) for k in where + (key,))
        f = fields.get(key) if isinstance(key, str) else None
        if isinstance(key, str) and key in refused:
            problems.append((doc.line(*where, key), f"'{label}' is not a key here: {refused[key]}"))
            continue
        if f is None:
            known = ", ".join(n for n in fields if n not in refused)
            problems.append((doc.line(*where, key), f"unknown key '{label}' (known: {known})"))
            continue
        current = getattr(defaults, f.name)
        if isinstance(current, AutopilotSection):
            values[f.name] = _load_autopilot(doc, where + (key,), problems)
        elif dataclasses.is_dataclass(current):
            values[f.name] = _load_section(doc, current, where + (key,), problems)
        else:
            ok, v = _value(doc, where, key, value, f, type(current), problems)
            if ok:
                values[f.name] = v
    return dataclasses.replace(defaults, **values)


_AP_FIELDS = {f.name: f for f in dataclasses.fields(AutopilotConfig)}


def _load_autopilot(doc: YamlDoc, where: tuple[Any, ...], problems: Problems) -> AutopilotSection:
    data = _mapping_at(doc, where, problems)
    if data is None:
        return AutopilotSection()
    preset = "default"
    overrides: list[tuple[str, Any]] = []
    preset_field = next(f for f in dataclasses.fields(AutopilotSection) if f.name == "preset")
    for key, value in data.items():
        label = ".".join(str(k) for k in where + (key,))
        if key == "preset":
            ok, v = _value(doc, where, key, value, preset_field, str, problems)
            preset = v if ok else preset
            continue
        if isinstance(key, str) and key in FAILSAFE_FIELDS:
            problems.append((doc.line(*where, key), f"'{label}' is set in the failsafes: section"))
            continue
        f = _AP_FIELDS.get(key) if isinstance(key, str) else None
        if f is None:
            problems.append((doc.line(*where, key), f"unknown key '{label}' (known: preset, "
                             f"{', '.join(n for n in _AP_FIELDS if n not in FAILSAFE_FIELDS)})"))
            continue
        ok, v = _value(doc, where, key, value, f, type(getattr(_AP, f.name)), problems)
        if ok:
            overrides.append((f.name, v))
    return AutopilotSection(preset=preset, overrides=tuple(overrides))


def station_config_from_doc(doc: YamlDoc) -> StationConfig:
    """A StationConfig from a parsed YAML document; UserFileError listing every problem."""
    if doc.data is None:
        return StationConfig(source=doc.path)
    problems: Problems = []
    config = _load_section(doc, StationConfig(), (), problems)
    d = config.drone
    if not problems and d.altitude_min >= d.altitude_max:
        problems.append((doc.line("drone", "altitude_min"),
                         "'drone.altitude_min' must be below 'drone.altitude_max'"))
    if not problems and config.link.navdata_silence_s <= config.link.command_period_s:
        problems.append((doc.line("link", "navdata_silence_s"),
                         "'link.navdata_silence_s' must exceed 'link.command_period_s'"))
    doc.fail_if(problems)                   # with every key written twice, sorted by line
    return dataclasses.replace(config, source=doc.path)


def load_station_config(path: str | Path) -> StationConfig:
    """Read the station's configuration YAML (unknown keys and wrong types are errors)."""
    return station_config_from_doc(load_yaml(path))


def parse_station_config(text: str, path: str = "<string>") -> StationConfig:
    """The same as ``load_station_config`` from YAML text."""
    return station_config_from_doc(parse_yaml(text, path))


def user_config_path() -> Path:
    """The per-user configuration file ($XDG_CONFIG_HOME/ardrone-gcs/config.yaml)."""
    base = os.environ.get("XDG_CONFIG_HOME") or str(Path.home() / ".config")
    return Path(base) / USER_CONFIG_NAME


def config_file(explicit: str | Path | None = None) -> Path | None:
    """Which file configures this run: ``--config``, else $ARDRONE_GCS_CONFIG (empty: none),
    else the per-user file if it exists, else None (the built-in defaults)."""
    if explicit:
        return Path(explicit)
    env = os.environ.get(CONFIG_ENV)
    if env is not None:
        return Path(env) if env.strip() else None
    user = user_config_path()
    return user if user.is_file() else None


def resolve_station_config(explicit: str | Path | None = None) -> StationConfig:
    """The run's configuration, read once (see ``config_file``); UserFileError if it is wrong."""
    path = config_file(explicit)
    return StationConfig() if path is None else load_station_config(path)


# ---- the default file ---------------------------------------------------------------------------

def field_docs(cls: type) -> dict[str, str]:
    """Each field's one-line description: its ``doc`` metadata, else its comment in the source
    (the comment on its line, and comment-only lines that continue it)."""
    docs: dict[str, str] = {}
    try:
        lines, _ = inspect.getsourcelines(cls)
    except (OSError, TypeError):
        lines = []
    comments: dict[int, str] = {}
    code_lines: set[int] = set()
    tree_body: list[ast.stmt] = []
    if lines:
        src = textwrap.dedent("".join(lines))
        for tok in tokenize.generate_tokens(io.StringIO(src).readline):
            if tok.type == tokenize.COMMENT:
                comments[tok.start[0]] = tok.string.lstrip("#").strip()
            elif tok.type not in (tokenize.NL, tokenize.NEWLINE, tokenize.INDENT,
                                  tokenize.DEDENT, tokenize.ENDMARKER):
                code_lines.add(tok.start[0])
        node = ast.parse(src).body[0]
        tree_body = node.body if isinstance(node, ast.ClassDef) else []
        split = src.splitlines()
    for i, stmt in enumerate(tree_body):
        if not (isinstance(stmt, ast.AnnAssign) and isinstance(stmt.target, ast.Name)):
            continue
        end = stmt.end_lineno or stmt.lineno
        texts = [comments[n] for n in range(stmt.lineno, end + 1) if n in comments]
        n = end + 1
        while n in comments and n not in code_lines and len(split[n - 1]) - \
                len(split[n - 1].lstrip()) > 8:
            texts.append(comments[n])
            n += 1
        docs[stmt.target.id] = " ".join(texts)
    for f in dataclasses.fields(cls):
        if f.metadata.get("doc"):
            docs[f.name] = f.metadata["doc"]
    return docs


def _yaml_scalar(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value + '"'
    return repr(value)


def _section_lines(obj: Any, indent: str, skip: frozenset[str] = frozenset(),
                   commented: bool = False) -> list[str]:
    """One ``key: value  # doc`` line per field (read-only drone keys commented out)."""
    out: list[str] = []
    docs = field_docs(type(obj))
    for f in dataclasses.fields(obj):
        if f.name in skip or f.name == "source":
            continue
        value = getattr(obj, f.name)
        if dataclasses.is_dataclass(value):
            out.append(f"{indent}{f.name}:  # {(type(value).__doc__ or '').splitlines()[0]}")
            out.extend(_section_lines(value, indent + "  "))
            continue
        mark = "# " if commented or f.metadata.get("read_only") else ""
        out.append(f"{indent}{mark}{f.name}: {_yaml_scalar(value)}  # {docs.get(f.name, '')}")
    return out


def config_text(config: StationConfig, *, title: str) -> str:
    """A configuration as a YAML file: every section, one comment per key.

    The autopilot section holds its preset; its numbers are written commented out (with the
    preset's values): uncomment a line to override it, so that a preset change still counts.
    """
    lines = [f"# {title}", "# ardrone-gcs configuration: --config FILE, $ARDRONE_GCS_CONFIG or "
             f"~/.config/{USER_CONFIG_NAME}", ""]
    sections = {f.name: getattr(config, f.name) for f in dataclasses.fields(config)
                if f.name != "source"}
    for name, value in sections.items():
        lines.append(f"{name}:  # {(type(value).__doc__ or '').splitlines()[0]}")
        if isinstance(value, AutopilotSection):
            docs = field_docs(AutopilotSection)
            lines.append(f"  preset: {_yaml_scalar(value.preset)}  # {docs['preset']}")
            shown = config.autopilot.resolve()
            set_here = dict(value.overrides)
            ap_docs = field_docs(AutopilotConfig)
            for f in dataclasses.fields(AutopilotConfig):
                if f.name in FAILSAFE_FIELDS:
                    continue
                mark = "" if f.name in set_here else "# "
                lines.append(f"  {mark}{f.name}: {_yaml_scalar(getattr(shown, f.name))}  "
                             f"# {ap_docs.get(f.name, '')}")
        elif isinstance(value, EstimatorConfig):
            lines.extend(_section_lines(value, "  ", skip=frozenset(_NOT_KEYS["estimator"])))
        else:
            lines.extend(_section_lines(value, "  "))
        lines.append("")
    return "\n".join(lines)


def default_text() -> str:
    """The whole default configuration file (``ardrone-gcs config --default``)."""
    return config_text(StationConfig(), title="the default configuration")

"""The frozen Snapshot: everything the UI (or a lockstep test) can see of a running Runtime."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ardrone_gcs.config import CameraConfig
from ardrone_gcs.messages import DroneCommand, Motion
from ardrone_gcs.position.current import CurrentData

if TYPE_CHECKING:
    from ardrone_gcs.link.profile import DroneProfile


@dataclass(frozen=True, slots=True)
class NavdataView:
    """The last navdata packet, summarised: drone mode, state flags, attitude, speeds."""

    sequence: int
    battery_pct: int
    control_state: str          # "LANDED", "FLYING", "HOVERING", "TRANS_TAKEOFF", ... or "?N"
    flags: tuple[str, ...]      # names of the NavdataState bits that are set
    emergency: bool
    flying: bool                # the FLY bit
    altitude_mm: int
    theta_deg: float            # pitch
    phi_deg: float              # roll
    psi_deg: float              # yaw as the drone reports it
    vx_mm_s: float
    vy_mm_s: float
    vz_mm_s: float
    age_s: float                # time since it arrived


@dataclass(frozen=True, slots=True)
class LinkView:
    """The health of the link: the link's own counters plus what the runtime measures."""

    connected: bool             # navdata arrived in the last ``silence_s``
    status: str                 # one line for a human: "ok", "no answer from 192.168.1.1 ..."
    navdata_hz: float           # navdata packets handled per second
    video_fps: float            # pictures the link decoded and published per second
    detect_fps: float           # pictures the runtime searched for tags per second
    navdata_loss_pct: float     # sequence gaps
    video_dropped: int          # pictures lost or skipped by the link
    latency_ms: float | None    # one-way excess delay, when the link measures it
    picture_age_s: float | None
    decode_ms: float | None     # the link's mean UVLC decode time
    commands: int               # AT commands sent so far
    errors: int                 # errors caught by the link's workers and the detector
    last_error: str | None = None


@dataclass(frozen=True, slots=True)
class AutopilotView:
    """The autopilot as the pilot sees it."""

    engaged: bool               # the operator's ON/OFF switch
    state: str                  # state-machine state ("-" when off)
    monitor: str                # the monitor's status line
    failsafes: tuple[str, ...]  # active failsafes
    command: str                # the command last sent to the drone, readable
    manual: Motion | None       # the pilot's manual motion while it is held, else None
    target: tuple[float, float] | None = None   # the destination it flies to (mm)
    distance_mm: float | None = None            # estimated distance to it


@dataclass(frozen=True, slots=True)
class WaypointView:
    """One waypoint of the plan and where the queue stands with it."""

    index: int
    x: float
    y: float
    z: float | None
    status: str                 # "reached", "current", "next" or "pending"


@dataclass(frozen=True, slots=True)
class PlanView:
    """The flight plan and its queue."""

    name: str
    path: str
    waypoints: tuple[WaypointView, ...]
    current: int | None         # index of the current destination
    next: int | None            # index of the one after it


@dataclass(frozen=True, slots=True)
class TableView:
    """The tag table: tag value -> position on the floor (mm)."""

    name: str
    path: str
    tags: tuple[tuple[int, float, float], ...]   # (value, x, y), sorted by value
    yaws: tuple[tuple[int, float], ...] = ()     # (value, yaw deg) of the tags laid rotated
    untrusted: tuple[int, ...] = ()              # tags found moved in this flight (not used)
    cover_mm: float = 0.0                        # a tag is in view at any heading within this of
                                                 # the drone, at the plan's altitude (map shading)


@dataclass(frozen=True, slots=True)
class SightingView:
    """A recent tag sighting, with its ASCII preview."""

    value: int
    rotation_deg: float
    center: tuple[float, float]
    confidence: float
    age_s: float
    known: bool                 # the value is in the tag table
    preview: tuple[str, ...]    # the ASCII preview, lines of Rich markup (may be empty)
    crop: np.ndarray | None = None  # the tag cut out of the picture (BGR, read-only), or None
    colours: tuple[str, ...] = ()   # the colours read for circles B, C, D


@dataclass(frozen=True, slots=True)
class TagMark:
    """A tag found in the camera picture, for the overlay: circle centres (px), radius, value."""

    value: int
    known: bool
    center: tuple[float, float]
    circles: tuple[tuple[float, float], ...]
    radius_px: float


@dataclass(frozen=True, slots=True)
class CameraView:
    """The latest camera picture, as the camera panel draws it."""

    channel: str                # "bottom" or "front"
    frame: np.ndarray | None    # BGR (read-only), None before the first picture
    age_s: float | None         # since the picture was handled
    marks: tuple[TagMark, ...]  # tags found in it (bottom camera only)
    stamp: float = -1.0         # runtime time of the picture (tells a new picture from the last)


@dataclass(frozen=True, slots=True)
class Event:
    """One line of the event log."""

    time_s: float               # runtime time (seconds since start)
    level: str                  # "info", "warning" or "error"
    text: str


@dataclass(frozen=True, slots=True)
class ReplayView:
    """Where a replay stands (the status line's REPLAY badge)."""

    t_s: float                  # recorded time reached
    end_s: float                # recorded time of the last cycle
    speed: float                # times the recorded pace (0: as fast as possible)
    paused: bool
    finished: bool


@dataclass(frozen=True, slots=True)
class Alert:
    """Something the pilot must see now (shown in red, the bell rung once) until acknowledged."""

    seq: int                    # grows with each new alert
    time_s: float
    kind: str                   # "failsafe", "battery" or "link"
    text: str


@dataclass(frozen=True, slots=True)
class CheckItem:
    """One item of the pre-flight checklist."""

    name: str
    ok: bool
    detail: str
    deferred: bool = False      # not checked yet (counts as holding): "tag in view" on the ground


@dataclass(frozen=True, slots=True)
class Snapshot:
    """Everything the UI shows, frozen at one instant of the runtime's clock."""

    time_s: float                                 # seconds since the runtime started
    mode: str                                     # "lockstep" or "realtime"
    target: str                                   # "simulator (lockstep)", "sim 127.0.0.2", "192.168.1.1"
    running: bool
    navdata: NavdataView | None
    link: LinkView
    current: CurrentData | None                   # the estimate (frozen), None before navdata
    autopilot: AutopilotView
    plan: PlanView | None
    table: TableView | None
    sightings: tuple[SightingView, ...]           # newest first
    trail: tuple[tuple[float, float], ...]        # past corrected (x, y), oldest first
    odometry_trail: tuple[tuple[float, float], ...]
    events: tuple[Event, ...]                     # oldest first, bounded
    checklist: tuple[CheckItem, ...]
    last_command: DroneCommand | None
    truth: tuple[float, float, float, float] | None = None   # simulator's true (x, y, z, yaw); lockstep only
    errors: int = 0                               # pipeline errors caught so far
    camera: CameraView | None = None              # the camera picture and its tags
    alerts: tuple[Alert, ...] = ()                # not yet acknowledged, oldest first
    replay: ReplayView | None = None              # a replay's position; None when live
    profile: "DroneProfile | None" = None         # the drone's dump, its settings read back
    camera_model: CameraConfig | None = None      # the camera model the tag fix uses

    @property
    def ready(self) -> bool:
        """Every item of the pre-flight checklist holds."""
        return all(item.ok for item in self.checklist)

    @property
    def failed_checks(self) -> tuple[str, ...]:
        """Names of the checklist items that do not hold."""
        return tuple(item.name for item in self.checklist if not item.ok)

"""The values that travel through the autopilot's graph: one frozen dataclass per spec structure.

Each class mirrors a ``structure`` (or ``enumeration``) of ``autopilot.diaspec`` field for field
(spec lowerCamelCase -> Python snake_case); the DiaSpec runtime checks every published value
against the spec, so a field added here and not there (or the reverse) fails at the first
publication. Units: mm, mm/s, degrees; headings clockwise from world +Y.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field


class DroneMode(enum.Enum):
    """What the drone is doing, from its navdata control state."""

    LANDED = "landed"
    TAKING_OFF = "taking_off"
    FLYING = "flying"
    HOVERING = "hovering"
    LANDING = "landing"
    EMERGENCY = "emergency"
    UNKNOWN = "unknown"


class NavigationState(enum.Enum):
    """The five states of the seed's figure 5.1."""

    NORMAL = "Normal"
    NORMAL_ROTATION = "Normal_Rotation"
    INTERMEDIATE_ROTATION = "Intermediate_Rotation"
    IN_DESTINATION = "In_Destination"
    WAITING = "Waiting"


class CommandType(enum.Enum):
    """What kind of command the state machine chose."""

    HOVER = "hover"
    TRANSLATE = "translate"
    ROTATE = "rotate"
    TRANSLATE_AND_ROTATE = "translate_and_rotate"


class FlightOrder(enum.Enum):
    """A discrete order of the monitor."""

    NONE = "none"
    TAKE_OFF = "take_off"
    LAND = "land"


class Target(enum.Enum):
    """The destination the heading error refers to."""

    CURRENT = "current"
    NEXT = "next"
    NONE = "none"


@dataclass(frozen=True)
class Destination:
    """A destination of the route (z = 0 and has_z False when the plan gives no height)."""

    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    has_z: bool = False
    hold: float = 0.0
    speed: float = 0.0                 # mm/s: the most to fly toward it (0: the configured one)


@dataclass(frozen=True)
class Position:
    """The drone's corrected position, world frame."""

    x: float = 0.0
    y: float = 0.0
    z: float = 0.0


@dataclass(frozen=True)
class Velocity:
    """The drone's velocity, world frame."""

    vx: float = 0.0
    vy: float = 0.0
    vz: float = 0.0
    #: where the firmware's hover would take the drone: its optical flow's bias, which the
    #: estimator learns (world mm/s; issue 17)
    drift_vx: float = 0.0
    drift_vy: float = 0.0


@dataclass(frozen=True)
class Fix:
    """Age of the last tag fix (valid False before the first) and the navdata link's health."""

    valid: bool = False
    age: float = 0.0
    link_ok: bool = True


@dataclass(frozen=True)
class Vector:
    """A world-frame difference vector."""

    dx: float = 0.0
    dy: float = 0.0
    dz: float = 0.0


@dataclass(frozen=True)
class Differences:
    """Drone -> current and next destinations (Cartesian Difference)."""

    to_current: Vector = field(default_factory=Vector)
    to_next: Vector = field(default_factory=Vector)
    current_valid: bool = False
    next_valid: bool = False
    hold: float = 0.0


@dataclass(frozen=True)
class Polar:
    """Horizontal distance, bearing (deg, clockwise from +Y) and height offset."""

    module: float = 0.0
    angle: float = 0.0
    dz: float = 0.0


@dataclass(frozen=True)
class PolarDifferences:
    """Both differences in polar form (To Polar Coordinates)."""

    current: Polar = field(default_factory=Polar)
    next: Polar = field(default_factory=Polar)
    current_valid: bool = False
    next_valid: bool = False
    hold: float = 0.0


@dataclass(frozen=True)
class Relative:
    """Distance and angle relative to the drone's nose (angle = bearing - psi in (-180, 180])."""

    distance: float = 0.0
    angle: float = 0.0
    dz: float = 0.0


@dataclass(frozen=True)
class RelativeDifferences:
    """Both destinations relative to the nose (Angle Difference)."""

    current: Relative = field(default_factory=Relative)
    next: Relative = field(default_factory=Relative)
    current_valid: bool = False
    next_valid: bool = False
    hold: float = 0.0


@dataclass(frozen=True)
class SafetyStatus:
    """The failsafes active now; ``hover`` and ``land`` are what they ask for."""

    failsafes: list[str] = field(default_factory=list)
    hover: bool = False
    land: bool = False
    go_back: bool = False              # fly back to ``back`` and land there
    back: Position = field(default_factory=lambda: Position())
    reason: str = ""                   # the failsafe that asks to land or to go back


@dataclass(frozen=True)
class MonitorDecision:
    """The monitor's verdict for this cycle (Drone Monitor)."""

    order: FlightOrder = FlightOrder.NONE
    engaged: bool = False
    wake_up: bool = False
    hold: bool = False
    status: str = "off"
    failsafes: list[str] = field(default_factory=list)
    go_back: bool = False              # the route becomes ``back`` alone (a returning failsafe)
    back: Position = field(default_factory=lambda: Position())


@dataclass(frozen=True)
class NavigationCommand:
    """The state machine's output: drone-frame distance to the current destination and heading."""

    state: NavigationState = NavigationState.WAITING
    type: CommandType = CommandType.HOVER
    target: Target = Target.NONE
    forward: float = 0.0
    right: float = 0.0
    vertical: float = 0.0
    heading_error: float = 0.0
    brake: bool = False
    reached: bool = False
    tick: int = 0


@dataclass(frozen=True)
class TranslationCommand:
    """Tilt and climb commands (fractions) and the accelerations behind them (Translation Speed)."""

    type: CommandType = CommandType.HOVER
    roll: float = 0.0
    pitch: float = 0.0
    gaz: float = 0.0
    forward_acc: float = 0.0
    right_acc: float = 0.0
    tick: int = 0


@dataclass(frozen=True)
class RotationCommand:
    """Yaw command fraction (Rotation Speed)."""

    yaw: float = 0.0
    tick: int = 0


@dataclass(frozen=True)
class MotionCommand:
    """The complete progressive command (Complete Command); HOVER means PCMD flag 0."""

    type: CommandType = CommandType.HOVER
    roll: float = 0.0
    pitch: float = 0.0
    gaz: float = 0.0
    yaw: float = 0.0

"""Frozen messages that cross layers: what the autopilot or the pilot wants the drone to do."""

from __future__ import annotations

import enum
from dataclasses import dataclass


class Action(enum.Enum):
    """A discrete command for the drone (the command sender turns it into AT*REF/FTRIM/...)."""

    TAKEOFF = "takeoff"
    LAND = "land"
    EMERGENCY = "emergency"          # toggles the emergency state (cuts the motors when flying)
    FLAT_TRIM = "flat_trim"
    HOVER = "hover"                  # PCMD flag 0: hold position, forget the last motion


def _clip(value: float) -> float:
    return max(-1.0, min(1.0, float(value)))


@dataclass(frozen=True, slots=True)
class Motion:
    """A progressive command (AT*PCMD with flag 1); each value is a fraction in -1..+1.

    roll: + = bank right (move right); pitch: - = nose down (move forward);
    gaz: + = climb; yaw: + = turn clockwise seen from above.
    """

    roll: float = 0.0
    pitch: float = 0.0
    gaz: float = 0.0
    yaw: float = 0.0

    def clipped(self) -> "Motion":
        """The same motion with every value limited to -1..+1."""
        return Motion(_clip(self.roll), _clip(self.pitch), _clip(self.gaz), _clip(self.yaw))


@dataclass(frozen=True, slots=True)
class DroneCommand:
    """What a controller hands to the command sender: an action, a motion, or both absent (hover)."""

    action: Action | None = None
    motion: Motion | None = None

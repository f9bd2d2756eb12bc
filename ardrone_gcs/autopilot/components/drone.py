"""Drone device: publishes the current data as sources; its actions become the DroneCommand."""

from __future__ import annotations

from ardrone_gcs.autopilot.datatypes import DroneMode, Fix, MotionCommand, Position, Velocity
from ardrone_gcs.autopilot.diaspec.runtime import Device
from ardrone_gcs.messages import Action, DroneCommand, Motion
from ardrone_gcs.position.current import CurrentData

#: major control state (spec 3.6.1) -> mode
_MODES = {0: DroneMode.UNKNOWN, 1: DroneMode.LANDED, 2: DroneMode.LANDED, 3: DroneMode.FLYING,
          4: DroneMode.HOVERING, 5: DroneMode.LANDED, 6: DroneMode.TAKING_OFF,
          7: DroneMode.FLYING, 8: DroneMode.LANDING}


def drone_mode(current: CurrentData) -> DroneMode:
    """The spec's DroneMode from a ``CurrentData`` (emergency first)."""
    if current.emergency:
        return DroneMode.EMERGENCY
    return _MODES.get(int(current.control_state), DroneMode.UNKNOWN)


class Drone(Device):
    """One ``update(current)`` per cycle publishes every source; actions are collected."""

    spec_name = "Drone"

    def __init__(self) -> None:
        super().__init__()
        self.order: Action | None = None
        self.motion: Motion | None = None
        self.hovered = False

    def update(self, current: CurrentData) -> None:
        """Publish battery, mode, heading, velocity, position and, last, the fix (Safety's trigger)."""
        self.publish("battery", int(current.battery_pct))
        self.publish("droneMode", drone_mode(current))
        self.publish("psi", float(current.yaw_deg))
        self.publish("velXYZ", Velocity(float(current.vx), float(current.vy),
                                        float(current.vz), float(current.hover_drift_vx),
                                        float(current.hover_drift_vy)))
        self.publish("xyz", Position(float(current.x), float(current.y), float(current.altitude_mm)))
        age = current.fix_age_s
        self.publish("fix", Fix(valid=age is not None, age=float(age) if age is not None else 0.0,
                                link_ok=bool(current.link_ok)))

    def take_command(self) -> DroneCommand:
        """What the controller asked this cycle: an order wins, then a motion, else hover."""
        order, motion = self.order, self.motion
        self.order, self.motion, self.hovered = None, None, False
        if order is not None:
            return DroneCommand(action=order)
        if motion is not None:
            return DroneCommand(motion=motion)
        return DroneCommand(action=Action.HOVER)

    # -- action Pilot ---------------------------------------------------------------------
    def move(self, command: MotionCommand) -> None:
        self.motion = Motion(command.roll, command.pitch, command.gaz, command.yaw).clipped()

    def hover(self) -> None:
        self.motion = None
        self.hovered = True

    # -- action Flight --------------------------------------------------------------------
    def take_off(self) -> None:
        self.order = Action.TAKEOFF

    def land(self) -> None:
        self.order = Action.LAND

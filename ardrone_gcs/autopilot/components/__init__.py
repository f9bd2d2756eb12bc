"""The implementations of ``autopilot.diaspec``: one module per device, context and controller."""

from __future__ import annotations

from ardrone_gcs.autopilot.components.angle_difference import AngleDifference
from ardrone_gcs.autopilot.components.cartesian_difference import CartesianDifference
from ardrone_gcs.autopilot.components.command import Command
from ardrone_gcs.autopilot.components.complete_command import CompleteCommand
from ardrone_gcs.autopilot.components.destination_reached import DestinationReached
from ardrone_gcs.autopilot.components.drone import Drone
from ardrone_gcs.autopilot.components.drone_controller import DroneController
from ardrone_gcs.autopilot.components.drone_monitor import DroneMonitor
from ardrone_gcs.autopilot.components.flight_route import FlightRoute
from ardrone_gcs.autopilot.components.rotation_speed import RotationSpeed
from ardrone_gcs.autopilot.components.safety import Bounds, Safety
from ardrone_gcs.autopilot.components.status_verifier import StatusVerifier
from ardrone_gcs.autopilot.components.to_polar_coordinates import ToPolarCoordinates
from ardrone_gcs.autopilot.components.translation_speed import TranslationSpeed
from ardrone_gcs.autopilot.components.wind_estimate import WindEstimate
from ardrone_gcs.autopilot.config import AutopilotConfig
from ardrone_gcs.autopilot.diaspec.runtime import Component, Device

__all__ = ["build", "Drone", "FlightRoute", "UserInterface"]

from ardrone_gcs.autopilot.components.user_interface import UserInterface  # noqa: E402


def build(cfg: AutopilotConfig, geofence: Bounds | None = None) -> tuple[list[Device], list[Component]]:
    """Fresh instances of every device and component, in the spec's order."""
    devices: list[Device] = [FlightRoute(return_speed=cfg.return_speed_mm_s), Drone(), UserInterface()]
    components: list[Component] = [
        StatusVerifier(cfg), Safety(cfg, geofence), DroneMonitor(cfg), CartesianDifference(),
        ToPolarCoordinates(), AngleDifference(), Command(cfg), DestinationReached(),
        TranslationSpeed(cfg), WindEstimate(cfg), RotationSpeed(cfg), CompleteCommand(), DroneController(),
    ]
    return devices, components

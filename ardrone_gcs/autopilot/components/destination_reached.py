"""Destination Reached: tells the controller to delete the current destination (In_Destination)."""

from __future__ import annotations

from ardrone_gcs.autopilot.datatypes import NavigationCommand
from ardrone_gcs.autopilot.diaspec.runtime import Context, Discover


class DestinationReached(Context):
    """Publishes True once per destination, when the state machine reports it reached."""

    spec_name = "DestinationReached"

    def on_command(self, cmd: NavigationCommand, discover: Discover) -> bool | None:
        return True if cmd.reached else None

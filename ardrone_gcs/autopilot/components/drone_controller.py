"""Drone Controller: the only component that acts: moves, hovers, takes off, lands, advances."""

from __future__ import annotations

from ardrone_gcs.autopilot.datatypes import CommandType, FlightOrder, MonitorDecision, MotionCommand
from ardrone_gcs.autopilot.diaspec.runtime import Controller, Discover


class DroneController(Controller):
    """Trivial on purpose (the DSLRob advice): every decision was made by a context."""

    spec_name = "DroneController"

    def on_complete_command(self, cmd: MotionCommand, discover: Discover) -> None:
        pilot = discover.action("Pilot", "Drone")
        if cmd.type is CommandType.HOVER:
            pilot.hover()
        else:
            pilot.move(cmd)

    def on_drone_monitor(self, decision: MonitorDecision, discover: Discover) -> None:
        if decision.order is FlightOrder.TAKE_OFF:
            discover.action("Flight", "Drone").take_off()
        elif decision.order is FlightOrder.LAND:
            discover.action("Flight", "Drone").land()
        elif not decision.engaged:
            discover.action("Pilot", "Drone").hover()
        if decision.go_back:
            discover.action("Return", "FlightRoute").return_to(decision.back)
        discover.action("DisplayStatus", "UserInterface").display(decision)

    def on_destination_reached(self, reached: bool, discover: Discover) -> None:
        discover.action("Advance", "FlightRoute").advance()

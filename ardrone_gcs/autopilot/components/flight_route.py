"""Flight Route device: the plan queue's current and next destinations; Advance and Return.

``Return`` (a failsafe's return) makes the route one point alone, flown at ``return_speed``; the
plan's queue is left as it was (what is left of the plan stays to be seen and flown again).
Reaching the point empties the route, so the monitor lands there.
"""

from __future__ import annotations

from typing import Protocol

from ardrone_gcs.autopilot.datatypes import Destination, Position
from ardrone_gcs.autopilot.diaspec.runtime import Device
from ardrone_gcs.plan.flight_plan import PlanState, Waypoint


class RouteQueue(Protocol):
    """What the device needs of ``plan.flight_plan.FlightPlanQueue``."""

    def state(self) -> PlanState: ...

    def advance(self) -> Waypoint | None: ...


def destination(wp: Waypoint | None) -> Destination:
    """A plan ``Waypoint`` (x, y, z or None, hold_s) as the spec's Destination."""
    if wp is None:
        return Destination()
    z = wp.z
    return Destination(x=float(wp.x), y=float(wp.y), z=float(z) if z is not None else 0.0,
                       has_z=z is not None, hold=float(wp.hold_s or 0.0))


class FlightRoute(Device):
    """Publishes the route whenever the queue's version changes (plan loaded, point deleted)."""

    spec_name = "FlightRoute"

    def __init__(self, queue: RouteQueue | None = None, return_speed: float = 0.0) -> None:
        super().__init__()
        self.queue = queue
        self.return_speed = return_speed
        self.back: Destination | None = None     # a return under way (None: the plan)
        self.back_reached = False
        self._version: object = object()
        self.advanced = 0

    def set_queue(self, queue: RouteQueue | None) -> None:
        """Fly another queue (or none); published at the next refresh."""
        self.queue = queue
        self.clear_return()

    def clear_return(self) -> None:
        """Back to the plan's queue (the autopilot was switched on again)."""
        self.back, self.back_reached = None, False
        self._version = object()

    def refresh(self) -> None:
        """Publish the four sources when the route changed since the last refresh."""
        if self.back is not None:
            version: object = ("back", self.back, self.back_reached)
            if version == self._version:
                return
            self._version = version
            self.publish("currDest", self.back if not self.back_reached else Destination())
            self.publish("nextDest", Destination())
            self.publish("validND", False)
            self.publish("validCD", not self.back_reached)
            return
        state = self.queue.state() if self.queue is not None else None
        version = (id(self.queue), state.version) if state is not None else None
        if version == self._version:
            return
        self._version = version
        current = state.current if state is not None else None
        nxt = state.next if state is not None else None
        self.publish("currDest", destination(current))
        self.publish("nextDest", destination(nxt))
        self.publish("validND", nxt is not None)
        self.publish("validCD", current is not None)

    # -- action Return --------------------------------------------------------------------
    def return_to(self, point: Position) -> None:
        """The route becomes ``point`` alone, flown at ``return_speed``; published at once."""
        self.back = Destination(x=float(point.x), y=float(point.y), speed=self.return_speed)
        self.back_reached = False
        self.refresh()

    # -- action Advance -------------------------------------------------------------------
    def advance(self) -> None:
        """Delete the current destination (it was reached) and publish the new route."""
        if self.back is not None:
            self.back_reached = True
        elif self.queue is not None:
            self.queue.advance()
            self.advanced += 1
        self.refresh()

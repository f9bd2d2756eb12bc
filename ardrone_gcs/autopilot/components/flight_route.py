"""Flight Route device: the plan queue's current and next destinations, and the Advance action."""

from __future__ import annotations

from typing import Any, Protocol

from ardrone_gcs.autopilot.datatypes import Destination
from ardrone_gcs.autopilot.diaspec.runtime import Device


class RouteQueue(Protocol):
    """What the device needs of ``plan.flight_plan.FlightPlanQueue``."""

    def state(self) -> Any: ...          # PlanState: current, next, version

    def advance(self) -> Any: ...


def destination(wp: Any) -> Destination:
    """A plan ``Waypoint`` (x, y, z or None, hold_s) as the spec's Destination."""
    if wp is None:
        return Destination()
    z = getattr(wp, "z", None)
    return Destination(x=float(wp.x), y=float(wp.y), z=float(z) if z is not None else 0.0,
                       has_z=z is not None, hold=float(getattr(wp, "hold_s", 0.0) or 0.0))


class FlightRoute(Device):
    """Publishes the route whenever the queue's version changes (plan loaded, point deleted)."""

    spec_name = "FlightRoute"

    def __init__(self, queue: RouteQueue | None = None) -> None:
        super().__init__()
        self.queue = queue
        self._version: object = object()
        self.advanced = 0

    def set_queue(self, queue: RouteQueue | None) -> None:
        """Fly another queue (or none); published at the next refresh."""
        self.queue = queue
        self._version = object()

    def refresh(self) -> None:
        """Publish the four sources when the queue changed since the last refresh."""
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

    # -- action Advance -------------------------------------------------------------------
    def advance(self) -> None:
        """Delete the current destination (it was reached) and publish the new route."""
        if self.queue is not None:
            self.queue.advance()
            self.advanced += 1
        self.refresh()

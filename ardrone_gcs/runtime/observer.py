"""Observer: what the runtime publishes to its subscribers (the flight recorder is one).

The runtime tells each subscriber, in order and from the thread that made it: every datagram
that crossed the wire (``on_datagram``: from the drone, or an AT datagram sent), every pipeline
cycle (``on_cycle``: what it used and what it estimated; the navdata callback's answer is one
too), every searched picture's tags (``on_sightings``), every accepted tag fix with the
correction it made (``on_fix``), every command the
pipeline decided (``on_command``), every event of the log (``on_event``) and the end
(``on_close``). Times are runtime times (seconds since the runtime was built, on its clock).
A subscriber's exception is counted by the runtime and never reaches the flight.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

from ardrone_gcs.link.interface import Capture, Wire
from ardrone_gcs.messages import DroneCommand
from ardrone_gcs.position.current import CurrentData
from ardrone_gcs.runtime.protocols import FixResult, Sighting
from ardrone_gcs.runtime.snapshot import Event

if TYPE_CHECKING:
    from ardrone_gcs.protocol.navdata import Navdata


@dataclass(frozen=True)
class CycleReport:
    """One pipeline cycle at ``now``: the navdata and picture it had, the estimate it made."""

    now: float
    nav: "Navdata | None"               # the latest navdata taken (None before the first)
    nav_time: float | None              # its receive time, runtime time
    capture: Capture | None             # the latest picture taken (None before the first)
    current: CurrentData | None         # the estimate after the cycle
    reached: int                        # waypoints reached so far
    link_t0: float = 0.0                # link times (the capture's) minus this = runtime times
    #: the autopilot as the pilot saw it: (engaged, state, monitor, failsafes), None: no autopilot
    autopilot: "tuple[bool, str, str, tuple[str, ...]] | None" = None


@dataclass(frozen=True)
class FixReport:
    """An accepted tag fix: the estimator's result and the estimate just before and after it."""

    now: float
    result: FixResult                   # the estimator's fix (TagFix, or the seed's True)
    before: CurrentData | None
    after: CurrentData | None
    sightings: tuple[Sighting, ...]
    t_capture: float


@dataclass(frozen=True)
class SightingsReport:
    """Every tag of one searched picture, before the estimator takes them."""

    now: float
    sightings: tuple[Sighting, ...]
    nav: "Navdata | None"               # the navdata of the capture instant, if paired
    t_capture: float
    known: frozenset[int]               # the values of the tag table


class Observer(Protocol):
    """A subscriber of the runtime (``Runtime.subscribe``); each method must be quick."""

    def on_datagram(self, kind: Wire, data: bytes, t: float) -> None: ...

    def on_cycle(self, cycle: CycleReport) -> None: ...

    def on_sightings(self, seen: SightingsReport) -> None: ...

    def on_fix(self, fix: FixReport) -> None: ...

    def on_command(self, now: float, command: DroneCommand) -> None: ...

    def on_event(self, event: Event) -> None: ...

    def on_close(self, now: float) -> None: ...


class NullObserver:
    """An observer that keeps nothing: subclass it and override what you need."""

    def on_datagram(self, kind: Wire, data: bytes, t: float) -> None:
        """Nothing to keep."""

    def on_cycle(self, cycle: CycleReport) -> None:
        """Nothing to keep."""

    def on_sightings(self, seen: SightingsReport) -> None:
        """Nothing to keep."""

    def on_fix(self, fix: FixReport) -> None:
        """Nothing to keep."""

    def on_command(self, now: float, command: DroneCommand) -> None:
        """Nothing to keep."""

    def on_event(self, event: Event) -> None:
        """Nothing to keep."""

    def on_close(self, now: float) -> None:
        """Nothing to close."""

"""The pure Autopilot facade: CurrentData in, DroneCommand out, through the DiaSpec graph.

``Autopilot.step(current, now)`` runs one cycle: the User Interface and Flight Route devices
publish what changed, the Drone device publishes the current data, the runtime dispatches it
through ``autopilot.diaspec``'s contexts, and the controller's actions on the Drone device
become the returned command: an ``Action`` (TAKEOFF, LAND) on the cycle the monitor orders it
(resent every ``retry_s`` while not obeyed), else a ``Motion``, else ``Action.HOVER``.
No clock is read: ``now`` is an argument.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from pathlib import Path

from ardrone_gcs.autopilot import components as comps
from ardrone_gcs.autopilot.components.command import Command, Transition
from ardrone_gcs.autopilot.components.flight_route import RouteQueue
from ardrone_gcs.autopilot.components.drone_monitor import DroneMonitor
from ardrone_gcs.autopilot.components.safety import Bounds, Safety
from ardrone_gcs.autopilot.config import AutopilotConfig
from ardrone_gcs.autopilot.datatypes import Position
from ardrone_gcs.autopilot.diaspec.model import Spec
from ardrone_gcs.autopilot.diaspec.parser import parse_file
from ardrone_gcs.autopilot.diaspec.runtime import Application
from ardrone_gcs.messages import DroneCommand
from ardrone_gcs.position.current import CurrentData

SPEC_PATH = Path(__file__).with_name("autopilot.diaspec")


@functools.lru_cache(maxsize=4)
def load_spec(path: str = str(SPEC_PATH)) -> Spec:
    """The parsed specification (parsed once per process and path)."""
    return parse_file(path)


def _home(queue: RouteQueue | None) -> Position | None:
    """The plan's first waypoint as a Position (a return's point without a good fix)."""
    state = queue.state() if queue is not None else None
    if state is None:
        return None
    first = (tuple(state.reached) + tuple(state.remaining))[:1]
    return Position(float(first[0].x), float(first[0].y), 0.0) if first else None


@dataclass(frozen=True)
class AutopilotStatus:
    """What the UI shows of the autopilot at one instant."""

    on: bool
    engaged: bool
    state: str                              # state-machine state, e.g. "Normal_Rotation"
    monitor: str                            # the monitor's status line
    command: DroneCommand | None            # the last command returned by step()
    failsafes: tuple[str, ...]              # active failsafes, e.g. ("no_fix",)
    target: tuple[float, float] | None      # current destination (x, y) mm
    distance_mm: float | None               # estimated distance to it
    reached: int                            # destinations reached so far
    transitions: tuple[Transition, ...]     # the last state changes (t, event, from, to)
    pilot_stop: bool = False
    returning: str | None = None            # a failsafe's return: its name (until on again)
    return_point: tuple[float, float] | None = None   # where the return flies to
    last_good_fix: tuple[float, float] | None = None  # the last position with a fresh fix
    landed_by: str | None = None            # the failsafe that landed the drone, if one did


class Autopilot:
    """The seed's autopilot: one instance per flight session; pure, time is an argument."""

    def __init__(self, queue: RouteQueue | None = None, config: AutopilotConfig | None = None,
                 geofence: Bounds | None = None, spec_path: Path | str = SPEC_PATH) -> None:
        self.config = config or AutopilotConfig()
        devices, components = comps.build(self.config, geofence)
        self.app = Application(load_spec(str(spec_path)), devices, components)
        self._route: comps.FlightRoute = devices[0]        # type: ignore[assignment]
        self._drone: comps.Drone = devices[1]              # type: ignore[assignment]
        self._ui: comps.UserInterface = devices[2]         # type: ignore[assignment]
        self._command: Command = next(c for c in components if isinstance(c, Command))
        self._monitor: DroneMonitor = next(c for c in components if isinstance(c, DroneMonitor))
        self._safety: Safety = next(c for c in components if isinstance(c, Safety))
        self._route.set_queue(queue)
        self._safety.failsafes.home = _home(queue)
        self._last: DroneCommand | None = None
        self._position: tuple[float, float] | None = None

    # -- operator switches ----------------------------------------------------------------
    def set_route(self, queue: RouteQueue | None) -> None:
        """Fly another ``FlightPlanQueue`` (or None)."""
        self._route.set_queue(queue)
        self._safety.failsafes.home = _home(queue)

    def set_geofence(self, bounds: Bounds | None) -> None:
        """The tag table's area (x0, y0, x1, y1) mm; the margin is in the config."""
        self._safety.failsafes.geofence = bounds

    def switch_on(self) -> None:
        """Turn the autopilot on: it takes off when a plan is loaded."""
        self.set_enabled(True)

    def switch_off(self) -> None:
        """Turn it off: the state machine stops and the drone hovers (the pilot takes over)."""
        self._ui.set_on(False)

    def set_enabled(self, on: bool) -> None:
        """The ON/OFF switch as one call (what the runtime uses); on again flies the plan (a
        failsafe's return is over)."""
        if on and self._route.back is not None:
            self._route.clear_return()
        self._ui.set_on(bool(on))

    def set_pilot_stop(self, active: bool = True) -> None:
        """The pilot's stop: hover while active; the plan resumes when released."""
        self._ui.stop = active

    # -- the cycle ------------------------------------------------------------------------
    def step(self, current: CurrentData, now: float) -> DroneCommand:
        """One cycle on a ``CurrentData``; returns what the drone should do now."""
        with self.app.cycle(now):
            self._ui.refresh()
            self._route.refresh()
        with self.app.cycle(now):
            self._drone.update(current)
        self._position = (float(current.x), float(current.y))
        self._last = self._drone.take_command()
        return self._last

    def status(self) -> AutopilotStatus:
        """A frozen view for the UI and the logs."""
        machine = self._command.machine
        decision = self._ui.shown
        target = None
        distance = None
        queue = self._route.queue
        state = queue.state() if queue is not None else None
        back = self._route.back
        if back is not None and not self._route.back_reached:
            target = (back.x, back.y)
        elif back is None and state is not None and state.current is not None:
            target = (float(state.current.x), float(state.current.y))
        if target is not None:
            if self._position is not None:
                distance = math.hypot(target[0] - self._position[0], target[1] - self._position[1])
        failsafes = self._safety.failsafes
        return AutopilotStatus(
            on=self._monitor.monitor.on,
            engaged=machine.engaged,
            state=machine.state.value if machine.engaged else "Off",
            monitor=self._monitor.monitor.status,
            command=self._last,
            failsafes=tuple(decision.failsafes) if decision is not None else (),
            target=target,
            distance_mm=distance,
            reached=len(state.reached) if state is not None else 0,
            transitions=tuple(machine.transitions[-10:]),
            pilot_stop=self._ui.stop,
            returning=self._monitor.monitor.returning,
            return_point=None if back is None else (back.x, back.y),
            last_good_fix=None if failsafes.last_good is None else
            (failsafes.last_good.x, failsafes.last_good.y),
            landed_by=self._monitor.monitor.failsafe_landing,
        )

    @property
    def transitions(self) -> list[Transition]:
        """Every state change so far (the last 50)."""
        return list(self._command.machine.transitions)

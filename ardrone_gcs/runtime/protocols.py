"""The small interfaces the runtime sees its parts through (the link's is ``link.interface.Link``).

The real parts (``position.estimator.PositionEstimator``, ``record.seed_estimator.SeedEstimator``,
``autopilot.Autopilot``) and the test fakes implement them; mypy checks the runtime against them.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Protocol

from ardrone_gcs.autopilot.autopilot import AutopilotStatus
from ardrone_gcs.messages import DroneCommand
from ardrone_gcs.position.current import CurrentData

if TYPE_CHECKING:
    from ardrone_gcs.protocol.navdata import Navdata


class Estimator(Protocol):
    """The position calculator: navdata and tag sightings in, the current data out."""

    def on_navdata(self, nav: "Navdata", now: float) -> Any:
        """Take one navdata received at ``now`` (runtime time)."""
        ...

    def on_sightings(self, sightings: list[Any], nav: "Navdata | None", t_capture: float,
                     now: float) -> Any:
        """Take one picture's sightings (captured at ``t_capture``); a fix, or a falsy value."""
        ...

    def current(self, now: float) -> CurrentData:
        """The current data at ``now`` (pure: asking changes nothing)."""
        ...


class AutopilotPart(Protocol):
    """The autopilot: current data in, a command out; switched on and off by the pilot."""

    def step(self, current: CurrentData, now: float) -> DroneCommand | None:
        """One cycle at ``now``."""
        ...

    def set_enabled(self, on: bool) -> None:
        """The User Interface's ON/OFF switch."""
        ...

    def status(self) -> AutopilotStatus:
        """What the UI shows of it now."""
        ...

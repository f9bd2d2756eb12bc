"""The small interfaces the runtime sees its parts through (the link's is ``link.interface.Link``).

The real parts (``position.estimator.PositionEstimator``, ``record.seed_estimator.SeedEstimator``,
``autopilot.Autopilot``, ``sim.drone.Truth``) and the test fakes
(``tests/runtime/fakes.py``) implement them; mypy checks the runtime against them, and
``tests/runtime/test_protocols.py`` checks each implementation with ``isinstance`` (they are
``runtime_checkable``). A sighting is ``vision.sighting.Sighting`` (re-exported here).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Protocol, runtime_checkable

from ardrone_gcs.autopilot.autopilot import AutopilotStatus
from ardrone_gcs.messages import DroneCommand
from ardrone_gcs.position.current import CurrentData
from ardrone_gcs.position.tagfix import TagFix
from ardrone_gcs.position.tagwatch import MovedTag
from ardrone_gcs.protocol.navdata import Navdata
from ardrone_gcs.vision.sighting import Sighting

#: what an estimator answers a picture's sightings with: the fix (our estimator's ``TagFix``,
#: the seed's True), or a falsy value when there was nothing usable or the fix was refused
FixResult = TagFix | bool | None

__all__ = ["AutopilotPart", "Estimator", "FixResult", "Sighting", "TruePose"]


@runtime_checkable
class TruePose(Protocol):
    """The simulator's true state as the runtime shows and records it (``sim.drone.Truth``)."""

    @property
    def x(self) -> float: ...

    @property
    def y(self) -> float: ...

    @property
    def z(self) -> float: ...

    @property
    def yaw_deg(self) -> float: ...

    @property
    def roll_deg(self) -> float: ...

    @property
    def pitch_deg(self) -> float: ...

    @property
    def on_ground(self) -> bool: ...

    @property
    def battery_pct(self) -> float: ...


@runtime_checkable
class Estimator(Protocol):
    """The position calculator: navdata and tag sightings in, the current data out."""

    def on_navdata(self, nav: Navdata, now: float) -> None:
        """Take one navdata received at ``now`` (runtime time)."""
        ...

    def on_sightings(self, sightings: Sequence[Sighting], nav_at_capture: Navdata | None,
                     t_capture: float, now: float) -> FixResult:
        """Take one picture's sightings (captured at ``t_capture``); a fix, or a falsy value."""
        ...

    def current(self, now: float) -> CurrentData:
        """The current data at ``now`` (pure: asking changes nothing)."""
        ...

    @property
    def moved(self) -> Mapping[int, MovedTag]:
        """The tags found moved in this flight (value -> where seen): no longer used."""
        ...

    @property
    def revoked(self) -> Sequence[tuple[MovedTag, int, float]]:
        """Moved-tag verdicts withdrawn: (the tag, the tag that disagreed the same way, time)."""
        ...


@runtime_checkable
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

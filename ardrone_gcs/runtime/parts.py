"""PartsFactory: where the runtime builds the other layers (the one place that knows their constructors)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from ardrone_gcs.clock import ManualClock


@dataclass
class LinkBundle:
    """A link and what comes with it: the lockstep driver, the simulator's truth, a UDP server."""

    link: Any                                           # DroneLink or LockstepLink
    advance: Callable[[float], None] | None = None      # lockstep: move sim + link to ``now``
    truth: Callable[[float], Any] | None = None         # lockstep: the simulator's true pose
    server: Any | None = None                           # realtime --sim: the SimServer to close


class PartsFactory:
    """Builds link, simulator, estimator, autopilot, plans and tables from the real modules.

    Tests may subclass it to wire their own parts behind the same interfaces.
    """

    # -- files -----------------------------------------------------------------------------
    def load_plan(self, path: Path) -> Any:
        from ardrone_gcs.plan.flight_plan import load_flight_plan

        return load_flight_plan(path)

    def load_table(self, path: Path) -> Any:
        from ardrone_gcs.plan.tag_table import load_tag_table

        return load_tag_table(path)

    def make_queue(self, plan: Any) -> Any:
        from ardrone_gcs.plan.flight_plan import FlightPlanQueue

        return FlightPlanQueue(plan)

    # -- the pipeline ----------------------------------------------------------------------
    def make_estimator(self, table: Any) -> Any:
        from ardrone_gcs.position.estimator import PositionEstimator

        return PositionEstimator(table)

    def make_autopilot(self, queue: Any, table: Any) -> Any:
        from ardrone_gcs.autopilot import Autopilot

        return Autopilot(queue)

    def decode_picture(self, data: bytes) -> Any:
        from ardrone_gcs.protocol.uvlc import decode_picture

        return decode_picture(data)

    def to_bgr(self, picture: Any) -> Any:
        from ardrone_gcs.protocol.uvlc import to_bgr

        return to_bgr(picture)

    def detect_tags(self, bgr: Any) -> list[Any]:
        from ardrone_gcs.vision.detector import detect_tags

        return detect_tags(bgr)

    def preview(self, bgr: Any, sighting: Any) -> tuple[str, ...]:
        """ASCII preview lines of one sighting (empty when the preview module is absent)."""
        try:
            from ardrone_gcs.vision.preview import sighting_preview
        except ImportError:
            return ()
        return tuple(sighting_preview(bgr, sighting))

    # -- links -----------------------------------------------------------------------------
    def make_lockstep_link(self, sim_config: Path | None, seed: int | None,
                           clock: ManualClock) -> LinkBundle:
        from ardrone_gcs.link.lockstep import LockstepLink
        from ardrone_gcs.sim import SimDrone, load_scenario

        scenario = load_scenario(sim_config, seed=seed)
        drone = SimDrone(scenario)
        link = LockstepLink(drone, clock)
        return LinkBundle(link=link, advance=link.advance, truth=drone.truth)

    def make_realtime_link(self, address: str, sim: bool, sim_config: Path | None) -> LinkBundle:
        from ardrone_gcs.link import DroneLink

        server = None
        if sim:
            from ardrone_gcs.sim import SimServer, load_scenario

            server = SimServer(load_scenario(sim_config), bind=address)
            server.start()
        try:
            link = DroneLink(address)
        except BaseException:
            if server is not None:
                server.close()
            raise
        return LinkBundle(link=link, server=server)


def autopilot_switch(autopilot: Any, on: bool) -> None:
    """Turn the autopilot's ON/OFF switch (the User Interface device of the spec)."""
    autopilot.set_enabled(on)


def autopilot_status(autopilot: Any) -> tuple[str, str, tuple[str, ...]]:
    """(state, monitor, failsafes) from ``autopilot.status()``."""
    status = autopilot.status()
    state = str(getattr(status, "state", "-"))
    monitor = str(getattr(status, "monitor", ""))
    failsafes = tuple(str(f) for f in getattr(status, "failsafes", ()) or ())
    return state, monitor, failsafes

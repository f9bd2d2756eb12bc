"""PartsFactory: where the runtime builds the other layers (the one place that knows their constructors)."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Protocol

import numpy as np

from ardrone_gcs.autopilot.config import AutopilotConfig
from ardrone_gcs.cameramodel import CameraModel
from ardrone_gcs.clock import ManualClock
from ardrone_gcs.config import EstimatorConfig, StationConfig
from ardrone_gcs.link.interface import Link, NavdataCallback
from ardrone_gcs.plan.flight_plan import FlightPlan, FlightPlanQueue
from ardrone_gcs.plan.tag_table import TagTable
from ardrone_gcs.runtime.protocols import AutopilotPart, Estimator, Sighting, TruePose
from ardrone_gcs.runtime.truth import TruthPoller

if TYPE_CHECKING:                       # built lazily: the simulator only with --sim
    from ardrone_gcs.link.drone_link import DroneLink
    from ardrone_gcs.link.sender import LinkOptions
    from ardrone_gcs.protocol.navdata import Navdata
    from ardrone_gcs.protocol.uvlc import Picture
    from ardrone_gcs.sim.scenario import Scenario


class SimServing(Protocol):
    """The real-time simulator served for ``--sim`` (``SimProcess``, or ``SimServer``)."""

    @property
    def ports(self) -> Mapping[str, int]: ...

    def truth(self) -> TruePose: ...

    def close(self) -> None: ...


@dataclass
class LinkBundle:
    """A link and what comes with it: the lockstep driver, the simulator's truth, a UDP server."""

    link: Link                                          # DroneLink, LockstepLink, ReplayLink
    advance: Callable[[float], None] | None = None      # lockstep: move sim + link to ``now``
    #: the simulator's true pose at a link time (None: not yet)
    truth: Callable[[float], TruePose | None] | None = None
    server: SimServing | None = None                    # realtime --sim: the server to close
    poller: TruthPoller | None = None                   # realtime --sim: the TruthPoller


class PartsFactory:
    """Builds link, simulator, estimator, autopilot, plans and tables from the real modules.

    Tests may subclass it to wire their own parts behind the same interfaces.
    """

    sim_in_process = False          # --sim: the UDP simulator in a child process (see below)

    # -- files -----------------------------------------------------------------------------
    def load_plan(self, path: Path) -> FlightPlan:
        from ardrone_gcs.plan.flight_plan import load_flight_plan

        return load_flight_plan(path)

    def load_table(self, path: Path) -> TagTable:
        from ardrone_gcs.plan.tag_table import load_tag_table

        return load_tag_table(path)

    def make_queue(self, plan: FlightPlan) -> FlightPlanQueue:
        from ardrone_gcs.plan.flight_plan import FlightPlanQueue

        return FlightPlanQueue.from_plan(plan)

    # -- the pipeline ----------------------------------------------------------------------
    def make_estimator(self, table: TagTable | Mapping[int, tuple[float, float]],
                       config: EstimatorConfig, camera: CameraModel | None = None) -> Estimator:
        """The position calculator; ``camera``: the station's ``CameraModel`` (None: nominal)."""
        from ardrone_gcs.position.estimator import PositionEstimator

        return PositionEstimator(table, config, camera)

    def make_autopilot(self, queue: FlightPlanQueue, table: TagTable | None,
                       config: AutopilotConfig) -> AutopilotPart:
        from ardrone_gcs.autopilot import Autopilot

        bounds = table.bounds() if table is not None and table.tags else None
        return Autopilot(queue, config, geofence=bounds)

    def to_bgr(self, picture: "Picture") -> np.ndarray:
        from ardrone_gcs.vision.frames import to_bgr    # protocol.uvlc.to_bgr's bytes, with OpenCV

        return to_bgr(picture)

    def detect_tags(self, bgr: np.ndarray) -> Sequence[Sighting]:
        from ardrone_gcs.vision.detector import detect_tags

        return detect_tags(bgr)

    def preview(self, bgr: np.ndarray, sighting: Sighting) -> tuple[str, ...]:
        """The sighting's preview as Rich-markup lines: the circle grid, then the colours."""
        from ardrone_gcs.vision.preview import GRID_H, preview_lines

        lines = preview_lines(sighting, markup=True)
        return tuple(lines[:GRID_H]) + tuple(lines[GRID_H + 1:])

    # -- links -----------------------------------------------------------------------------
    def load_scenario(self, sim_config: Path | None, seed: int | None,
                      start: tuple[float, float] | None) -> "Scenario | None":
        """The simulator's scenario; unless its file gives a start, the drone starts at ``start``."""
        from ardrone_gcs.sim.scenario import Scenario, load_scenario

        scenario = load_scenario(sim_config) if sim_config is not None else Scenario()
        if start is not None and not scenario.start_set:    # a file's own start wins
            scenario = replace(scenario, start_x=float(start[0]), start_y=float(start[1]))
        if seed is not None:
            scenario = replace(scenario, seed=int(seed))
        return scenario

    def make_lockstep_link(self, scenario: "Scenario | None", clock: ManualClock,
                           station: StationConfig,
                           on_navdata: NavdataCallback | None = None) -> LinkBundle:
        from ardrone_gcs.link.lockstep import LockstepLink
        from ardrone_gcs.sim import SimDrone

        drone = SimDrone(scenario)
        link = LockstepLink(drone, options=link_options(station), on_navdata=on_navdata)
        return LinkBundle(link=link, advance=link.step, truth=drone.truth)

    def make_realtime_link(self, address: str, scenario: "Scenario | None",
                           station: StationConfig,
                           on_navdata: NavdataCallback | None = None) -> LinkBundle:
        """A DroneLink to ``address``; with a scenario, first the UDP simulator served there."""
        def callback(nav: "Navdata", t: float) -> None:
            if on_navdata is not None:
                on_navdata(nav, t)
            return None

        server = None
        cfg = station.with_address(address)
        if scenario is None:
            # a drone, real or served by ``ardrone-gcs sim``: the same sockets and code; only
            # the address differs (and a local port taken on this machine, see DroneLink._bind)
            return LinkBundle(link=self.make_drone_link(cfg, callback))
        server = self.make_sim_server(scenario, address)
        try:
            ports = server.ports            # free ports: never in the way of another simulator
            cfg = replace(cfg, link=replace(
                cfg.link, bind_address="127.0.0.1", bind_equal_ports=False,
                navdata_port=ports["navdata"], video_port=ports["video"], at_port=ports["at"],
                control_port=ports.get("control", cfg.link.control_port)))
            link = self.make_drone_link(cfg, callback)
        except BaseException:
            server.close()
            raise
        poller = TruthPoller(server.truth)
        return LinkBundle(link=link, server=server, truth=poller.latest, poller=poller)

    def make_drone_link(self, cfg: StationConfig, on_navdata: NavdataCallback) -> "DroneLink":
        """The real-time UDP link of ``cfg`` (a benchmark may give it its own transports)."""
        from ardrone_gcs.link.drone_link import DroneLink

        return DroneLink.from_config(cfg, on_navdata=on_navdata)

    def make_sim_server(self, scenario: "Scenario", address: str) -> SimServing:
        """The started real-time simulator on ``address`` (free ports), for ``--sim``.

        In a child process (``SimProcess``): in this one, its rendering and encoding would hold
        the GIL the UI and the link's threads wait for. ``sim_in_process = True`` (a subclass, a
        comparison) serves the same ``SimServer`` in this process instead.
        """
        if self.sim_in_process:
            from ardrone_gcs.sim.server import SimServer

            return SimServer(scenario, host=address, navdata_port=0, video_port=0,
                             at_port=0).start()
        from ardrone_gcs.sim.process import SimProcess

        return SimProcess(scenario, host=address).start()


def link_options(cfg: StationConfig | None = None) -> "LinkOptions":
    """The link's options from the station's configuration (start-up CONFIG: navdata demo,
    bottom camera)."""
    from ardrone_gcs.link.sender import LinkOptions

    return LinkOptions.from_config(cfg or StationConfig())


@dataclass(frozen=True)
class AutopilotReport:
    """What the runtime reads of ``autopilot.status()``."""

    state: str
    monitor: str
    failsafes: tuple[str, ...]
    on: bool
    target: tuple[float, float] | None
    distance_mm: float | None


def autopilot_report(autopilot: AutopilotPart) -> AutopilotReport:
    """One call of ``autopilot.status()`` (an AutopilotStatus), read into an AutopilotReport."""
    status = autopilot.status()
    target = status.target
    return AutopilotReport(
        state=str(status.state), monitor=str(status.monitor),
        failsafes=tuple(str(f) for f in status.failsafes), on=bool(status.on),
        target=None if target is None else (float(target[0]), float(target[1])),
        distance_mm=None if status.distance_mm is None else float(status.distance_mm))

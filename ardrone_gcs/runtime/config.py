"""RuntimeConfig: what the runtime builds (real drone, UDP simulator or lockstep) and with what settings."""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from ardrone_gcs.config import StationConfig, resolve_station_config
from ardrone_gcs.resources import default_log_path, demo_plan

if TYPE_CHECKING:
    from ardrone_gcs.runtime.core import Runtime

SIM_ADDRESS = "127.0.0.2"
DEFAULT_PLAN = "plans/square.yaml"


@dataclass(frozen=True)
class RuntimeConfig:
    """How to run the pipeline (what to talk to, which files) and the station's configuration,
    whose sections the runtime hands to the parts it builds; defaults suit the field and ``--sim``."""

    mode: str = "realtime"                 # "realtime" or "lockstep"
    sim: bool = False                      # realtime: serve the simulator on ``sim_address``
    drone: str | None = None               # realtime without sim: the drone's address
                                           # (None: the configuration's link.address)
    sim_address: str = SIM_ADDRESS         # loopback address the in-process simulator binds
    sim_config: Path | None = None         # scenario YAML for the simulator
    plan: Path | None = None
    tags: Path | None = None               # None: the plan's own tag table
    seed: int | None = None                # lockstep: overrides the scenario's seed
    tick_s: float = 0.01                   # lockstep: the largest step of the pipeline
    record: Path | None = None             # flight log to write (issue 10); None: no recording
    #: how the flight log is written: called with the built runtime and ``record`` (the
    #: command line gives ``record.recorder.FlightRecorder.attach``; the runtime never
    #: imports the recorder: it publishes, the recorder subscribes)
    recorder: "Callable[[Runtime, Path], object] | None" = field(default=None, compare=False)
    record_overwrite: bool = False         # --force: the flight log may replace an existing file
    station: StationConfig = field(default_factory=StationConfig)   # the configuration file's

    @property
    def drone_address(self) -> str:
        """The real drone's address: ``--drone``, else the configuration's link.address."""
        return self.drone or self.station.link.address

    @property
    def silence_s(self) -> float:
        """No navdata this long: the link is lost (the configuration's one threshold)."""
        return self.station.link.navdata_silence_s

    @property
    def bringup_s(self) -> float:
        """No navdata at all this long after start: the status says "no answer"."""
        return self.station.link.bringup_s

    def __post_init__(self) -> None:
        if self.mode not in ("realtime", "lockstep"):
            raise ValueError(f"mode must be 'realtime' or 'lockstep', not {self.mode!r}")

    @property
    def target(self) -> str:
        """What this runtime talks to, for a human."""
        if self.mode == "lockstep":
            return "simulator (lockstep)"
        if self.sim:
            return f"simulator on {self.sim_address}"
        return self.drone_address


def find_default_plan() -> Path | None:
    """The shipped demonstration plan: in the working dir, else the source tree or install."""
    candidate = Path.cwd() / DEFAULT_PLAN
    if candidate.is_file():
        return candidate
    return demo_plan()


def config_from_args(args: argparse.Namespace, *, mode: str = "realtime") -> RuntimeConfig:
    """A RuntimeConfig from the session options of the command line (``--drone``, ``--sim``...)."""
    sim = bool(getattr(args, "sim", False)) or mode == "lockstep"
    plan = getattr(args, "plan", None)
    plan_path = Path(plan) if plan else (find_default_plan() if sim else None)
    tags = getattr(args, "tags", None)
    sim_config = getattr(args, "sim_config", None)
    seed = getattr(args, "seed", None)
    station = getattr(args, "station", None)
    if not isinstance(station, StationConfig):
        station = resolve_station_config(getattr(args, "config", None))
    return RuntimeConfig(
        mode=mode,
        sim=sim,
        station=station,
        drone=getattr(args, "drone", None) or None,
        sim_address=getattr(args, "sim_address", None) or SIM_ADDRESS,
        sim_config=Path(sim_config) if sim_config else None,
        plan=plan_path,
        tags=Path(tags) if tags else None,
        seed=seed,
        record=record_path(args, sim),
        record_overwrite=bool(getattr(args, "force", False)),
        recorder=getattr(args, "recorder", None),
    )


def record_path(args: argparse.Namespace, sim: bool) -> Path | None:
    """The flight log of ``--record FILE`` / ``--no-record``; by default a dated file in logs/.

    A namespace without these options (not from ``add_session_arguments``) records nothing.
    """
    if not hasattr(args, "no_record") or getattr(args, "no_record", False):
        return None
    chosen = getattr(args, "record", None)
    if chosen:
        return Path(chosen)
    return default_log_path("sim" if sim else "drone")

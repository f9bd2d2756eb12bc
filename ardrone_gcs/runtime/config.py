"""RuntimeConfig: what the runtime builds (real drone, UDP simulator or lockstep) and its limits."""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path

from ardrone_gcs.resources import demo_plan

DEFAULT_DRONE = "192.168.1.1"
SIM_ADDRESS = "127.0.0.2"
DEFAULT_PLAN = "plans/square.yaml"


@dataclass(frozen=True)
class RuntimeConfig:
    """How to run the pipeline; defaults suit the field and ``--sim``."""

    mode: str = "realtime"                 # "realtime" or "lockstep"
    sim: bool = False                      # realtime: serve the simulator on ``sim_address``
    drone: str = DEFAULT_DRONE             # realtime without sim: the drone's address
    sim_address: str = SIM_ADDRESS         # loopback address the in-process simulator binds
    sim_config: Path | None = None         # scenario YAML for the simulator
    plan: Path | None = None
    tags: Path | None = None               # None: the plan's own tag table
    seed: int | None = None                # lockstep: overrides the scenario's seed
    tick_s: float = 0.01                   # lockstep: the largest step of the pipeline
    takeoff_battery_pct: int = 30          # pre-flight: no autopilot start below this
    silence_s: float = 1.0                 # no navdata for this long: the link is silent
    bringup_s: float = 5.0                 # no navdata at all this long after start: "no answer"
    video_silence_s: float = 1.5
    tag_recent_s: float = 1.0              # "a tag in view": a sighting this recent
    deadman_s: float = 0.35                # a manual motion not renewed in time falls back to hover
    trail_len: int = 600
    trail_every_s: float = 0.2
    event_len: int = 200
    sightings_len: int = 6
    record: Path | None = None             # flight log to write (issue 10); None: no recording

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
        return self.drone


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
    return RuntimeConfig(
        mode=mode,
        sim=sim,
        drone=getattr(args, "drone", None) or DEFAULT_DRONE,
        sim_address=getattr(args, "sim_address", None) or SIM_ADDRESS,
        sim_config=Path(sim_config) if sim_config else None,
        plan=plan_path,
        tags=Path(tags) if tags else None,
        seed=seed,
        record=record_path(args, sim),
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
    from ardrone_gcs.record.recorder import default_log_path

    return default_log_path("sim" if sim else "drone")

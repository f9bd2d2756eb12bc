"""The runtime: builds and runs the pipeline (real time or lockstep) and makes frozen Snapshots."""

from __future__ import annotations

from ardrone_gcs.runtime.config import RuntimeConfig, config_from_args, find_default_plan
from ardrone_gcs.runtime.core import Runtime
from ardrone_gcs.runtime.parts import LinkBundle, PartsFactory
from ardrone_gcs.runtime.protocols import AutopilotPart, Estimator, Sighting, TruePose
from ardrone_gcs.runtime.snapshot import (AutopilotView, CheckItem, Event, LinkView, NavdataView,
                                          PlanView, SightingView, Snapshot, TableView,
                                          WaypointView)

__all__ = [
    "AutopilotPart", "AutopilotView", "CheckItem", "Estimator", "Event", "LinkBundle", "LinkView",
    "NavdataView", "PartsFactory", "PlanView", "Runtime", "RuntimeConfig", "Sighting",
    "SightingView", "Snapshot", "TableView", "TruePose", "WaypointView", "config_from_args",
    "find_default_plan",
]

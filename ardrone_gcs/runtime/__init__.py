"""The runtime: builds and runs the pipeline (real time or lockstep) and makes frozen Snapshots."""

from __future__ import annotations

from ardrone_gcs.runtime.config import RuntimeConfig, config_from_args, find_default_plan
from ardrone_gcs.runtime.core import Runtime
from ardrone_gcs.runtime.parts import LinkBundle, PartsFactory
from ardrone_gcs.runtime.snapshot import (AutopilotView, CheckItem, Event, LinkView, NavdataView,
                                          PlanView, SightingView, Snapshot, TableView,
                                          WaypointView)

__all__ = [
    "AutopilotView", "CheckItem", "Event", "LinkBundle", "LinkView", "NavdataView",
    "PartsFactory", "PlanView", "Runtime", "RuntimeConfig", "SightingView", "Snapshot",
    "TableView", "WaypointView", "config_from_args", "find_default_plan",
]

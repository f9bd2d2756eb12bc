"""The autopilot: DiaSpec specification, its runtime, contexts and controller."""

from __future__ import annotations

from ardrone_gcs.autopilot.autopilot import SPEC_PATH, Autopilot, AutopilotStatus
from ardrone_gcs.autopilot.config import AutopilotConfig

__all__ = ["SPEC_PATH", "Autopilot", "AutopilotConfig", "AutopilotStatus"]

"""Status Verifier: is the battery low? (pulled by Safety)."""

from __future__ import annotations

from ardrone_gcs.autopilot.config import AutopilotConfig
from ardrone_gcs.autopilot.diaspec.runtime import Context, Discover


class StatusVerifier(Context):
    """``battery < battery_low_pct``; a value of 0 (no navdata yet) does not count as low."""

    spec_name = "StatusVerifier"

    def __init__(self, cfg: AutopilotConfig) -> None:
        self.cfg = cfg

    def get_value(self, discover: Discover) -> bool:
        battery = discover.source("battery", "Drone")
        return 0 < battery < self.cfg.battery_low_pct

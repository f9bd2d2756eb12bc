"""The short seeded lockstep flight the recorder tests record (and fly again without a recorder)."""

from __future__ import annotations

from pathlib import Path

from ardrone_gcs.record.recorder import FlightRecorder
from ardrone_gcs.runtime import Runtime

ROOT = Path(__file__).resolve().parents[2]
HOP = ROOT / "plans" / "hop.yaml"
#: a drone whose heading reference drifts fast and whose odometry under-reads by a quarter:
#: the raw odometry visibly leaves the truth
SCENARIO = (
    "seed: 11\nstart: {x: 1000, y: 1000, yaw: 0}\nyaw_drift_deg_s: 2.0\nodometry_scale: 0.75\n"
    # and whose optical flow has a strong bias, which the estimator learns only over the
    # flight: the estimate stays visibly off the truth (since the flat trim before the
    # take-off, nothing else separates them by more than the report's 3 px)
    "odometry_bias: {forward: 110, right: 0}\n")


def fly(record: Path | None, scenario: Path, seconds: float = 9.0) -> Runtime:
    """Take off, engage the autopilot towards the hop's waypoints, stop after ``seconds``."""
    rt = Runtime.lockstep(plan=HOP, sim_config=scenario, record=record,
                          recorder=FlightRecorder.attach)
    rt.step(1.0)
    assert rt.start_autopilot()
    rt.step(seconds - 1.0)
    rt.close()
    return rt

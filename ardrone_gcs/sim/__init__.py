"""The simulated AR.Drone 1.0: dynamics, firmware, sensors, cameras, UDP server and lockstep."""

from __future__ import annotations

from ardrone_gcs.sim.drone import AT_PORT, NAVDATA_PORT, VIDEO_PORT, Capture, SimDrone, Truth
from ardrone_gcs.sim.lockstep import LockstepSim
from ardrone_gcs.sim.scenario import Scenario, load_scenario, parse_scenario
from ardrone_gcs.sim.server import SimServer

__all__ = ["AT_PORT", "NAVDATA_PORT", "VIDEO_PORT", "Capture", "LockstepSim", "Scenario",
           "SimDrone", "SimServer", "Truth", "load_scenario", "parse_scenario"]

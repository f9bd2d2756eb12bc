"""Simulated identification flights for the identify tests: the excitation flown by hand in the
lockstep runtime (real link, estimator and recorder), over the demo floor, with given dynamics."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

from ardrone_gcs.plan.excite import DURATION_S, motion_at
from ardrone_gcs.record.recorder import FlightRecorder
from ardrone_gcs.runtime import Runtime
from ardrone_gcs.runtime.parts import LinkBundle, PartsFactory

ROOT = Path(__file__).resolve().parents[2]


class DynamicsFactory(PartsFactory):
    """The lockstep simulator built with these DynamicsParams (the scenario's others kept)."""

    def __init__(self, params: Any) -> None:
        super().__init__()
        self.params = params

    def make_lockstep_link(self, scenario, clock, station, on_navdata=None) -> LinkBundle:
        from ardrone_gcs.link.lockstep import LockstepLink
        from ardrone_gcs.runtime.parts import link_options
        from ardrone_gcs.sim import SimDrone

        drone = SimDrone(scenario, params=self.params)
        link = LockstepLink(drone, options=link_options(station), on_navdata=on_navdata)
        return LinkBundle(link=link, advance=link.step, truth=drone.truth)


def fly_excitation(log: Path, params: Any, *, scenario: Path | None = None, seed: int = 3,
                   length_s: float | None = None, moves: bool = True,
                   full_navdata: bool = False) -> Path:
    """Take off, fly the excitation (``moves`` False: hover only), land; the flight log.

    ``full_navdata``: the drone sends full navdata (200 Hz, ``drone: navdata_demo: false``)."""
    from ardrone_gcs.config import StationConfig

    station = StationConfig()
    if full_navdata:
        station = dataclasses.replace(station, drone=dataclasses.replace(station.drone,
                                                                         navdata_demo=False))
    rt = Runtime.lockstep(plan=ROOT / "plans" / "identify.yaml", sim_config=scenario, seed=seed,
                          factory=DynamicsFactory(params), record=log, station=station,
                          recorder=FlightRecorder.attach)
    try:
        rt.step(1.0)
        rt.takeoff()
        rt.run_until(lambda s: s.navdata is not None and s.navdata.control_state == "HOVERING",
                     timeout_s=10.0)
        t, end, dt = 0.0, length_s if length_s is not None else DURATION_S, 0.05
        while t < end:
            m = motion_at(t) if moves else None
            if m is None:
                rt.hover()
            else:
                rt.manual(m)
            rt.step(dt)
            t += dt
        rt.land()
        rt.run_until(lambda s: s.navdata is not None and s.navdata.control_state == "LANDED",
                     timeout_s=10.0)
    finally:
        rt.close()
    return log

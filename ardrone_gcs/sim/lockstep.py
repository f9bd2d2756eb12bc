"""``LockstepSim``: the simulated drone on an in-memory network, stepped in simulated time.

The same ``SimDrone`` core as the UDP server, but its three ports are ``MemoryTransport``
endpoints of a ``MemoryNetwork`` and time moves only when ``step_to(now)`` is called, so a
client written against the ``DatagramTransport`` interface (or driving ``SimDrone`` directly,
as ``link/lockstep.py`` does) runs many times faster than real time, bytes still passing
through the AT, navdata and UVLC codecs. Deterministic for a seed: one thread, FIFO queues,
seeded noise.
"""

from __future__ import annotations

from ardrone_gcs.link.transport import Address, MemoryNetwork, MemoryTransport
from ardrone_gcs.sim.drone import AT_PORT, NAVDATA_PORT, VIDEO_PORT, SimDrone, Truth
from ardrone_gcs.sim.scenario import Scenario

DEFAULT_HOST = "127.0.0.2"


class LockstepSim:
    """A ``SimDrone`` bound on a ``MemoryNetwork``; ``step_to(now)`` moves it to ``now``."""

    def __init__(self, scenario: Scenario | None = None, *, network: MemoryNetwork | None = None,
                 host: str = DEFAULT_HOST, start_time: float = 0.0) -> None:
        self.network = network if network is not None else MemoryNetwork()
        self.drone = SimDrone(scenario, start_time=start_time)
        self.host = host
        self._now = start_time
        self._endpoints: dict[int, MemoryTransport] = {
            port: self.network.bind((host, port)) for port in (NAVDATA_PORT, VIDEO_PORT, AT_PORT)}

    @property
    def now(self) -> float:
        """The simulated time reached so far."""
        return self._now

    def address(self, port: int) -> Address:
        """(host, port) of the drone's endpoint for logical port 5554, 5555 or 5556."""
        return (self.host, port)

    def step_to(self, now: float) -> None:
        """Deliver what clients sent (stamped ``now``), run the drone to ``now``, send its output."""
        if now < self._now:
            raise ValueError(f"lockstep time never goes back ({now} < {self._now})")
        self._now = now
        for port, endpoint in self._endpoints.items():
            while endpoint.pending():
                got = endpoint.recv(0)
                if got is None:
                    break
                self.drone.on_datagram(port, got[0], got[1], now)
        self.drone.advance(now)
        for port, data, dst in self.drone.outgoing():
            self._endpoints[port].send(data, dst)

    def step(self, dt: float) -> None:
        """``step_to(now + dt)``."""
        self.step_to(self._now + dt)

    def truth(self) -> Truth:
        """The true state (tests and reports only)."""
        return self.drone.truth()

    def close(self) -> None:
        """Release the three endpoints."""
        for endpoint in self._endpoints.values():
            endpoint.close()

"""A tiny ground station for the simulator tests: bytes in, bytes out, time as an argument."""

from __future__ import annotations

from collections.abc import Callable, Iterable

from ardrone_gcs.protocol import at
from ardrone_gcs.protocol.navdata import Navdata, NavdataState, decode_navdata
from ardrone_gcs.sim import SimDrone

Maker = Callable[[int], bytes]
NAV = ("127.0.0.1", 45554)
VID = ("127.0.0.1", 45555)
ATS = ("127.0.0.1", 45556)


class CoreClient:
    """Drives a ``SimDrone`` through its ports only: triggers, AT bytes, navdata/video bytes."""

    def __init__(self, drone: SimDrone, t: float = 0.0) -> None:
        self.drone = drone
        self.t = t
        self.seq = 0
        self.navdata: list[tuple[float, Navdata]] = []
        self.raw_navdata: list[bytes] = []
        self.video: list[tuple[float, bytes]] = []
        self.every: Iterable[Maker] = ()

    def trigger(self, video: bool = False, data: bytes = b"\x01\x00\x00\x00") -> None:
        self.drone.on_datagram(5554, data, NAV, self.t)
        if video:
            self.drone.on_datagram(5555, data, VID, self.t)

    def raw_at(self, data: bytes) -> None:
        self.drone.on_datagram(5556, data, ATS, self.t)

    def send(self, *makers: Maker) -> None:
        data = b""
        for make in makers:
            self.seq += 1
            data += make(self.seq)
        self.raw_at(data)

    def wait(self, seconds: float, period: float = 0.03) -> None:
        """Let ``seconds`` pass, sending ``self.every`` each ``period`` (none when empty)."""
        end = self.t + seconds
        while self.t < end - 1e-9:
            if self.every:
                self.send(*self.every)
            self.t = min(end, self.t + period)
            self.drone.advance(self.t)
            self._collect()

    def wait_until(self, predicate: Callable[[Navdata], bool], timeout: float,
                   period: float = 0.03) -> Navdata:
        end = self.t + timeout
        while self.t < end:
            self.wait(period, period)
            if self.navdata and predicate(self.last):
                return self.last
        raise AssertionError(f"condition not met within {timeout} s; last state "
                             f"{self.last.flags!r}" if self.navdata else "no navdata")

    def _collect(self) -> None:
        for port, data, dst in self.drone.outgoing():
            if port == 5554:
                assert dst == NAV
                self.raw_navdata.append(data)
                self.navdata.append((self.t, decode_navdata(data)))
            elif port == 5555:
                assert dst == VID
                self.video.append((self.t, data))

    @property
    def last(self) -> Navdata:
        return self.navdata[-1][1]

    def boot(self, demo: bool = True, video: bool = False) -> None:
        """Trigger, leave bootstrap with navdata_demo, finish the ACK handshake."""
        self.trigger(video=video)
        self.wait(0.2)
        self.send(lambda s: at.config_ids(s, "00000000", "00000000", "00000000"),
                  lambda s: at.config(s, "general:navdata_demo", demo))
        self.wait_until(lambda n: n.has(NavdataState.COMMAND), 1.0)
        self.send(lambda s: at.ctrl(s, at.CTRL_ACK))
        self.wait_until(lambda n: not n.has(NavdataState.COMMAND), 1.0)

    def take_off(self) -> None:
        self.every = (lambda s: at.ref(s, takeoff=True), lambda s: at.pcmd(s, None))
        self.wait(6.0)

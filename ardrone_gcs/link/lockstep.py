"""LockstepLink: the same sessions and sender wired to an in-process SimDrone, in simulated time.

No threads, no sleeps, no sockets: ``step(now)`` moves the simulator to ``now`` and, on the
way, runs every event in time order — the sender's 30 ms grid, the drone's navdata and video
ticks — with every datagram still going through the real encoders and decoders.
"""

from __future__ import annotations

from contextlib import nullcontext
from typing import Any

from ardrone_gcs.link.interface import NavdataCallback, Wire
from ardrone_gcs.link.navdata_session import NavdataSession
from ardrone_gcs.link.sender import CommandSender, LinkOptions
from ardrone_gcs.link.session_link import SessionLink
from ardrone_gcs.link.stats import LinkStats
from ardrone_gcs.link.transport import Address
from ardrone_gcs.link.video_session import Decoder, VideoSession
from ardrone_gcs.protocol.wire import AT_PORT, NAVDATA_PORT, VIDEO_PORT



class LockstepLink(SessionLink):
    """The Link interface over ``sim`` (a SimDrone: ``on_datagram``, ``advance``, ``outgoing``,
    ``next_event_time``, ``now``), driven by ``step(now)`` from the runtime."""

    def __init__(self, sim: Any, *, options: LinkOptions | None = None,
                 on_navdata: NavdataCallback | None = None, decode: Decoder | None = None,
                 drone_host: str = "127.0.0.2", client_host: str = "127.0.0.1") -> None:
        self.sim = sim
        self.options = options or LinkOptions()
        self._now = float(getattr(sim, "now", 0.0))
        self._drone_host = drone_host
        self._client: dict[int, Address] = {NAVDATA_PORT: (client_host, 15554),
                                            VIDEO_PORT: (client_host, 15555),
                                            AT_PORT: (client_host, 15556)}
        super().__init__(   # one thread, no lock: commands apply at the simulated time reached
            NavdataSession((drone_host, NAVDATA_PORT), trigger_s=self.options.trigger_s),
            VideoSession((drone_host, VIDEO_PORT), trigger_s=self.options.video_trigger_s,
                         decode=decode),
            CommandSender(self.options, start=self._now), on_navdata=on_navdata,
            lock=nullcontext())
        self._started = False
        self._closed = False
        self._dumps_seen = 0

    # ---- life cycle ---------------------------------------------------------------------

    @property
    def now(self) -> float:
        """The simulated time the link has reached."""
        return self._now

    def start(self) -> None:
        """Send the triggers (at the current simulated time)."""
        if not self._started:
            self._started = True
            self._io(self._now)

    def close(self) -> bool:
        """Nothing to stop (no threads); idempotent. Returns True."""
        self._closed = True
        return True

    def alive_threads(self) -> list[str]:
        """Always empty: a lockstep link has no threads."""
        return []

    def step(self, now: float) -> None:
        """Run the link and the simulator up to ``now``, every event at its own time."""
        if now < self._now:
            raise ValueError(f"lockstep time never goes back ({now} < {self._now})")
        self.start()
        while True:
            t = min(self.sender.next_deadline, float(self.sim.next_event_time()))
            if t > now:
                break
            self._at(max(t, self._now))
        self._at(now)

    advance = step

    # ---- counters -----------------------------------------------------------------------

    def stats(self) -> LinkStats:
        """A frozen snapshot of the link's counters at the current simulated time."""
        now = self._now
        return LinkStats(self.navdata.stats(now), self.video.stats(now), self.sender.stats(now),
                         errors=self._errors, last_error=self._last_error)

    # ---- internals ----------------------------------------------------------------------

    def _time(self) -> float:
        return self._now

    def _at(self, t: float) -> None:
        self._now = t
        self.sim.advance(t)
        for src_port, data, _dst in self.sim.outgoing():
            self._from_drone(src_port, data, t)
        self._control(t)
        self._io(t)

    def _io(self, t: float) -> None:
        for data, _ in self.navdata.poll(t):
            self.sim.on_datagram(NAVDATA_PORT, data, self._client[NAVDATA_PORT], t)
        for data, _ in self.video.poll(t):
            self.sim.on_datagram(VIDEO_PORT, data, self._client[VIDEO_PORT], t)
        self._out(self.sender.poll(t), t)

    def _control(self, t: float) -> None:
        """The control port in lockstep: each dump the simulator was asked for (CTRL 4), as
        TCP 5559 would carry it (a simulator without one has no control port)."""
        firmware = getattr(self.sim, "firmware", None)
        requests = int(getattr(firmware, "dump_requests", 0))
        if requests > self._dumps_seen:
            self._dumps_seen = requests
            self._dump_bytes(self.sim.config_dump().encode("ascii", "replace"))

    def _emit(self, datagrams: list[bytes]) -> None:
        for data in datagrams:
            self.sim.on_datagram(AT_PORT, data, self._client[AT_PORT], self._now)

    def _from_drone(self, src_port: int, data: bytes, t: float) -> None:
        addr = (self._drone_host, src_port)
        try:
            if src_port == NAVDATA_PORT:
                self._heard(Wire.NAVDATA_RX, data, addr, self._drone_host, t)
                nav = self.navdata.on_datagram(data, addr, t)
                if nav is not None:
                    self._accepted(nav, t)       # t is the time reached (_at), as _time() says
            elif src_port == VIDEO_PORT:
                self._heard(Wire.VIDEO_RX, data, addr, self._drone_host, t)
                picture = self.video.on_datagram(data, addr, t)
                if picture is not None:
                    self._new_capture(self.navdata.pair(picture, t))
        except Exception as exc:              # counted like the threads do, never fatal
            self._count_error("lockstep", exc)

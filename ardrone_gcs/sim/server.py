"""``SimServer``: the simulated drone served in real time over UDP on a loopback address.

Three UDP endpoints (navdata, video, AT; ports configurable, 0 = pick a free one) bound on
``bind`` (default 127.0.0.2: loopback, never all interfaces unless asked for), and the TCP
control port for the configuration dump (5559 with the default ports, else a free one). The
``sim-loop`` thread sleeps until the drone next has something to send
(``SimDrone.next_wake_time``: the next picture and demo navdata at 15 Hz, a delayed datagram's
release, every 5 ms tick in full navdata mode), then takes what arrived meanwhile, each datagram
with its arrival time, feeds it to the ``SimDrone`` core, advances it to now (a wake that fell
behind by more than a frame renders only the newest picture: ``advance(newest_picture=True)``)
and sends what it emits from the matching endpoint to the client's own address and port. A
datagram does not wake the loop: the core runs it at the tick its arrival time falls in, so what
the drone sends is what it would send had it been fed at once (nothing a datagram changes is
seen before the next send), and a flight in demo mode costs ~30 wake-ups a second. The arrival
times are the kernel's (``StampedUdpTransport``, Linux): the datagrams wait in the sockets and
no thread wakes for them. With transports that give no stamps (a ``transport_factory``'s,
another system) one receiver thread per endpoint stamps them on the monotonic clock and queues
them instead.
``start()``/``close()``; a context manager too.
"""

from __future__ import annotations

import select
import threading
from collections import deque
from collections.abc import Callable

from ardrone_gcs.clock import Clock, MonotonicClock
from ardrone_gcs.errors import LinkError
from ardrone_gcs.link.transport import (Address, DatagramTransport, StampedUdpTransport,
                                        UdpTransport, kernel_stamps)
from ardrone_gcs.sim.control import ControlPort
from ardrone_gcs.protocol.wire import AT_PORT, CONTROL_PORT, NAVDATA_PORT, VIDEO_PORT
from ardrone_gcs.sim.drone import SimDrone, Truth
from ardrone_gcs.sim.scenario import Scenario
from ardrone_gcs.threads import NamedThread

DEFAULT_BIND = "127.0.0.2"
MAX_WAIT_S = 0.1                # the longest sleep (the drone's next send is sooner in flight)
Item = tuple[int, bytes, Address, float]


def _udp(addr: Address) -> DatagramTransport:
    """The default endpoint: kernel-stamped where the system gives stamps, else plain UDP."""
    return StampedUdpTransport(addr) if kernel_stamps() else UdpTransport(addr)


def serve_alone() -> None:
    """Settings for a process that serves only the simulator (``ardrone-gcs sim``, the
    ``--sim`` child): OpenCV on one thread. Its pictures are 176x144: handing a remap or a
    transform of that size to a worker thread and waiting for it cost more than the work
    (measured: 7.5 -> 6.3 % of a core for the whole simulator in flight, same pictures)."""
    import cv2

    cv2.setNumThreads(1)


class SimServer:
    """A ``SimDrone`` behind real UDP sockets, running in real time in its own threads."""

    def __init__(self, scenario: Scenario | None = None, *, bind: str = DEFAULT_BIND,
                 navdata_port: int = NAVDATA_PORT, video_port: int = VIDEO_PORT,
                 at_port: int = AT_PORT, control_port: int | None = None,
                 clock: Clock | None = None,
                 transport_factory: Callable[[Address], DatagramTransport] | None = None,
                 host: str | None = None) -> None:
        bind = host if host is not None else bind          # ``host=`` is accepted as an alias
        self.clock = clock or MonotonicClock()
        self.drone = SimDrone(scenario, start_time=self.clock.now())
        factory = transport_factory or _udp
        self._transports: dict[int, DatagramTransport] = {}
        try:
            for logical, port in ((NAVDATA_PORT, navdata_port), (VIDEO_PORT, video_port),
                                  (AT_PORT, at_port)):
                self._transports[logical] = factory((bind, port))
        except LinkError:
            self._close_transports()
            raise
        self.host = bind
        self.errors = 0
        self.last_error: str | None = None
        if control_port is None:
            defaults = (navdata_port, video_port, at_port) == (NAVDATA_PORT, VIDEO_PORT, AT_PORT)
            control_port = CONTROL_PORT if defaults else 0
        self.control: ControlPort | None = None
        try:
            self.control = ControlPort(bind, control_port)
        except OSError as exc:            # the UDP drone works without it; say why
            self._error(exc)
        self._dumps = 0
        self._queue: deque[Item] = deque()          # appended by the receivers, taken by the loop
        #: the endpoints the loop reads itself (kernel stamps), else receiver threads read them all
        self._stamped = [(p, t) for p, t in self._transports.items()
                         if isinstance(t, StampedUdpTransport)]
        if len(self._stamped) != len(self._transports):
            self._stamped = []
        self._read_at = self.clock.now()            # when the loop last read the sockets
        self._poll = select.poll()                  # which of them hold datagrams
        self._by_fd: dict[int, tuple[int, StampedUdpTransport]] = {}
        for logical, transport in self._stamped:
            self._by_fd[transport.fileno()] = (logical, transport)
            self._poll.register(transport.fileno(), select.POLLIN)
        self._got: list[tuple[bytes, Address, float]] = []
        self._lock = threading.Lock()
        self._stop = threading.Event()
        #: held while serving; the loop sleeps on it (one C call, cheaper than an Event's wait)
        #: and ``close`` releases it to wake the loop at once
        self._wake = threading.Lock()
        self._wake.acquire()
        self._threads: list[threading.Thread] = []
        #: wakes that only sent delayed datagrams (``SimDrone.release_only``: no reads, no ticks)
        self.release_only_wakes = 0

    @property
    def ports(self) -> dict[str, int]:
        """The bound ports: {"navdata", "video", "at"} and "control" (TCP) when it is open."""
        ports = {name: self._transports[p].local_address[1]
                 for name, p in (("navdata", NAVDATA_PORT), ("video", VIDEO_PORT), ("at", AT_PORT))}
        if self.control is not None:
            ports["control"] = self.control.port
        return ports

    def address(self, name: str) -> Address:
        """(host, port) of the "navdata", "video" or "at" endpoint."""
        return (self.host, self.ports[name])

    def truth(self) -> Truth:
        """The simulated drone's true state now (tests and reports only)."""
        with self._lock:
            return self.drone.truth()

    def counters(self) -> dict[str, int]:
        """A copy of the core's counters plus the server's error count."""
        with self._lock:
            return dict(self.drone.counters, server_errors=self.errors)

    def start(self) -> "SimServer":
        """Start the simulation loop (and the receiver threads where the sockets give no stamps)."""
        if self._threads:
            return self
        for logical, transport in self._transports.items():
            if self._stamped:
                break
            self._threads.append(NamedThread(target=self._receive, args=(logical, transport),
                                             name=f"sim-rx-{logical}", daemon=True))
        self._threads.append(NamedThread(target=self._loop, name="sim-loop", daemon=True))
        # the floor build is pure computation: a daemon thread, not joined at close
        NamedThread(target=self._prepare, name="sim-floor", daemon=True).start()
        for t in self._threads:
            t.start()
        if self.control is not None:
            self.control.start()
        return self

    def close(self) -> None:
        """Stop the threads (bounded join) and release the sockets; idempotent."""
        self._stop.set()
        if self._wake.locked():
            try:
                self._wake.release()
            except RuntimeError:             # released meanwhile by another close()
                pass
        self._close_transports()
        for t in self._threads:
            t.join(timeout=1.0)
        self._threads = []

    def __enter__(self) -> "SimServer":
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _close_transports(self) -> None:
        for transport in self._transports.values():
            transport.close()
        if getattr(self, "control", None) is not None:
            self.control.close()  # type: ignore[union-attr]

    def _receive(self, logical: int, transport: DatagramTransport) -> None:
        while not self._stop.is_set():
            try:
                got = transport.recv(0.5)
            except Exception as exc:  # noqa: BLE001 - a worker loop never dies of one error
                if self._stop.is_set():
                    return
                self._error(exc)
                continue
            if got is not None:
                self._queue.append((logical, got[0], got[1], self.clock.now()))

    def _read(self) -> None:
        """Queue what waits in the sockets, each datagram at its kernel arrival time (never
        before the previous read: a clock step cannot move it back further)."""
        got = self._got
        for fd, _events in self._poll.poll(0):
            if fd not in self._by_fd:
                continue
            logical, transport = self._by_fd[fd]
            got.clear()
            try:
                transport.drain(got)
            except LinkError as exc:
                if self._stop.is_set():
                    return
                self._error(exc)
            if got:
                now = self.clock.now()
                floor = self._read_at
                for data, src, age in got:
                    at = now - age
                    self._queue.append((logical, data, src, at if at > floor else floor))
        self._read_at = self.clock.now()

    def _prepare(self) -> None:
        try:
            self.drone.bottom.prepare()      # the floor raster, before a bottom picture is due
        except Exception as exc:  # noqa: BLE001
            self._error(exc)

    def _loop(self) -> None:
        while not self._stop.is_set():
            try:
                self._cycle()
            except Exception as exc:  # noqa: BLE001
                self._error(exc)

    def _cycle(self) -> None:
        with self._lock:
            wait = self.drone.next_wake_time() - self.clock.now()
        if wait > 0 and self._wake.acquire(timeout=min(wait, MAX_WAIT_S)):
            return                                # released: closing
        with self._lock:
            only = self.drone.release_only(self.clock.now())
            out = self.drone.outgoing() if only else []
        if only:                                  # the video alone: no reads, no ticks
            self.release_only_wakes += 1
            self._send_all(out)
            return
        if self._stamped:
            self._read()
        queued = self._queue
        with self._lock:
            while queued:
                port, data, src, at = queued.popleft()
                self.drone.on_datagram(port, data, src, at)
            self.drone.advance(self.clock.now(), newest_picture=True)   # late: no backlog
            out = self.drone.outgoing()
            dump = None
            if self.drone.firmware.dump_requests > self._dumps:
                self._dumps = self.drone.firmware.dump_requests
                dump = self.drone.config_dump()
        if dump is not None and self.control is not None:
            self.control.send_dump(dump)
        self._send_all(out)

    def _send_all(self, out: list[tuple[int, bytes, Address]]) -> None:
        for port, data, dst in out:
            try:
                self._transports[port].send(data, dst)
            except LinkError as exc:
                if self._stop.is_set():
                    return
                with self._lock:
                    self.drone.forget_client(dst)
                self._error(exc)

    def _error(self, exc: BaseException) -> None:
        self.errors += 1
        self.last_error = f"{type(exc).__name__}: {exc}"

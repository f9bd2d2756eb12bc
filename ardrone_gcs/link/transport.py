"""Datagram transports: the interface every worker is given, over UDP or in memory."""

from __future__ import annotations

import errno
import queue
import socket
import struct
import sys
import threading
import time
from typing import Any, Protocol

from ardrone_gcs.errors import LinkError

Address = tuple[str, int]
#: Linux's SO_TIMESTAMPNS (include/uapi/asm-generic/socket.h: 35; Python's socket module does not
#: name it): each datagram then carries the kernel's receive time, a struct timespec of
#: CLOCK_REALTIME, as ancillary data of the same number
SO_TIMESTAMPNS = 35
_TIMESPEC = struct.Struct("@ll")


class DatagramTransport(Protocol):
    """One bound datagram endpoint. Thread-safe: one thread may receive while others send."""

    @property
    def local_address(self) -> Address:
        """The (host, port) this endpoint is bound to."""
        ...

    def send(self, data: bytes, addr: Address) -> None:
        """Send one datagram to ``addr``; errors of the network are raised as LinkError."""
        ...

    def recv(self, timeout: float | None) -> tuple[bytes, Address] | None:
        """The next datagram and its sender, or None after ``timeout`` seconds (or once closed)."""
        ...

    def close(self) -> None:
        """Release the endpoint; a blocked ``recv`` returns None soon after."""
        ...


class UdpTransport:
    """A UDP socket bound to ``bind`` (host, port); port 0 picks a free one.

    A subclass may extend ``_recvfrom`` (how one datagram is read, e.g. with its kernel receive
    stamp) while ``recv`` keeps the timeout, close and error handling.
    """

    MAX_DATAGRAM = 65535

    def __init__(self, bind: Address, *, reuse: bool = False) -> None:
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        if reuse:
            self._sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self._sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
        try:
            self._sock.bind(bind)
        except OSError as exc:
            self._sock.close()
            error = LinkError(f"cannot bind UDP {bind[0]}:{bind[1]}: {exc.strerror or exc}")
            error.in_use = exc.errno == errno.EADDRINUSE      # the port is another program's
            raise error from exc
        self._closed = False

    @property
    def local_address(self) -> Address:
        host, port = self._sock.getsockname()[:2]
        return (host, port)

    def send(self, data: bytes, addr: Address) -> None:
        if self._closed:
            raise LinkError("send on a closed transport")
        try:
            self._sock.sendto(data, addr)
        except OSError as exc:
            raise LinkError(f"cannot send to {addr[0]}:{addr[1]}: {exc.strerror or exc}") from exc

    def recv(self, timeout: float | None) -> tuple[bytes, Address] | None:
        if self._closed:
            return None
        try:
            self._sock.settimeout(timeout)
            data, addr = self._recvfrom()
        except (socket.timeout, BlockingIOError):
            return None
        except OSError:
            if self._closed:
                return None
            raise
        return data, (addr[0], addr[1])

    def _recvfrom(self) -> tuple[bytes, Any]:
        """One datagram and its sender's address, read from the socket (timeout already set)."""
        return self._sock.recvfrom(self.MAX_DATAGRAM)

    def close(self) -> None:
        if not self._closed:
            self._closed = True
            self._sock.close()


_stamps: bool | None = None


def kernel_stamps() -> bool:
    """Whether this system's UDP sockets give kernel receive stamps (``StampedUdpTransport``);
    tried once."""
    global _stamps
    if _stamps is None:
        _stamps = False
        if sys.platform.startswith("linux"):
            try:
                with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
                    probe.setsockopt(socket.SOL_SOCKET, SO_TIMESTAMPNS, 1)
                    _stamps = bool(probe.getsockopt(socket.SOL_SOCKET, SO_TIMESTAMPNS))
            except OSError:
                pass
    return _stamps


class StampedUdpTransport(UdpTransport):
    """A ``UdpTransport`` that also hands over, without blocking, every datagram waiting in its
    socket with the time the kernel received it (Linux ``SO_TIMESTAMPNS``).

    A server that needs a datagram's arrival time but not the datagram itself at once can leave
    it in the socket and read it when it wakes for its own reasons: no receiver thread, no
    wake-up per datagram (the simulator's ``SimServer``). ``LinkError`` at construction where
    the kernel gives no stamps (not Linux).
    """

    def __init__(self, bind: Address, *, reuse: bool = False) -> None:
        super().__init__(bind, reuse=reuse)
        try:
            if not sys.platform.startswith("linux"):
                raise OSError(errno.ENOPROTOOPT, "kernel receive stamps need Linux")
            self._sock.setsockopt(socket.SOL_SOCKET, SO_TIMESTAMPNS, 1)
        except OSError as exc:
            self.close()
            raise LinkError(f"no kernel receive stamps on {bind[0]}:{bind[1]}: "
                            f"{exc.strerror or exc}") from exc
        self._anc_size = socket.CMSG_SPACE(_TIMESPEC.size)
        self._buffer = bytearray(self.MAX_DATAGRAM)
        self._view = memoryview(self._buffer)

    def fileno(self) -> int:
        """The socket's file descriptor (to poll it; -1 once closed)."""
        return self._sock.fileno()

    def receive(self) -> tuple[bytes, Address, float] | None:
        """The oldest datagram waiting now, without blocking, as (data, sender, age_s): how long
        before this call returned the kernel received it (>= 0; 0 if it came without a stamp).
        None when none waits, or once closed. An error of the network (e.g. an ICMP "port
        unreachable" the kernel reports on this socket) is raised as ``LinkError``."""
        if self._closed:
            return None
        sock = self._sock
        if sock.gettimeout() != 0.0:
            sock.settimeout(0.0)                       # recvmsg then never waits
        try:
            size, anc, _flags, addr = sock.recvmsg_into((self._buffer,), self._anc_size)
        except BlockingIOError:
            return None
        except OSError as exc:
            if self._closed:
                return None
            raise LinkError(f"UDP {self.local_address[1]}: {exc.strerror or exc}") from exc
        stamp = 0.0
        for level, kind, raw in anc:
            if level == socket.SOL_SOCKET and kind == SO_TIMESTAMPNS and len(raw) >= _TIMESPEC.size:
                sec, nsec = _TIMESPEC.unpack_from(raw)
                stamp = sec + nsec * 1e-9
        data = self._view[:size].tobytes()
        return data, (addr[0], addr[1]), max(0.0, time.time() - stamp) if stamp else 0.0

    def drain(self, into: list[tuple[bytes, Address, float]]) -> int:
        """Append every datagram waiting now to ``into``, oldest first, as ``receive`` gives
        them. Returns how many. An error of the network is raised as ``LinkError`` after the
        datagrams read before it were appended; nothing is read once closed."""
        start = len(into)
        while (item := self.receive()) is not None:
            into.append(item)
        return len(into) - start


class MemoryNetwork:
    """A set of in-memory endpoints addressed by (host, port): python-can's VirtualBus for UDP."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._endpoints: dict[Address, MemoryTransport] = {}
        self._next_port = 40000

    def bind(self, addr: Address) -> "MemoryTransport":
        """A new endpoint at ``addr`` (port 0 picks a free one)."""
        with self._lock:
            host, port = addr
            if port == 0:
                while (host, self._next_port) in self._endpoints:
                    self._next_port += 1
                port = self._next_port
                self._next_port += 1
            if (host, port) in self._endpoints:
                raise LinkError(f"address in use: {host}:{port}")
            endpoint = MemoryTransport(self, (host, port))
            self._endpoints[(host, port)] = endpoint
            return endpoint

    def _deliver(self, data: bytes, src: Address, dst: Address) -> None:
        with self._lock:
            endpoint = self._endpoints.get(dst)
        if endpoint is not None:           # like UDP: nobody listening, the datagram is lost
            endpoint._inbox.put((bytes(data), src))

    def _unbind(self, addr: Address) -> None:
        with self._lock:
            self._endpoints.pop(addr, None)


class MemoryTransport:
    """An endpoint of a MemoryNetwork; same interface and semantics as UdpTransport."""

    def __init__(self, network: MemoryNetwork, addr: Address) -> None:
        self._network = network
        self._addr = addr
        self._inbox: queue.Queue[tuple[bytes, Address] | None] = queue.Queue()
        self._closed = False

    @property
    def local_address(self) -> Address:
        return self._addr

    def send(self, data: bytes, addr: Address) -> None:
        if self._closed:
            raise LinkError("send on a closed transport")
        self._network._deliver(data, self._addr, addr)

    def recv(self, timeout: float | None) -> tuple[bytes, Address] | None:
        if self._closed:
            return None
        try:
            item = self._inbox.get(timeout=timeout) if timeout != 0 else self._inbox.get_nowait()
        except queue.Empty:
            return None
        return item

    def pending(self) -> int:
        """Datagrams waiting to be received (for lockstep loops)."""
        return self._inbox.qsize()

    def close(self) -> None:
        if not self._closed:
            self._closed = True
            self._network._unbind(self._addr)
            self._inbox.put(None)

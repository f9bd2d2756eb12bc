"""The simulated drone's control port (TCP 5559): the configuration dump of spec 4.9.

Clients connect (the SDK's control thread does); whenever the drone is asked for its
configuration (``AT*CTRL=<seq>,4,0``) every connected client receives the ``key = value``
lines, ended by a NUL byte. What clients write on the port is read and ignored.

The ``sim-control`` thread sleeps in one ``select`` on the listener, the clients and a wake-up
socket (``close`` writes to it): it wakes only when a client connects, writes or hangs up
(it woke every 0.2 s to look for them: 5 wakes a second of a flying simulator, session 8).
"""

from __future__ import annotations

import select
import socket
import threading

from ardrone_gcs.threads import NamedThread


class ControlPort:
    """A TCP listener on (host, port) that sends the configuration dump to its clients."""

    def __init__(self, host: str, port: int) -> None:
        self._server = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self._server.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            self._server.bind((host, port))
        except OSError:
            self._server.close()
            raise
        self._server.listen(4)
        self._server.setblocking(False)             # accepted after select says it is ready
        self._wake_r, self._wake_w = socket.socketpair()
        self._clients: list[socket.socket] = []
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.dumps_sent = 0
        self.errors = 0

    @property
    def port(self) -> int:
        """The bound port."""
        return int(self._server.getsockname()[1])

    def start(self) -> None:
        """Accept clients in the ``sim-control`` thread."""
        self._thread = NamedThread(target=self._accept, name="sim-control", daemon=True)
        self._thread.start()

    def send_dump(self, text: str) -> None:
        """Send ``text`` (already NUL-ended) to every connected client; drop the dead ones."""
        data = text.encode("ascii", "replace")
        with self._lock:
            alive = []
            for client in self._clients:
                try:
                    client.sendall(data)
                    alive.append(client)
                    self.dumps_sent += 1
                except OSError:
                    self.errors += 1
                    client.close()
            self._clients = alive

    def close(self) -> None:
        """Stop accepting, close every connection; bounded join."""
        self._stop.set()
        try:
            self._wake_w.send(b"x")                 # out of its select
        except OSError:
            pass
        if self._thread is not None:
            self._thread.join(timeout=1.0)
        self._server.close()
        with self._lock:
            for client in self._clients:
                client.close()
            self._clients = []
        self._wake_r.close()
        self._wake_w.close()

    def _accept(self) -> None:
        while not self._stop.is_set():
            with self._lock:
                watched = [self._server, self._wake_r, *self._clients]
            try:
                ready, _, _ = select.select(watched, [], [])
            except (OSError, ValueError):
                return                      # closed
            if self._stop.is_set():
                return
            if len(ready) > (self._server in ready) + (self._wake_r in ready):
                self._drain()               # a client wrote or hung up
            if self._server in ready:
                try:
                    client, _ = self._server.accept()
                except (BlockingIOError, InterruptedError):
                    continue                # gone meanwhile
                except OSError:
                    return                  # closed
                client.setblocking(False)
                with self._lock:
                    self._clients.append(client)

    def _drain(self) -> None:
        """Read (and ignore) what clients wrote; forget the ones that hung up."""
        with self._lock:
            alive = []
            for client in self._clients:
                try:
                    if client.recv(4096) == b"":
                        client.close()
                        continue
                except BlockingIOError:
                    pass
                except OSError:
                    client.close()
                    continue
                alive.append(client)
            self._clients = alive

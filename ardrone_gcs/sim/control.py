"""The simulated drone's control port (TCP 5559): the configuration dump of spec 4.9.

Clients connect (the SDK's control thread does); whenever the drone is asked for its
configuration (``AT*CTRL=<seq>,4,0``) every connected client receives the ``key = value``
lines, ended by a NUL byte. What clients write on the port is read and ignored.
"""

from __future__ import annotations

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
        self._server.settimeout(0.2)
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
        self._server.close()
        with self._lock:
            for client in self._clients:
                client.close()
            self._clients = []
        if self._thread is not None:
            self._thread.join(timeout=1.0)

    def _accept(self) -> None:
        while not self._stop.is_set():
            try:
                client, _ = self._server.accept()
            except (socket.timeout, TimeoutError):
                self._drain()
                continue
            except OSError:
                return                      # closed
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

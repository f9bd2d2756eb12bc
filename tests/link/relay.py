"""A loopback UDP relay between the link and the simulator's server, to cut the drone's Wi-Fi.

The link talks to the relay's three ports on ``host`` as if it were the drone; the relay
forwards to the SimServer and back. ``mute_drone`` drops what the drone sends (navdata and
video: the drone goes silent); every AT datagram passing through is logged with its time.
"""

from __future__ import annotations

import selectors
import socket
import threading
import time

Address = tuple[str, int]


class Relay:
    """Forwards client <-> server for the channels of ``server`` (name -> (host, port))."""

    def __init__(self, host: str, server: dict[str, Address]) -> None:
        self._sel = selectors.DefaultSelector()
        self._server = server
        self.ports: dict[str, int] = {}
        self._front: dict[str, socket.socket] = {}
        self._back: dict[str, socket.socket] = {}
        self._client: dict[str, Address | None] = {}
        for name in server:
            front = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            front.bind((host, 0))
            back = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            back.bind(("127.0.0.1", 0))
            self._front[name], self._back[name], self._client[name] = front, back, None
            self.ports[name] = front.getsockname()[1]
            self._sel.register(front, selectors.EVENT_READ, (name, "up"))
            self._sel.register(back, selectors.EVENT_READ, (name, "down"))
        self.host = host
        self.mute_drone = False
        self.dropped = 0
        self.at_log: list[tuple[float, bytes]] = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="test-relay", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while not self._stop.is_set():
            for key, _ in self._sel.select(0.05):
                name, direction = key.data
                try:
                    data, addr = key.fileobj.recvfrom(65535)      # type: ignore[union-attr]
                except OSError:
                    continue
                if direction == "up":
                    self._client[name] = addr
                    if name == "at":
                        self.at_log.append((time.monotonic(), data))
                    self._back[name].sendto(data, self._server[name])
                elif self.mute_drone:
                    self.dropped += 1
                elif self._client[name] is not None:
                    self._front[name].sendto(data, self._client[name])

    def close(self) -> None:
        """Stop the thread and close the sockets."""
        self._stop.set()
        self._thread.join(1.0)
        for sock in list(self._front.values()) + list(self._back.values()):
            sock.close()
        self._sel.close()

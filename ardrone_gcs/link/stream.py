"""StreamSession: what the navdata and video receivers share (trigger, source filter, latest).

Spec 2, 3.4 and 5.1: each stream is started by a 4-byte trigger ``01 00 00 00`` sent to the
drone's port, and the trigger is sent again after every ``trigger_s`` without a datagram from
the drone; only datagrams from the drone's host count (others are counted as foreign); the
latest published value is kept with its receive time. Sans-thread: time is an argument.
"""

from __future__ import annotations

from typing import Generic, TypeVar

from ardrone_gcs.link.stats import RateMeter
from ardrone_gcs.link.transport import Address

#: int32 1 = unicast (spec 2, step 2): what starts (and restarts) a stream
TRIGGER = b"\x01\x00\x00\x00"

T = TypeVar("T")


class StreamSession(Generic[T]):
    """One stream from one drone: ``poll`` for the trigger to send, ``latest`` for what it has."""

    def __init__(self, drone: Address, trigger_s: float) -> None:
        self.drone = drone                       # (host, port) of the drone's stream
        self._trigger_s = trigger_s
        self._last_rx: float | None = None      # any datagram from the drone
        self._last_trigger: float | None = None
        self._latest: tuple[T, float] | None = None
        self._rate = RateMeter()
        self.received = 0
        self.foreign = 0
        self.triggers = 0

    def poll(self, now: float) -> list[tuple[bytes, Address]]:
        """The trigger to send now (at the start and after each ``trigger_s`` of silence)."""
        if self._last_trigger is not None:
            quiet_since = self._last_trigger if self._last_rx is None \
                else max(self._last_trigger, self._last_rx)
            if now - quiet_since < self._trigger_s:
                return []
            self._on_silence()
        self._last_trigger = now
        self.triggers += 1
        return [(TRIGGER, self.drone)]

    def trigger_due(self) -> float:
        """When ``poll`` sends the trigger next (-inf before the first: at once), unless a
        datagram from the drone comes first (it moves this later): how long a receive may
        wait without making a trigger late."""
        if self._last_trigger is None:
            return -float("inf")
        quiet_since = self._last_trigger if self._last_rx is None \
            else max(self._last_trigger, self._last_rx)
        return quiet_since + self._trigger_s

    def latest(self) -> tuple[T, float] | None:
        """The latest published value (accepted navdata, complete picture) and its receive time."""
        return self._latest

    def _on_silence(self) -> None:
        """Called before the trigger is sent again after ``trigger_s`` of silence."""

    def _foreign(self, addr: Address) -> bool:
        """True, and counted, for a datagram from another host than the drone's."""
        if addr[0] != self.drone[0]:
            self.foreign += 1
            return True
        return False

    def _arrived(self, addr: Address, now: float) -> bool:
        """Filter one datagram: False for a foreign one, else counted as received at ``now``."""
        if self._foreign(addr):
            return False
        self.received += 1
        self._last_rx = now
        return True

    def _publish(self, value: T, now: float) -> None:
        """Keep ``value`` as the latest, received at ``now`` (and count it in the rate)."""
        self._rate.mark(now)
        self._latest = (value, now)

    def _age_s(self, now: float) -> float | None:
        """Seconds since the latest value was received; None before the first."""
        return None if self._latest is None else now - self._latest[1]

"""EventLog: a bounded, thread-safe log of state changes, warnings and errors."""

from __future__ import annotations

import collections
import threading
from typing import Callable

from ardrone_gcs.runtime.snapshot import Alert, Event

LEVELS = ("info", "warning", "error")


class EventLog:
    """The last ``maxlen`` events; repeated identical lines are folded into one."""

    def __init__(self, maxlen: int = 200, listener: Callable[[Event], None] | None = None) -> None:
        self._events: collections.deque[Event] = collections.deque(maxlen=maxlen)
        self._lock = threading.Lock()
        self._last_text: str | None = None
        self._listener = listener          # told each new event (after it is kept)

    def add(self, time_s: float, level: str, text: str) -> None:
        """Append one event (``level`` is info, warning or error)."""
        if level not in LEVELS:
            level = "info"
        with self._lock:
            if text == self._last_text and self._events:
                return
            self._last_text = text
            event = Event(round(time_s, 3), level, text)
            self._events.append(event)
        if self._listener is not None:
            self._listener(event)

    def info(self, time_s: float, text: str) -> None:
        self.add(time_s, "info", text)

    def warning(self, time_s: float, text: str) -> None:
        self.add(time_s, "warning", text)

    def error(self, time_s: float, text: str) -> None:
        self.add(time_s, "error", text)

    def events(self) -> tuple[Event, ...]:
        """All kept events, oldest first."""
        with self._lock:
            return tuple(self._events)


class AlertBoard:
    """Alerts (a failsafe, low battery, a lost link) kept until the pilot acknowledges them.

    Each alert has a growing number, so that the UI rings the bell once per new one; an alert
    raised again while still shown is not added twice.
    """

    def __init__(self) -> None:
        self._alerts: list[Alert] = []
        self._seq = 0
        self.acknowledged = 0

    def raise_(self, time_s: float, kind: str, text: str) -> None:
        """A new alert (``kind``: failsafe, battery, link), unless the same one is shown."""
        if any(a.kind == kind and a.text == text for a in self.pending()):
            return
        self._seq += 1
        self._alerts.append(Alert(self._seq, round(time_s, 3), kind, text))
        del self._alerts[:-20]

    def pending(self) -> tuple[Alert, ...]:
        """The alerts not yet acknowledged, oldest first."""
        return tuple(a for a in self._alerts if a.seq > self.acknowledged)

    def acknowledge(self, time_s: float) -> int:
        """Every alert so far has been seen; returns how many were pending."""
        n = len(self.pending())
        self.acknowledged = self._seq
        return n

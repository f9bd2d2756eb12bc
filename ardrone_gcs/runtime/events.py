"""EventLog: a bounded, thread-safe log of state changes, warnings and errors."""

from __future__ import annotations

import collections
import threading

from ardrone_gcs.runtime.snapshot import Event

LEVELS = ("info", "warning", "error")


class EventLog:
    """The last ``maxlen`` events; repeated identical lines are folded into one."""

    def __init__(self, maxlen: int = 200) -> None:
        self._events: collections.deque[Event] = collections.deque(maxlen=maxlen)
        self._lock = threading.Lock()
        self._last_text: str | None = None

    def add(self, time_s: float, level: str, text: str) -> None:
        """Append one event (``level`` is info, warning or error)."""
        if level not in LEVELS:
            level = "info"
        with self._lock:
            if text == self._last_text and self._events:
                return
            self._last_text = text
            self._events.append(Event(round(time_s, 3), level, text))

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

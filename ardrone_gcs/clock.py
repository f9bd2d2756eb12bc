"""Clocks: the monotonic clock of real time and a manual clock for tests and lockstep runs."""

from __future__ import annotations

import threading
import time
from typing import Protocol


class Clock(Protocol):
    """Seconds on a monotonic time line; only the runtime and the link read one."""

    def now(self) -> float:
        """Current time in seconds."""
        ...

    def sleep_until(self, deadline: float) -> None:
        """Block (real clock) or jump (manual clock) until ``now() >= deadline``."""
        ...


class MonotonicClock:
    """Real time, from ``time.monotonic()``."""

    def now(self) -> float:
        return time.monotonic()

    def sleep_until(self, deadline: float) -> None:
        delay = deadline - time.monotonic()
        if delay > 0:
            time.sleep(delay)


class ManualClock:
    """Time that moves only when told to: deterministic tests and lockstep simulation."""

    def __init__(self, start: float = 0.0) -> None:
        self._now = float(start)
        self._lock = threading.Lock()

    def now(self) -> float:
        with self._lock:
            return self._now

    def advance(self, dt: float) -> float:
        """Move time forward by ``dt`` seconds (never backward) and return the new time."""
        if dt < 0:
            raise ValueError(f"a clock never goes back (dt={dt})")
        with self._lock:
            self._now += dt
            return self._now

    def set(self, t: float) -> None:
        """Jump to ``t``, which must not be earlier than now."""
        with self._lock:
            if t < self._now:
                raise ValueError(f"a clock never goes back ({t} < {self._now})")
            self._now = float(t)

    def sleep_until(self, deadline: float) -> None:
        with self._lock:
            if deadline > self._now:
                self._now = float(deadline)

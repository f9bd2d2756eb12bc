"""Rate and loss meters over a sliding window of runtime time (time is an argument)."""

from __future__ import annotations

import collections


class RateMeter:
    """Events per second over the last ``window_s`` seconds."""

    def __init__(self, window_s: float = 2.0) -> None:
        self.window_s = window_s
        self._times: collections.deque[float] = collections.deque()
        self.total = 0
        self.last: float | None = None

    def mark(self, now: float) -> None:
        """Count one event at ``now``."""
        self._times.append(now)
        self.total += 1
        self.last = now
        self._trim(now)

    def rate(self, now: float) -> float:
        """Events per second in the window ending at ``now``."""
        self._trim(now)
        if len(self._times) < 2:
            return 0.0
        span = max(now - self._times[0], self._times[-1] - self._times[0])
        return (len(self._times) - 1) / span if span > 0 else 0.0

    def age(self, now: float) -> float | None:
        """Seconds since the last event, None if none yet."""
        return None if self.last is None else max(0.0, now - self.last)

    def _trim(self, now: float) -> None:
        while self._times and self._times[0] < now - self.window_s:
            self._times.popleft()


class SequenceLoss:
    """Lost packets from gaps in sequence numbers, over the last ``window`` packets."""

    def __init__(self, window: int = 200) -> None:
        self._gaps: collections.deque[tuple[int, int]] = collections.deque(maxlen=window)
        self._last: int | None = None

    def see(self, sequence: int) -> None:
        """Record one received sequence number (a reset or reorder counts as no loss)."""
        if self._last is not None and sequence > self._last:
            self._gaps.append((1, sequence - self._last - 1))
        elif self._last is None or sequence != self._last:
            self._gaps.append((1, 0))
        self._last = sequence

    def loss_pct(self) -> float:
        """Lost / (received + lost), in percent."""
        received = sum(r for r, _ in self._gaps)
        lost = sum(m for _, m in self._gaps)
        if received + lost == 0:
            return 0.0
        return 100.0 * lost / (received + lost)

"""Rate and loss meters over a sliding window of runtime time (time is an argument).

``RateMeter`` is the link's (``link.stats``), so that a rate reads the same wherever it is shown.
"""

from __future__ import annotations

import collections

from ardrone_gcs.link.stats import RateMeter

__all__ = ["RateMeter", "SequenceLoss"]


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

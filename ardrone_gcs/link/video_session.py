"""The video receiver (the seed's Video Decoder module), sans-thread: trigger, decode, keep latest.

Spec 5.1-5.2: a trigger ``01 00 00 00`` goes to the drone's video port at the start and after
every ``trigger_s`` without a datagram; each datagram is one UVLC picture. Only complete
pictures are published (partial ones are counted as damaged); a gap in frame numbers counts
the missing pictures as dropped, and so does a datagram skipped because a newer one was
already waiting (``on_datagrams`` decodes only the newest of a backlog).
"""

from __future__ import annotations

import time
from collections import deque
from typing import Callable

from ardrone_gcs.errors import VideoError
from ardrone_gcs.link.stats import VideoStats
from ardrone_gcs.link.stream import StreamSession
from ardrone_gcs.link.transport import Address

Decoder = Callable[[bytes], object]     # decode_picture: bytes -> Picture, raises VideoError


def _default_decoder() -> Decoder:
    from ardrone_gcs.protocol.uvlc import decode_picture
    return decode_picture


class VideoSession(StreamSession[object]):
    """Pictures from one drone: ``on_datagram(s)`` to decode, ``poll`` for triggers."""

    def __init__(self, drone: Address, *, trigger_s: float = 1.0,
                 decode: Decoder | None = None) -> None:
        super().__init__(drone, trigger_s)      # drone: (host, video port) of the drone
        self._decode = decode or _default_decoder()
        self._last_frame: int | None = None
        self._decode_s: deque[float] = deque(maxlen=30)
        self.decoded = 0
        self.dropped = 0
        self.damaged = 0
        self.malformed = 0

    def on_datagrams(self, batch: list[tuple[bytes, Address]], now: float) -> object | None:
        """A backlog received together: decode only the newest from the drone, skip the rest."""
        mine = [data for data, addr in batch if not self._foreign(addr)]
        if not mine:
            return None
        self.received += len(mine) - 1           # skipped: the frame-number gap counts them
        return self.on_datagram(mine[-1], self.drone, now)

    def on_datagram(self, data: bytes, addr: Address, now: float) -> object | None:
        """Decode one datagram; return the Picture when it is published, else None."""
        if not self._arrived(addr, now):
            return None
        start = time.perf_counter()              # decode cost (a measurement, not logic time)
        try:
            picture = self._decode(data)
        except VideoError:
            self.malformed += 1
            return None
        finally:
            self._decode_s.append(time.perf_counter() - start)
        frame = int(getattr(picture, "frame_number", 0))
        if self._last_frame is not None and frame > self._last_frame + 1:
            self.dropped += frame - self._last_frame - 1
        if self._last_frame is None or frame > self._last_frame or frame + 1000 < self._last_frame:
            self._last_frame = frame             # (a big step back: the drone restarted)
        if not getattr(picture, "complete", True):
            self.damaged += 1
            return None
        self.decoded += 1
        self._publish(picture, now)
        return picture

    def stats(self, now: float) -> VideoStats:
        """Counters at ``now``."""
        times = list(self._decode_s)             # one C-level copy: safe beside the video thread
        mean = (1000.0 * sum(times) / len(times)) if times else None
        return VideoStats(
            received=self.received, decoded=self.decoded, dropped=self.dropped,
            damaged=self.damaged, malformed=self.malformed, foreign=self.foreign,
            triggers=self.triggers, rate_hz=self._rate.rate(now), decode_ms_mean=mean,
            age_s=self._age_s(now))

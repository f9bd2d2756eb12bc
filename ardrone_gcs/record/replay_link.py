"""ReplayLink: the Link interface over a recorded flight; the datagrams go through the same sessions.

``step(now)`` hands every recorded navdata and video datagram received up to ``now`` to a
``NavdataSession`` and a ``VideoSession`` (the real decoders), at its recorded receive time, and
pairs pictures with navdata as the live links do. Video datagrams recorded at one instant (a
backlog drained together by DroneLink) go through ``on_datagrams`` together. ``choose(payload)``
(a TICK record's payload) makes ``latest_navdata`` and ``latest_capture`` answer with what the
recorded cycle used: in real time a datagram can arrive while a cycle runs, and the replay must
not take it one cycle early. The recorded AT
datagrams are decoded and shown (``recorded_command``, ``recorded_text``), never sent; commands
the runtime hands to this link are counted in ``not_sent`` and dropped: a replay sends nothing.
"""

from __future__ import annotations

import math
import time
from collections.abc import Hashable, Sequence
from typing import TypeVar

from ardrone_gcs.config import LINK_LOST_S
from ardrone_gcs.errors import ATError
from ardrone_gcs.link.interface import Capture, WireListener
from ardrone_gcs.link.navdata_session import NavdataSession
from ardrone_gcs.link.profile import REPLAY_PROFILE, DroneProfile
from ardrone_gcs.link.stats import LinkStats, SenderStats
from ardrone_gcs.link.video_session import Decoder, VideoSession
from ardrone_gcs.messages import Action, DroneCommand, Motion
from ardrone_gcs.protocol import at
from ardrone_gcs.protocol.navdata import Navdata
from ardrone_gcs.protocol.uvlc.picture import Picture
from ardrone_gcs.protocol.wire import NAVDATA_PORT, VIDEO_PORT
from ardrone_gcs.record.log import TICK_PAYLOAD, Kind, Record

WIRE = (Kind.NAVDATA_RX, Kind.VIDEO_RX, Kind.AT_TX)
#: navdata silence after which the recorded link counts as lost (the sender's default)
#: how many recent navdata / pictures are kept for ``choose`` (a cycle uses recent ones)
KEEP_NAVDATA, KEEP_CAPTURES = 512, 64


class ReplayLink:
    """A Link whose drone is a recording: deterministic, no sockets, no threads."""

    def __init__(self, records: Sequence[Record], *, drone_host: str | None = None,
                 decode: Decoder | None = None, link_timeout_s: float = LINK_LOST_S) -> None:
        self.link_timeout_s = link_timeout_s              # navdata older than this: link lost
        wire = [r for r in records if r.kind in WIRE]
        wire.sort(key=lambda r: r.t)                      # stable: same-time order is kept
        self._wire = wire
        self._i = 0
        self._now = 0.0
        host = drone_host or "127.0.0.2"
        self._addr = {NAVDATA_PORT: (host, NAVDATA_PORT), VIDEO_PORT: (host, VIDEO_PORT)}
        self.navdata = NavdataSession((host, NAVDATA_PORT))
        self.video = VideoSession((host, VIDEO_PORT), decode=decode)
        self._capture: Capture | None = None
        self._navs: dict[int, tuple[Navdata, float]] = {}           # sequence -> (navdata, t)
        self._pictures: dict[float, Picture] = {}               # receive time -> picture
        self._captures: dict[tuple[float, int], Capture] = {}
        self._choice: tuple[int, float, int] | None = None
        self.at_datagrams = 0
        self.at_commands = 0
        self.at_malformed = 0
        self.last_seq = 0
        self.recorded_command: DroneCommand | None = None
        self.recorded_text = "-"
        self.not_sent = 0
        self._errors = 0
        self._last_error: str | None = None
        self.end_t = wire[-1].t if wire else 0.0

    # -- driving ---------------------------------------------------------------------------
    @property
    def now(self) -> float:
        """The recorded time this link has reached."""
        return self._now

    @property
    def done(self) -> bool:
        """True when every recorded datagram has been fed."""
        return self._i >= len(self._wire)

    def step(self, now: float) -> None:
        """Feed every recorded datagram with a receive time up to ``now``, in order."""
        wire, n = self._wire, len(self._wire)
        while self._i < n and wire[self._i].t <= now:
            r = wire[self._i]
            self._i += 1
            try:
                if r.kind is Kind.NAVDATA_RX:
                    nav = self.navdata.on_datagram(r.payload, self._addr[NAVDATA_PORT], r.t)
                    if nav is not None:
                        _keep(self._navs, int(nav.sequence), (nav, r.t), KEEP_NAVDATA)
                elif r.kind is Kind.VIDEO_RX:
                    batch = [(r.payload, self._addr[VIDEO_PORT])]
                    while self._i < n and wire[self._i].kind is Kind.VIDEO_RX \
                            and wire[self._i].t == r.t:
                        batch.append((wire[self._i].payload, self._addr[VIDEO_PORT]))
                        self._i += 1
                    self._picture(batch, r.t)
                else:
                    self._at(r.payload)
            except Exception as exc:          # a damaged record is counted, never fatal
                self._errors += 1
                self._last_error = f"replay: {type(exc).__name__}: {exc}"
        self._now = max(self._now, now)

    advance = step

    def _picture(self, batch: list[tuple[bytes, tuple[str, int]]], t: float) -> None:
        if len(batch) == 1:
            picture = self.video.on_datagram(batch[0][0], batch[0][1], t)
        else:
            picture = self.video.on_datagrams(batch, t)
        if picture is not None:
            self._capture = self.navdata.pair(picture, t)
            nav = self._capture.navdata
            _keep(self._pictures, t, self._capture.picture, KEEP_CAPTURES)
            _keep(self._captures, (t, int(nav.sequence) if nav is not None else -1), self._capture,
                  KEEP_CAPTURES)

    def choose(self, payload: bytes | None) -> None:
        """Answer the next cycle with the navdata and picture a recorded cycle used (a TICK
        payload); None or an empty payload: with the latest ones, as a live link does."""
        if payload and len(payload) == TICK_PAYLOAD.size:
            self._choice = TICK_PAYLOAD.unpack(payload)
        else:
            self._choice = None

    def _at(self, data: bytes) -> None:
        self.at_datagrams += 1
        try:
            batch = at.decode_datagram(data)
        except ATError:
            self.at_malformed += 1
            return
        self.at_malformed += batch.malformed
        ref = pcmd = None
        for cmd in batch.commands:
            self.at_commands += 1
            self.last_seq = max(self.last_seq, cmd.seq)
            if cmd.name == "REF":
                ref = cmd
            elif cmd.name == "PCMD":
                pcmd = cmd
        if ref is None and pcmd is None:
            return
        old = self.recorded_command
        motion: Motion | None = pcmd.motion if pcmd is not None else (old.motion if old else None)
        action = None
        words = []
        if ref is not None:
            if ref.emergency:
                action = Action.EMERGENCY
            words.append("REF " + ("emergency" if ref.emergency else
                                   "take-off bit" if ref.takeoff else "landed bit"))
        self.recorded_command = DroneCommand(action=action, motion=motion)
        if pcmd is not None:
            m = pcmd.motion
            words.append("PCMD hover" if m is None else
                         f"PCMD roll {m.roll:+.2f} pitch {m.pitch:+.2f} gaz {m.gaz:+.2f} "
                         f"yaw {m.yaw:+.2f}")
        self.recorded_text = ", ".join(words)

    # -- the Link interface ----------------------------------------------------------------
    def start(self) -> None:
        """Nothing to open."""

    def close(self) -> bool:
        """Nothing to stop; idempotent. Returns True."""
        return True

    def alive_threads(self) -> list[str]:
        """Always empty."""
        return []

    def send(self, cmd: DroneCommand) -> None:
        """Dropped (counted): a replay never sends."""
        self.not_sent += 1

    def set_motion(self, motion: Motion | None) -> None:
        """Dropped (counted)."""
        self.not_sent += 1

    def send_now(self) -> None:
        """Nothing to send."""

    def watch(self, listener: WireListener | None) -> None:
        """Nothing crosses a wire in a replay: the listener is never called."""

    def configure(self, key: str, value: str | bool | int | float) -> None:
        """Dropped (counted)."""
        self.not_sent += 1

    def led(self, anim: int, freq_hz: float, duration_s: int) -> None:
        """Dropped (counted)."""
        self.not_sent += 1

    def latest_navdata(self) -> "tuple[Navdata, float] | None":
        if self._choice is not None:
            seq = self._choice[0]
            if seq < 0:
                return None
            if seq in self._navs:
                return self._navs[seq]
        return self.navdata.latest()

    def notes(self) -> tuple[str, ...]:
        """Nothing local to tell: no sockets."""
        return ()

    def profile(self) -> DroneProfile:
        """A replay has no control port: the profile says so (state "replay")."""
        return REPLAY_PROFILE

    def wait_capture(self, timeout_s: float) -> None:
        """A replay steps in lockstep (nobody waits): returns after a short sleep."""
        time.sleep(min(timeout_s, 0.005))

    def latest_capture(self) -> Capture | None:
        if self._choice is not None:
            _, cap_t, cap_seq = self._choice
            if math.isnan(cap_t):
                return None
            capture = self._captures.get((cap_t, cap_seq))
            if capture is None and cap_t in self._pictures:      # paired otherwise in flight
                nav = self._navs.get(cap_seq)
                capture = Capture(self._pictures[cap_t], cap_t, nav[0] if nav else None,
                                  nav[1] if nav else None)
                _keep(self._captures, (cap_t, cap_seq), capture, KEEP_CAPTURES)
            if capture is not None:
                return capture
        return self._capture

    def stats(self) -> LinkStats:
        """The sessions' counters at the replayed time; the sender's from the recorded AT."""
        now = self._now
        nav = self.navdata.stats(now)
        ok = nav.age_s is not None and nav.age_s <= self.link_timeout_s
        sender = SenderStats(datagrams=self.at_datagrams, commands=self.at_commands,
                             last_seq=self.last_seq, link_ok=ok)
        return LinkStats(nav, self.video.stats(now), sender, errors=self._errors,
                         last_error=self._last_error)


K = TypeVar("K", bound=Hashable)
V = TypeVar("V")


def _keep(table: dict[K, V], key: K, value: V, limit: int) -> None:
    """Insert ``key`` as the newest entry; forget the oldest beyond ``limit``."""
    table.pop(key, None)
    table[key] = value
    while len(table) > limit:
        del table[next(iter(table))]

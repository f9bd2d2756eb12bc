"""The one interface of a link to the drone, shared by DroneLink (UDP) and LockstepLink."""

from __future__ import annotations

import enum
from dataclasses import dataclass
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Protocol, runtime_checkable

from ardrone_gcs.link.stats import LinkStats
from ardrone_gcs.messages import DroneCommand, Motion

if TYPE_CHECKING:                      # the codecs are imported lazily by the implementations
    from ardrone_gcs.link.profile import DroneProfile
    from ardrone_gcs.protocol.navdata import Navdata
    from ardrone_gcs.protocol.uvlc import Picture

#: called with each accepted navdata and its receive time; may return a command to send at once
NavdataCallback = Callable[["Navdata", float], "DroneCommand | None"]


class Wire(enum.Enum):
    """What crossed the wire: a datagram from the drone (navdata, video) or to it (AT)."""

    NAVDATA_RX = "navdata_rx"
    VIDEO_RX = "video_rx"
    AT_TX = "at_tx"


#: told every datagram from the drone's host and every AT datagram the sender produced, with
#: its link time (called from the link's threads; it must be quick and must not raise)
WireListener = Callable[[Wire, bytes, float], None]


@dataclass(frozen=True)
class Capture:
    """The latest picture, when it arrived, and the navdata of the moment it was captured.

    ``navdata`` is the accepted navdata whose demo ``num_frames`` equals the picture's
    ``frame_number`` (the simulator stamps it so), else the navdata received last before the
    picture arrived; None when no navdata had arrived yet.
    """

    picture: "Picture"
    received_at: float
    navdata: "Navdata | None"
    navdata_at: float | None


@runtime_checkable
class Link(Protocol):
    """What the runtime owns: a started link, fed with commands, read for latest values."""

    def start(self) -> None:
        """Open the transports and (real time) start the worker threads."""
        ...

    def close(self) -> bool:
        """Stop the workers (bounded joins) and release the transports; idempotent. True when
        every worker stopped in time."""
        ...

    def notes(self) -> Sequence[str]:
        """What the pilot should know of the local set-up (a local port that had to differ)."""
        ...

    def send(self, cmd: DroneCommand) -> None:
        """Hand a command to the sender: an action (emergency/land go out at once), a motion."""
        ...

    def set_motion(self, motion: Motion | None) -> None:
        """The desired motion, repeated every cycle; None = hover (PCMD flag 0)."""
        ...

    def send_now(self) -> None:
        """Send one full cycle (REF + PCMD + queued) immediately, off the 30 ms grid."""
        ...

    def watch(self, listener: WireListener | None) -> None:
        """Tell ``listener`` what crosses the wire from now on (None: nobody)."""
        ...

    def configure(self, key: str, value: str | bool | int | float) -> None:
        """Queue AT*CONFIG ``key`` = ``value``, sent with the ACK handshake and retries."""
        ...

    def led(self, anim: int, freq_hz: float, duration_s: int) -> None:
        """Queue one LED animation (AT*LED)."""
        ...

    def latest_navdata(self) -> "tuple[Navdata, float] | None":
        """The latest accepted navdata and its receive time."""
        ...

    def latest_capture(self) -> Capture | None:
        """The latest picture paired with the navdata at its capture time."""
        ...

    def wait_capture(self, timeout_s: float) -> None:
        """Return once a picture may have come since the last call, or after ``timeout_s``
        (the runtime's detector sleeps here instead of polling ``latest_capture``)."""
        ...

    def stats(self) -> LinkStats:
        """A frozen snapshot of every counter of the link."""
        ...

    def profile(self) -> "DroneProfile":
        """The drone's profile: configuration dump, firmware, settings read back."""
        ...

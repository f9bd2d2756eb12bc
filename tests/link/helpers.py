"""Helpers for the link tests: hand-built navdata and decoded AT datagrams."""

from __future__ import annotations

from ardrone_gcs.protocol import at
from ardrone_gcs.protocol.navdata import ControlState, Demo, NavdataState, encode_navdata

BOOTSTRAP_STATE = 0x4F800C10          # the real fw 1.7.11 bootstrap packet (spec 2, step 3)
DEMO_STATE = int(NavdataState.NAVDATA_DEMO | NavdataState.ALTITUDE)


def navbytes(seq: int, state: int = DEMO_STATE, *, ctrl: ControlState = ControlState.LANDED,
             num_frames: int = 0, time_us: int | None = None) -> bytes:
    """A navdata datagram (demo option unless bootstrap)."""
    if state & NavdataState.NAVDATA_BOOTSTRAP:
        return encode_navdata(state, seq)
    demo = Demo(ctrl_state=int(ctrl) << 16, num_frames=num_frames)
    return encode_navdata(state, seq, demo=demo, time_us=time_us)


def commands(datagrams: list[bytes]) -> list[at.ATCommand]:
    """Every AT command of the datagrams, in order."""
    out: list[at.ATCommand] = []
    for data in datagrams:
        batch = at.decode_datagram(data)
        assert batch.malformed == 0 and batch.unknown == 0, data
        out.extend(batch.commands)
    return out


def names(datagrams: list[bytes]) -> list[str]:
    """The command names of the datagrams, in order."""
    return [c.name for c in commands(datagrams)]


def pcmd_of(datagrams: list[bytes]) -> at.ATCommand:
    """The (single) AT*PCMD of a cycle."""
    found = [c for c in commands(datagrams) if c.name == "PCMD"]
    assert len(found) == 1, found
    return found[0]


def ref_of(datagrams: list[bytes]) -> at.ATCommand:
    """The (single) AT*REF of a cycle."""
    found = [c for c in commands(datagrams) if c.name == "REF"]
    assert len(found) == 1, found
    return found[0]

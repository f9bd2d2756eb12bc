"""Navdata (UDP 5554): decode a datagram from the drone, and encode one for the simulator.

Spec: ``docs/protocol.md`` section 3. A datagram is a 16-byte header (magic, state
word, sequence, vision flag) followed by option blocks ``uint16 tag, uint16 size, payload``
(size includes the 4 header bytes, no alignment) and ends with the checksum block (tag
0xFFFF, size 8): the unsigned byte sum of everything before it.

Unknown options and options longer than SDK 1.8 defines are kept raw and skipped by their
size; a zero-size or overrunning option, a bad magic or a missing checksum block is a
``NavdataError``. A wrong checksum is reported (``checksum_ok=False``), not raised.
"""

from __future__ import annotations

import enum
import struct
from dataclasses import dataclass
from typing import Iterable

from ardrone_gcs.errors import NavdataError

NAVDATA_HEADER = 0x55667788
NAVDATA_HEADER_ALT = 0x55667789          # also accepted by node-ar-drone
TAG_DEMO = 0
TAG_TIME = 1
TAG_CHECKSUM = 0xFFFF
HEADER_SIZE = 16
CHECKSUM_BLOCK_SIZE = 8
DEMO_SIZE = 148                          # whole demo block, header included

_HEADER = struct.Struct("<IIIi")
_OPTION = struct.Struct("<HH")
#: demo payload after tag/size: ctrl_state, battery, theta, phi, psi, altitude, vx, vy, vz,
#: num_frames, detection_camera_rot[9], detection_camera_trans[3], detection_tag_index,
#: detection_camera_type, drone_camera_rot[9], drone_camera_trans[3]
_DEMO = struct.Struct("<IIfffifffI9f3fII9f3f")


class NavdataState(enum.IntFlag):
    """The 32 bits of the ``ardrone_state`` word (SDK 1.8 names, spec 3.2)."""

    FLY = 1 << 0
    VIDEO = 1 << 1
    VISION = 1 << 2
    CONTROL = 1 << 3
    ALTITUDE = 1 << 4
    USER_FEEDBACK_START = 1 << 5
    COMMAND = 1 << 6
    FW_FILE = 1 << 7
    FW_VER = 1 << 8
    FW_UPD = 1 << 9
    NAVDATA_DEMO = 1 << 10
    NAVDATA_BOOTSTRAP = 1 << 11
    MOTORS = 1 << 12
    COM_LOST = 1 << 13
    BIT14 = 1 << 14
    VBAT_LOW = 1 << 15
    USER_EL = 1 << 16
    TIMER_ELAPSED = 1 << 17
    BIT18 = 1 << 18
    ANGLES_OUT_OF_RANGE = 1 << 19
    BIT20 = 1 << 20
    ULTRASOUND = 1 << 21
    CUTOUT = 1 << 22
    PIC_VERSION = 1 << 23
    ATCODEC_THREAD_ON = 1 << 24
    NAVDATA_THREAD_ON = 1 << 25
    VIDEO_THREAD_ON = 1 << 26
    ACQ_THREAD_ON = 1 << 27
    CTRL_WATCHDOG = 1 << 28
    ADC_WATCHDOG = 1 << 29
    COM_WATCHDOG = 1 << 30
    EMERGENCY = 1 << 31


#: the bits tested per datagram, as plain ints (``state & NavdataState.X`` builds a flag member
#: at each test: ten times the cost of an int's ``&``)
FLY_BIT = int(NavdataState.FLY)
COMMAND_BIT = int(NavdataState.COMMAND)
BOOTSTRAP_BIT = int(NavdataState.NAVDATA_BOOTSTRAP)
COM_WATCHDOG_BIT = int(NavdataState.COM_WATCHDOG)
EMERGENCY_BIT = int(NavdataState.EMERGENCY)


#: the 32 flags in bit order (bit n at index n)
STATE_FLAGS: tuple[NavdataState, ...] = tuple(NavdataState(1 << n) for n in range(32))


class ControlState(enum.IntEnum):
    """Major control state (high 16 bits of the demo ``ctrl_state``, spec 3.6.1)."""

    DEFAULT = 0
    INIT = 1
    LANDED = 2
    FLYING = 3
    HOVERING = 4
    TEST = 5
    TRANS_TAKEOFF = 6
    TRANS_GOTOFIX = 7
    TRANS_LANDING = 8


#: the major control states in which the drone is in the air (taking off, flying, landing)
AIRBORNE_STATES = frozenset({ControlState.FLYING, ControlState.HOVERING, ControlState.TRANS_TAKEOFF,
                             ControlState.TRANS_GOTOFIX, ControlState.TRANS_LANDING})
#: the major control states in which the drone is on the ground
LANDED_STATES = frozenset({ControlState.DEFAULT, ControlState.INIT, ControlState.LANDED})


def control_major(ctrl_state: int) -> int:
    """The major control state (a ControlState value) of a raw demo ``ctrl_state``."""
    return (int(ctrl_state) >> 16) & 0xFFFF


def control_name(ctrl_state: int) -> str:
    """The major control state's name of a raw demo ``ctrl_state`` ("?N" when unknown)."""
    major = control_major(ctrl_state)
    try:
        return ControlState(major).name
    except ValueError:
        return f"?{major}"


def is_airborne(ctrl_state: int) -> bool:
    """True when a raw demo ``ctrl_state`` says the drone is in the air."""
    return control_major(ctrl_state) in AIRBORNE_STATES


_ZERO9 = (0.0,) * 9
_ZERO3 = (0.0,) * 3


@dataclass(frozen=True, slots=True)
class Demo:
    """The demo option (tag 0): attitude in milli-degrees, altitude in mm, speeds in mm/s."""

    ctrl_state: int = ControlState.LANDED << 16
    battery_pct: int = 100
    theta_mdeg: float = 0.0
    phi_mdeg: float = 0.0
    psi_mdeg: float = 0.0
    altitude_mm: int = 0
    vx_mm_s: float = 0.0
    vy_mm_s: float = 0.0
    vz_mm_s: float = 0.0
    num_frames: int = 0
    detection_camera_type: int = 3
    detection_camera_rot: tuple[float, ...] = _ZERO9
    detection_camera_trans: tuple[float, ...] = _ZERO3
    detection_tag_index: int = 0
    drone_camera_rot: tuple[float, ...] = _ZERO9
    drone_camera_trans: tuple[float, ...] = _ZERO3

    @property
    def control_state(self) -> ControlState | int:
        """The major state: a ControlState when known, else the raw number."""
        major = self.ctrl_state >> 16
        try:
            return ControlState(major)
        except ValueError:
            return major

    @property
    def fly_state(self) -> int:
        """The minor state (low 16 bits); its meaning depends on the major state."""
        return self.ctrl_state & 0xFFFF


@dataclass(frozen=True, slots=True)
class Navdata:
    """One decoded navdata datagram."""

    state: int
    sequence: int
    vision_defined: int
    demo: Demo | None
    time_us: int | None
    options: dict[int, bytes]
    checksum: int
    checksum_ok: bool
    header: int = NAVDATA_HEADER

    @property
    def flags(self) -> NavdataState:
        """The state word as flags."""
        return NavdataState(self.state)

    def has(self, flag: NavdataState) -> bool:
        """Whether every bit of ``flag`` is set in the state word."""
        return self.state & int(flag) == int(flag)

    def flag_dict(self) -> dict[str, bool]:
        """Every one of the 32 state flags by name, in bit order."""
        return {f.name: bool(self.state & f) for f in STATE_FLAGS}   # type: ignore[misc]


def checksum(data: bytes) -> int:
    """The navdata checksum: unsigned byte sum modulo 2**32."""
    return sum(data) & 0xFFFFFFFF


def split_time(raw: int) -> tuple[int, int]:
    """The time option word as (seconds = top 11 bits, microseconds = low 21 bits)."""
    return raw >> 21, raw & 0x1FFFFF


def join_time(seconds: int, micros: int) -> int:
    """The time option word of ``seconds`` (0..2047) and ``micros`` (0..2**21-1)."""
    if not (0 <= seconds < 1 << 11 and 0 <= micros < 1 << 21):
        raise NavdataError(f"time {seconds} s + {micros} us does not fit the time option")
    return seconds << 21 | micros


def _decode_demo(payload: bytes) -> Demo | None:
    if len(payload) < _DEMO.size:
        return None                       # short demo: kept raw in options, no made-up values
    v = _DEMO.unpack_from(payload)
    # by position, in Demo's field order (the wire's order but for detection_camera_type)
    return Demo(v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8], v[9], v[23], v[10:19],
                v[19:22], v[22], v[24:33], v[33:36])


def decode_navdata(data: bytes) -> Navdata:
    """Decode one datagram; raise NavdataError when its structure is broken."""
    if not isinstance(data, (bytes, bytearray, memoryview)):
        raise NavdataError(f"navdata is bytes, not {type(data).__name__}")
    if type(data) is not bytes:
        data = bytes(data)
    if len(data) < HEADER_SIZE:
        raise NavdataError(f"navdata of {len(data)} bytes is shorter than its 16-byte header")
    header, state, sequence, vision = _HEADER.unpack_from(data)
    if header not in (NAVDATA_HEADER, NAVDATA_HEADER_ALT):
        raise NavdataError(f"bad navdata header 0x{header:08X} (expected 0x{NAVDATA_HEADER:08X})")
    options: dict[int, bytes] = {}
    offset = HEADER_SIZE
    while True:
        if offset + _OPTION.size > len(data):
            raise NavdataError(f"navdata ends at byte {len(data)} without a checksum option: "
                               f"option header at {offset} reads beyond the end")
        tag, size = _OPTION.unpack_from(data, offset)
        if size < _OPTION.size:
            raise NavdataError(f"option tag {tag} at byte {offset} has invalid size {size}")
        if offset + size > len(data):
            raise NavdataError(f"option tag {tag} at byte {offset} (size {size}) reads beyond "
                               f"the end of the {len(data)}-byte datagram")
        if tag == TAG_CHECKSUM:
            if size != CHECKSUM_BLOCK_SIZE:
                raise NavdataError(f"checksum option at byte {offset} has size {size}, not 8")
            stored = struct.unpack_from("<I", data, offset + 4)[0]
            computed = checksum(data[:offset])
            break
        options.setdefault(tag, data[offset + 4:offset + size])   # a repeated tag keeps its first
        offset += size
    demo = _decode_demo(options[TAG_DEMO]) if TAG_DEMO in options else None
    time_raw = options.get(TAG_TIME)
    time_us = struct.unpack_from("<I", time_raw)[0] if time_raw and len(time_raw) >= 4 else None
    return Navdata(state=state, sequence=sequence, vision_defined=vision, demo=demo,
                   time_us=time_us, options=options, checksum=stored,
                   checksum_ok=stored == computed, header=header)


def _block(tag: int, payload: bytes) -> bytes:
    if not 0 <= tag < TAG_CHECKSUM:
        raise NavdataError(f"option tag {tag} is not 0..65534")
    if len(payload) + 4 > 0xFFFF:
        raise NavdataError(f"option tag {tag}: payload of {len(payload)} bytes is too long")
    return _OPTION.pack(tag, len(payload) + 4) + payload


def encode_demo(demo: Demo) -> bytes:
    """The demo payload (144 bytes, without tag and size)."""
    try:
        return _DEMO.pack(
            demo.ctrl_state, demo.battery_pct, demo.theta_mdeg, demo.phi_mdeg, demo.psi_mdeg,
            demo.altitude_mm, demo.vx_mm_s, demo.vy_mm_s, demo.vz_mm_s, demo.num_frames,
            *demo.detection_camera_rot, *demo.detection_camera_trans, demo.detection_tag_index,
            demo.detection_camera_type, *demo.drone_camera_rot, *demo.drone_camera_trans)
    except (struct.error, OverflowError) as exc:
        raise NavdataError(f"demo values do not fit the demo option: {exc}") from None


def encode_navdata(state: int, sequence: int, vision_defined: int = 0, demo: Demo | None = None,
                   time_us: int | None = None,
                   options: Iterable[tuple[int, bytes]] = ()) -> bytes:
    """A datagram: header, demo, time, the given (tag, payload) options, checksum block."""
    try:
        head = _HEADER.pack(NAVDATA_HEADER, int(state), int(sequence), int(vision_defined))
        time_block = b"" if time_us is None else _block(TAG_TIME, struct.pack("<I", time_us))
    except struct.error as exc:
        raise NavdataError(f"navdata header values out of range: {exc}") from None
    parts = [head]
    if demo is not None:
        parts.append(_block(TAG_DEMO, encode_demo(demo)))
    parts.append(time_block)
    parts.extend(_block(tag, bytes(payload)) for tag, payload in options)
    body = b"".join(parts)
    return body + _OPTION.pack(TAG_CHECKSUM, CHECKSUM_BLOCK_SIZE) + struct.pack("<I", checksum(body))

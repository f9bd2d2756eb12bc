"""AT commands (UDP 5556): encoders for the ground station, a lenient decoder for the simulator.

Spec: ``docs/protocol.md`` section 4. Every encoder returns one command as ``bytes``
ending with CR (0x0D); floats travel as the decimal of their IEEE-754 single bit pattern read
as a signed int32. ``pack`` joins commands into datagrams below 1024 bytes.

The decoder accepts what the drone's parser accepts and a little more (LF as well as CR,
trailing commas, REF with or without its constant bits); unknown commands are counted and
skipped, malformed ones counted. ``ATSequenceFilter`` applies the sequence rules of 4.2.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from typing import Callable

from ardrone_gcs.errors import ATError
from ardrone_gcs.messages import Motion

#: every datagram stays strictly below this size (the drone's 1024-byte buffer)
MAX_DATAGRAM = 1024
#: longest string value the drone's configuration store keeps
MAX_STRING = 128

#: AT*REF: bits 18, 20, 22, 24 and 28 always set (trims and pad "neutral" = value + 1)
REF_CONSTANT = (1 << 18) | (1 << 20) | (1 << 22) | (1 << 24) | (1 << 28)
REF_EMERGENCY_BIT = 1 << 8           # SELECT: toggles emergency
REF_TAKEOFF_BIT = 1 << 9             # START: 1 = take off / stay flying, 0 = land
REF_LANDED = REF_CONSTANT            # 290717696
REF_TAKEOFF = REF_CONSTANT | REF_TAKEOFF_BIT      # 290718208
REF_EMERGENCY = REF_CONSTANT | REF_EMERGENCY_BIT  # 290717952

PCMD_PROGRESSIVE = 1                 # flag bit 0: use the four values (0 = hover)
PCMD_COMBINED_YAW = 2                # flag bit 1

#: AT*CTRL modes (spec 4.7)
CTRL_NO_CONTROL = 0
CTRL_CFG_GET = 4
CTRL_ACK = 5
CTRL_CUSTOM_CFG_GET = 6

_INT_MIN = -(1 << 31)
_UINT_MAX = (1 << 32) - 1
_SEQ_MAX = _UINT_MAX


def float_to_int(x: float) -> int:
    """The float's IEEE-754 single-precision bit pattern as a signed int32 (-0.8 -> -1085485875)."""
    try:
        return struct.unpack("<i", struct.pack("<f", float(x)))[0]
    except (OverflowError, struct.error) as exc:
        raise ATError(f"float {x!r} does not fit in single precision") from exc


_FOUR_FLOATS = struct.Struct("<4f")
_FOUR_INTS = struct.Struct("<4i")


def int_to_float(i: int) -> float:
    """The float whose single-precision bit pattern is ``i`` (signed or unsigned 32-bit)."""
    if not _INT_MIN <= i <= _UINT_MAX:
        raise ATError(f"{i} is not a 32-bit float bit pattern")
    return struct.unpack("<f", struct.pack("<I", i & _UINT_MAX))[0]


def ref_value(*, takeoff: bool = False, emergency: bool = False) -> int:
    """The AT*REF input word: the constant bits plus take-off (bit 9) and emergency (bit 8)."""
    return REF_CONSTANT | (REF_TAKEOFF_BIT if takeoff else 0) | (REF_EMERGENCY_BIT if emergency else 0)


# ---------------------------------------------------------------- encoding

def _seq(seq: int) -> str:
    if isinstance(seq, bool) or not isinstance(seq, int) or not 0 <= seq <= _SEQ_MAX:
        raise ATError(f"sequence number must be an integer in 0..{_SEQ_MAX}, not {seq!r}")
    return str(seq)


def _int(value: int, what: str) -> str:
    if isinstance(value, bool) or not isinstance(value, int) or not _INT_MIN <= value <= _UINT_MAX:
        raise ATError(f"{what} must be a 32-bit integer, not {value!r}")
    return str(value)


def _str(value: str, what: str) -> str:
    if not isinstance(value, str):
        raise ATError(f"{what} must be a string, not {value!r}")
    if any(c in value for c in '"\r\n') or not value.isascii():
        raise ATError(f"{what} {value!r}: no quotes, CR, LF or non-ASCII allowed")
    if len(value) > MAX_STRING:
        raise ATError(f"{what} is {len(value)} characters long (the drone keeps {MAX_STRING})")
    return f'"{value}"'


def _command(name: str, seq: int, *args: str) -> bytes:
    text = f"AT*{name}={_seq(seq)}" + "".join("," + a for a in args) + "\r"
    return text.encode("ascii")


def ref(seq: int, *, takeoff: bool = False, emergency: bool = False) -> bytes:
    """AT*REF: land (default), take off / keep flying, or toggle emergency."""
    return _command("REF", seq, str(ref_value(takeoff=takeoff, emergency=emergency)))


def pcmd(seq: int, motion: Motion | None, *, combined_yaw: bool = False) -> bytes:
    """AT*PCMD: ``None`` = hover (flag 0, all zero); a Motion (clipped to -1..1) uses flag 1."""
    if motion is None:
        return _command("PCMD", seq, "0", "0", "0", "0", "0")
    m = motion.clipped()
    flag = PCMD_PROGRESSIVE | (PCMD_COMBINED_YAW if combined_yaw else 0)
    # the four floats' bit patterns in one pack (float_to_int's, each in -1..1: no overflow)
    roll, pitch, gaz, yaw = _FOUR_INTS.unpack(_FOUR_FLOATS.pack(m.roll, m.pitch, m.gaz, m.yaw))
    return f"AT*PCMD={_seq(seq)},{flag},{roll},{pitch},{gaz},{yaw}\r".encode("ascii")


def ftrim(seq: int) -> bytes:
    """AT*FTRIM: flat trim (the drone lies horizontal); send only when landed."""
    return _command("FTRIM", seq)


def format_config_value(value: str | bool | int | float) -> str:
    """A configuration value as the drone expects it: TRUE/FALSE, %d, %f, or the string."""
    if isinstance(value, bool):
        return "TRUE" if value else "FALSE"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return "%f" % value
    if isinstance(value, str):
        return value
    raise ATError(f"configuration value {value!r} is not a string, bool, int or float")


def config(seq: int, key: str, value: str | bool | int | float) -> bytes:
    """AT*CONFIG="section:name","value" (value formatted by ``format_config_value``)."""
    if not isinstance(key, str) or key.count(":") != 1:
        raise ATError(f"configuration key {key!r} must be 'section:name'")
    return _command("CONFIG", seq, _str(key, "key"), _str(format_config_value(value), "value"))


def config_ids(seq: int, session: str, user: str, app: str) -> bytes:
    """AT*CONFIG_IDS="session","user","application" (8 hex digits each, "00000000" default)."""
    return _command("CONFIG_IDS", seq, _str(session, "session id"), _str(user, "user id"),
                    _str(app, "application id"))


def ctrl(seq: int, mode: int, arg: int = 0) -> bytes:
    """AT*CTRL=mode,arg (mode 5 acknowledges a configuration, 4 asks for the config dump)."""
    return _command("CTRL", seq, _int(mode, "mode"), _int(arg, "argument"))


def comwdg(seq: int) -> bytes:
    """AT*COMWDG: reset the communication watchdog."""
    return _command("COMWDG", seq)


def led(seq: int, anim: int, freq_hz: float, duration_s: int) -> bytes:
    """AT*LED=animation,frequency (float as int),duration in seconds."""
    return _command("LED", seq, _int(anim, "LED animation"), str(float_to_int(freq_hz)),
                    _int(duration_s, "duration"))


def anim(seq: int, anim: int, duration: int) -> bytes:
    """AT*ANIM=animation,duration (flight animation 0..15)."""
    return _command("ANIM", seq, _int(anim, "animation"), _int(duration, "duration"))


def zap(seq: int, channel: int) -> bytes:
    """AT*ZAP=channel (video channel 0..4; config video:video_channel replaces it)."""
    return _command("ZAP", seq, _int(channel, "channel"))


def pmode(seq: int, v: int) -> bytes:
    """AT*PMODE=v (undocumented; the SDK sends 2 at start-up)."""
    return _command("PMODE", seq, _int(v, "PMODE value"))


def misc(seq: int, a: int, b: int, c: int, d: int) -> bytes:
    """AT*MISC=a,b,c,d (undocumented; the SDK sends 2,20,2000,3000 at start-up)."""
    return _command("MISC", seq, *(_int(v, "MISC value") for v in (a, b, c, d)))


def pack(commands: list[bytes]) -> list[bytes]:
    """Join commands, in order, into as few datagrams as possible, each below 1024 bytes."""
    datagrams: list[bytes] = []
    current = b""
    for command in commands:
        if len(command) >= MAX_DATAGRAM:
            raise ATError(f"one command of {len(command)} bytes cannot fit in a datagram")
        if len(current) + len(command) >= MAX_DATAGRAM:
            datagrams.append(current)
            current = b""
        current += command
    if current:
        datagrams.append(current)
    return datagrams


# ---------------------------------------------------------------- decoding

#: argument types after the sequence number: i = int, f = float as int32, s = quoted string
SIGNATURES: dict[str, str] = {
    "REF": "i", "PCMD": "iffff", "PCMD_MAG": "iffffff", "FTRIM": "", "CONFIG": "ss",
    "CONFIG_IDS": "sss", "CTRL": "ii", "COMWDG": "", "LED": "ifi", "ANIM": "ii", "ZAP": "i",
    "PMODE": "i", "MISC": "iiii", "CALIB": "i",
}
#: trailing arguments a client may leave out, filled in with these texts (AT*CTRL=seq,mode)
DEFAULTS: dict[str, tuple[str, ...]] = {"CTRL": ("0",)}


@dataclass(frozen=True, slots=True)
class ATCommand:
    """One decoded command: name without ``AT*``, sequence number and raw argument texts."""

    name: str
    seq: int
    args: tuple[str, ...]

    def int_arg(self, i: int) -> int:
        """Argument ``i`` (0 = the first after the sequence number) as an integer."""
        return int(self.args[i])

    def float_arg(self, i: int) -> float:
        """Argument ``i`` as the float whose bit pattern it carries."""
        return int_to_float(int(self.args[i]))

    def str_arg(self, i: int) -> str:
        """Argument ``i`` without its quotes."""
        return self.args[i][1:-1]

    @property
    def takeoff(self) -> bool:
        """AT*REF: bit 9 (take off / keep flying); the constant bits are not required."""
        return bool(self.int_arg(0) & REF_TAKEOFF_BIT)

    @property
    def emergency(self) -> bool:
        """AT*REF: bit 8 (emergency toggle)."""
        return bool(self.int_arg(0) & REF_EMERGENCY_BIT)

    @property
    def motion(self) -> Motion | None:
        """AT*PCMD: the Motion when flag bit 0 is set, None for hover."""
        if not self.int_arg(0) & PCMD_PROGRESSIVE:
            return None
        return Motion(self.float_arg(1), self.float_arg(2), self.float_arg(3), self.float_arg(4))


@dataclass(frozen=True, slots=True)
class ATBatch:
    """What one datagram held: the well-formed known commands, and counts of the rest."""

    commands: tuple[ATCommand, ...]
    unknown: int = 0
    malformed: int = 0


def _split_args(text: str) -> list[str] | None:
    """Split on commas outside double quotes; None if a quote is left open."""
    if '"' not in text:
        return text.split(",")                  # no quotes: every comma splits
    out: list[str] = []
    start = 0
    quoted = False
    for i, c in enumerate(text):
        if c == '"':
            quoted = not quoted
        elif c == "," and not quoted:
            out.append(text[start:i])
            start = i + 1
    if quoted:
        return None
    out.append(text[start:])
    return out


def _is_int(text: str, lo: int, hi: int) -> bool:
    body = text[1:] if text[:1] == "-" else text
    if not body.isascii() or not body.isdigit() or len(body) > 11:
        return False
    return lo <= int(text) <= hi


def _valid(arg: str, kind: str) -> bool:
    if kind == "s":
        return len(arg) >= 2 and arg[0] == '"' and arg[-1] == '"' and '"' not in arg[1:-1]
    return _is_int(arg, _INT_MIN, _UINT_MAX)


def _decode_one(text: str) -> ATCommand | str:
    """One command text (no terminator) -> ATCommand, or 'unknown' / 'malformed'."""
    if not text.startswith("AT*") or "=" not in text:
        return "malformed"
    name, _, rest = text[3:].partition("=")
    if name not in SIGNATURES:
        return "unknown" if name.replace("_", "").isalnum() else "malformed"
    parts = _split_args(rest)
    if parts is None:
        return "malformed"
    while len(parts) > 1 and parts[-1] == "":          # trailing commas
        parts.pop()
    seq_text, args = parts[0], parts[1:]
    signature = SIGNATURES[name]
    missing = len(signature) - len(args)
    if 0 < missing <= len(DEFAULTS.get(name, ())):
        args += list(DEFAULTS[name][-missing:])
    if not _is_int(seq_text, 0, _SEQ_MAX) or len(args) != len(signature):
        return "malformed"
    if not all(_valid(a, k) for a, k in zip(args, signature)):
        return "malformed"
    return ATCommand(name, int(seq_text), tuple(args))


def decode_datagram(data: bytes) -> ATBatch:
    """Decode every command of one datagram (CR or LF terminated; an unterminated tail counts)."""
    return _decode_with(data, _decode_one)


def _decode_with(data: bytes | bytearray | memoryview,
                 one: Callable[[str], ATCommand | str]) -> ATBatch:
    """Every command of one datagram, each decoded by ``one`` (an ATCommand, or "unknown" or
    "malformed"), counted into one ATBatch."""
    if not isinstance(data, (bytes, bytearray, memoryview)):
        raise ATError(f"an AT datagram is bytes, not {type(data).__name__}")
    text = bytes(data).decode("latin-1")
    commands: list[ATCommand] = []
    unknown = malformed = 0
    for piece in text.replace("\n", "\r").split("\r"):
        if not piece.strip():
            continue
        result = one(piece.strip(" \t\0"))
        if isinstance(result, ATCommand):
            commands.append(result)
        elif result == "unknown":
            unknown += 1
        else:
            malformed += 1
    return ATBatch(tuple(commands), unknown, malformed)


class CachedDecoder:
    """``decode_datagram`` for one client's stream, whose commands repeat but for their
    sequence numbers (REF and PCMD every 30 ms): the same ``ATBatch`` for every datagram.

    A command whose number is plain digits (at most 11, the value within 0..2**32-1: what
    ``_decode_one`` accepts) is looked up by its text with the number cut out; the first time,
    ``_decode_one`` decodes it with the number 1 (its outcome and arguments depend on the rest
    of the text alone: the number is checked apart and is not an argument), and the outcome is
    kept. Any other command goes to ``_decode_one`` as it is. At most ``MAX_CACHED`` texts are
    kept (a client sending ever new arguments empties the cache now and then). The simulated
    drone decodes ~50 datagrams a second: measured 25 -> ~8 us a REF + PCMD datagram (session 8).
    """

    MAX_CACHED = 512

    def __init__(self) -> None:
        self._known: dict[str, ATCommand | str] = {}

    def decode(self, data: bytes | bytearray | memoryview) -> ATBatch:
        """``decode_datagram(data)``."""
        return _decode_with(data, self._one)

    def _one(self, text: str) -> ATCommand | str:
        eq = text.find("=")
        comma = text.find(",", eq + 1)
        end = comma if comma >= 0 else len(text)
        seq_text = text[eq + 1:end]
        if (eq < 0 or not seq_text.isdigit() or not seq_text.isascii() or len(seq_text) > 11
                or int(seq_text) > _SEQ_MAX):
            return _decode_one(text)
        key = text[:eq + 1] + text[end:]
        known = self._known.get(key)
        if known is None:
            known = _decode_one(text[:eq + 1] + "1" + text[end:])
            if len(self._known) >= self.MAX_CACHED:
                self._known.clear()
            self._known[key] = known
        if isinstance(known, str):
            return known
        return ATCommand(known.name, int(seq_text), known.args)


class ATSequenceFilter:
    """The drone's sequence rule (spec 4.2): accept only increasing numbers; 1 resets.

    Number 0 is never accepted (the drone waits for >= 1); an equal number is refused.
    """

    def __init__(self) -> None:
        self.last = 0
        self.accepted = 0
        self.rejected = 0

    def accept(self, seq: int) -> bool:
        """Whether a command numbered ``seq`` is taken; updates the remembered number."""
        if seq == 1 or seq > self.last:
            self.last = seq
            self.accepted += 1
            return True
        self.rejected += 1
        return False

    def filter(self, commands: tuple[ATCommand, ...] | list[ATCommand]) -> list[ATCommand]:
        """The commands the drone would execute, in order."""
        return [c for c in commands if self.accept(c.seq)]

    def reset(self) -> None:
        """Forget the last number (a new connection)."""
        self.last = 0

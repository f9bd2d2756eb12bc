"""The flight-log format: a versioned header, then framed, numbered, checksummed records.

Layout (all little-endian), version 2::

    header   b"ARDRONE-GCS-LOG\\n" + uint16 version + uint32 meta_len + meta (UTF-8 JSON)
    record   4-byte SYNC marker, uint8 kind, float64 t (seconds since the log's t0),
             uint32 index (0, 1, 2, ...), uint32 length, uint32 crc32, ``length`` payload bytes

``crc32`` covers kind, t, index, length and the payload. A reader that meets a damaged record
(bad CRC, unknown kind, impossible length) looks for the next SYNC marker whose record checks
out and goes on from there: damage anywhere loses only the records it touched, and the reader
says how many bytes it skipped and, from the indexes, how many records. A record cut by a crash
at the end is recognised and everything before it is kept. Version 1 logs (no marker, no
index) are still read, up to their first damaged record. Payloads: raw datagrams for
NAVDATA_RX / VIDEO_RX / AT_TX; UTF-8 JSON objects for EVENT, ESTIMATE, TRUTH, META; the struct
``TICK_PAYLOAD`` for TICK. ``docs/flight-log.md`` documents every record. A writer is used
from one thread at a time (``record.recorder.FlightRecorder`` serialises the link's threads).
"""

from __future__ import annotations

import enum
import json
import math
import os
import struct
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any, Iterator

from ardrone_gcs.errors import UserFileError

MAGIC = b"ARDRONE-GCS-LOG\n"
VERSION = 2
#: versions this reader reads
READS = (1, 2)
_HEADER = struct.Struct("<HI")
#: the marker in front of every version-2 record (0xA5 'G' 'L' 0x5A: rare in datagrams)
SYNC = b"\xa5GL\x5a"
_RECORD = struct.Struct("<4sBdIII")     # sync, kind, t, index, length, crc
_HEAD = struct.Struct("<BdII")          # what the CRC covers besides the payload
_CRC = struct.Struct("<I")
#: size of a version-2 record without its payload
RECORD_OVERHEAD = _RECORD.size
#: no record is longer (a UDP datagram is at most 64 KiB; JSON records are a few hundred bytes)
MAX_PAYLOAD = 1 << 20
# version 1: kind, t, length, crc (no marker, no index)
_RECORD_V1 = struct.Struct("<BdII")
_HEAD_V1 = struct.Struct("<BdI")
_KINDS = frozenset(int(k) for k in range(1, 9))
#: TICK payload: navdata sequence used (-1 none), picture receive time (NaN none), sequence of
#: the navdata paired with that picture (-1 none)
TICK_PAYLOAD = struct.Struct("<qdq")
FLUSH_PERIOD_S = 1.0


class Kind(enum.IntEnum):
    """What a record holds."""

    NAVDATA_RX = 1      # a navdata datagram as received from the drone
    VIDEO_RX = 2        # a video datagram as received
    AT_TX = 3           # an AT datagram as sent
    EVENT = 4           # the station's own events: state changes, fixes, failsafes (JSON)
    ESTIMATE = 5        # the position estimate (JSON)
    TRUTH = 6           # the simulator's true pose, when simulated (JSON)
    META = 7            # anything else about the flight (JSON)
    TICK = 8            # a pipeline cycle ran at t, with what it used: replay repeats the cycles


JSON_KINDS = frozenset({Kind.EVENT, Kind.ESTIMATE, Kind.TRUTH, Kind.META})


@dataclass(frozen=True, slots=True)
class Record:
    """One record of a flight log."""

    kind: Kind
    t: float
    payload: bytes

    def json(self) -> Any:
        """The payload of a JSON record, decoded."""
        return json.loads(self.payload.decode("utf-8"))


def _open_new(path: Path, overwrite: bool) -> IO[bytes]:
    """``path`` opened for writing: created, or an empty file (a reserved name), or any file with
    ``overwrite``; FileExistsError for a file with something in it."""
    if overwrite:
        return open(path, "wb")
    try:
        return open(path, "xb")
    except FileExistsError:
        f = open(path, "r+b")
        try:
            if os.fstat(f.fileno()).st_size == 0:
                return f
        except BaseException:
            f.close()
            raise
        f.close()
        raise


#: (required, optional) number fields of each JSON record the replay and the report read; a
#: required one must be a finite number, an optional one a finite number or null
_FIELDS: dict[Any, tuple[tuple[str, ...], tuple[str, ...]]] = {
    Kind.ESTIMATE: (("x", "y", "yaw", "alt", "vx", "vy", "ox", "oy", "oyaw", "bat"),
                    ("tn", "seq", "fix", "sxy", "syaw", "k", "acc", "rej", "ctrl", "wp")),
    Kind.TRUTH: (("x", "y"), ("z", "yaw", "roll", "pitch", "bat")),
    "fix": (("x", "y", "yaw"), ("t_capture", "residual", "dx", "dy", "dyaw", "since_fix_s")),
}


def _finite(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def decoded(record: Record) -> dict[str, Any] | None:
    """A JSON record's object when it is one with the fields its kind needs, else None.

    Records the station wrote always are; this guards the readers against a log that was made
    or edited by something else (its records checksummed but their contents wrong).
    """
    try:
        obj = record.json()
    except (UnicodeDecodeError, ValueError, RecursionError):
        return None
    if not isinstance(obj, dict):
        return None
    kind: Any = record.kind
    if kind is Kind.EVENT and obj.get("type") == "fix":
        kind = "fix"
        if "tags" in obj and not (isinstance(obj["tags"], list)
                                  and all(isinstance(v, int) for v in obj["tags"])):
            return None
        if ("dx" in obj) != ("dy" in obj):
            return None
    elif kind is Kind.EVENT and not isinstance(obj.get("text", ""), str):
        return None
    required, optional = _FIELDS.get(kind, ((), ()))
    if not all(_finite(obj.get(k)) for k in required):
        return None
    if not all(obj.get(k) is None or _finite(obj[k]) for k in optional):
        return None
    return obj


class LogWriter:
    """Appends records to a flight log; ``flush_if_due(now)`` keeps at most a second unflushed."""

    def __init__(self, path: str | Path, meta: dict[str, Any] | None = None, *, t0: float = 0.0,
                 overwrite: bool = False) -> None:
        self.path = Path(path)
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._file: IO[bytes] = _open_new(self.path, overwrite)
        except FileExistsError:
            raise UserFileError.single(str(self.path), None, "already exists: a flight log is never "
                                       "written over another file (another name, or --force)") from None
        except OSError as exc:
            raise UserFileError.single(str(self.path), None,
                                       f"cannot write flight log: {exc.strerror or exc}") from None
        self._t0 = t0
        self._last_flush = 0.0                  # relative to t0, like the records' times
        self.records = 0
        self.bytes = 0
        blob = json.dumps(meta or {}, sort_keys=True).encode("utf-8")
        self._file.write(MAGIC + _HEADER.pack(VERSION, len(blob)) + blob)
        self._file.flush()

    def write(self, kind: Kind, now: float, payload: bytes) -> None:
        """Append one record at time ``now`` (same clock as ``t0``)."""
        self.write_at(kind, now - self._t0, payload)

    def write_at(self, kind: Kind, t: float, payload: bytes = b"") -> None:
        """Append one record at ``t`` seconds since ``t0`` (the runtime's own time line)."""
        head = _HEAD.pack(int(kind), t, self.records & 0xFFFFFFFF, len(payload))
        crc = zlib.crc32(payload, zlib.crc32(head))
        self._file.write(SYNC + head + _CRC.pack(crc) + payload)
        self.records += 1
        self.bytes += _RECORD.size + len(payload)
        if t - self._last_flush >= FLUSH_PERIOD_S:
            self.flush(t)

    def write_json(self, kind: Kind, now: float, obj: Any) -> None:
        """Append a JSON record."""
        self.write(kind, now, json.dumps(obj, separators=(",", ":")).encode("utf-8"))

    def flush_if_due(self, now: float) -> None:
        """Flush to the OS when the last flush is a second old or more (``now`` on t0's clock)."""
        if now - self._t0 - self._last_flush >= FLUSH_PERIOD_S:
            self.flush(now - self._t0)

    def flush(self, t: float | None = None) -> None:
        """Hand everything written so far to the OS (``t``: when, since t0)."""
        if not self._file.closed:
            self._file.flush()
        if t is not None:
            self._last_flush = t

    @property
    def closed(self) -> bool:
        """True once ``close`` ran."""
        return self._file.closed

    def close(self) -> None:
        """Flush and close (idempotent)."""
        if not self._file.closed:
            self._file.flush()
            self._file.close()


@dataclass
class LogReader:
    """Reads a flight log; skips damaged records (version 2), stops at a cut one, says which."""

    path: Path
    meta: dict[str, Any]
    version: int
    _data: bytes
    _start: int
    truncated_at: int | None = None     # byte offset of a record cut at the end of the file
    #: (byte offset, bytes skipped, records lost) of each damaged stretch the reader passed
    damage: list[tuple[int, int, int]] = field(default_factory=list)
    records_read: int = 0
    #: the last record read is the recorder's closing META ``end`` record
    ended: bool = False

    @classmethod
    def open(cls, path: str | Path) -> "LogReader":
        p = Path(path)
        try:
            data = p.read_bytes()
        except IsADirectoryError:
            raise UserFileError.single(str(p), None, "is a directory, not a flight log") from None
        except OSError as exc:
            raise UserFileError.single(str(p), None, f"cannot read flight log: {exc.strerror or exc}") from None
        if not data.startswith(MAGIC) or len(data) < len(MAGIC) + _HEADER.size:
            raise UserFileError.single(str(p), None, "not an ardrone-gcs flight log (bad magic)")
        version, meta_len = _HEADER.unpack_from(data, len(MAGIC))
        if version not in READS:
            raise UserFileError.single(str(p), None, f"flight log version {version} (this reads "
                                       f"{', '.join(map(str, READS))})")
        start = len(MAGIC) + _HEADER.size
        try:
            meta = json.loads(data[start:start + meta_len].decode("utf-8"))
            if not isinstance(meta, dict):
                raise ValueError("not an object")
        except (UnicodeDecodeError, ValueError, RecursionError):
            raise UserFileError.single(str(p), None, "flight log header is damaged") from None
        return cls(p, meta, version, data, start + meta_len)

    @property
    def skipped_bytes(self) -> int:
        """Bytes passed over in damaged stretches (a cut at the end not counted)."""
        return sum(n for _, n, _ in self.damage)

    @property
    def skipped_records(self) -> int:
        """Records lost in damaged stretches (from the records' indexes)."""
        return sum(r for _, _, r in self.damage)

    def __iter__(self) -> Iterator[Record]:
        self.truncated_at, self.damage, self.records_read, self.ended = None, [], 0, False
        last = None
        for last in (self._iter_v1() if self.version == 1 else self._iter_v2()):
            yield last
        if last is not None and last.kind is Kind.META:
            obj = decoded(last)
            self.ended = obj is not None and obj.get("type") == "end"

    def _record_at(self, pos: int) -> tuple[Record, int, int] | None:
        """(record, index, end) of a whole, valid version-2 record at ``pos``, else None."""
        data = self._data
        if pos + _RECORD.size > len(data):
            return None
        sync, kind, t, index, length, crc = _RECORD.unpack_from(data, pos)
        if sync != SYNC or kind not in _KINDS or length > MAX_PAYLOAD:
            return None
        body = pos + _RECORD.size
        if body + length > len(data):
            return None
        payload = data[body:body + length]
        if zlib.crc32(payload, zlib.crc32(_HEAD.pack(kind, t, index, length))) != crc:
            return None
        return Record(Kind(kind), t, payload), index, body + length

    def _iter_v2(self) -> Iterator[Record]:
        data, pos, end = self._data, self._start, len(self._data)
        last_index = -1
        while pos < end:
            found = self._record_at(pos)
            if found is None:
                nxt = self._resync(pos + 1)
                if nxt is None:                 # nothing valid after: a cut (or damaged) tail
                    self.truncated_at = pos
                    return
                record, index, after = nxt[1]
                lost = max(index - last_index - 1, 1)
                self.damage.append((pos, nxt[0] - pos, lost))
                pos = nxt[0]
            else:
                record, index, after = found
            last_index = index
            self.records_read += 1
            yield record
            pos = after

    def _resync(self, pos: int) -> tuple[int, tuple[Record, int, int]] | None:
        """The offset of the next valid record at or after ``pos``, with that record."""
        data = self._data
        while True:
            pos = data.find(SYNC, pos)
            if pos < 0:
                return None
            found = self._record_at(pos)
            if found is not None:
                return pos, found
            pos += 1

    def _iter_v1(self) -> Iterator[Record]:
        data, pos, end = self._data, self._start, len(self._data)
        while pos < end:
            if pos + _RECORD_V1.size > end:
                self.truncated_at = pos
                return
            kind, t, length, crc = _RECORD_V1.unpack_from(data, pos)
            body = pos + _RECORD_V1.size
            payload = data[body:body + length]
            head = _HEAD_V1.pack(kind, t, length)
            if len(payload) < length or kind not in _KINDS or \
                    zlib.crc32(payload, zlib.crc32(head)) != crc:
                self.truncated_at = pos
                return
            self.records_read += 1
            yield Record(Kind(kind), t, payload)
            pos = body + length

    def truncation_message(self) -> str | None:
        """A sentence for the pilot when the log was damaged or ended mid-record, else None."""
        parts = []
        if self.damage:
            parts.append(f"{self.path}: {self.skipped_bytes} damaged bytes skipped in "
                         f"{len(self.damage)} place(s), first at byte {self.damage[0][0]}: "
                         f"{self.skipped_records} record(s) lost, {self.records_read} read")
        if self.truncated_at is not None:
            old = " (a version 1 log: nothing after damage can be read)" if self.version == 1 else ""
            parts.append(f"{self.path}: the log ends in a cut or damaged record at byte "
                         f"{self.truncated_at} (the recorder was stopped abruptly?){old}; "
                         "replaying what comes before it")
        elif not self.ended and self.meta.get("format") == "ardrone-gcs flight log":
            parts.append(f"{self.path}: the log ends without the recorder's closing record, cut "
                         f"between two records at byte {len(self._data)} (the recorder was "
                         "stopped abruptly?); replaying what it holds")
        return "\n".join(parts) if parts else None

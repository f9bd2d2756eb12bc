"""The flight-log format: a versioned header, then length-prefixed, checksummed records.

Layout (all little-endian)::

    header   b"ARDRONE-GCS-LOG\\n" + uint16 version + uint32 meta_len + meta (UTF-8 JSON)
    record   uint8 kind, float64 t (seconds since the log's t0), uint32 length, uint32 crc32,
             then ``length`` payload bytes

``crc32`` covers kind, t, length and the payload, so a record cut or damaged by a crash is
recognised and the log is read up to the last whole record. Payloads: raw datagrams for
NAVDATA_RX / VIDEO_RX / AT_TX; UTF-8 JSON objects for EVENT, ESTIMATE, TRUTH, META; the struct
``TICK_PAYLOAD`` for TICK. ``docs/flight-log.md`` documents every record. A writer is used
from one thread at a time (``record.recorder.FlightRecorder`` serialises the link's threads).
"""

from __future__ import annotations

import enum
import json
import struct
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any, Iterator

from ardrone_gcs.errors import UserFileError

MAGIC = b"ARDRONE-GCS-LOG\n"
VERSION = 1
_HEADER = struct.Struct("<HI")
_RECORD = struct.Struct("<BdII")
_HEAD = struct.Struct("<BdI")           # what the CRC covers besides the payload
_CRC = struct.Struct("<I")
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


class LogWriter:
    """Appends records to a flight log; ``flush_if_due(now)`` keeps at most a second unflushed."""

    def __init__(self, path: str | Path, meta: dict[str, Any] | None = None, *, t0: float = 0.0) -> None:
        self.path = Path(path)
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._file: IO[bytes] = open(self.path, "wb")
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
        head = _HEAD.pack(int(kind), t, len(payload))
        crc = zlib.crc32(payload, zlib.crc32(head))
        self._file.write(head + _CRC.pack(crc) + payload)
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
    """Reads a flight log; stops cleanly at a record cut by a crash and says where."""

    path: Path
    meta: dict[str, Any]
    version: int
    _data: bytes
    _start: int
    truncated_at: int | None = None     # byte offset of the first incomplete or damaged record

    @classmethod
    def open(cls, path: str | Path) -> "LogReader":
        p = Path(path)
        try:
            data = p.read_bytes()
        except OSError as exc:
            raise UserFileError.single(str(p), None, f"cannot read flight log: {exc}") from None
        if not data.startswith(MAGIC) or len(data) < len(MAGIC) + _HEADER.size:
            raise UserFileError.single(str(p), None, "not an ardrone-gcs flight log (bad magic)")
        version, meta_len = _HEADER.unpack_from(data, len(MAGIC))
        if version != VERSION:
            raise UserFileError.single(str(p), None, f"flight log version {version} (this reads {VERSION})")
        start = len(MAGIC) + _HEADER.size
        try:
            meta = json.loads(data[start:start + meta_len].decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError):
            raise UserFileError.single(str(p), None, "flight log header is damaged") from None
        return cls(p, meta, version, data, start + meta_len)

    def __iter__(self) -> Iterator[Record]:
        data, pos, end = self._data, self._start, len(self._data)
        while pos < end:
            if pos + _RECORD.size > end:
                self.truncated_at = pos
                return
            kind, t, length, crc = _RECORD.unpack_from(data, pos)
            body = pos + _RECORD.size
            payload = data[body:body + length]
            head = _HEAD.pack(kind, t, length)
            if len(payload) < length or zlib.crc32(payload, zlib.crc32(head)) != crc:
                self.truncated_at = pos
                return
            try:
                k = Kind(kind)
            except ValueError:
                self.truncated_at = pos
                return
            yield Record(k, t, payload)
            pos = body + length

    def truncation_message(self) -> str | None:
        """A sentence for the pilot when the log ended mid-record, else None."""
        if self.truncated_at is None:
            return None
        return (f"{self.path}: the log ends in a cut or damaged record at byte {self.truncated_at} "
                f"(the recorder was stopped abruptly?); replaying what comes before it")

"""The flight-log format: round trip, flush period, and reading a log cut at any byte."""

from __future__ import annotations

import random

import pytest

from ardrone_gcs.errors import UserFileError
from ardrone_gcs.record.log import RECORD_OVERHEAD, Kind, LogReader, LogWriter


def _write_sample(path, n=200):
    w = LogWriter(path, {"sim": True}, t0=10.0)
    rng = random.Random(1)
    expected = []
    for i in range(n):
        kind = rng.choice([Kind.NAVDATA_RX, Kind.VIDEO_RX, Kind.AT_TX])
        payload = bytes(rng.randrange(256) for _ in range(rng.randrange(0, 300)))
        w.write(kind, 10.0 + i * 0.01, payload)
        expected.append((kind, round(i * 0.01, 9), payload))
    w.write_json(Kind.EVENT, 13.0, {"state": "Normal"})
    expected.append((Kind.EVENT, 3.0, b'{"state":"Normal"}'))
    w.close()
    return expected


def test_round_trip(tmp_path):
    """Every record comes back with its kind, time (relative to t0) and bytes."""
    path = tmp_path / "f.log"
    expected = _write_sample(path)
    reader = LogReader.open(path)
    got = [(r.kind, round(r.t, 9), r.payload) for r in reader]
    assert got == expected
    assert reader.meta == {"sim": True}
    assert reader.truncated_at is None and reader.truncation_message() is None


def test_cut_at_any_byte_reads_up_to_the_cut(tmp_path):
    """A log cut at a random byte yields exactly the whole records before the cut."""
    path = tmp_path / "f.log"
    expected = _write_sample(path, 60)
    data = path.read_bytes()
    rng = random.Random(7)
    header_end = LogReader.open(path)._start
    for cut in [rng.randrange(header_end, len(data)) for _ in range(200)]:
        cut_path = tmp_path / "cut.log"
        cut_path.write_bytes(data[:cut])
        reader = LogReader.open(cut_path)
        got = [r.payload for r in reader]
        assert got == [p for _, _, p in expected][:len(got)]
        whole = header_end + sum(RECORD_OVERHEAD + len(p) for _, _, p in expected[:len(got)])
        assert whole <= cut
        if whole < cut:
            assert reader.truncated_at == whole
            assert "cut or damaged" in reader.truncation_message()


def test_not_a_log(tmp_path):
    """A file that is not a flight log is a user-file error naming the file."""
    path = tmp_path / "x.log"
    path.write_bytes(b"hello")
    with pytest.raises(UserFileError, match="x.log"):
        LogReader.open(path)


def test_flush_at_least_every_second(tmp_path):
    """Records older than a second are on disk while the writer is still open."""
    path = tmp_path / "f.log"
    w = LogWriter(path, t0=0.0)
    w.write(Kind.AT_TX, 0.1, b"AT*REF=1,290717696\r")
    w.write(Kind.AT_TX, 1.2, b"AT*REF=2,290717696\r")     # a second after the last flush
    on_disk = [r.payload for r in LogReader.open(path)]
    assert on_disk == [b"AT*REF=1,290717696\r", b"AT*REF=2,290717696\r"]
    w.close()

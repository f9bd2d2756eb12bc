"""Flight logs survive damage: corrupted bytes anywhere lose only the records they touch."""

from __future__ import annotations

import random

from ardrone_gcs.record.log import RECORD_OVERHEAD, LogReader
from ardrone_gcs.record.replay import Replay


def _damage(data: bytes, start: int, rng: random.Random) -> tuple[bytes, int, int]:
    """One random corruption past the header: (damaged bytes, first and last byte touched)."""
    kind = rng.choice(("flip", "zero", "insert", "delete"))
    at = rng.randrange(start, len(data) - 1)
    n = rng.randint(1, 64)
    if kind == "flip":
        b = bytearray(data)
        b[at] ^= 1 << rng.randrange(8)
        return bytes(b), at, at
    if kind == "zero":
        return data[:at] + bytes(min(n, len(data) - at)) + data[at + n:], at, at + n
    if kind == "insert":
        return data[:at] + rng.randbytes(n) + data[at:], at, at
    return data[:at] + data[at + n:], at, at + n


def test_200_random_corruptions_keep_99_percent_of_the_undamaged_records(flight, tmp_path):
    """Bit flips, zeroed runs, inserted and deleted bytes of a real flight log, 200 times: every
    record the damage did not touch is read back (at least 99 % over all runs), the reader says
    how many bytes and records it skipped, and a damaged log still replays. Before, one byte
    corrupted at 500 kB of a 1.65 MB log kept 9.4 s of 33.3 s."""
    path, _ = flight
    data = path.read_bytes()
    clean = LogReader.open(path)
    spans = []                                  # (start, end, payload) of every record
    records = list(clean)
    pos = clean._start
    for r in records:
        end = pos + RECORD_OVERHEAD + len(r.payload)
        spans.append((pos, end, (r.kind, r.t, r.payload)))
        pos = end
    assert pos == len(data)
    distinct = {(r.kind, r.t, r.payload) for r in records}
    rng = random.Random(15)
    kept = expected = 0
    damaged = tmp_path / "damaged.gcslog"
    for _ in range(200):
        bad, lo, hi = _damage(data, clean._start, rng)
        untouched = {rec for a, b, rec in spans if b <= lo or a > hi}
        damaged.write_bytes(bad)
        reader = LogReader.open(damaged)
        got = {(r.kind, r.t, r.payload) for r in reader}
        expected += len(untouched)
        kept += len(untouched & got)
        if len(got) < len(distinct):       # records lost (a set: a log may hold twin records)
            assert reader.truncation_message() is not None
            assert reader.skipped_bytes > 0 or reader.truncated_at is not None
    assert kept >= 0.99 * expected, (kept, expected)


def test_a_log_damaged_in_the_middle_replays_both_halves(flight, tmp_path):
    """A zeroed kilobyte in the middle: the replay runs to the end and says what it skipped."""
    path, _ = flight
    data = bytearray(path.read_bytes())
    mid = len(data) // 2
    data[mid:mid + 1024] = bytes(1024)
    damaged = tmp_path / "mid.gcslog"
    damaged.write_bytes(bytes(data))
    reader = LogReader.open(damaged)
    n = sum(1 for _ in reader)
    clean = LogReader.open(path)
    touched = 0                                 # records with a byte in the zeroed kilobyte
    pos = clean._start
    for r in clean:
        end = pos + RECORD_OVERHEAD + len(r.payload)
        touched += pos < mid + 1024 and end > mid
        pos = end
    assert n == clean.records_read - touched
    assert reader.damage and reader.skipped_records == touched and reader.truncated_at is None
    message = reader.truncation_message()
    assert "damaged bytes skipped" in message and "record(s) lost" in message
    with Replay(damaged) as rp:
        rp.run()
        assert rp.truncation == message
        assert rp.now == rp.end_t and rp.end_t > 5.0

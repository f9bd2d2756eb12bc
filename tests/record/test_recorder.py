"""The recorder's own rules: default names, a wire listener that changes nothing, a failing disk."""

from __future__ import annotations

import datetime as dt

import pytest

from ardrone_gcs.errors import UserFileError
from ardrone_gcs.record.log import Kind, LogReader, LogWriter
from ardrone_gcs.record.recorder import FlightRecorder, default_log_path
from ardrone_gcs.runtime.config import record_path
from ardrone_gcs.runtime.events import EventLog


def test_default_log_names_are_dated_and_never_overwrite(tmp_path):
    """logs/<date>T<time>-<ms>-<label>.gcslog, reserved at once; the same millisecond gets -2, -3."""
    when = dt.datetime(2026, 12, 13, 5, 40, 12, 345_678)
    first = default_log_path("sim", when, tmp_path)
    assert first.name == "2026-12-13T05-40-12-345-sim.gcslog"
    assert first.exists()                   # reserved: another flight cannot take the name
    assert default_log_path("sim", when, tmp_path).name == "2026-12-13T05-40-12-345-sim-2.gcslog"
    assert default_log_path("sim", when, tmp_path).name == "2026-12-13T05-40-12-345-sim-3.gcslog"


def test_record_options_of_the_command_line(tmp_path):
    """--record FILE, --no-record, neither (a dated file in logs/), or no such options at all."""
    from ardrone_gcs.cli import build_parser

    parser, _ = build_parser()
    assert record_path(parser.parse_args(["--record", "x.gcslog"]), True).name == "x.gcslog"
    assert record_path(parser.parse_args(["--no-record"]), True) is None
    auto = record_path(parser.parse_args(["--sim"]), True)
    assert auto.parent.name == "logs" and auto.name.endswith("-sim.gcslog")
    import argparse

    assert record_path(argparse.Namespace(sim=True), True) is None
    with pytest.raises(SystemExit):
        parser.parse_args(["--record", "x", "--no-record"])


def test_the_link_tells_what_crosses_the_wire_and_changes_nothing():
    """The link's wire listener is told the drone's datagrams (not another host's) and every
    AT datagram exactly as it leaves, with its link time; the datagrams are the same with and
    without a listener."""
    from ardrone_gcs.link.interface import Wire
    from ardrone_gcs.link.lockstep import LockstepLink

    class Sim:
        now = 0.0

        def __init__(self):
            self.got = []

        def on_datagram(self, port, data, src, t):
            self.got.append((port, data, t))

        def advance(self, t):
            pass

        def outgoing(self):
            return []

        def next_event_time(self):
            return 1e9

    seen = []
    told, quiet = Sim(), Sim()
    link = LockstepLink(told)
    link.watch(lambda kind, data, t: seen.append((kind, data, t)))
    plain = LockstepLink(quiet)
    for lk in (link, plain):
        lk.step(0.1)
        lk.send_now()
    link._heard(Wire.NAVDATA_RX, b"abc", ("127.0.0.2", 5554), "127.0.0.2", 0.1)
    link._heard(Wire.NAVDATA_RX, b"x", ("127.0.0.9", 5554), "127.0.0.2", 0.1)   # not the drone
    at = [(data, t) for port, data, t in told.got if port == 5556]
    assert at and at == [(data, t) for port, data, t in quiet.got if port == 5556]
    assert [(d, t) for k, d, t in seen if k is Wire.AT_TX] == at
    assert [(k, d) for k, d, t in seen if k is not Wire.AT_TX] == [(Wire.NAVDATA_RX, b"abc")]


def test_a_failing_disk_stops_the_recording_not_the_flight(tmp_path):
    """An OSError while writing: no exception to the caller, one error event, nothing more written."""
    events = EventLog()
    rec = FlightRecorder(tmp_path / "f.gcslog", {}, t0=100.0, events=events)
    rec.datagram(Kind.AT_TX, b"AT*REF=1,0\r", 100.5)

    def broken(*a, **k):
        raise OSError(28, "No space left on device")
    rec.writer.write_at = broken
    rec.datagram(Kind.AT_TX, b"AT*REF=2,0\r", 101.0)
    rec.fix(1.0, {"tags": [1]})
    assert rec.failed is not None and "No space left" in rec.failed
    assert [e.text for e in events.events() if e.level == "error"] == \
        [f"recording stopped: {rec.failed}"]
    rec.close(2.0)
    got = [(r.kind, r.t, r.payload) for r in LogReader.open(tmp_path / "f.gcslog")]
    assert got == [(Kind.AT_TX, 0.5, b"AT*REF=1,0\r")]


def test_an_unwritable_log_path_is_a_user_file_error(tmp_path):
    """The log cannot be created: a clear error naming the file."""
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(UserFileError, match="cannot write flight log"):
        LogWriter(blocker / "sub" / "f.gcslog")

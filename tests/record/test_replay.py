"""Recording a lockstep flight and replaying it: same estimates, cut logs, other estimators."""

from __future__ import annotations

import random

import pytest

from ardrone_gcs.cli import main
from ardrone_gcs.errors import UserFileError
from ardrone_gcs.record.compare import first_difference, truth_errors
from ardrone_gcs.record.log import Kind, LogReader, LogWriter
from ardrone_gcs.record.replay import Replay, ReplayOptions, parse_settings
from record_flights import fly


def test_the_log_holds_every_stream(flight):
    """Navdata, video, AT, cycles, estimates, truth, events and fixes are all in the log."""
    path, rt = flight
    reader = LogReader.open(path)
    kinds = {k: 0 for k in Kind}
    for r in reader:
        kinds[r.kind] += 1
    assert reader.truncated_at is None
    stats = rt.pipe.bundle.link.stats()
    assert kinds[Kind.NAVDATA_RX] == stats.navdata.received
    assert kinds[Kind.VIDEO_RX] == stats.video.received
    assert kinds[Kind.AT_TX] == stats.sender.datagrams > 100
    assert kinds[Kind.ESTIMATE] == kinds[Kind.TRUTH] == stats.navdata.accepted
    assert kinds[Kind.TICK] >= 0.99 * 9.0 / 0.01
    assert kinds[Kind.EVENT] > 10
    assert reader.meta["plan"].endswith("hop.yaml") and "waypoints" in reader.meta["plan_yaml"]


def test_replay_gives_the_same_estimates_sample_for_sample(flight):
    """The replayed estimator produces exactly the recorded estimate sequence, and the same fixes."""
    path, rt = flight
    with Replay(path) as rp:
        rp.run()
        assert len(rp.recorded) > 100
        assert rp.recorded[-1][1]["acc"] > 20, "the flight must include tag fixes"
        assert first_difference(rp.recorded, rp.sink.estimates) is None
        live, again = rt.pipe.estimator, rp.runtime.pipe.estimator
        assert (again.accepted, again.rejected) == (live.accepted, live.rejected)
        assert again.last_fix == live.last_fix
        recorded_fixes = [(r.t, r.json()) for r in rp.records
                          if r.kind is Kind.EVENT and r.json()["type"] == "fix"]
        assert [(t, {k: v for k, v in f.items() if k != "type"}) for t, f in recorded_fixes] \
            == rp.sink.fixes


def test_recording_changes_nothing_in_the_flight(flight, scenario):
    """The same seeded flight without a recorder ends with the very same estimator state."""
    _, recorded = flight
    plain = fly(None, scenario)
    assert plain.observers == ()
    a, b = plain.pipe.estimator, recorded.pipe.estimator
    assert (a.accepted, a.rejected, a.last_fix) == (b.accepted, b.rejected, b.last_fix)
    assert plain.pipe.current == recorded.pipe.current


def test_first_difference_sees_a_changed_sample(flight):
    """The comparison is not blind: one changed coordinate is reported with its sample."""
    path, _ = flight
    samples = [(r.t, r.json()) for r in LogReader.open(path) if r.kind is Kind.ESTIMATE]
    changed = [(t, dict(e)) for t, e in samples]
    changed[40][1]["x"] += 1e-9
    assert first_difference(samples, samples) is None
    assert first_difference(samples, changed).startswith("sample 40")
    assert "samples" in first_difference(samples, samples[:-1])


def test_replay_sends_nothing_and_shows_the_recorded_commands(flight):
    """Operator commands during a replay are dropped; the recorded AT commands are decoded."""
    path, _ = flight
    with Replay(path) as rp:
        for _ in range(300):
            rp.step()
        rp.runtime.takeoff()
        rp.runtime.land()
        assert rp.link.not_sent == 2
        assert rp.link.at_datagrams > 50 and rp.link.recorded_text.startswith("REF")
        snap = rp.runtime.snapshot()
        assert snap.truth is not None and snap.navdata is not None
        recorded = [text for _, e in rp.events for text in (e.get("text"),)
                    if _ <= rp.now]
        shown = [e.text for e in snap.events]
        assert recorded and all(shown.count(t) >= 1 for t in recorded[-5:])


def test_a_log_cut_at_a_random_byte_replays_up_to_the_cut(flight, tmp_path, capsys):
    """A log cut anywhere (as by a crash) replays what comes before the cut and says so."""
    path, _ = flight
    data = path.read_bytes()
    rng = random.Random(5)
    for cut in (rng.randrange(len(data) // 4, len(data)) for _ in range(3)):
        cut_path = tmp_path / "cut.gcslog"
        cut_path.write_bytes(data[:cut])
        with Replay(cut_path) as rp:
            # inside a record: "a cut or damaged record at byte N"; exactly between two (one
            # of these cuts is): "without the recorder's closing record, cut between two"
            assert rp.truncation is not None and "stopped abruptly" in rp.truncation
            assert "cut or damaged record" in rp.truncation or "cut between two" in rp.truncation
            rp.run()
            rec, new = rp.recorded, rp.sink.estimates
            assert len(rec) > 10 and abs(len(rec) - len(new)) <= 1
            n = min(len(rec), len(new))
            assert first_difference(rec[:n], new[:n]) is None
    assert main(["replay", str(cut_path), "--headless", "--fast"]) == 0
    out = capsys.readouterr()
    assert "cut or damaged record at byte" in out.err
    assert "identical, sample for sample" in out.out and "differ" not in out.out


def test_replay_with_the_seed_method_shows_how_it_would_have_done(flight, capsys):
    """Another estimator gives other estimates; both are compared with the truth."""
    path, _ = flight
    with Replay(path, ReplayOptions(estimator="seed")) as rp:
        rp.run()
        assert first_difference(rp.recorded, rp.sink.estimates) is not None
        seed = truth_errors(rp.sink.estimates, rp.truth)
        ours = truth_errors(rp.recorded, rp.truth)
        assert seed.samples > 50 and ours.samples > 50
    assert main(["replay", str(path), "--headless", "--fast", "--set", "gate=5"]) == 0
    out = capsys.readouterr().out
    assert "recorded (PositionEstimator): n " in out
    assert "replayed (PositionEstimator gate=5.0): n " in out


def test_settings_are_checked():
    """--set takes EstimatorConfig fields with numbers; anything else is a clear error."""
    assert parse_settings(["gate=20", "reanchor_after=3"]) == (("gate", 20.0), ("reanchor_after", 3))
    with pytest.raises(UserFileError, match="NAME=VALUE"):
        parse_settings(["gain=2"])
    with pytest.raises(UserFileError, match="not a number"):
        parse_settings(["gate=big"])


def test_replay_uses_the_embedded_plan_when_the_files_are_gone(flight, tmp_path):
    """A log whose plan and table files moved replays with the texts kept in its header."""
    path, _ = flight
    reader = LogReader.open(path)
    meta = dict(reader.meta, plan=str(tmp_path / "gone" / "plan.yaml"),
                tags=str(tmp_path / "gone" / "tags.yaml"))
    moved = tmp_path / "moved.gcslog"
    w = LogWriter(moved, meta)
    for r in reader:
        w.write_at(r.kind, r.t, r.payload)
    w.close()
    with Replay(moved) as rp:
        plan = rp.runtime.pipe.plan
        assert plan is not None and [(wp.x, wp.y) for wp in plan.waypoints] == [(1000, 1000), (2000, 1000)]
        assert len(rp.runtime.pipe.table.tags) == 16


def test_replay_keeps_recorded_time_and_the_driver_stops(flight, tmp_path):
    """Paced replay takes the recorded time divided by the speed; the TUI's driver thread runs
    a replay to its end and stops on close."""
    import time

    from ardrone_gcs.cli.replay import ReplayDriver, pace

    path, _ = flight
    reader = LogReader.open(path)
    short = tmp_path / "short.gcslog"
    w = LogWriter(short, reader.meta)
    for r in reader:
        if r.t <= 1.5:
            w.write_at(r.kind, r.t, r.payload)
    w.close()
    with Replay(short) as rp:
        start = time.monotonic()
        pace(rp, 4.0)
        took = time.monotonic() - start
        assert rp.done and took >= 0.9 * (rp.end_t - rp.ticks[0]) / 4.0
    with Replay(short) as rp:
        driver = ReplayDriver(rp, 0.0)
        driver.start()
        end = time.monotonic() + 20.0
        while not rp.done and time.monotonic() < end:
            time.sleep(0.02)
        driver.close()
        assert rp.done and driver.error is None
        assert not driver._thread.is_alive()


def test_a_replay_opens_no_socket(flight, monkeypatch):
    """Replaying a flight (and pressing keys during it) never creates a socket."""
    import socket

    def refuse(*a, **k):
        raise AssertionError("a replay opened a socket")
    monkeypatch.setattr(socket, "socket", refuse)
    path, _ = flight
    with Replay(path) as rp:
        rp.runtime.takeoff()
        rp.run()
        rp.runtime.emergency()
        assert rp.link.not_sent == 2 and len(rp.sink.estimates) > 100

"""Recording in real time: the UDP simulator on loopback, DroneLink's threads, flushes, kill -9."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from ardrone_gcs.record.compare import first_difference
from ardrone_gcs.record.log import Kind, LogReader
from ardrone_gcs.record.recorder import FlightRecorder
from ardrone_gcs.record.replay import Replay
from ardrone_gcs.runtime import Runtime, RuntimeConfig

pytestmark = pytest.mark.integration

ROOT = Path(__file__).resolve().parents[2]


def kinds_in(path):
    reader = LogReader.open(path)
    counts: dict[Kind, int] = {}
    last = 0.0
    for r in reader:
        counts[r.kind] = counts.get(r.kind, 0) + 1
        last = max(last, r.t)
    return counts, last, reader


def test_a_realtime_flight_is_on_disk_within_a_second_and_replays(tmp_path):
    """While a real-time sim flight runs, its log already holds every stream up to about a
    second ago; after close it replays through the pipeline (sending nothing) and gives the
    recorded estimates sample for sample, although threads decided the order in flight."""
    log = tmp_path / "rt.gcslog"
    rt = Runtime(RuntimeConfig(mode="realtime", sim=True, sim_address="127.0.0.2",
                               plan=ROOT / "plans" / "hop.yaml", record=log,
                               recorder=FlightRecorder.attach))
    try:
        rt.start()
        end = time.monotonic() + 8.0
        while time.monotonic() < end and not rt.snapshot().link.connected:
            time.sleep(0.05)
        rt.takeoff()                                          # airborne: tags come into view
        wanted = (Kind.NAVDATA_RX, Kind.VIDEO_RX, Kind.AT_TX, Kind.TICK, Kind.ESTIMATE,
                  Kind.TRUTH, Kind.EVENT)
        end = time.monotonic() + 15.0
        while time.monotonic() < end:                         # read while the flight runs
            time.sleep(0.25)
            now = rt.time_s()
            counts, last, reader = kinds_in(log)
            current = rt.snapshot().current
            if all(counts.get(k, 0) >= 5 for k in wanted) and counts[Kind.ESTIMATE] >= 25 \
                    and current is not None and current.fixes_accepted >= 5:
                break
        assert all(counts.get(k, 0) >= 5 for k in wanted), counts
        assert now - last <= 1.5, f"only {last:.2f} s of {now:.2f} s on disk"
        assert reader.meta["mode"] == "realtime" and reader.meta["drone_host"] == "127.0.0.2"
    finally:
        rt.close()
    counts, _, reader = kinds_in(log)
    assert reader.truncated_at is None
    with Replay(log) as rp:
        rp.run()
        fed = [r for r in rp.records if r.kind is Kind.NAVDATA_RX and r.t <= rp.end_t]
        assert rp.link.navdata.accepted == len(fed) >= 25       # up to the last recorded cycle
        assert len(rp.sink.estimates) > 20 and rp.link.not_sent == 0
        assert rp.recorded[-1][1]["acc"] > 0, "a tag fix is part of the check"
        assert first_difference(rp.recorded, rp.sink.estimates) is None   # threads and all


def test_a_recorder_killed_with_sigkill_leaves_a_readable_log(tmp_path):
    """``fly --sim --record`` killed by SIGKILL mid-flight: everything that was on disk before
    the kill (read while it flew: flushed within a second) is still read back after it."""
    log = tmp_path / "killed.gcslog"
    proc = subprocess.Popen(
        [sys.executable, "-m", "ardrone_gcs", "fly", str(ROOT / "plans" / "hop.yaml"), "--sim",
         "--record", str(log), "--quiet", "--timeout", "60"],
        cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    before: dict = {}
    try:
        end = time.monotonic() + 30.0
        while time.monotonic() < end:
            time.sleep(0.2)
            if log.exists() and log.stat().st_size > 1000:
                before, last_before, _ = kinds_in(log)
                if before.get(Kind.ESTIMATE, 0) >= 20:
                    break
    finally:
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=5)
    assert proc.returncode == -signal.SIGKILL
    assert before.get(Kind.ESTIMATE, 0) >= 20, f"the flight did not get going: {before}"
    after, last_after, reader = kinds_in(log)
    assert all(after.get(k, 0) >= n for k, n in before.items()), (before, after)
    assert last_after >= last_before
    if reader.truncated_at is not None:
        assert "cut or damaged" in reader.truncation_message()

"""Recording in real time: the UDP simulator on loopback, DroneLink's threads, flushes, kill -9."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from ardrone_gcs.record.log import Kind, LogReader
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
    second ago; after close it replays through the pipeline (sending nothing)."""
    log = tmp_path / "rt.gcslog"
    rt = Runtime(RuntimeConfig(mode="realtime", sim=True, sim_address="127.0.0.2",
                               plan=ROOT / "plans" / "hop.yaml", record=log))
    try:
        rt.start()
        end = time.monotonic() + 8.0
        while time.monotonic() < end and not rt.snapshot().link.connected:
            time.sleep(0.05)
        time.sleep(2.5)
        now = rt.time_s()
        counts, last, reader = kinds_in(log)                  # read while the flight runs
        for kind in (Kind.NAVDATA_RX, Kind.VIDEO_RX, Kind.AT_TX, Kind.TICK, Kind.ESTIMATE,
                     Kind.TRUTH, Kind.EVENT):
            assert counts.get(kind, 0) > 0, kind
        assert now - last <= 1.5, f"only {last:.2f} s of {now:.2f} s on disk"
        assert reader.meta["mode"] == "realtime" and reader.meta["drone_host"] == "127.0.0.2"
    finally:
        rt.close()
    counts, _, reader = kinds_in(log)
    assert reader.truncated_at is None
    with Replay(log) as rp:
        rp.run()
        fed = [r for r in rp.records if r.kind is Kind.NAVDATA_RX and r.t <= rp.end_t]
        assert rp.link.navdata.accepted == len(fed) > 20       # up to the last recorded cycle
        assert len(rp.sink.estimates) > 20 and rp.link.not_sent == 0


def test_a_recorder_killed_with_sigkill_leaves_a_readable_log(tmp_path):
    """``fly --sim --record`` killed by SIGKILL mid-flight: the log reads up to the last flush
    (at most about a second before the kill)."""
    log = tmp_path / "killed.gcslog"
    proc = subprocess.Popen(
        [sys.executable, "-m", "ardrone_gcs", "fly", str(ROOT / "plans" / "hop.yaml"), "--sim",
         "--record", str(log), "--quiet", "--timeout", "60"],
        cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        end = time.monotonic() + 20.0
        while time.monotonic() < end:
            if log.exists() and log.stat().st_size > 50_000:
                break
            time.sleep(0.1)
        time.sleep(2.0)
    finally:
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=5)
    assert proc.returncode == -signal.SIGKILL
    counts, last, reader = kinds_in(log)
    assert counts.get(Kind.NAVDATA_RX, 0) > 20 and counts.get(Kind.ESTIMATE, 0) > 20
    assert last > 1.0
    if reader.truncated_at is not None:
        assert "cut or damaged" in reader.truncation_message()

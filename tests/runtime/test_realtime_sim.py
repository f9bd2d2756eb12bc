"""Real time with --sim: the UDP simulator in a child process on loopback, a DroneLink to it."""

from __future__ import annotations

import multiprocessing
import threading
import time
from pathlib import Path

import pytest

from ardrone_gcs.errors import UserFileError
from ardrone_gcs.plan.tag_table import load_tag_table
from ardrone_gcs.runtime import Runtime, RuntimeConfig
from ardrone_gcs.runtime.parts import PartsFactory
from ardrone_gcs.sim import Scenario

pytestmark = pytest.mark.integration

ROOT = Path(__file__).resolve().parents[2]


def wait_for(rt, predicate, timeout_s):
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        snap = rt.snapshot()
        if predicate(snap):
            return snap
        time.sleep(0.05)
    raise AssertionError(f"not within {timeout_s} s: last snapshot {rt.snapshot().link}")


def test_sim_runtime_flows_takes_off_and_closes_every_thread():
    """Navdata and video flow over loopback UDP, take-off is obeyed, close() stops all threads
    and child processes."""
    before = set(threading.enumerate())
    config = RuntimeConfig(mode="realtime", sim=True, sim_address="127.0.0.2",
                           plan=ROOT / "plans" / "square.yaml")
    rt = Runtime(config)
    try:
        rt.start()
        snap = wait_for(rt, lambda s: s.link.connected and s.link.video_fps > 10
                        and s.link.detect_fps > 10, 8.0)
        assert snap.navdata.control_state == "LANDED" and snap.target == "simulator on 127.0.0.2"
        # the simulator renders and encodes in its own process: none of its threads run here
        assert not any(t.name.startswith("sim-") for t in threading.enumerate())
        assert [p.name for p in multiprocessing.active_children()].count("sim-server") == 1
        time.sleep(2.5)                     # a full 2 s window of the rate meters
        snap = rt.snapshot()
        assert snap.link.navdata_hz > 10.0                   # the link's own figure
        # the runtime searches every picture that arrives: its rate follows the video's (a burst
        # after a stall of the loaded machine moves both meters together)
        assert snap.link.detect_fps > 10.0
        assert abs(snap.link.detect_fps - snap.link.video_fps) <= 3.0
        rt.takeoff()
        wait_for(rt, lambda s: s.navdata.control_state in ("TRANS_TAKEOFF", "HOVERING"), 3.0)
        rt.emergency()
        snap = wait_for(rt, lambda s: s.navdata.emergency, 3.0)
        # the child's truth reaches the snapshot through the poller, the emergency included
        wait_for(rt, lambda s: s.truth is not None and rt.pipe.bundle.server.truth().emergency,
                 2.0)
        assert rt.pipe.bundle.poller.errors == 0
    finally:
        t0 = time.monotonic()
        rt.close()
        closing = time.monotonic() - t0
    time.sleep(0.1)
    left = [t.name for t in set(threading.enumerate()) - before if t.is_alive()]
    assert left == [], f"threads left after close ({closing:.2f} s): {left}"
    assert multiprocessing.active_children() == []      # a decoder process, if any, is gone


class BadFloorFactory(PartsFactory):
    """A scenario whose floor is a broken tag table: only the simulator's process reads it."""

    def __init__(self, table: Path) -> None:
        self.table = table

    def load_scenario(self, sim_config, seed, start):
        return Scenario(tags_path=self.table)


def test_sim_child_error_is_raised_by_the_runtime_with_the_file_text(tmp_path):
    """An error of the simulator's child at start-up (its floor's tag table is broken) fails the
    runtime's construction with that table's UserFileError text (path:line), leaving no thread
    or child process behind."""
    bad = tmp_path / "floor.yaml"
    bad.write_text("tags:\n  - {value: 3, x: 0, y: zero}\n")
    with pytest.raises(UserFileError) as expected:
        load_tag_table(bad)
    before = set(threading.enumerate())
    config = RuntimeConfig(mode="realtime", sim=True, sim_address="127.0.0.2")
    with pytest.raises(UserFileError) as got:
        Runtime(config, BadFloorFactory(bad))
    assert str(got.value) == str(expected.value) and f"{bad}:" in str(got.value)
    assert multiprocessing.active_children() == []
    assert [t for t in set(threading.enumerate()) - before if t.is_alive()] == []

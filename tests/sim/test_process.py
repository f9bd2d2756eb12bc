"""SimProcess: the UDP simulator served from a child process (what ``ardrone-gcs --sim`` runs)."""

from __future__ import annotations

import multiprocessing
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from ardrone_gcs.errors import LinkError, UserFileError
from ardrone_gcs.link.transport import UdpTransport
from ardrone_gcs.protocol.navdata import decode_navdata
from ardrone_gcs.sim import Scenario, SimServer
from ardrone_gcs.sim.process import SimProcess

pytestmark = pytest.mark.integration

ROOT = Path(__file__).resolve().parents[2]


def gone(pid: int) -> bool:
    """The process no longer runs (exited, or a zombie nobody has reaped yet)."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] in ("Z", "X")
    except FileNotFoundError:
        return True


def test_child_serves_navdata_and_truth_on_free_ports_and_closes_within_a_second():
    """The child binds free ports on 127.0.0.2 and reports them; navdata answers a trigger sent
    there; truth() comes through the pipe; none of the server's threads run in this process;
    close() stops and joins the child within 1 s."""
    sim = SimProcess(Scenario(tags={}), bind="127.0.0.2").start()
    client = UdpTransport(("127.0.0.1", 0))
    try:
        ports = sim.ports
        assert set(ports) >= {"navdata", "video", "at"} and all(ports.values())
        assert sim.address("navdata") == ("127.0.0.2", ports["navdata"])
        assert not any(t.name.startswith("sim-") for t in threading.enumerate())
        got = None
        end = time.monotonic() + 5.0
        while got is None and time.monotonic() < end:
            client.send(b"\x01\x00\x00\x00", sim.address("navdata"))
            got = client.recv(0.2)
        assert got is not None and got[1] == sim.address("navdata")
        assert decode_navdata(got[0]).sequence >= 1
        truth = sim.truth()
        assert truth.on_ground and not truth.flying and abs(truth.time_s - time.monotonic()) < 5
        assert sim.counters()["navdata_sent"] >= 1
        assert sim.server_errors() == (0, None)
        pid = sim.pid
    finally:
        client.close()
        t0 = time.monotonic()
        sim.close()
        closing = time.monotonic() - t0
    assert closing < 1.0
    assert multiprocessing.active_children() == [] and gone(pid)
    with pytest.raises(LinkError):
        sim.truth()


def test_start_up_error_of_the_child_is_raised_with_the_in_process_text(tmp_path):
    """A broken tag table of the scenario fails in the child; start() raises the same
    UserFileError (path:line: message) as the in-process SimServer, and no child is left."""
    bad = tmp_path / "table.yaml"
    bad.write_text("tags:\n  - {value: 9, x: oops}\n  - [\n")
    scenario = Scenario(tags_path=bad)
    with pytest.raises(UserFileError) as here:
        SimServer(scenario, navdata_port=0, video_port=0, at_port=0)
    t0 = time.monotonic()
    with pytest.raises(UserFileError) as there:
        SimProcess(scenario).start()
    assert time.monotonic() - t0 < 20.0
    assert str(there.value) == str(here.value) and str(bad) in str(there.value)
    assert there.value.problems == here.value.problems
    assert multiprocessing.active_children() == []


def test_a_port_in_use_is_a_link_error_not_a_hang():
    """Binding a port already taken fails in the child: start() raises LinkError."""
    taken = UdpTransport(("127.0.0.2", 0))
    try:
        with pytest.raises(LinkError):
            SimProcess(navdata_port=taken.local_address[1]).start()
    finally:
        taken.close()
    assert multiprocessing.active_children() == []


def test_a_killed_child_makes_truth_fail_fast():
    """When the child dies, truth() raises LinkError at once instead of waiting; close() is fine."""
    sim = SimProcess(Scenario(tags={})).start()
    os.kill(sim.pid, signal.SIGKILL)
    time.sleep(0.2)
    t0 = time.monotonic()
    with pytest.raises(LinkError):
        sim.truth()
    assert time.monotonic() - t0 < 1.5
    sim.close()
    assert multiprocessing.active_children() == []


CHILD_OF_A_PARENT = """
import sys, time
from ardrone_gcs.sim import Scenario
from ardrone_gcs.sim.process import SimProcess
sim = SimProcess(Scenario(tags={})).start()
print(sim.pid, flush=True)
time.sleep(60)
"""


def test_the_child_exits_when_its_parent_is_killed():
    """A parent killed with SIGKILL (no close, no atexit) leaves no orphan: the child sees its
    pipe close and exits."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    parent = subprocess.Popen([sys.executable, "-c", CHILD_OF_A_PARENT], cwd=ROOT, env=env,
                              stdout=subprocess.PIPE, text=True)
    try:
        line = parent.stdout.readline()
        assert line.strip().isdigit(), "the parent did not start its simulator"
        child = int(line)
        assert not gone(child)
    finally:
        parent.kill()
        parent.wait(5.0)
    end = time.monotonic() + 5.0
    while not gone(child) and time.monotonic() < end:
        time.sleep(0.05)
    assert gone(child), "the simulator outlived its parent"

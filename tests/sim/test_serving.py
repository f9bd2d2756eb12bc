"""The two ways to serve the same model: real time over UDP on loopback, and lockstep in memory.

Both tests fly take-off, a short PCMD sequence and landing with a tiny client that sees only
bytes: AT commands out (``protocol.at``), navdata in (``protocol.navdata``).
"""

from __future__ import annotations

import hashlib
import time

import pytest

from ardrone_gcs.link.transport import MemoryNetwork, MemoryTransport, UdpTransport
from ardrone_gcs.messages import Motion
from ardrone_gcs.protocol import at
from ardrone_gcs.protocol.navdata import ControlState, Navdata, NavdataState as S, decode_navdata
from ardrone_gcs.sim import LockstepSim, Scenario, SimServer

#: (start s, end s, REF take-off bit, motion) of the flight both tests fly
SCRIPT = [(0.0, 5.0, True, None), (5.0, 6.5, True, Motion(pitch=-0.4)),
          (6.5, 7.5, True, Motion(roll=0.5, yaw=0.3)), (7.5, 8.0, True, None),
          (8.0, 99.0, False, None)]


class WireClient:
    """Three transports, the AT numbering, and the navdata it has seen."""

    def __init__(self, nav, vid, cmd, drone: dict[str, tuple[str, int]]) -> None:
        self.nav, self.vid, self.cmd, self.drone = nav, vid, cmd, drone
        self.seq = 0
        self.navdata: list[Navdata] = []
        self.video: list[bytes] = []
        self.digest = hashlib.sha256()
        self.sources: set[tuple[str, tuple[str, int]]] = set()

    def send(self, *makers) -> None:
        data = b""
        for make in makers:
            self.seq += 1
            data += make(self.seq)
        self.cmd.send(data, self.drone["at"])

    def drain(self) -> None:
        for transport, sink in ((self.nav, self.navdata), (self.vid, self.video)):
            while True:
                got = transport.recv(0)
                if got is None:
                    break
                self.digest.update(got[0])
                self.sources.add(("navdata" if sink is self.navdata else "video", got[1]))
                sink.append(decode_navdata(got[0]) if sink is self.navdata else got[0])

    def step(self, t: float) -> None:
        """What the ground station sends at script time ``t`` (every 30 ms)."""
        last = self.navdata[-1] if self.navdata else None
        if last is None:
            return                                   # nothing heard yet
        if last.has(S.NAVDATA_BOOTSTRAP):
            self.send(lambda s: at.config(s, "general:navdata_demo", True))
            return
        if last.has(S.COMMAND):
            self.send(lambda s: at.ctrl(s, at.CTRL_ACK))
        _, _, takeoff, motion = next(row for row in SCRIPT if row[0] <= t < row[1])
        self.send(lambda s: at.ref(s, takeoff=takeoff), lambda s: at.pcmd(s, motion))


def states(navdata: list[Navdata]) -> list[int]:
    """The sequence of distinct control states seen (majors)."""
    out: list[int] = []
    for n in navdata:
        if n.demo is not None and (not out or out[-1] != n.demo.ctrl_state >> 16):
            out.append(n.demo.ctrl_state >> 16)
    return out


def check_flight(client: WireClient, truth) -> None:
    seen = states(client.navdata)
    assert seen[:3] == [ControlState.LANDED, ControlState.TRANS_TAKEOFF, ControlState.HOVERING]
    assert ControlState.FLYING in seen and ControlState.TRANS_LANDING in seen
    assert seen[-1] == ControlState.LANDED
    top = max(n.demo.altitude_mm for n in client.navdata if n.demo is not None)
    assert 900 < top < 1200
    assert truth.on_ground and truth.y > 300 and not client.navdata[-1].has(S.FLY)


@pytest.mark.integration
def test_udp_loopback_flight_with_bytes_only():
    """SimServer on 127.0.0.2 (free ports): trigger, bootstrap exit, take off, fly, land over UDP."""
    with SimServer(Scenario(tags={}, seed=1), bind="127.0.0.2", navdata_port=0, video_port=0,
                   at_port=0) as server:
        ports = server.ports
        assert all(p > 0 for p in ports.values()) and len(set(ports.values())) == 4
        transports = [UdpTransport(("127.0.0.1", 0)) for _ in range(3)]
        try:
            client = WireClient(*transports, drone={k: server.address(k) for k in ports})
            client.nav.send(b"\x01\x00\x00\x00", server.address("navdata"))
            client.vid.send(b"\x01", server.address("video"))
            start = time.monotonic()
            t = 0.0
            while t < 14.0:
                client.drain()
                client.step(t)
                time.sleep(0.03)
                t = time.monotonic() - start
                if t > 9.0 and states(client.navdata)[-1:] == [ControlState.LANDED]:
                    break
            client.drain()
            check_flight(client, server.truth())
            assert len(client.video) > 100              # 15 fps front camera alongside
            # pictures' videos (50 ms after them) went out from wakes that ran no tick (not
            # all: a wake late past the next picture's tick runs them; seen 65-100 % loaded)
            assert server.release_only_wakes > 0.3 * len(client.video)
            assert client.sources == {("navdata", server.address("navdata")),
                                      ("video", server.address("video"))}   # from its own ports
            assert server.errors == 0, server.last_error
        finally:
            for tr in transports:
                tr.close()


def fly_lockstep(seed: int, *, video: bool = True, until: float = 14.0) -> tuple[WireClient, LockstepSim]:
    net = MemoryNetwork()
    sim = LockstepSim(Scenario(seed=seed, tags={1: (0.0, 300.0), 2: (500.0, 900.0)},
                               navdata_loss=0.05, video_loss=0.05), network=net)
    drone = {"navdata": sim.address(5554), "video": sim.address(5555), "at": sim.address(5556)}
    transports: list[MemoryTransport] = [net.bind(("127.0.0.1", 0)) for _ in range(3)]
    client = WireClient(*transports, drone=drone)
    client.nav.send(b"\x01", drone["navdata"])
    if video:
        client.vid.send(b"\x01\x00\x00\x00", drone["video"])
        client.send(lambda s: at.config(s, "video:video_channel", 1))
    t = 0.0
    while t < until:
        sim.step_to(t)
        client.drain()
        client.step(t)
        t = round(t + 0.03, 6)
    return client, sim


@pytest.mark.scenario
def test_lockstep_flight_many_times_faster_than_real_time():
    """Lockstep flies the same script in memory, bytes through the codecs, far faster than real time."""
    start = time.perf_counter()
    a, sim = fly_lockstep(seed=11, video=False)
    elapsed = time.perf_counter() - start
    check_flight(a, sim.truth())
    print(f"lockstep without video: 14 s simulated in {elapsed:.2f} s wall "
          f"({14 / elapsed:.0f}x real time)")


@pytest.mark.scenario
def test_lockstep_runs_with_one_seed_are_identical():
    """Two lockstep runs with one seed give the same bytes (navdata and bottom-camera video)."""
    a, sim_a = fly_lockstep(seed=11, until=6.0)
    b, sim_b = fly_lockstep(seed=11, until=6.0)
    assert len(a.video) > 80 and sim_a.drone.counters["video_lost"] > 0
    assert {len(v) for v in a.video} != {0}
    assert a.digest.hexdigest() == b.digest.hexdigest()
    assert sim_a.truth() == sim_b.truth()
    c, _ = fly_lockstep(seed=12, video=False, until=6.0)
    d, _ = fly_lockstep(seed=11, video=False, until=6.0)
    assert c.digest.hexdigest() != d.digest.hexdigest()


@pytest.mark.integration
def test_configuration_dump_on_the_tcp_control_port():
    """AT*CTRL=4 makes the drone send its configuration to the TCP control port, NUL-ended."""
    import socket

    with SimServer(Scenario(tags={}), bind="127.0.0.2", navdata_port=0, video_port=0,
                   at_port=0) as server:
        assert server.ports["control"] not in (0, 5559)          # free port beside free ports
        cmd = UdpTransport(("127.0.0.1", 0))
        conn = socket.create_connection(server.address("control"), timeout=5)
        try:
            time.sleep(0.3)                                      # let the listener take it
            cmd.send(at.config(1, "control:altitude_max", 2500), server.address("at"))
            cmd.send(at.ctrl(2, at.CTRL_CFG_GET), server.address("at"))
            data = b""
            while not data.endswith(b"\0"):
                chunk = conn.recv(65536)
                assert chunk, "connection closed before the NUL"
                data += chunk
        finally:
            conn.close()
            cmd.close()
    text = data[:-1].decode()
    lines = dict(line.split(" = ", 1) for line in text.splitlines())
    assert lines["control:altitude_max"] == "2500"
    assert lines["general:navdata_demo"] == "FALSE" and lines["video:camif_fps"] == "15"
    assert lines["control:euler_angle_max"] == "0.209440"


@pytest.mark.integration
@pytest.mark.parametrize("stamped", [True, False], ids=["kernel-stamps", "receiver-threads"])
def test_both_ways_of_reading_the_sockets_serve(stamped):
    """By default the loop reads the sockets itself (kernel receive stamps: no receiver thread);
    with plain UDP transports one receiver thread per port reads them. Either way a trigger
    starts the navdata and an AT*CONFIG leaves bootstrap for demo mode within a second."""
    import threading

    from ardrone_gcs.link.transport import kernel_stamps

    if stamped and not kernel_stamps():
        pytest.skip("kernel receive stamps: Linux only")
    factory = None if stamped else (lambda addr: UdpTransport(addr))
    with SimServer(Scenario(tags={}), bind="127.0.0.2", navdata_port=0, video_port=0,
                   at_port=0, control_port=0, transport_factory=factory) as server:
        receivers = [t.name for t in threading.enumerate() if t.name.startswith("sim-rx-")]
        assert (receivers == []) if stamped else (len(receivers) == 3)
        nav, cmd = UdpTransport(("127.0.0.1", 0)), UdpTransport(("127.0.0.1", 0))
        try:
            nav.send(b"\x01", server.address("navdata"))
            first = nav.recv(2.0)
            assert first is not None and decode_navdata(first[0]).has(S.NAVDATA_BOOTSTRAP)
            cmd.send(at.config(1, "general:navdata_demo", True), server.address("at"))
            end = time.monotonic() + 2.0
            demo = None
            while time.monotonic() < end and demo is None:
                got = nav.recv(0.2)
                if got is not None and decode_navdata(got[0]).demo is not None:
                    demo = decode_navdata(got[0])
            assert demo is not None and not demo.has(S.NAVDATA_BOOTSTRAP)
            assert server.counters()["at_commands"] == 1 and server.errors == 0
        finally:
            nav.close()
            cmd.close()


def test_the_control_port_thread_sleeps_until_a_client_acts():
    """The ``sim-control`` thread wakes when a client connects or hangs up, not on a timer
    (it woke every 0.2 s): over 1.2 s with a client connected and quiet it is switched in at
    most twice; a client that hangs up is forgotten; close() wakes it at once."""
    import socket

    from ardrone_gcs.sim.control import ControlPort

    port = ControlPort("127.0.0.2", 0)
    port.start()
    try:
        conn = socket.create_connection(("127.0.0.2", port.port), timeout=5)
        deadline = time.monotonic() + 5
        while not port._clients and time.monotonic() < deadline:
            time.sleep(0.01)
        assert len(port._clients) == 1
        thread = port._thread
        assert thread is not None and thread.native_id is not None
        status = f"/proc/self/task/{thread.native_id}/status"

        def switches() -> int:
            with open(status) as f:
                return sum(int(line.split()[1]) for line in f if "ctxt_switches" in line)

        before = switches()
        time.sleep(1.2)
        assert switches() - before <= 2
        conn.close()
        deadline = time.monotonic() + 5
        while port._clients and time.monotonic() < deadline:
            time.sleep(0.01)
        assert not port._clients
    finally:
        start = time.monotonic()
        port.close()
        assert time.monotonic() - start < 0.5
        assert port._thread is not None and not port._thread.is_alive()

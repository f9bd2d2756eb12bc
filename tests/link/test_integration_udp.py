"""DroneLink against the simulator's UDP server on loopback: the issue's "done when" scenarios."""

from __future__ import annotations

import socket
import threading
import time

import pytest

from ardrone_gcs.link.drone_link import DroneLink, DronePorts
from ardrone_gcs.messages import Action, DroneCommand, Motion
from ardrone_gcs.protocol.at import decode_datagram
from ardrone_gcs.protocol.navdata import ControlState, NavdataState, encode_navdata

from .relay import Relay

import ardrone_gcs.sim.server as server_mod  # noqa: E402  (a broken import fails, never skips)

pytestmark = [pytest.mark.integration, pytest.mark.timeout(60)]

DRONE_HOST = "127.0.0.2"
OTHER_HOST = "127.0.0.3"
RELAY_HOST = "127.0.0.4"


def wait_for(predicate, timeout: float, what: str = "condition") -> None:
    end = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > end:
            raise AssertionError(f"{what}: not reached within {timeout} s")
        time.sleep(0.01)


def major(link: DroneLink) -> int | None:
    latest = link.latest_navdata()
    if latest is None or latest[0].demo is None:
        return None
    return latest[0].demo.ctrl_state >> 16


class Flight:
    """A SimServer on 127.0.0.2 (free ports), optionally a relay, and a DroneLink to it."""

    def __init__(self, *, relay: bool = False, decode=None) -> None:
        self.server = server_mod.SimServer(bind=DRONE_HOST, navdata_port=0, video_port=0,
                                           at_port=0).start()
        self.seen: list[int] = []                  # state word of every accepted navdata
        self.relay = None
        host, ports = DRONE_HOST, self.server.ports
        if relay:
            self.relay = Relay(RELAY_HOST, {n: self.server.address(n) for n in ports})
            host, ports = RELAY_HOST, self.relay.ports
        kwargs = {} if decode is None else {"decode": decode}
        self.link = DroneLink(host, ports=DronePorts(ports["navdata"], ports["video"], ports["at"]),
                              local_host="127.0.0.1", local_ports=DronePorts(0, 0, 0),
                              on_navdata=self._record, **kwargs)

    def _record(self, nav, t):
        self.seen.append(nav.state)
        return None

    def up(self) -> None:
        self.link.start()
        wait_for(lambda: major(self.link) is not None and not self.link.stats().navdata.bootstrap,
                 10.0, "demo navdata")

    def takeoff(self) -> None:
        self.link.send(DroneCommand(Action.TAKEOFF))
        wait_for(lambda: major(self.link) == ControlState.HOVERING, 8.0, "hovering")

    def close(self) -> None:
        self.link.close()
        if self.relay is not None:
            self.relay.close()
        self.server.close()

    def relayed(self, name: str, since: float) -> list:
        assert self.relay is not None
        return [(t, c) for t, d in list(self.relay.at_log) if t >= since
                for c in decode_datagram(d).commands if c.name == name]


@pytest.fixture
def flight():
    f = Flight()
    yield f
    f.close()


@pytest.fixture
def relayed_flight():
    f = Flight(relay=True)
    yield f
    f.close()


def test_bring_up_take_off_fly_and_land(flight):
    """From bootstrap to demo navdata, take off, forward then right, land; all AT accepted."""
    flight.up()
    assert flight.seen[0] & NavdataState.NAVDATA_BOOTSTRAP
    flight.takeoff()
    truth = flight.server.truth()
    flight.link.set_motion(Motion(pitch=-0.5))
    time.sleep(1.0)
    assert flight.server.truth().y - truth.y > 150
    truth = flight.server.truth()
    flight.link.set_motion(Motion(roll=0.5))
    time.sleep(1.0)
    assert flight.server.truth().x - truth.x > 150
    flight.link.send(DroneCommand(Action.LAND))
    wait_for(lambda: major(flight.link) == ControlState.LANDED, 8.0, "landed")
    st = flight.link.stats()
    assert st.errors == 0 and st.link_ok and not st.sender.land_pending
    assert st.navdata.malformed == 0 and st.navdata.bad_checksum == 0
    assert st.video.decoded > 30 and st.video.malformed == 0
    counters = flight.server.counters()
    assert counters["at_rejected_seq"] == 0 and counters["at_malformed"] == 0


def test_three_seconds_of_silence_hover_and_clean_return(relayed_flight):
    """Drone silent 3 s: hover after 0.5 s, no land/take-off/emergency, no replayed motion."""
    f = relayed_flight
    f.up()
    f.takeoff()
    f.link.set_motion(Motion(pitch=-0.25))
    time.sleep(0.3)
    losses_before = f.link.stats().sender.link_losses   # (a starved simulator may lag too)
    refused_before = f.link.stats().sender.motions_refused
    t_mute = time.monotonic()
    f.relay.mute_drone = True
    wait_for(lambda: not f.link.stats().link_ok, 1.0, "link lost")
    t_lost = time.monotonic()
    assert f.link.stats().navdata.age_s > 0.5
    f.link.set_motion(Motion(roll=0.5))          # stale output during the loss: refused
    time.sleep(3.0 - (time.monotonic() - t_mute))
    f.relay.mute_drone = False
    wait_for(lambda: f.link.stats().link_ok, 1.0, "link back")
    losses_during = f.link.stats().sender.link_losses - losses_before
    time.sleep(0.5)
    after_loss = f.relayed("PCMD", t_lost + 0.05)
    span = after_loss[-1][0] - (t_lost + 0.05)
    assert len(after_loss) >= 0.9 * span / 0.03   # the 30 ms cadence kept all along
    assert all(c.motion is None for _, c in after_loss)
    refs = f.relayed("REF", t_mute)
    assert refs and all(c.takeoff and not c.emergency for _, c in refs)
    truth = f.server.truth()
    assert truth.flying and not truth.on_ground and major(f.link) == ControlState.HOVERING
    st = f.link.stats()
    assert losses_during == 1 and st.errors == 0
    assert st.sender.motions_refused - refused_before == 1
    t_new = time.monotonic()
    f.link.set_motion(Motion(gaz=0.25))
    wait_for(lambda: any(c.motion == Motion(gaz=0.25) for _, c in f.relayed("PCMD", t_new)),
             1.0, "new motion sent")


def test_emergency_goes_through_while_everything_else_is_stalled():
    """No navdata, the video thread stuck in a decode: EMERGENCY still cuts the motors."""
    stuck = threading.Event()
    release = threading.Event()

    def decode(data: bytes):
        from ardrone_gcs.protocol.uvlc import decode_picture
        if stuck.is_set():
            release.wait(5.0)
        return decode_picture(data)

    f = Flight(relay=True, decode=decode)
    try:
        f.up()
        f.takeoff()
        f.link.set_motion(Motion(yaw=0.5))
        stuck.set()
        f.relay.mute_drone = True
        time.sleep(0.7)                               # link lost, video thread blocked
        assert not f.link.stats().link_ok
        t_sent = time.monotonic()
        f.link.send(DroneCommand(Action.EMERGENCY))
        wait_for(lambda: f.server.truth().emergency, 1.0, "motors cut")
        refs = [c for _, c in f.relayed("REF", t_sent)]
        first = next(c for c in refs if c.emergency)
        # at once: at most the one regular cycle already on its way goes before it
        assert refs.index(first) <= 1
        assert not first.takeoff
        assert f.link.stats().sender.emergency_pending
        f.relay.mute_drone = False
        release.set()
        wait_for(lambda: not f.link.stats().sender.emergency_pending, 2.0, "confirmed")
        assert f.link.latest_navdata()[0].has(NavdataState.EMERGENCY)
        assert f.link.stats().errors == 0
    finally:
        release.set()
        f.close()


def test_malformed_flood_and_foreign_datagrams_change_nothing(flight):
    """Junk from the drone's host and forged navdata from another host: counted, ignored."""
    flight.up()
    link_nav = flight.link._transports[0].local_address
    link_vid = flight.link._transports[1].local_address
    same = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    same.bind((DRONE_HOST, 0))
    other = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    other.bind((OTHER_HOST, 0))
    forged = encode_navdata(int(NavdataState.EMERGENCY | NavdataState.NAVDATA_DEMO), 2**31)
    before = flight.link.stats()
    junk = [b"", b"\x88\x77\x66\x55", b"\xff" * 700, forged[:-3], b"AT*REF=1,0\r"]
    try:
        for burst in range(8):
            for i in range(50):
                same.sendto(junk[i % len(junk)], link_nav)
                same.sendto(b"\x00\x00\x01\x00junk", link_vid)
                other.sendto(forged, link_nav)
                other.sendto(b"\x00" * 64, link_vid)
            time.sleep(0.02)
    finally:
        same.close()
        other.close()
    wait_for(lambda: flight.link.stats().navdata.foreign - before.navdata.foreign == 400, 2.0,
             "all forged navdata counted")
    # the video thread takes a backlog in batches, each with a decode round trip to its child
    # process: on a loaded machine 800 datagrams take longer than the navdata's 400
    wait_for(lambda: flight.link.stats().video.foreign - before.video.foreign >= 400, 5.0,
             "all foreign video datagrams counted")
    time.sleep(0.3)
    st = flight.link.stats()
    assert st.navdata.malformed - before.navdata.malformed == 400
    assert st.video.foreign - before.video.foreign == 400
    assert st.video.received - before.video.received >= 400     # junk: received, not shown
    assert st.video.malformed > before.video.malformed
    wait_for(lambda: flight.link.stats().video.decoded > st.video.decoded, 1.0,
             f"pictures go on {st} {flight.server.counters()}")
    assert flight.link.latest_capture().picture.complete
    nav, t = flight.link.latest_navdata()
    assert not nav.has(NavdataState.EMERGENCY) and nav.sequence < 2**31
    assert st.navdata.accepted > before.navdata.accepted          # the real stream goes on
    assert st.link_ok and st.errors == 0
    assert flight.server.counters()["at_rejected_seq"] == 0
    assert not flight.server.truth().emergency


def test_all_threads_stop_within_one_second_of_close():
    """With the sim streaming and pictures decoding, close() ends the threads in < 1 s."""
    f = Flight()
    try:
        f.up()
        time.sleep(0.3)
        t0 = time.monotonic()
        assert f.link.close() is True
        assert time.monotonic() - t0 < 1.0
        alive = {t.name for t in threading.enumerate() if t.is_alive()}
        assert not alive & {"link-navdata", "link-video", "link-sender"}
    finally:
        f.close()


def test_a_navdata_that_waited_in_the_socket_is_timed_when_it_arrived():
    """With kernel receive stamps (Linux), a navdata the link's thread reads late (here: its
    callback busy with the previous one for 0.3 s; on a field laptop a loaded machine) keeps the
    time it reached the machine, so the position calculator integrates the odometry over the
    right interval; without stamps it is timed when read."""
    from ardrone_gcs.link.transport import kernel_stamps
    from ardrone_gcs.link.transport import UdpTransport

    from .helpers import navbytes

    drone = UdpTransport(("127.0.0.62", 0))               # a fake drone: navdata port only
    others = [UdpTransport(("127.0.0.62", 0)) for _ in range(2)]
    entered, release, times = threading.Event(), threading.Event(), []

    def busy_callback(nav, t):
        times.append((int(nav.sequence), t))
        if len(times) == 1:
            entered.set()
            release.wait(2.0)

    link = DroneLink("127.0.0.62", ports=DronePorts(drone.local_address[1],
                                                    others[0].local_address[1],
                                                    others[1].local_address[1]),
                     local_host="127.0.0.1", local_ports=DronePorts(0, 0, 0),
                     on_navdata=busy_callback, decode=lambda data: None)
    try:
        link.start()
        got = drone.recv(2.0)                             # the trigger: where to send navdata
        assert got is not None
        client = got[1]
        drone.send(navbytes(1), client)
        assert entered.wait(2.0)
        sent_at = time.monotonic()
        drone.send(navbytes(2), client)                   # waits in the socket meanwhile
        time.sleep(0.3)
        read_from = time.monotonic()
        release.set()
        wait_for(lambda: len(times) == 2, 2.0, "the second navdata")
        seq, t = times[1]
        assert seq == 2
        if kernel_stamps():
            assert sent_at - 0.01 <= t < sent_at + 0.1, (t - sent_at)
        else:
            assert t >= read_from
    finally:
        link.close()
        for transport in [drone, *others]:
            transport.close()

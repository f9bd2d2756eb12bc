"""``SimDrone.next_wake_time``: a real-time server that wakes only then sends what a drone run
tick by tick sends, at the same instants, and never wakes for nothing."""

from __future__ import annotations

import pytest

from ardrone_gcs.messages import Motion
from ardrone_gcs.protocol import at
from ardrone_gcs.sim import Scenario, SimDrone
from ardrone_gcs.sim.drone import TICK_S

NAV, VID, CMD = ("127.0.0.1", 1), ("127.0.0.1", 2), ("127.0.0.1", 3)


def _inputs(seconds: float) -> list[tuple[float, int, bytes, tuple[str, int]]]:
    """A station's datagrams: the triggers, demo navdata, the bottom camera, then REF + PCMD
    every 30 ms (take-off, a turn, landing), stamped off the tick grid."""
    out = [(0.0013, 5554, b"\x01", NAV), (0.0013, 5555, b"\x01", VID),
           (0.0021, 5556, at.config(1, "general:navdata_demo", True), CMD),
           (0.0022, 5556, at.config(2, "video:video_channel", 1), CMD)]
    seq, t = 2, 0.0107
    while t < seconds:
        motion = Motion(pitch=-0.2, yaw=0.3) if 4.0 < t < 6.0 else None
        out.append((t, 5556, at.ref(seq + 1, takeoff=t < seconds - 3) + at.pcmd(seq + 2, motion), CMD))
        seq, t = seq + 2, round(t + 0.03, 6)
    return out


def _tick_by_tick(sc: Scenario, seconds: float) -> list[tuple[float, int, bytes]]:
    drone, sent = SimDrone(sc), []
    inputs = _inputs(seconds)
    for k in range(1, int(seconds / TICK_S) + 1):
        t = k * TICK_S
        while inputs and inputs[0][0] <= t:
            at_, port, data, src = inputs.pop(0)
            drone.on_datagram(port, data, src, at_)
        drone.advance(t)
        sent += [(t, port, data) for port, data, _ in drone.outgoing()]
    return sent


def _woken(sc: Scenario, seconds: float) -> tuple[list[tuple[float, int, bytes]], int, int]:
    drone, sent, wakes, empty = SimDrone(sc), [], 0, 0
    inputs = _inputs(seconds)
    while True:
        t = drone.next_wake_time()
        if t > seconds:
            return sent, wakes, empty
        while inputs and inputs[0][0] <= t:          # what arrived meanwhile, with its stamp
            at_, port, data, src = inputs.pop(0)
            drone.on_datagram(port, data, src, at_)
        drone.advance(t, newest_picture=True)      # as the server does
        out = drone.outgoing()
        wakes += 1
        empty += not out
        sent += [(t, port, data) for port, data, _ in out]


@pytest.mark.scenario
def test_waking_at_next_wake_time_sends_what_every_tick_sends_and_never_wakes_for_nothing():
    """12 s of flight with the bottom camera: the same datagrams at the same instants; two
    wake-ups per picture (navdata, then the video 50 ms later), none empty."""
    sc = Scenario(tags={1: (0.0, 300.0)}, seed=3)
    ticked = _tick_by_tick(sc, 12.0)
    woken, wakes, empty = _woken(sc, 12.0)
    assert len(ticked) > 300 and {p for _, p, _ in ticked} == {5554, 5555}
    assert [(p, d) for _, p, d in woken] == [(p, d) for _, p, d in ticked]
    assert max(abs(a[0] - b[0]) for a, b in zip(woken, ticked)) < 1e-6
    assert empty == 0 and wakes <= 2 * 15 * 12 + 2


@pytest.mark.scenario
def test_with_link_latency_the_bytes_are_the_same_and_never_later():
    """With 7 ms of latency (off the 5 ms tick grid) the datagrams are the same, each sent
    no later than by the drone advanced tick by tick (which can only send on a tick)."""
    sc = Scenario(tags={}, seed=4, latency_ms=7.0)
    ticked = _tick_by_tick(sc, 6.0)
    woken, _, _ = _woken(sc, 6.0)
    assert [(p, d) for _, p, d in woken] == [(p, d) for _, p, d in ticked]
    assert all(a[0] <= b[0] + 1e-9 and b[0] - a[0] < TICK_S for a, b in zip(woken, ticked))


def _woken_releasing(sc: Scenario, seconds: float
                     ) -> tuple[list[tuple[float, int, bytes]], int, int, int]:
    """``_woken`` as the server runs it: a wake that ``release_only`` serves reads nothing and
    runs no tick (the datagrams wait for the next wake, with their arrival stamps)."""
    drone, sent, wakes, only, empty = SimDrone(sc), [], 0, 0, 0
    inputs = _inputs(seconds)
    while True:
        t = drone.next_wake_time()
        if t > seconds:
            return sent, wakes, only, empty
        wakes += 1
        if drone.release_only(t):
            only += 1
        else:
            while inputs and inputs[0][0] <= t:
                at_, port, data, src = inputs.pop(0)
                drone.on_datagram(port, data, src, at_)
            drone.advance(t, newest_picture=True)
        out = drone.outgoing()
        empty += not out
        sent += [(t, port, data) for port, data, _ in out]


@pytest.mark.scenario
@pytest.mark.parametrize("latency_ms", [0.0, 7.0])
def test_video_only_wakes_run_no_ticks_and_change_nothing_sent(latency_ms):
    """Waking for the delayed video alone without reading or ticking: the same datagrams at the
    same instants as tick by tick; every picture's video wake is such a wake (no latency)."""
    sc = Scenario(tags={1: (0.0, 300.0)}, seed=3, latency_ms=latency_ms)
    ticked = _tick_by_tick(sc, 8.0)
    woken, wakes, only, empty = _woken_releasing(sc, 8.0)
    assert [(p, d) for _, p, d in woken] == [(p, d) for _, p, d in ticked]
    assert all(a[0] <= b[0] + 1e-9 and b[0] - a[0] < TICK_S for a, b in zip(woken, ticked))
    pictures = sum(p == 5555 for _, p, _ in ticked)
    assert pictures > 100
    if latency_ms == 0:
        assert only >= pictures - 2 and wakes <= 2 * pictures + 4 and empty == 0
    else:
        assert only > 0


def test_full_navdata_never_skips_ticks():
    """In full navdata mode every tick sends: ``release_only`` never holds."""
    drone = SimDrone(Scenario(tags={}, seed=1, latency_ms=3.0))
    drone.on_datagram(5554, b"\x01", NAV, 0.0)
    drone.on_datagram(5556, at.config(1, "general:navdata_demo", False), CMD, 0.0)
    drone.advance(0.5)
    assert drone._delayed
    assert not any(drone.release_only(0.5 + k * TICK_S / 3) for k in range(1, 30))


def _late_wakes(sc: Scenario, seconds: float) -> tuple[list[tuple[float, int, bytes]], list[float]]:
    """The server's loop with ``release_only``, waking 0-40 ms after ``next_wake_time`` (a
    loaded machine oversleeps): what it sent, and every wake's time."""
    import random

    drone, sent, wakes, late = SimDrone(sc), [], [], random.Random(5)
    inputs = _inputs(seconds)
    while (t := drone.next_wake_time() + late.uniform(0.0, 0.04)) <= seconds:
        wakes.append(t)
        if not drone.release_only(t):
            while inputs and inputs[0][0] <= t:
                at_, port, data, src = inputs.pop(0)
                drone.on_datagram(port, data, src, at_)
            drone.advance(t, newest_picture=True)
        sent += [(t, port, data) for port, data, _ in drone.outgoing()]
    return sent, wakes


@pytest.mark.scenario
def test_a_late_wake_with_a_picture_due_runs_its_ticks():
    """Oversleeping wakes (a picture's tick passed as well as the video's release): the same
    datagrams as tick by tick, each sent at the first wake at or after its own tick (a wake
    that skipped a due picture's tick would hold its navdata to the next wake)."""
    sc = Scenario(tags={1: (0.0, 300.0)}, seed=3)
    ticked = _tick_by_tick(sc, 6.0)
    sent, wakes = _late_wakes(sc, 6.0)
    assert len(sent) > 100
    assert [(p, d) for _, p, d in sent] == [(p, d) for _, p, d in ticked[:len(sent)]]
    for (t, _, _), (due, _, _) in zip(sent, ticked):
        assert t == min(w for w in wakes if w >= due - 1e-9)


def _stalled(seconds: float, stall: tuple[float, float], newest: bool
             ) -> tuple[SimDrone, list[tuple[int, bytes]]]:
    """The server's wakes with the bottom camera, but no wake at all from ``stall[0]`` to
    ``stall[1]`` (a starved process: SIGSTOP, a loaded machine): what the wakes of the 60 ms
    from its end sent (the burst, then the newest picture's video, 50 ms after it)."""
    drone = SimDrone(Scenario(tags={1: (0.0, 300.0)}, seed=3))
    inputs, burst = _inputs(seconds), []
    while (t := drone.next_wake_time()) <= stall[1] + 0.06:
        if stall[0] < t < stall[1]:
            t = stall[1]
        while inputs and inputs[0][0] <= t:
            at_, port, data, src = inputs.pop(0)
            drone.on_datagram(port, data, src, at_)
        drone.advance(t, newest_picture=newest)
        out = [(port, data) for port, data, _ in drone.outgoing()]
        if t >= stall[1]:
            burst += out
    return drone, burst


def test_a_wake_seconds_late_renders_only_the_newest_picture_and_sends_every_navdata():
    """Session 9: a simulator starved for 3 s must not render and encode the 45 pictures it
    missed (on the front camera ~28 ms of CPU each: on a loaded machine more than the time they
    cover, so it never caught up and the station lost navdata for good). Only the newest leaves;
    the others are counted skipped (their frame numbers used, as dropped pictures are); the
    navdata of every tick still goes out, as before."""
    late, burst = _stalled(5.0, (1.0, 4.0), newest=True)
    every, reference = _stalled(5.0, (1.0, 4.0), newest=False)
    pictures = [d for p, d in burst if p == 5555]
    assert len([d for p, d in reference if p == 5555]) >= 45          # the old behaviour
    assert len(pictures) == 2 and late.captures[-1].sent   # the one of before, the newest
    skipped = [c for c in late.captures if not c.sent]
    assert len(skipped) == late.counters["video_skipped"] >= 44
    assert all(1.0 < c.time_s < 4.0 for c in skipped)                  # the stall's, only
    assert late.frame_number == every.frame_number                     # same camera clock
    assert [d for p, d in burst if p == 5554] == [d for p, d in reference if p == 5554]
    from ardrone_gcs.protocol.uvlc import decode_picture

    before, newest = (decode_picture(d).frame_number for d in pictures)
    assert newest == late.frame_number and before == min(c.frame_number for c in skipped) - 1


def test_the_server_advances_with_the_newest_picture_only():
    """``SimServer``'s wake after a stall sends one picture, not the backlog."""
    from ardrone_gcs.clock import ManualClock
    from ardrone_gcs.link.transport import MemoryNetwork
    from ardrone_gcs.sim.server import SimServer

    net, clock = MemoryNetwork(), ManualClock(100.0)
    server = SimServer(Scenario(tags={}, seed=2), clock=clock, navdata_port=0, video_port=0,
                       at_port=0, control_port=0, transport_factory=net.bind)
    video = net.bind(("127.0.0.1", 0))
    try:
        with server._lock:
            server.drone.on_datagram(5555, b"\x01", video.local_address, 100.0)
            server.drone.on_datagram(5556, at.config(1, "video:video_channel", 1), CMD, 100.0)

        def run_to(t: float) -> int:
            """Wake as the server's loop does until ``t``: how many pictures reached the client."""
            while (due := server.drone.next_wake_time()) <= t:
                clock.set(max(due, clock.now()))
                server._cycle()
            return sum(1 for _ in iter(lambda: video.recv(0), None))

        assert run_to(101.0) >= 14                     # keeping up: every picture
        clock.set(104.0)                               # then three seconds without a wake
        server._cycle()
        assert run_to(104.1) <= 2                      # not the 45 it missed
        assert server.drone.counters["video_skipped"] >= 43
    finally:
        server.close()
        video.close()

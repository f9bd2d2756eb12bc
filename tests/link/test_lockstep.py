"""LockstepLink against the in-process SimDrone: bring-up, flight, link loss, emergency, pairing."""

from __future__ import annotations

import pytest

from ardrone_gcs.link.lockstep import AT_PORT, NAVDATA_PORT, LockstepLink
from ardrone_gcs.messages import Action, DroneCommand, Motion
from ardrone_gcs.protocol.at import decode_datagram
from ardrone_gcs.protocol.navdata import ControlState, NavdataState

import ardrone_gcs.sim.drone as sim_drone  # noqa: E402  (a broken import fails, never skips)


class MutedSim:
    """A SimDrone whose navdata can be cut (the drone's Wi-Fi going silent) and whose AT
    datagrams are recorded with their time."""

    def __init__(self) -> None:
        self.sim = sim_drone.SimDrone()
        self.muted = False
        self.at_log: list[tuple[float, bytes]] = []

    def __getattr__(self, name):
        return getattr(self.sim, name)

    def on_datagram(self, port, data, src, now):
        if port == AT_PORT:
            self.at_log.append((now, data))
        self.sim.on_datagram(port, data, src, now)

    def outgoing(self):
        out = self.sim.outgoing()
        return [o for o in out if not (self.muted and o[0] == NAVDATA_PORT)]

    def pcmds_since(self, t0: float):
        return [(t, c) for t, d in self.at_log if t >= t0
                for c in decode_datagram(d).commands if c.name == "PCMD"]

    def refs_since(self, t0: float):
        return [(t, c) for t, d in self.at_log if t >= t0
                for c in decode_datagram(d).commands if c.name == "REF"]


def run(link: LockstepLink, until: float, dt: float = 0.05) -> None:
    t = link.now
    while t < until - 1e-9:
        t = min(until, t + dt)
        link.step(t)


def control_state(link: LockstepLink) -> int:
    nav, _ = link.latest_navdata()
    return nav.demo.ctrl_state >> 16


def flying_link() -> tuple[MutedSim, LockstepLink]:
    sim = MutedSim()
    link = LockstepLink(sim)
    link.start()
    run(link, 1.0)
    link.send(DroneCommand(Action.TAKEOFF))
    run(link, 6.0)
    assert control_state(link) in (ControlState.HOVERING, ControlState.FLYING)
    return sim, link


def test_bring_up_from_bootstrap_into_demo_navdata():
    """The sim starts in bootstrap; the link configures navdata_demo and the ACK clears."""
    sim = MutedSim()
    link = LockstepLink(sim)
    link.start()
    run(link, 0.1)
    run(link, 1.0)
    nav, t = link.latest_navdata()
    assert not nav.has(NavdataState.NAVDATA_BOOTSTRAP) and nav.has(NavdataState.NAVDATA_DEMO)
    assert not nav.has(NavdataState.COMMAND)
    st = link.stats()
    assert st.sender.configs_done >= 1 and st.link_ok and st.navdata.malformed == 0


def test_takeoff_motions_and_land():
    """Take off, fly forward then right (the truth moves that way), then land."""
    sim, link = flying_link()
    x0, y0 = sim.truth().x, sim.truth().y
    link.set_motion(Motion(pitch=-0.5))
    run(link, 8.0)
    assert sim.truth().y - y0 > 300                 # nose along +Y: forward = +Y
    x1 = sim.truth().x
    link.set_motion(Motion(roll=0.5))
    run(link, 10.0)
    assert sim.truth().x - x1 > 300
    link.send(DroneCommand(Action.LAND))
    run(link, 16.0)
    assert control_state(link) == ControlState.LANDED and sim.truth().on_ground
    assert not link.stats().sender.land_pending


def test_navdata_loss_means_hover_and_a_clean_return():
    """3 s without navdata: hover after 0.5 s, still flying; back: no replayed motion."""
    sim, link = flying_link()
    link.set_motion(Motion(pitch=-0.25))
    run(link, 7.0)
    sim.muted = True
    run(link, 10.0)
    lost = [c for t, c in sim.pcmds_since(7.0 + 0.5 + 0.05)]
    assert lost and all(c.motion is None for c in lost)
    link.set_motion(Motion(roll=0.5))                # stale autopilot output: refused
    sim.muted = False
    run(link, 12.0)
    assert all(c.motion is None for t, c in sim.pcmds_since(7.6))
    assert all(c.takeoff and not c.emergency for t, c in sim.refs_since(7.0))
    assert sim.truth().flying and not sim.truth().on_ground
    st = link.stats()
    assert st.link_ok and st.sender.link_losses == 1 and st.sender.motions_refused == 1
    link.set_motion(Motion(gaz=0.25))                # a fresh command after the return
    run(link, 12.2)
    assert sim.pcmds_since(12.0)[-1][1].motion == Motion(gaz=0.25)


def test_emergency_reaches_the_drone_at_once_and_is_confirmed():
    """EMERGENCY is delivered at the current time (not the next tick) and cuts the motors."""
    sim, link = flying_link()
    link.set_motion(Motion(yaw=0.5))
    sim.muted = True                                 # no navdata: everything else stalled
    run(link, 7.0)
    now = link.now
    link.send(DroneCommand(Action.EMERGENCY))
    t, ref = sim.refs_since(now)[0]
    assert t == now and ref.emergency and not ref.takeoff
    sim.muted = False
    run(link, 8.0)
    assert sim.truth().emergency
    assert link.latest_navdata()[0].has(NavdataState.EMERGENCY)
    assert not link.stats().sender.emergency_pending
    assert not sim.refs_since(7.9)[-1][1].emergency       # released once confirmed


def test_on_navdata_callback_answers_at_the_same_time():
    """A command returned by on_navdata leaves at the navdata's own (simulated) time."""
    answered: list[float] = []

    def answer(nav, t):
        answered.append(t)
        return DroneCommand(motion=Motion(yaw=0.25)) if len(answered) > 30 else None

    sim = MutedSim()
    link = LockstepLink(sim, on_navdata=answer)
    run(link, 3.0)
    t_answer = answered[30]
    assert any(t == t_answer and c.motion == Motion(yaw=0.25) for t, c in sim.pcmds_since(0))


def test_pictures_are_decoded_and_paired_with_their_navdata():
    """Each picture is paired with the navdata measured on its capture tick (num_frames)."""
    sim = MutedSim()
    link = LockstepLink(sim)
    run(link, 2.0)
    cap = link.latest_capture()
    assert cap is not None and cap.picture.complete
    assert cap.navdata is not None and cap.navdata.demo.num_frames == cap.picture.frame_number
    by_number = {c.frame_number: c for c in sim.sim.captures}
    assert by_number[cap.picture.frame_number].navdata_sequence == cap.navdata.sequence
    assert link.stats().video.decoded >= 20


def test_wait_capture_returns_at_a_new_picture_and_otherwise_after_its_timeout():
    """The runtime's detector sleeps in ``wait_capture`` (it polled every 5 ms before): a
    picture that came since the last call returns at once; none, after the timeout."""
    import threading
    import time

    sim = MutedSim()
    link = LockstepLink(sim)
    run(link, 2.0)                               # pictures came: the first call returns at once
    t = time.monotonic()
    link.wait_capture(5.0)
    assert time.monotonic() - t < 1.0
    t = time.monotonic()
    link.wait_capture(0.2)                       # nothing new since: waits its timeout
    assert time.monotonic() - t >= 0.15
    before = link.latest_capture()
    woke: list[float] = []

    def waiter() -> None:
        t0 = time.monotonic()
        link.wait_capture(5.0)
        woke.append(time.monotonic() - t0)

    th = threading.Thread(target=waiter)
    th.start()
    time.sleep(0.1)
    run(link, 3.0)                               # a new picture wakes the waiter
    th.join(timeout=5.0)
    assert woke and woke[0] < 4.0
    assert link.latest_capture() is not before


def test_both_links_implement_the_one_interface():
    """DroneLink and LockstepLink have every method of the Link protocol."""
    from ardrone_gcs.link.drone_link import DroneLink
    from ardrone_gcs.link.interface import Link

    wanted = [n for n in vars(Link) if not n.startswith("_")]
    assert {"start", "close", "send", "set_motion", "latest_navdata", "stats"} <= set(wanted)
    for cls in (DroneLink, LockstepLink):
        missing = [n for n in wanted if not callable(getattr(cls, n, None))]
        assert missing == [], (cls.__name__, missing)


def test_lockstep_time_never_goes_back():
    """step() to an earlier time is refused."""
    link = LockstepLink(MutedSim())
    link.step(1.0)
    with pytest.raises(ValueError):
        link.step(0.5)


def test_round_trip_estimate_reflects_the_simulated_latency():
    """With 20 ms each way in the sim, the REF -> navdata round trip reads 40-75 ms."""
    from dataclasses import replace

    from ardrone_gcs.sim.scenario import Scenario

    sim = sim_drone.SimDrone(replace(Scenario(), latency_ms=20.0))
    link = LockstepLink(sim)
    link.configure("general:navdata_options", (1 << 0) | (1 << 19))
    run(link, 3.0)
    rtt = link.stats().sender.rtt_s
    assert rtt is not None and 0.0399 <= rtt <= 0.075

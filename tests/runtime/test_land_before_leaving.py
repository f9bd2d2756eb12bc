"""Runtime.land_before_leaving: what the station does when it leaves with the drone in the air."""

from __future__ import annotations

from pathlib import Path

from ardrone_gcs.messages import Action
from ardrone_gcs.protocol.navdata import ControlState
from ardrone_gcs.runtime import Runtime

from runtime.fakes import FakeFactory

ROOT = Path(__file__).resolve().parents[2]
SQUARE = ROOT / "plans" / "square.yaml"


def airborne() -> tuple[Runtime, object]:
    factory = FakeFactory()
    rt = Runtime.lockstep(plan=SQUARE, factory=factory)
    rt.step(1.0)
    rt.takeoff()
    rt.step(2.0)
    assert rt.snapshot().navdata.control_state == "HOVERING"
    return rt, factory.link


def test_on_the_ground_nothing_is_sent_and_nothing_said():
    factory = FakeFactory()
    rt = Runtime.lockstep(plan=SQUARE, factory=factory)
    rt.step(1.0)
    sent = len(factory.link.sent)
    said = []
    assert rt.land_before_leaving(say=said.append) is None
    assert said == [] and all(c.action is not Action.LAND for c in factory.link.sent[sent:])


def test_in_the_air_it_lands_and_waits_for_the_navdata_to_say_landed():
    rt, link = airborne()
    said = []
    outcome = rt.land_before_leaving(say=said.append)
    assert len(said) == 1 and said[0].startswith("the drone is in the air (HOVERING)")
    assert outcome.startswith("landed before leaving (")
    assert any(c.action is Action.LAND for c in link.sent)
    assert link.state == ControlState.LANDED and rt.snapshot().navdata.control_state == "LANDED"
    assert not rt.snapshot().autopilot.engaged


def test_the_link_lost_meanwhile_names_the_drones_own_watchdog():
    rt, link = airborne()
    link.answers = False                    # the navdata stops: out of Wi-Fi range, say
    outcome = rt.land_before_leaving()
    assert outcome.startswith("the link is lost (navdata lost")
    assert "LAND was sent" in outcome and "watchdog" in outcome and "hovers, then lands" in outcome


def test_a_drone_that_does_not_land_is_given_up_after_the_timeout():
    rt, link = airborne()
    link.send = lambda cmd, send=link.send: None if cmd.action is Action.LAND else send(cmd)
    start = rt.time_s()
    outcome = rt.land_before_leaving(timeout_s=3.0)
    assert 3.0 <= rt.time_s() - start < 3.2
    assert outcome.startswith("LAND sent for 3 s and the drone still reports HOVERING")


def test_an_error_while_landing_is_reported_not_raised():
    rt, _ = airborne()

    def broken(dt):
        raise RuntimeError("simulated failure")

    rt.step = broken
    outcome = rt.land_before_leaving()
    assert outcome.startswith("landing before leaving failed (RuntimeError: simulated failure)")
    assert "watchdog" in outcome


def test_fly_lands_first_when_a_layer_fails_in_flight(capsys):
    """An unhandled error in mid-flight (here raised by a hook of the mission loop): fly lands
    the (lockstep-simulated) drone, says so in one line, then lets the error go on."""
    import pytest

    from ardrone_gcs.cli.fly import run_mission

    seen = {}

    def failing(rt):
        snap = rt.snapshot()
        if snap.navdata is not None and snap.navdata.control_state == "FLYING":
            seen["rt"] = rt
            raise RuntimeError("a layer failed")

    with pytest.raises(RuntimeError, match="a layer failed"):
        run_mission(ROOT / "plans" / "hop.yaml", fast=True, runtime_hook=failing, timeout_s=60)
    out = capsys.readouterr().out.splitlines()
    lines = [line for line in out if "landing before leaving" in line]
    assert len(lines) == 1, out
    assert lines[0].startswith("RuntimeError: a layer failed: the drone is in the air (FLYING)")
    assert "landed before leaving" in lines[0]
    truth = seen["rt"].pipe.bundle.truth(seen["rt"].clock.now())
    assert truth.on_ground and not truth.flying

"""The runtime's own logic (checklist, commands, dead-man, events, snapshot) on placeholder parts."""

from __future__ import annotations

from pathlib import Path

import pytest

from ardrone_gcs.errors import InternalError
from ardrone_gcs.messages import Action, DroneCommand, Motion
from ardrone_gcs.runtime import Runtime, RuntimeConfig

from runtime.fakes import FakeFactory

ROOT = Path(__file__).resolve().parents[2]
SQUARE = ROOT / "plans" / "square.yaml"


def make(**options):
    factory = FakeFactory(**{k: options.pop(k) for k in ("battery", "answers") if k in options})
    rt = Runtime.lockstep(plan=SQUARE, factory=factory, **options)
    return rt, factory.link


def test_snapshot_before_and_after_navdata():
    """Before the first step nothing is known; after 1 s navdata, video and the plan are shown."""
    rt, _ = make()
    s0 = rt.snapshot()
    assert s0.navdata is None and not s0.link.connected and s0.mode == "lockstep"
    rt.step(1.0)
    s = rt.snapshot()
    assert s.navdata is not None and s.navdata.control_state == "LANDED"
    assert s.link.connected and s.link.navdata_hz == 15.0      # what the link reports
    assert 13.0 <= s.link.detect_fps <= 17.0
    assert [w.status for w in s.plan.waypoints] == ["current", "next"] + ["pending"] * 3
    assert s.table is not None and len(s.table.tags) == 16
    assert abs(s.time_s - 1.0) < 1e-9
    assert not s.sightings                   # on the floor no whole tag fits the camera's view
    rt.takeoff()
    rt.step(1.5)
    s = rt.snapshot()
    assert s.sightings and s.sightings[0].value == 5 and s.sightings[0].known


def test_checklist_refuses_low_battery_then_allows():
    """start_autopilot is refused (with an event) below the battery floor, accepted above."""
    rt, link = make(battery=10)
    rt.step(1.0)
    assert not rt.start_autopilot()
    s = rt.snapshot()
    assert "battery" in s.failed_checks and not s.autopilot.engaged
    assert any("autopilot not started" in e.text for e in s.events)
    link.battery = 80
    rt.step(0.2)
    assert rt.snapshot().ready
    assert rt.start_autopilot()


def test_autopilot_flies_the_plan_and_lands():
    """Engaged, the (placeholder) autopilot takes off, reaches all waypoints and lands."""
    rt, link = make()
    rt.step(1.0)
    assert rt.start_autopilot()
    seen = set()

    def done(s):
        seen.add(s.navdata.control_state if s.navdata else None)
        return s.plan.current is None and s.navdata.control_state == "LANDED"

    s = rt.run_until(done, timeout_s=60)
    assert {"TRANS_TAKEOFF", "FLYING", "TRANS_LANDING"} <= seen
    assert [w.status for w in s.plan.waypoints] == ["reached"] * 5
    texts = [e.text for e in s.events]
    assert "waypoint 2 reached (3000, 1000), 3 to go" in texts
    assert "waypoint 5 reached (1000, 1000), 0 to go" in texts
    assert s.truth is not None and abs(s.truth[0] - 1000) < 100 and abs(s.truth[1] - 1000) < 100


def test_emergency_from_flight_cuts_motors_and_is_not_toggled_back():
    """Emergency disengages the autopilot and sends EMERGENCY once; pressing again sends nothing."""
    rt, link = make()
    rt.step(1.0)
    rt.start_autopilot()
    rt.step(3.0)
    assert rt.snapshot().navdata.flying
    rt.emergency()
    rt.step(0.2)
    s = rt.snapshot()
    assert s.navdata.emergency and not s.autopilot.engaged and not s.navdata.flying
    n = len(link.sent)
    rt.emergency()
    rt.step(0.2)
    assert link.sent[n:] == [] and link.emergency
    rt.reset_emergency()
    rt.step(0.2)
    assert not rt.snapshot().navdata.emergency


def test_manual_deadman_falls_back_to_hover():
    """A manual motion not renewed within deadman_s is replaced by hover."""
    rt, link = make()
    rt.step(0.5)
    rt.takeoff()
    rt.step(1.5)
    rt.manual(Motion(pitch=-0.5))
    assert link.sent[-1] == DroneCommand(motion=Motion(pitch=-0.5))
    rt.step(0.2)
    assert rt.snapshot().autopilot.manual == Motion(pitch=-0.5)
    rt.step(0.3)
    assert link.sent[-1] == DroneCommand()
    assert rt.snapshot().autopilot.manual is None
    assert any(e.text == "manual released: hover" for e in rt.snapshot().events)


def test_manual_takes_over_from_the_autopilot():
    """A manual command switches the autopilot off at once."""
    rt, link = make()
    rt.step(1.0)
    rt.start_autopilot()
    rt.step(0.5)
    rt.manual(Motion(roll=0.2))
    assert not rt.snapshot().autopilot.engaged
    assert link.sent[-1].motion == Motion(roll=0.2)


def test_silent_drone_is_reported_and_retried():
    """No navdata: the link status says the address does not answer, and the checklist fails."""
    rt, _ = make(answers=False)
    rt.step(2.0)
    s = rt.snapshot()
    assert not s.link.connected and "no answer" in s.link.status
    # bring-up is given its time: no alarm in the event log before bringup_s
    assert not any("no answer" in e.text for e in s.events)
    rt.step(rt.config.bringup_s)
    s = rt.snapshot()
    alarms = [e for e in s.events if e.level == "warning" and "no answer" in e.text]
    assert len(alarms) == 1 and f"after {rt.config.bringup_s:.0f} s" in alarms[0].text
    assert not rt.start_autopilot()


def test_bad_plan_is_reported_with_its_line(tmp_path):
    """A plan that does not load leaves plan invalid and logs path:line: message."""
    rt, _ = make()
    bad = tmp_path / "bad.yaml"
    bad.write_text(f"name: bad\ntags: {ROOT / 'tag_tables' / 'demo.yaml'}\nwaypoints:\n  - {{y: 1000}}\n")
    assert not rt.load_plan(bad)
    s = rt.snapshot()
    assert s.plan is not None and s.plan.name == "square"        # the good plan is kept
    assert "plan valid" not in s.failed_checks
    assert any(e.level == "error" and e.text.startswith(f"{bad}:4: ") for e in s.events)
    assert s.events[-1].text == f"plan {bad} not loaded; kept square"
    estimator = rt.pipe.estimator
    assert rt.load_plan(ROOT / "plans" / "zigzag.yaml")
    assert rt.snapshot().plan.name != "square"
    assert rt.pipe.estimator is estimator          # same floor: the position estimate goes on


def test_a_bad_plan_at_start_leaves_no_plan(tmp_path):
    """Started with a broken plan: no plan, the checklist says so, the error is logged."""
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nwaypoints: 3\n")
    rt = Runtime.lockstep(plan=bad, factory=FakeFactory())
    s = rt.snapshot()
    assert s.plan is None and "plan valid" in s.failed_checks
    assert any(e.level == "error" and str(bad) in e.text for e in s.events)


def test_step_refused_in_real_time_and_close_is_idempotent():
    """step() belongs to lockstep; close() twice is harmless and stops the worker thread."""
    factory = FakeFactory()
    rt = Runtime(RuntimeConfig(mode="realtime", sim=True, plan=None), factory)
    rt.start()
    assert rt.threads
    with pytest.raises(InternalError):
        rt.step(0.1)
    rt.close()
    rt.close()
    assert not rt.threads and factory.link.closed


def test_snapshot_is_frozen():
    """A Snapshot cannot be changed by its reader."""
    rt, _ = make()
    s = rt.snapshot()
    with pytest.raises(Exception):
        s.time_s = 3.0  # type: ignore[misc]


def test_a_drone_that_starts_answering_late_is_picked_up():
    """Silence is reported, then the first navdata flips the link to ok with an event."""
    rt, link = make(answers=False)
    rt.step(2.0)
    assert not rt.snapshot().link.connected
    link.answers = True
    rt.step(0.5)
    s = rt.snapshot()
    assert s.link.connected and s.link.status == "ok"
    assert s.events[-1].text.startswith("navdata from") or \
        any(e.text.startswith("navdata from") for e in s.events)
    link.answers = False
    rt.step(2.0)
    s = rt.snapshot()
    assert not s.link.connected and "navdata lost" in s.link.status


def test_checklist_items_and_tag_rule():
    """Landed, the tag check passes (the camera is too close to the floor); airborne it needs a tag."""
    from ardrone_gcs.runtime.checklist import ChecklistInput, evaluate

    base = dict(battery_pct=80, emergency=False, navdata_age_s=0.1, picture_age_s=0.1,
                tag_age_s=None, plan_ok=True, plan_detail="p", table_ok=True, table_detail="t")
    limits = dict(battery_floor=30, silence_s=1.0, video_silence_s=1.5, tag_recent_s=1.0)
    on_ground = evaluate(ChecklistInput(**base), **limits)
    assert all(i.ok for i in on_ground)
    airborne = evaluate(ChecklistInput(**base, airborne=True), **limits)
    assert [i.name for i in airborne if not i.ok] == ["tag in view"]
    stale = evaluate(ChecklistInput(**{**base, "navdata_age_s": 3.0, "emergency": True,
                                       "battery_pct": 29}), **limits)
    assert [i.name for i in stale if not i.ok] == ["battery", "emergency clear", "navdata flowing"]
    nothing = evaluate(ChecklistInput(**{**base, "battery_pct": None, "emergency": None,
                                         "navdata_age_s": None, "picture_age_s": None}), **limits)
    assert not any(i.ok for i in nothing[:5])


def test_an_autopilot_that_cannot_be_built_leaves_manual_flight():
    """A broken autopilot is an event and a refused start; take-off and emergency still work."""
    from ardrone_gcs.errors import UserFileError

    class Broken(FakeFactory):
        def make_autopilot(self, queue, table, config):
            raise UserFileError.single("autopilot.diaspec", 124, "WindEstimate has no implementation")

    factory = Broken()
    rt = Runtime.lockstep(plan=SQUARE, factory=factory)
    rt.step(1.0)
    assert not rt.start_autopilot()
    s = rt.snapshot()
    assert "WindEstimate" in s.autopilot.monitor
    assert any(e.level == "error" and "autopilot unavailable" in e.text for e in s.events)
    rt.takeoff()
    rt.step(2.0)
    rt.emergency()
    rt.step(0.2)
    assert rt.snapshot().navdata.emergency


def test_tags_option_overrides_the_plans_table(tmp_path):
    """--tags FILE: that table, not the plan's, feeds the snapshot (and the estimator)."""
    from ardrone_gcs.plan.tag_table import table_yaml

    table = tmp_path / "two.yaml"
    table.write_text(table_yaml("two", {1: (0.0, 0.0), 2: (1000.0, 0.0)}))
    rt = Runtime.lockstep(plan=SQUARE, tags=table, factory=FakeFactory())
    s = rt.snapshot()
    assert s.table.name == "two" and [t[0] for t in s.table.tags] == [1, 2]
    assert "table valid" not in s.failed_checks
    broken = tmp_path / "broken.yaml"
    broken.write_text("name: b\ntags:\n  1: {x: 0}\n")
    rt2 = Runtime.lockstep(plan=SQUARE, tags=broken, factory=FakeFactory())
    s2 = rt2.snapshot()
    assert s2.table is None and "table valid" in s2.failed_checks
    assert any(e.level == "error" and str(broken) in e.text for e in s2.events)

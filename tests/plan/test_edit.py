"""Plan edits in flight as pure logic: the commands, their checks, what they do to the queue."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
import yaml

from ardrone_gcs.plan.edit import PlanEditError, apply_edit, parse_edit, plan_yaml
from ardrone_gcs.plan.flight_plan import FlightPlanQueue, Waypoint, load_flight_plan

ROOT = Path(__file__).resolve().parents[2]
PLAN = load_flight_plan(ROOT / "plans" / "square.yaml")
TABLE = PLAN.table


def queue() -> FlightPlanQueue:
    q = FlightPlanQueue(PLAN.waypoints, PLAN.name)
    q.advance()                                   # waypoint 1 reached
    return q


def test_add_insert_delete_skip_change_the_queue_and_tell_its_listeners():
    q = queue()
    told = []
    q.add_listener(lambda state: told.append(state.reason))
    apply_edit(q, parse_edit("add 2000,2000", TABLE))
    assert q.state().remaining[-1] == Waypoint(2000.0, 2000.0)
    apply_edit(q, parse_edit("insert 3 tag 5", TABLE))            # before waypoint 3
    x, y = TABLE.tags[5][:2]
    assert q.state().remaining[1] == Waypoint(float(x), float(y))
    apply_edit(q, parse_edit("delete 2", TABLE))                  # the current one
    assert q.state().current == Waypoint(float(x), float(y))
    apply_edit(q, parse_edit("skip", TABLE))
    assert q.state().current == PLAN.waypoints[2]
    assert told == ["append", "insert", "remove", "remove"]
    assert len(q.state().reached) == 1


def test_hold_fly_to_and_return_home():
    q = queue()
    apply_edit(q, parse_edit("hold", TABLE, here=(1500.0, 1200.0)))
    assert q.state().current == Waypoint(1500.0, 1200.0, None, math.inf)
    apply_edit(q, parse_edit("hold 5", TABLE, here=(1500.0, 1200.0)))
    assert q.state().current.hold_s == 5.0
    apply_edit(q, parse_edit("fly to tag 0", TABLE))
    x, y = TABLE.tags[0][:2]
    assert q.state().current == Waypoint(float(x), float(y))
    apply_edit(q, parse_edit("return home", TABLE), first=PLAN.waypoints[0])
    assert q.state().remaining == (Waypoint(PLAN.waypoints[0].x, PLAN.waypoints[0].y,
                                            PLAN.waypoints[0].z),)


@pytest.mark.parametrize("command, message", [
    ("add 90000,0", "outside the tag table's area"),
    ("add tag 63", "not in the table"),
    ("add 1000,1000,9000", r"outside 200\.\.5000 mm"),
    ("add 10 20 30 40", r"expected X,Y\[,Z\]"),
    ("delete x", "not a waypoint number"),
    ("fly away", "unknown command"),
    ("hold -3", "between 0 and 3600"),
])
def test_bad_edits_say_why_and_change_nothing(command, message):
    q = queue()
    before = q.state()
    with pytest.raises(PlanEditError, match=message):
        apply_edit(q, parse_edit(command, TABLE, here=(0.0, 0.0)))
    assert q.state() == before


def test_reached_or_missing_waypoints_are_refused():
    q = queue()
    with pytest.raises(PlanEditError, match="already reached"):
        apply_edit(q, parse_edit("delete 1", TABLE))
    with pytest.raises(PlanEditError, match="no waypoint 9"):
        apply_edit(q, parse_edit("delete 9", TABLE))


def test_the_saved_plan_loads_back(tmp_path):
    q = queue()
    apply_edit(q, parse_edit("add 2000,2000,1200", TABLE))
    apply_edit(q, parse_edit("hold", TABLE, here=(1000.0, 1000.0)))
    waypoints = list(q.state().reached + q.state().remaining)
    out = tmp_path / "edited.yaml"
    out.write_text(plan_yaml("square edited", PLAN.table.path, waypoints, tmp_path))
    loaded = load_flight_plan(out)
    assert [(w.x, w.y, w.z) for w in loaded.waypoints] == [(w.x, w.y, w.z) for w in waypoints]
    assert all(math.isfinite(w.hold_s) for w in loaded.waypoints)
    assert yaml.safe_load(out.read_text())["name"] == "square edited"

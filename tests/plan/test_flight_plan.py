"""Flight plans: the shipped plans load; every problem of a bad plan is `path:line: message`;
the queue tells its listeners of every change."""

from __future__ import annotations

from pathlib import Path

import pytest

from ardrone_gcs.errors import UserFileError
from ardrone_gcs.plan.flight_plan import FlightPlanQueue, PlanState, Waypoint, load_flight_plan

ROOT = Path(__file__).resolve().parents[2]
TABLE = """name: t
tags:
  0: {x: 0, y: 0}
  1: {x: 1000, y: 0}
  2: {x: 0, y: 1000}
  3: {x: 1000, y: 1000}
"""


def _write(tmp_path: Path, text: str, table: str | None = TABLE) -> Path:
    (tmp_path / "tables").mkdir(exist_ok=True)
    if table is not None:
        (tmp_path / "tables" / "t.yaml").write_text(table)
    plan = tmp_path / "plans" / "p.yaml"
    plan.parent.mkdir(exist_ok=True)
    plan.write_text(text)
    return plan


def _problems(path: Path) -> list[str]:
    with pytest.raises(UserFileError) as exc:
        load_flight_plan(path)
    return exc.value.lines()


@pytest.mark.parametrize("name,count", [("square", 5), ("zigzag", 8), ("hop", 2)])
def test_shipped_plans_load_over_the_demo_table(name: str, count: int) -> None:
    """plans/square, zigzag and hop are valid and fly over tag_tables/demo.yaml."""
    plan = load_flight_plan(ROOT / "plans" / f"{name}.yaml")
    assert plan.name == name and len(plan.waypoints) == count
    assert Path(plan.table.path).resolve() == (ROOT / "tag_tables" / "demo.yaml").resolve()
    xmin, ymin, xmax, ymax = plan.table.bounds()
    assert all(xmin - 500 <= w.x <= xmax + 500 and ymin - 500 <= w.y <= ymax + 500 for w in plan.waypoints)


def test_a_good_plan_gives_waypoints(tmp_path: Path) -> None:
    """x, y in mm with optional z and hold_s; the table path is relative to the plan file."""
    plan = load_flight_plan(_write(tmp_path, "name: p\ntags: ../tables/t.yaml\nwaypoints:\n"
                                             "  - {x: 0, y: 0, z: 1200, hold_s: 2.5}\n  - {x: 1000, y: 500}\n"))
    assert plan.waypoints == (Waypoint(0.0, 0.0, 1200.0, 2.5), Waypoint(1000.0, 500.0, None, 0.0))
    assert plan.table.name == "t" and plan.name == "p"


def test_every_problem_is_reported_with_its_line(tmp_path: Path) -> None:
    """Missing and non-numeric coordinates, unknown keys (plan and point), a point far outside
    the table's area, a bad z and a negative hold: one `path:line: message` each, all at once."""
    text = ("name: p\n"                               # 1
            "tags: ../tables/t.yaml\n"                # 2
            "speed: 3\n"                              # 3  unknown key
            "waypoints:\n"                            # 4
            "  - {x: 0}\n"                            # 5  missing y
            "  - {x: one, y: 0}\n"                    # 6  non-numeric x
            "  - {x: 0, y: 0, w: 1}\n"                # 7  unknown point key
            "  - {x: 5000, y: 0}\n"                   # 8  4000 mm outside
            "  - {x: 1300, y: -300}\n"                # 9  within the 500 mm margin: fine
            "  - {x: 0, y: 0, z: 50}\n"               # 10 z too low
            "  - {x: 0, y: 0, hold_s: -1}\n"          # 11 negative hold
            "  - 7\n")                                # 12 not a mapping
    path = _write(tmp_path, text)
    lines = _problems(path)
    p = str(path)
    expect = {3: "unknown key 'speed'", 5: "missing coordinate 'y'", 6: "'x' must be a number",
              7: "unknown key 'w'", 8: "outside the tag table's area", 10: "z = 50 mm",
              11: "hold_s must not be negative", 12: "expected a mapping"}
    assert len(lines) == len(expect)
    for line, fragment in expect.items():
        assert any(l.startswith(f"{p}:{line}: ") and fragment in l for l in lines), (line, lines)


def test_an_empty_plan_is_refused(tmp_path: Path) -> None:
    """A plan without waypoints (missing key or empty list) is an error at its line."""
    for text, line in (("name: p\ntags: ../tables/t.yaml\nwaypoints: []\n", 3),
                       ("name: p\ntags: ../tables/t.yaml\n", 1)):
        lines = _problems(_write(tmp_path, text))
        assert len(lines) == 1 and lines[0].startswith(f"{tmp_path / 'plans' / 'p.yaml'}:{line}: ")
        assert "empty" in lines[0]


def test_a_missing_table_is_named(tmp_path: Path) -> None:
    """A plan naming a tag table that does not exist says which one, at the 'tags' line."""
    path = _write(tmp_path, "name: p\nwaypoints:\n  - {x: 0, y: 0}\ntags: ../tables/nope.yaml\n")
    lines = _problems(path)
    assert len(lines) == 1 and lines[0].startswith(f"{path}:4: ") and "nope.yaml" in lines[0]
    assert "does not exist" in lines[0]


def test_a_broken_table_is_reported_through_the_plan(tmp_path: Path) -> None:
    """The table's own problems come along, each naming the table file and its line."""
    path = _write(tmp_path, "name: p\ntags: ../tables/t.yaml\nwaypoints:\n  - {x: 0, y: 0}\n",
                  table="name: t\ntags:\n  0: {x: 0}\n  99: {x: 0, y: 0}\n")
    lines = _problems(path)
    assert len(lines) == 2 and all(l.startswith(f"{path}:2: ") for l in lines)
    assert any("t.yaml:3:" in l for l in lines) and any("t.yaml:4:" in l for l in lines)


def test_other_malformed_files(tmp_path: Path) -> None:
    """Not a mapping, a YAML syntax error, no name, waypoints not a list, table not a path."""
    assert "mapping" in _problems(_write(tmp_path, "- 1\n- 2\n"))[0]
    syntax = _problems(_write(tmp_path, "name: p\nwaypoints:\n  - {x: 0, y: 1]\n"))[0]
    assert syntax.startswith(f"{tmp_path / 'plans' / 'p.yaml'}:3: YAML syntax error")
    lines = _problems(_write(tmp_path, "tags: 12\nwaypoints: {x: 0}\n"))
    assert len(lines) == 3
    assert any("'name'" in l for l in lines) and any(":1: 'tags' must be the path" in l for l in lines)
    assert any(":2: 'waypoints' must be a list" in l for l in lines)
    assert "file not found" in _problems(tmp_path / "none.yaml")[0]


def test_queue_current_next_validity_and_advance() -> None:
    """CurrDest/NextDest with their validity; advance moves to the next and keeps the reached."""
    a, b, c = Waypoint(0, 0), Waypoint(1000, 0), Waypoint(1000, 1000)
    q = FlightPlanQueue([a, b, c])
    s = q.state()
    assert (s.current, s.next, s.valid_current, s.valid_next) == (a, b, True, True)
    assert q.advance() == b and q.reached == (a,)
    assert q.advance() == c and q.next is None and not q.state().valid_next
    assert q.advance() is None and q.current is None and not q.state().valid_current
    assert q.reached == (a, b, c) and len(q) == 0
    assert q.advance() is None


def test_listeners_hear_every_change_and_can_leave() -> None:
    """Each change (append, insert, remove, advance, replace, clear) is told once, with a
    fresh state; a failing listener is counted and does not stop the others."""
    q = FlightPlanQueue()
    heard: list[PlanState] = []

    def broken(state: PlanState) -> None:
        raise RuntimeError("boom")
    q.add_listener(broken)
    remove = q.add_listener(heard.append)
    q.append(Waypoint(1, 1))
    q.insert(0, Waypoint(0, 0))
    q.remove(1)
    q.advance()
    q.replace([Waypoint(5, 5), Waypoint(6, 6)], name="other")
    q.clear()
    assert [h.reason for h in heard] == ["append", "insert", "remove", "advance", "replace", "clear"]
    assert [h.version for h in heard] == [1, 2, 3, 4, 5, 6]
    assert heard[1].current == Waypoint(0, 0) and heard[4].remaining == (Waypoint(5, 5), Waypoint(6, 6))
    assert heard[4].reached == () and q.name == "other"
    assert q.listener_errors == 6 and isinstance(q.last_listener_error, RuntimeError)
    remove()
    q.append(Waypoint(2, 2))
    assert len(heard) == 6


def test_queue_from_a_loaded_plan() -> None:
    """A queue built from a plan holds its waypoints in order."""
    plan = load_flight_plan(ROOT / "plans" / "hop.yaml")
    q = FlightPlanQueue.from_plan(plan)
    assert q.current == plan.waypoints[0] and q.next == plan.waypoints[1] and q.name == "hop"

"""Plans, tag tables and scenarios range-check every number and report every problem at once."""

from __future__ import annotations

from pathlib import Path

import pytest

from ardrone_gcs.errors import UserFileError
from ardrone_gcs.plan.flight_plan import load_flight_plan
from ardrone_gcs.plan.tag_table import grid_tags, load_tag_table, parse_tag_table
from ardrone_gcs.sim.scenario import load_scenario, parse_scenario

ROOT = Path(__file__).resolve().parents[2]
DEMO = ROOT / "tag_tables" / "demo.yaml"


def _plan(tmp_path: Path, body: str) -> Path:
    p = tmp_path / "p.yaml"
    p.write_text(f"name: t\ntags: {DEMO}\nwaypoints:\n{body}", encoding="utf-8")
    return p


def _lines(call) -> list[str]:
    with pytest.raises(UserFileError) as info:
        call()
    return info.value.lines()


def test_a_plan_reads_yaml_1_2_numbers(tmp_path):
    """``x: 1e3`` is a thousand mm (it was "must be a number, got '1e3'")."""
    plan = load_flight_plan(_plan(tmp_path, "  - {x: 1e3, y: 2.0E+3, z: 1.2e3}\n"))
    assert plan.waypoints[0].x == 1000.0 and plan.waypoints[0].y == 2000.0
    assert plan.waypoints[0].z == 1200.0


def test_huge_hold_and_coordinates_are_refused(tmp_path):
    """``hold_s: 1.0e+300`` and ``x: 1e300`` are refused with their lines (they were accepted
    and ``fly`` printed a 300-digit ideal time)."""
    p = _plan(tmp_path, "  - {x: 1000, y: 1000, hold_s: 1.0e+300}\n  - {x: 1.0e+300, y: 1000}\n")
    lines = _lines(lambda: load_flight_plan(p))
    assert f"{p}:4: waypoint 1: hold_s = 1e+300 s is longer than 3600 s" in lines
    assert any(line.startswith(f"{p}:5: waypoint 2: x = 1e+300 mm is outside") for line in lines)


def test_repeated_keys_in_a_plan_are_refused_with_every_other_problem(tmp_path):
    """``name`` twice and ``x`` twice in a waypoint are refused (last-wins was silent), and
    reported together with the plan's other problems."""
    p = tmp_path / "p.yaml"
    p.write_text(f"name: a\nname: b\ntags: {DEMO}\nwaypoints:\n  - {{x: 1000, y: 1000, x: 2000}}\n"
                 "  - {x: 1000, y: 1000, z: 1}\n", encoding="utf-8")
    lines = _lines(lambda: load_flight_plan(p))
    assert lines == [
        f"{p}:2: key 'name' written twice in one mapping (lines 1 and 2); YAML would keep only the last",
        f"{p}:5: key 'x' written twice in one mapping (both on line 5); YAML would keep only the last",
        f"{p}:6: waypoint 2: z = 1 mm is outside 200..5000 mm"]


def test_a_plan_whose_tags_is_a_directory_says_so(tmp_path):
    """``tags:`` naming a directory is "is a directory" (it said "does not exist")."""
    (tmp_path / "tables").mkdir()
    p = tmp_path / "p.yaml"
    p.write_text("name: t\ntags: tables\nwaypoints:\n  - {x: 0, y: 0}\n", encoding="utf-8")
    assert any("is a directory" in line for line in _lines(lambda: load_flight_plan(p)))


def test_a_tag_table_given_as_a_plan_is_named_as_such():
    """A tag table loaded as a plan says it is a tag table (it said "the plan is empty")."""
    lines = _lines(lambda: load_flight_plan(DEMO))
    assert len(lines) == 1 and lines[0].startswith(f"{DEMO}:")
    assert "this is a tag table, not a flight plan" in lines[0]


def test_tag_coordinates_are_range_checked():
    """A tag at 1e300 mm is refused at its line."""
    lines = _lines(lambda: parse_tag_table("name: t\ntags:\n  0: {x: 0, y: 0}\n  1: {x: 1e300, y: 0}\n",
                                           "t.yaml"))
    assert lines == ["t.yaml:4: tag 1: x = 1e+300 mm is outside -100000..100000 mm"]


@pytest.mark.parametrize("spacing, origin", [(float("nan"), (0.0, 0.0)), (float("inf"), (0.0, 0.0)),
                                             (1000.0, (float("nan"), 0.0))])
def test_a_grid_of_nan_or_inf_is_refused(spacing, origin):
    """A grid with a NaN/inf spacing or origin is refused (it wrote nan/inf coordinates)."""
    with pytest.raises(ValueError):
        grid_tags(2, 2, spacing, origin)


@pytest.mark.parametrize("text, fragment", [
    ("wind: {x: 1.0e+300}\n", "wind.x: expected a number in -10000..10000"),
    ("start: {x: 1e9, y: 0}\n", "start.x: expected a number in -100000..100000"),
    ("start: {yaw: 1000}\n", "start.yaw: expected a number in -360..360"),
    ("seed: -1\n", "seed: expected a whole number 0..4294967295"),
    ("seed: 99999999999\n", "seed: expected a whole number 0..4294967295"),
    ("gusts: 1e300\n", "gusts: expected a number in 0..2000"),
    ("navdata_loss: 2\n", "navdata_loss: expected a number in 0..1"),
    ("latency_ms: -1\n", "latency_ms: expected a number in 0..5000"),
    ("battery: 1e3\n", "battery: expected a number in 0..100"),
    ("lighting: .nan\n", "lighting: expected a number in 0..0.9"),
    ("image_noise: .inf\n", "image_noise: expected a number in 0..50"),
    ("seed: 1\nseed: 2\n", "key 'seed' written twice in one mapping (lines 1 and 2)"),
])
def test_every_scenario_number_is_range_checked(text, fragment):
    """Every scenario key is range-checked (``wind: {x: 1.0e+300}`` was accepted and the
    flight failed after take-off with "float too large to pack")."""
    lines = _lines(lambda: parse_scenario(text, "s.yaml"))
    assert any(fragment in line for line in lines), lines


def test_a_scenario_reports_every_problem_at_once():
    """Three bad keys: three lines."""
    assert len(_lines(lambda: parse_scenario("seed: -1\nwind: {x: 1e300}\nbattery: 500\n"))) == 3


def test_an_empty_scenario_starts_the_drone_at_the_plan_start(tmp_path):
    """``--sim-config empty.yaml`` starts where no file does: the plan's first waypoint (it
    started at (0, 0)); a file's own ``start`` still wins."""
    from ardrone_gcs.runtime import Runtime

    empty = tmp_path / "empty.yaml"
    empty.write_text("", encoding="utf-8")
    own = tmp_path / "own.yaml"
    own.write_text("start: {x: 2000, y: 1000}\n", encoding="utf-8")
    plan = ROOT / "plans" / "square.yaml"
    first = load_flight_plan(plan).waypoints[0]
    for sim_config, expect in ((None, (first.x, first.y)), (empty, (first.x, first.y)),
                               (own, (2000.0, 1000.0))):
        rt = Runtime.lockstep(plan=plan, sim_config=sim_config, seed=1)
        try:
            truth = rt.pipe.bundle.truth(rt.clock.now())
            assert (round(truth.x), round(truth.y)) == expect, sim_config
        finally:
            rt.close()
    assert load_scenario(empty).start_set is False


def test_a_table_path_too_long_to_open_is_a_problem_not_an_os_error(tmp_path):
    """Found by benchmarks/fuzz.py: ``tags: 'zzz...'`` (300 characters) or a name holding an
    escaped NUL made pathlib raise out of the plan and scenario loaders."""
    long = "z" * 300
    p = _plan(tmp_path, "  - {x: 1000, y: 1000}\n").read_text().replace(str(DEMO), long)
    (tmp_path / "long.yaml").write_text(p)
    lines = _lines(lambda: load_flight_plan(tmp_path / "long.yaml"))
    assert any("cannot be opened" in line or "does not exist" in line for line in lines)
    (tmp_path / "s.yaml").write_text(f"tags: {long}\n")
    lines = _lines(lambda: load_scenario(tmp_path / "s.yaml"))
    assert any("tags: no such file" in line for line in lines)
    # an escaped NUL in the name ("\u0000", not a NUL byte): "embedded null byte" ValueError
    (tmp_path / "n.yaml").write_text('tags: "a\\u0000b"\n')
    assert any("tags: no such file" in line for line in _lines(lambda: load_scenario(tmp_path / "n.yaml")))
    (tmp_path / "long.yaml").write_text(p.replace(long, '"a\\u0000b"'))
    assert any("cannot be opened" in line for line in _lines(lambda: load_flight_plan(tmp_path / "long.yaml")))

"""The survey end to end in the lockstep simulator: plan, flight, table, then a plan flown on it."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from ardrone_gcs.cli import main
from ardrone_gcs.cli.fly import run_mission
from ardrone_gcs.plan.flight_plan import load_flight_plan
from ardrone_gcs.plan.tag_table import load_tag_table
from ardrone_gcs.sim.scenario import Scenario

FIXTURES = Path(__file__).resolve().parents[1] / "fixtures" / "survey"
TRUTH = FIXTURES / "truth.yaml"        # 14 tags at irregular places and yaws
ORIGIN = FIXTURES / "origin.yaml"      # only tag 0 at (0, 0)


def _floor(**kw) -> Scenario:
    table = load_tag_table(TRUTH)
    return Scenario(seed=kw.pop("seed", 5), tags=dict(table.poses()), tags_path=None, **kw)


def _bar(report: dict) -> None:
    """The usual bar of a mission: success, landed within 100 mm, every waypoint within 500 mm,
    at most 1.5 x the ideal time."""
    assert report["success"] and report["landed"]
    assert report["final_error_mm"] <= 100.0
    assert all(w["reached"] and w["error_mm"] <= 500.0 for w in report["waypoints"][:-1])
    assert report["duration_s"] <= 1.5 * report["ideal_duration_s"]


def test_survey_plan_cli_writes_a_plan_that_loads(tmp_path: Path, capsys) -> None:
    """`survey plan` writes a lawn-mower over the area from and back to the origin, at the
    altitude whose footprint overlaps between passes, whose table is the origin table and whose
    area widens the geofence; it never overwrites a file."""
    out = tmp_path / "survey.yaml"
    assert main(["survey", "plan", "--tags", str(ORIGIN), "--width", "3000", "--height", "2400",
                 "--out", str(out)]) == 0
    plan = load_flight_plan(out)
    assert plan.area == (0.0, 0.0, 3000.0, 2400.0) and plan.table.bounds() == (0.0, 0.0, 3000.0, 2400.0)
    assert set(plan.table.tags) == {0}
    wps = plan.waypoints
    assert (wps[0].x, wps[0].y) == (0.0, 0.0) and (wps[-1].x, wps[-1].y) == (0.0, 0.0)
    ys = sorted({w.y for w in wps})
    assert ys[0] == 0.0 and ys[-1] == 2400.0
    from ardrone_gcs.plan.survey import band_mm
    assert max(b - a for a, b in zip(ys, ys[1:])) <= band_mm(wps[0].z) * 0.7 + 1e-6
    assert "passes" in capsys.readouterr().err
    assert main(["survey", "plan", "--tags", str(ORIGIN), "--width", "3000", "--height", "2400",
                 "--out", str(out)]) == 1
    assert "never replaces a file" in capsys.readouterr().err
    assert main(["survey", "plan", "--tags", str(ORIGIN), "--width", "3000", "--height", "2400",
                 "--out", str(ORIGIN)]) == 1                       # an input: refused before any work
    assert "input" in capsys.readouterr().err
    assert main(["survey", "plan", "--tags", str(ORIGIN), "--width", "3000", "--height", "2400",
                 "--spacing", "2000"]) == 2
    assert "detector" in capsys.readouterr().err


@pytest.mark.scenario
@pytest.mark.timeout(600)
def test_a_simulated_survey_makes_a_table_good_enough_to_fly(tmp_path: Path, capsys) -> None:
    """Only the origin known: the survey flight over 14 irregular, rotated tags succeeds, `survey
    table` puts every tag within 20 mm RMS and 1 deg RMS of the truth, and a normal plan flown on
    the surveyed table meets the same bar as on the true table."""
    plan = tmp_path / "survey.yaml"
    assert main(["survey", "plan", "--tags", str(ORIGIN), "--width", "3000", "--height", "2400",
                 "--out", str(plan)]) == 0
    log = tmp_path / "survey.gcslog"
    flown = run_mission(plan, scenario=_floor(), timeout_s=300.0, record=log)
    assert flown["success"]
    from ardrone_gcs.record.log import Kind, LogReader
    seen = [t for r in LogReader.open(log) if r.kind is Kind.EVENT
            for e in (r.json(),) if e.get("type") == "sightings" for t in e["tags"]]
    assert {t["v"] for t in seen if not t["known"]} == set(load_tag_table(TRUTH).tags) - {0}
    assert all(len(t["c"]) == 4 for t in seen)         # every sighting of an unknown tag is logged
    table = tmp_path / "surveyed.yaml"
    assert main(["survey", "table", str(log), "--out", str(table)]) == 0
    capsys.readouterr()
    surveyed, truth = load_tag_table(table), load_tag_table(TRUTH)
    assert set(surveyed.tags) == set(truth.tags)
    d = [math.hypot(surveyed.tags[v][0] - p[0], surveyed.tags[v][1] - p[1]) for v, p in truth.tags.items()]
    a = [math.remainder(surveyed.yaw(v) - truth.yaw(v), 360.0) for v in truth.tags]
    rms_mm = math.sqrt(sum(e * e for e in d) / len(d))
    rms_deg = math.sqrt(sum(e * e for e in a) / len(a))
    assert rms_mm <= 20.0 and rms_deg <= 1.0, (rms_mm, rms_deg)
    # a normal plan over the floor, flown once on each table
    route = "\n".join(f"  - {{x: {x}, y: {y}, z: 1000{', hold_s: 1' if i == 0 else ''}}}" for i, (x, y) in
                      enumerate([(583, 348), (1675, 925), (2287, 1625), (882, 1706), (540, 955)]))
    reports = {}
    for name, path in (("surveyed", table), ("true", TRUTH)):
        p = tmp_path / f"tour-{name}.yaml"
        p.write_text(f"name: tour\ntags: {path}\nwaypoints:\n{route}\n", encoding="utf-8")
        reports[name] = run_mission(p, scenario=_floor(seed=8, start_x=583.0, start_y=348.0), timeout_s=200.0)
    for report in reports.values():
        _bar(report)
        assert report["untrusted_tags"] == []

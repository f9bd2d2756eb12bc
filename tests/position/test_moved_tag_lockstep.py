"""A tag moved on the floor but not in the table is caught in flight (lockstep scenario)."""

from __future__ import annotations

from pathlib import Path

import pytest

from ardrone_gcs.cli.fly import run_mission
from ardrone_gcs.plan.tag_table import load_tag_table
from ardrone_gcs.record.log import Kind, LogReader
from ardrone_gcs.sim.scenario import Scenario

ROOT = Path(__file__).resolve().parents[2]
SQUARE = ROOT / "plans" / "square.yaml"


@pytest.mark.scenario
def test_a_tag_moved_300_mm_is_reported_and_the_square_still_succeeds(tmp_path: Path) -> None:
    """Tag 6 (midway along the square's first leg) lies 300 mm north of its table position on the
    simulated floor: the mission meets the usual bar, the report names tag 6 and where it was
    seen, the event log and the flight log say so, and no other tag is blamed. (A moved tag at a
    corner with no other tag in view leaves the drone blind there: the fix_stale failsafe acts.)"""
    floor = dict(load_tag_table(ROOT / "tag_tables" / "demo.yaml").tags)
    floor[6] = (floor[6][0], floor[6][1] + 300.0)
    scenario = Scenario(seed=3, start_x=1000.0, start_y=1000.0, tags=floor, tags_path=None)
    lines: list[str] = []
    log = tmp_path / "flight.gcslog"
    report = run_mission(SQUARE, scenario=scenario, timeout_s=200.0, progress=lines.append, record=log)
    assert report["success"] and report["final_error_mm"] <= 100.0
    assert all(w["reached"] and w["error_mm"] <= 500.0 for w in report["waypoints"])
    assert report["duration_s"] <= 1.5 * report["ideal_duration_s"]
    assert [m["value"] for m in report["untrusted_tags"]] == [6]
    moved = report["untrusted_tags"][0]
    assert moved["distance_mm"] == pytest.approx(300.0, abs=40.0) and moved["dy_mm"] > 250.0
    # the estimate did not follow the moved tag (benchmarks/survey.py: check off vs on)
    assert report["estimate_rms_error_mm"] < 40.0
    assert any("tag 6 is" in line and "not used" in line for line in lines)
    texts = [r.json().get("text", "") for r in LogReader.open(log) if r.kind == Kind.EVENT]
    assert any(t.startswith("tag 6 is") for t in texts)

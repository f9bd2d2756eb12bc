"""`ardrone-gcs fly`: the square over UDP in real time, and a sample of the scenario suite in lockstep."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import pytest

from ardrone_gcs.autopilot import AutopilotConfig
from ardrone_gcs.autopilot.ideal import ideal_flight, trapezoid_s
from ardrone_gcs.cli import main
from ardrone_gcs.cli.fly import run_mission
from ardrone_gcs.plan.flight_plan import Waypoint
from ardrone_gcs.sim.scenario import Scenario

ROOT = Path(__file__).resolve().parents[2]
SQUARE = ROOT / "plans" / "square.yaml"
ZIGZAG = ROOT / "plans" / "zigzag.yaml"
DEMO = ROOT / "tag_tables" / "demo.yaml"


def check_bar(report: dict) -> None:
    """The issue's bar: success, landed within 100 mm, intermediates within 500 mm, <= 1.5 x ideal."""
    assert report["success"] and report["landed"]
    assert report["final_error_mm"] <= 100.0
    assert all(w["reached"] and w["error_mm"] <= 500.0 for w in report["waypoints"][:-1])
    assert report["duration_s"] <= 1.5 * report["ideal_duration_s"]


@pytest.mark.integration
@pytest.mark.timeout(180)
def test_fly_square_over_udp_in_real_time(tmp_path, capsys):
    """`ardrone-gcs fly plans/square.yaml --sim` flies the UDP simulator on loopback and succeeds."""
    out = tmp_path / "report.json"
    rc = main(["fly", str(SQUARE), "--sim", "--report", str(out), "--timeout", "120", "--no-record"])
    report = json.loads(out.read_text())
    printed = capsys.readouterr().out
    assert rc == 0, printed[-2000:]
    assert report["mode"] == "realtime"
    check_bar(report)
    assert report["estimate_rms_error_mm"] is not None and report["heading_rms_error_deg"] is not None
    assert "waypoint 5 reached" in printed and printed.strip().splitlines()[-1].startswith("success")


@pytest.mark.scenario
def test_lockstep_sample_wind_drift_and_loss(tmp_path):
    """The zig-zag in lockstep with wind, odometry scale, yaw drift and navdata/video loss at once."""
    scenario = Scenario(seed=11, start_x=500.0, start_y=-200.0, start_yaw=120.0, wind_x=-150.0,
                        wind_y=120.0, odometry_scale=1.15, yaw_drift_deg_s=0.5, navdata_loss=0.05,
                        video_loss=0.2, tags_path=DEMO)
    report = run_mission(ZIGZAG, scenario=scenario, timeout_s=200.0)
    check_bar(report)
    assert [w["t_s"] for w in report["waypoints"]] == sorted(w["t_s"] for w in report["waypoints"])


@pytest.mark.scenario
def test_fly_fast_cli_writes_the_report(tmp_path):
    """`fly --sim --fast --report`: exit 0 and every required key of the report."""
    out = tmp_path / "r.json"
    assert main(["fly", str(SQUARE), "--sim", "--fast", "--quiet", "--report", str(out),
                 "--record", str(tmp_path / "flight.gcslog")]) == 0
    assert (tmp_path / "flight.gcslog").stat().st_size > 0
    report = json.loads(out.read_text())
    for key in ("success", "landed", "duration_s", "ideal_duration_s", "waypoints", "final_error_mm",
                "estimate_rms_error_mm", "heading_rms_error_deg"):
        assert key in report
    assert set(report["waypoints"][0]) >= {"x", "y", "reached", "t_s", "error_mm"}
    check_bar(report)


def test_fly_fast_needs_sim(capsys):
    """--fast without --sim is refused (lockstep flies only the simulator)."""
    assert main(["fly", str(SQUARE), "--fast", "--no-record"]) == 2
    assert "--fast needs --sim" in capsys.readouterr().err


def test_fly_bad_plan_is_reported(tmp_path, capsys):
    """A plan that does not load: exit 1 and path:line: message."""
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nwaypoints: 3\n")
    assert main(["fly", str(bad), "--sim", "--fast", "--no-record"]) == 1
    assert str(bad) in capsys.readouterr().err


def test_trapezoid_times():
    """Rest to rest: 2 sqrt(d/a) when v_max is not reached, else 2 v/a + (d - v^2/a)/v."""
    assert trapezoid_s(1000.0, 700.0, 300.0) == pytest.approx(2 * math.sqrt(1000 / 300))
    assert trapezoid_s(3000.0, 700.0, 300.0) == pytest.approx(2 * 700 / 300 + (3000 - 700 ** 2 / 300) / 700)
    assert trapezoid_s(0.0, 700.0, 300.0) == 0.0


def test_ideal_flight_counts_heading_first_rotations_and_holds():
    """Ideal = take-off + rotations in place (> 30 deg) + trapezoids + holds + landing."""
    cfg = AutopilotConfig()
    flat = ideal_flight((0.0, 0.0, 0.0), [Waypoint(0, 3000)], cfg, 4.0, 3.0)
    assert flat.rotation_s == 0.0 and flat.total_s == pytest.approx(7.0 + trapezoid_s(3000, 700, 300))
    behind = ideal_flight((0.0, 0.0, 0.0), [Waypoint(0, -3000, hold_s=2.0)], cfg, 4.0, 3.0)
    assert behind.rotation_s == pytest.approx(180.0 / cfg.max_yaw_rate_deg_s)
    assert behind.hold_s == 2.0
    straight = ideal_flight((0.0, 0.0, 0.0), [Waypoint(0, 1500), Waypoint(0, 3000)], cfg, 0.0, 0.0)
    assert straight.translation_s == pytest.approx(trapezoid_s(3000, 700, 300))   # no stop when straight
    corner = ideal_flight((0.0, 0.0, 0.0), [Waypoint(0, 2000), Waypoint(2000, 2000)], cfg, 0.0, 0.0)
    assert corner.translation_s == pytest.approx(2 * trapezoid_s(2000, 700, 300))  # stop at the turn
    assert corner.rotation_s == 0.0         # 90 deg at 80 deg/s fits in the last 0.5 m of braking


def test_ideal_of_the_square_plan():
    """The shipped square from its first corner: one 90-deg turn in place after the 2 s hold."""
    from ardrone_gcs.plan.flight_plan import load_flight_plan

    plan = load_flight_plan(SQUARE)
    cfg = AutopilotConfig()
    ideal = ideal_flight((1000.0, 1000.0, 0.0), plan.waypoints, cfg, cfg.takeoff_s, cfg.landing_s)
    assert ideal.translation_s == pytest.approx(4 * trapezoid_s(2000, 700, 300))
    assert ideal.rotation_s == pytest.approx(90.0 / cfg.max_yaw_rate_deg_s)
    assert ideal.hold_s == 4.0 and ideal.distance_mm == pytest.approx(8000.0)
    assert replace(cfg).takeoff_s == ideal.takeoff_s


@pytest.mark.scenario
def test_the_report_names_the_failsafe_its_action_and_the_landing_point():
    """Video lost for good mid-plan: the report's ``failsafe`` says fix_stale, return, and where
    the drone landed (near the point it returned to); a clean flight reports None."""
    scenario = Scenario(seed=5, start_x=1000.0, start_y=1000.0, tags_path=DEMO)
    seen: dict[str, object] = {}

    def hook(rt) -> None:
        status = rt.pipe.autopilot.status()
        if status.reached >= 1 and "cut" not in seen:
            seen["cut"] = rt.time_s()
            sim = rt.pipe.bundle.link.sim
            sim.scenario = replace(sim.scenario, video_loss=1.0)
        if status.return_point is not None:
            seen["point"] = status.return_point

    report = run_mission(SQUARE, scenario=scenario, runtime_hook=hook, timeout_s=120)
    fs = report["failsafe"]
    assert fs is not None and fs["name"] == "fix_stale" and fs["action"] == "return"
    px, py = seen["point"]
    assert math.hypot(fs["landed_x"] - px, fs["landed_y"] - py) < 300.0
    assert not report["success"] and report["landed"]
    assert run_mission(SQUARE, scenario=scenario, timeout_s=120)["failsafe"] is None

"""`check PLAN --coverage`: blind stretches of each leg, the expected drift, and the map's shading."""

from __future__ import annotations

from pathlib import Path

import pytest

from ardrone_gcs.cli import main
from ardrone_gcs.plan.flight_plan import Waypoint
from ardrone_gcs.position.coverage import dead_reckoning_error, plan_coverage, tag_wholly_in_view

ROOT = Path(__file__).resolve().parents[2]


def test_a_tag_is_in_view_only_within_the_footprint() -> None:
    """At 1 m the picture is about 967 x 790 mm: a tag 250 mm ahead is wholly in view, 350 mm
    ahead is cut by the picture's edge, 350 mm to the side still fits; a rotated tag needs more room."""
    assert tag_wholly_in_view((0.0, 250.0), 0.0, 0.0, 1000.0, 0.0)
    assert not tag_wholly_in_view((0.0, 350.0), 0.0, 0.0, 1000.0, 0.0)
    assert tag_wholly_in_view((350.0, 0.0), 0.0, 0.0, 1000.0, 0.0)
    assert not tag_wholly_in_view((350.0, 0.0, 45.0), 0.0, 0.0, 1000.0, 0.0)


def test_the_expected_error_is_the_filters_and_grows_with_the_blind_distance() -> None:
    """From a fix's floor (8 mm) the filter's own covariance grows with the distance flown blind."""
    errors = [dead_reckoning_error(d) for d in (0.0, 500.0, 2000.0, 6000.0)]
    assert errors == sorted(errors) and errors[0] == pytest.approx(8.0, abs=1.0)
    assert 100.0 < errors[-1] < 600.0


def test_legs_over_a_gap_have_their_blind_stretch_and_its_error() -> None:
    """Two tags 5 m apart: the leg between them is blind except near its ends; a leg over a
    row of tags 500 mm apart never is."""
    tags = {0: (0.0, 0.0, 0.0), 1: (5000.0, 0.0, 0.0)}
    legs = plan_coverage([Waypoint(0, 0, 1000), Waypoint(5000, 0, 1000)], tags)
    (leg,) = legs
    (stretch,) = leg.stretches
    assert 200 < stretch.start_mm < 400 and 4600 < stretch.end_mm < 4800
    assert stretch.expected_error_mm == pytest.approx(dead_reckoning_error(stretch.length_mm))
    row = {v: (500.0 * v, 0.0, 0.0) for v in range(11)}
    assert plan_coverage([Waypoint(0, 0), Waypoint(5000, 0)], row)[0].stretches == ()


def test_check_coverage_warns_of_a_long_blind_leg(tmp_path: Path, capsys) -> None:
    """`check --coverage` lists each leg's blind stretches; a leg whose expected error exceeds
    the limit is a warning; the shipped square has none."""
    (tmp_path / "t.yaml").write_text("name: gap\ntags:\n  0: {x: 0, y: 0}\n  1: {x: 6000, y: 0}\n")
    (tmp_path / "p.yaml").write_text("name: p\ntags: t.yaml\nwaypoints:\n  - {x: 0, y: 0, z: 1000}\n"
                                     "  - {x: 6000, y: 0}\n")
    assert main(["check", str(tmp_path / "p.yaml"), "--coverage"]) == 0
    out = capsys.readouterr().out
    assert "leg 1 (0, 0) -> (6000, 0) at 1000 mm" in out and "warning: leg 1" in out
    assert "1 coverage warning(s)" in out
    assert main(["check", str(ROOT / "plans" / "square.yaml"), "--coverage"]) == 0
    out = capsys.readouterr().out
    assert "0 coverage warning(s)" in out and "leg 4" in out


def test_the_map_shades_the_covered_floor() -> None:
    """The map's canvas gives a background to the cells near a tag (the covered floor) only."""
    from ardrone_gcs.ui.canvas import Canvas

    c = Canvas(40, 12, (-500.0, -500.0, 3500.0, 3500.0))
    c.shade_disc(0.0, 0.0, 260.0)
    text = c.render()
    shaded = [s for s in text.spans if "grey19" in str(s.style)]
    assert shaded and len(shaded) < 6
    col, row = c.to_cell(0.0, 0.0)
    assert (col, row) in c._shaded and c.to_cell(3000.0, 3000.0) not in c._shaded

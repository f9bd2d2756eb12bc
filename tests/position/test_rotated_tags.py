"""Rotated tags (a table entry's ``yaw``): the table, the fix, the simulator's floor and the PDF note."""

from __future__ import annotations

import math

import pytest

from ardrone_gcs.errors import UserFileError
from ardrone_gcs.plan.tag_table import parse_tag_table, table_yaml, tag_poses
from ardrone_gcs.position import camera
from ardrone_gcs.position.tagfix import solve_fix, tag_circles_world
from ardrone_gcs.vision.detector import detect_tags

from tests.position.position_synth import Sighting


def _rotated_sighting(value: int, tag: tuple[float, float, float], pose: camera.CameraPose) -> Sighting:
    circles = tuple(camera.floor_to_pixel(x, y, pose, camera.NOMINAL) for x, y in tag_circles_world(tag))
    return Sighting(value, camera.floor_to_pixel(tag[0], tag[1], pose, camera.NOMINAL), tag[2] - pose.yaw_deg,
                    circles)


def test_yaw_is_read_wrapped_and_defaults_to_zero() -> None:
    """A table entry's yaw is optional (0), wrapped to (-180, 180], and kept by table_yaml."""
    t = parse_tag_table("name: t\ntags:\n  0: {x: 0, y: 0}\n  1: {x: 1000, y: 0, yaw: 270}\n"
                        "  2: {x: 0, y: 1000, yaw: 12.5}\n")
    assert t.yaw(0) == 0.0 and t.yaw(1) == -90.0 and t.yaw(2) == 12.5
    assert tag_poses(t)[1] == (1000.0, 0.0, -90.0)
    again = parse_tag_table(table_yaml(t.name, t.tags, yaws=t.yaws))
    assert again.yaws == t.yaws and again.tags == t.tags


@pytest.mark.parametrize("bad", ["400", "-181", "'ten'", "true", ".nan"])
def test_yaw_out_of_range_is_a_file_error(bad: str) -> None:
    """A yaw that is no number of degrees in -180..360 names the tag and its line."""
    with pytest.raises(UserFileError) as err:
        parse_tag_table(f"name: t\ntags:\n  0: {{x: 0, y: 0}}\n  3: {{x: 900, y: 0, yaw: {bad}}}\n", "t.yaml")
    text = "\n".join(err.value.lines())
    assert "t.yaml:4:" in text and "tag 3" in text and "yaw" in text


@pytest.mark.parametrize("tag_yaw", [0.0, 30.0, -75.0, 180.0])
@pytest.mark.parametrize("drone_yaw", [0.0, 50.0, -120.0])
def test_fix_over_a_rotated_tag_is_exact(tag_yaw: float, drone_yaw: float) -> None:
    """One rotated tag alone gives the drone's exact pose when the table gives its yaw; without
    the yaw the heading is off by exactly that yaw."""
    tag = (400.0, -200.0, tag_yaw)
    pose = camera.CameraPose(430.0, -160.0, 1100.0, drone_yaw, 2.0, -3.0)
    s = _rotated_sighting(7, tag, pose)
    fix = solve_fix([s], {7: tag}, pose.altitude, pose.roll_deg, pose.pitch_deg)
    assert fix is not None
    assert fix.x == pytest.approx(pose.x, abs=1e-6) and fix.y == pytest.approx(pose.y, abs=1e-6)
    assert math.remainder(fix.yaw_deg - drone_yaw, 360) == pytest.approx(0.0, abs=1e-6)
    unrotated = solve_fix([s], {7: tag[:2]}, pose.altitude, pose.roll_deg, pose.pitch_deg)
    assert unrotated is not None
    assert math.remainder(unrotated.yaw_deg - drone_yaw + tag_yaw, 360) == pytest.approx(0.0, abs=1e-6)


def test_simulated_floor_draws_rotated_tags_that_the_detector_reads() -> None:
    """The simulator's floor lays a tag at its yaw: the detector sees it turned by that yaw, and
    the fix on its circles finds the true pose (detector-to-fix path)."""
    from ardrone_gcs.sim.floor import FloorRenderer

    tag = (0.0, 0.0, 35.0)
    floor = FloorRenderer({5: tag}, "plain", 1)
    pose = camera.CameraPose(40.0, -30.0, 1000.0, 10.0)
    assert floor.tag_in_view(5, pose)
    found = [s for s in detect_tags(floor.render(pose, noise_sigma=0.0)) if s.value == 5]
    assert len(found) == 1
    assert math.remainder(found[0].rotation_deg - (tag[2] - pose.yaw_deg), 360) == pytest.approx(0.0, abs=2.0)
    fix = solve_fix(found, {5: tag}, pose.altitude, 0.0, 0.0)
    assert fix is not None
    assert math.hypot(fix.x - pose.x, fix.y - pose.y) < 15.0
    assert abs(math.remainder(fix.yaw_deg - pose.yaw_deg, 360)) < 1.5


def test_pdf_note_gives_the_yaw() -> None:
    """The printed page's table note says how the tag is to be turned."""
    from ardrone_gcs.vision.printing import _where

    t = parse_tag_table("name: t\ntags:\n  0: {x: 0, y: 0}\n  1: {x: 1000, y: 0, yaw: 45}\n")
    assert "yaw = 45 deg" in (_where(1, t) or "")
    assert "yaw" not in (_where(0, t) or "")

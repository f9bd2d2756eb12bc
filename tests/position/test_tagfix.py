"""Tag fixes from exact synthetic sightings: position within 1 mm, yaw within 0.1 deg."""

from __future__ import annotations

import math

import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from ardrone_gcs.position import camera
from ardrone_gcs.position.tagfix import CIRCLE_OFFSETS_MM, rigid_fit, solve_fix, wrap_deg
from position_synth import in_picture, sighting, visible

import numpy as np

ONE = {7: (1000.0, 2000.0)}
GRID = {v: (500.0 * (v % 3), 500.0 * (v // 3)) for v in range(9)}      # 3x3, 500 mm apart

angles = st.floats(-12.0, 12.0)
yaws = st.floats(-180.0, 180.0)


def test_circle_offsets_are_those_of_the_spec() -> None:
    """The fix uses the circle centres of tags.md in TagSighting order: A, B, C, D."""
    assert CIRCLE_OFFSETS_MM == ((-50.0, 50.0), (50.0, 50.0), (-50.0, -50.0), (50.0, -50.0))


@settings(max_examples=150, deadline=None)
@given(yaw=yaws, roll=angles, pitch=angles, dx=st.floats(-150, 150), dy=st.floats(-150, 150),
       alt=st.floats(800.0, 2000.0))
def test_one_tag_any_yaw_and_tilt(yaw: float, roll: float, pitch: float, dx: float, dy: float, alt: float) -> None:
    """One tag fully in the picture gives x, y within 1 mm and yaw within 0.1 deg, tilt up to 12 deg."""
    pose = camera.CameraPose(1000.0 + dx, 2000.0 + dy, alt, yaw, roll, pitch)
    s = sighting(7, ONE[7], pose)
    assume(in_picture(s))
    fix = solve_fix([s], ONE, alt, roll, pitch)
    assert fix is not None
    assert abs(fix.x - pose.x) < 1.0 and abs(fix.y - pose.y) < 1.0
    assert abs(wrap_deg(fix.yaw_deg - yaw)) < 0.1
    assert fix.tags == (7,) and fix.points == 4 and fix.residual_mm < 1e-6


@settings(max_examples=100, deadline=None)
@given(yaw=yaws, roll=angles, pitch=angles, dx=st.floats(-200, 200), dy=st.floats(-200, 200),
       alt=st.floats(1400.0, 2200.0))
def test_several_tags_any_yaw_and_tilt(yaw: float, roll: float, pitch: float, dx: float, dy: float, alt: float) -> None:
    """Several tags at once (least squares over all circles) give the pose within 1 mm and 0.1 deg."""
    pose = camera.CameraPose(500.0 + dx, 500.0 + dy, alt, yaw, roll, pitch)
    seen = visible(GRID, pose)
    assume(len(seen) >= 2)
    fix = solve_fix(seen, GRID, alt, roll, pitch)
    assert fix is not None and len(fix.tags) == len(seen) and fix.points == 4 * len(seen)
    assert abs(fix.x - pose.x) < 1.0 and abs(fix.y - pose.y) < 1.0
    assert abs(wrap_deg(fix.yaw_deg - yaw)) < 0.1


def test_several_tags_average_pixel_noise() -> None:
    """With pixel noise, four tags give a smaller error than one (the fit uses all circle points)."""
    rng = np.random.default_rng(3)
    pose = camera.CameraPose(500.0, 500.0, 1800.0, 33.0, 4.0, -6.0)
    seen = visible(GRID, pose)
    assert len(seen) >= 4
    err_one, err_all = [], []
    for _ in range(200):
        noisy = [type(s)(s.value, s.center, s.rotation_deg,
                         tuple((u + rng.normal(0, 0.5), v + rng.normal(0, 0.5)) for u, v in s.circles))
                 for s in seen]
        one = solve_fix(noisy[:1], GRID, pose.altitude, pose.roll_deg, pose.pitch_deg)
        every = solve_fix(noisy, GRID, pose.altitude, pose.roll_deg, pose.pitch_deg)
        err_one.append(math.hypot(one.x - pose.x, one.y - pose.y))
        err_all.append(math.hypot(every.x - pose.x, every.y - pose.y))
    assert np.sqrt(np.mean(np.square(err_all))) < 0.6 * np.sqrt(np.mean(np.square(err_one)))


def test_a_misread_tag_is_dropped_from_a_multi_tag_fix() -> None:
    """A tag whose value says it lies elsewhere disagrees with the others and is left out."""
    pose = camera.CameraPose(520.0, 480.0, 1800.0, -70.0, 3.0, 5.0)
    seen = visible(GRID, pose)
    assert len(seen) >= 3
    wrong = dict(GRID)
    wrong[seen[0].value] = (GRID[seen[0].value][0] + 300.0, GRID[seen[0].value][1])
    fix = solve_fix(seen, wrong, pose.altitude, pose.roll_deg, pose.pitch_deg)
    assert fix is not None and seen[0].value not in fix.tags
    assert abs(fix.x - pose.x) < 1.0 and abs(fix.y - pose.y) < 1.0


def test_unknown_tags_are_ignored_and_none_without_known_tag() -> None:
    """Values missing from the table are skipped; with no known tag there is no fix."""
    pose = camera.CameraPose(1000.0, 2000.0, 1000.0, 10.0)
    s = sighting(7, ONE[7], pose)
    assert solve_fix([s], {8: (0.0, 0.0)}, 1000.0, 0.0, 0.0) is None
    ghost = type(s)(63, s.center, s.rotation_deg, s.circles)
    fix = solve_fix([ghost, s], ONE, 1000.0, 0.0, 0.0)
    assert fix is not None and fix.tags == (7,)


def test_bad_altitude_is_a_value_error() -> None:
    """A fix needs a positive altitude."""
    s = sighting(7, ONE[7], camera.CameraPose(1000.0, 2000.0, 1000.0))
    with pytest.raises(ValueError):
        solve_fix([s], ONE, 0.0, 0.0, 0.0)


def test_uncertainty_grows_with_altitude() -> None:
    """The reported sigma of a fix scales with the ground size of a pixel."""
    low = solve_fix([sighting(7, ONE[7], camera.CameraPose(1000.0, 2000.0, 700.0))], ONE, 700.0, 0.0, 0.0)
    high = solve_fix([sighting(7, ONE[7], camera.CameraPose(1000.0, 2000.0, 1400.0))], ONE, 1400.0, 0.0, 0.0)
    assert high.sigma_xy_mm > 1.5 * low.sigma_xy_mm


def test_rigid_fit_heading_convention() -> None:
    """rigid_fit's yaw is clockwise: a heading of 90 deg maps forward (0, 1) to world +X."""
    local = np.array([[0.0, 100.0], [0.0, 0.0], [50.0, 0.0]])
    world = np.array([[100.0, 0.0], [0.0, 0.0], [0.0, -50.0]]) + [10.0, 20.0]
    yaw, t, resid = rigid_fit(local, world)
    assert math.degrees(yaw) == pytest.approx(90.0)
    assert t == pytest.approx([10.0, 20.0]) and max(resid) < 1e-9

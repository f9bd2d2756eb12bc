"""The seed's position calculator (thesis 4.2), kept for comparison: what it gets right and wrong."""

from __future__ import annotations

import pytest

from ardrone_gcs.position.seed import SeedPositionCalculator
from ardrone_gcs.position.tagfix import wrap_deg
from position_synth import Flight, visible

LINE = {v: (1000.0 * v, 0.0) for v in range(6)}
DT = 1 / 30


@pytest.mark.parametrize("yaw", [0.0, 45.0, -120.0, 180.0])
def test_level_fix_is_exact(yaw: float) -> None:
    """Level drone over a tag: the seed's formulas give the position and yaw (= -mu)."""
    seed = SeedPositionCalculator(LINE)
    f = Flight(2060.0, 40.0, yaw, psi_offset=17.0)
    seed.on_navdata(f.nav(), 0.0)
    assert seed.on_sightings(visible(LINE, f.pose()))
    assert (seed.x, seed.y) == pytest.approx((f.x, f.y), abs=0.2)
    assert abs(wrap_deg(seed.yaw_deg - yaw)) < 0.02


def test_tilt_errors_grow_with_the_tilt() -> None:
    """With 12 deg of tilt the small-angle formula is off by far more than at 2 deg."""
    errs = []
    for tilt in (2.0, 12.0):
        seed = SeedPositionCalculator(LINE)
        f = Flight(2060.0, 40.0, 30.0)
        f.roll, f.pitch = tilt, -tilt
        seed.on_navdata(f.nav(), 0.0)
        seed.on_sightings(visible(LINE, f.pose()))
        errs.append(abs(seed.x - f.x) + abs(seed.y - f.y))
    assert errs[1] > 3 * errs[0]


def test_without_a_tag_odometry_is_rotated_by_the_axis_difference() -> None:
    """Between tags: the odometry since the last fix turned by AxisDifference (tag yaw - drone
    yaw at the fix); exact when the odometry is exact, heading offset whatever it is."""
    seed = SeedPositionCalculator(LINE)
    f = Flight(1000.0, 0.0, 60.0, psi_offset=-35.0)
    f.vx_world, f.vy_world = 300.0, 200.0
    seed.on_navdata(f.nav(), f.t)
    assert seed.on_sightings(visible(LINE, f.pose()))
    for _ in range(60):
        seed.on_navdata(f.step(DT), f.t)
    assert (seed.x, seed.y) == pytest.approx((f.x, f.y), abs=0.5)
    assert abs(wrap_deg(seed.yaw_deg - f.yaw)) < 0.05


def test_scale_error_is_not_corrected() -> None:
    """The seed keeps the odometry's 13 % under-reading: 1 m flown reads ~870 mm."""
    seed = SeedPositionCalculator(LINE)
    f = Flight(1000.0, 0.0, 0.0, scale=0.87)
    f.vy_world = 500.0
    seed.on_navdata(f.nav(), f.t)
    seed.on_sightings(visible(LINE, f.pose()))
    for _ in range(60):
        seed.on_navdata(f.step(DT), f.t)
    assert seed.y - 0.0 == pytest.approx(0.87 * (f.y - 0.0), rel=0.01)

"""The bottom camera model: pixel <-> ray, exact floor projection, and the seed's small-angle form."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ardrone_gcs.position import camera
from ardrone_gcs.position.seed import seed_mu_deg, seed_offset, seed_rotate
from ardrone_gcs.position.tagfix import wrap_deg
from position_synth import sighting

tilts = st.floats(-15.0, 15.0)


def test_intrinsics_match_the_apertures() -> None:
    """The picture's edges lie at half the seed's apertures (51.62 x 43.18 deg) off the axis."""
    left = camera.pixel_to_ray(-0.5, camera.CY)
    top = camera.pixel_to_ray(camera.CX, -0.5)
    assert math.degrees(math.atan(-left[0])) == pytest.approx(51.62 / 2)
    assert math.degrees(math.atan(-top[1])) == pytest.approx(43.18 / 2)
    assert (camera.CX, camera.CY) == (87.5, 71.5)
    assert camera.pixel_to_ray(87.5, 71.5) == pytest.approx([0.0, 0.0, 1.0])


@given(u=st.floats(-50, 225), v=st.floats(-50, 195))
def test_pixel_ray_round_trip(u: float, v: float) -> None:
    """ray_to_pixel inverts pixel_to_ray, also for any positive scaling of the ray."""
    ray = camera.pixel_to_ray(u, v)
    assert camera.ray_to_pixel(ray * 3.7) == pytest.approx((u, v), abs=1e-9)


@settings(max_examples=200, deadline=None)
@given(u=st.floats(0, 175), v=st.floats(0, 143), yaw=st.floats(-180, 180), roll=tilts, pitch=tilts,
       alt=st.floats(200, 4000), x=st.floats(-5000, 5000), y=st.floats(-5000, 5000))
def test_floor_pixel_round_trip(u: float, v: float, yaw: float, roll: float, pitch: float,
                                alt: float, x: float, y: float) -> None:
    """floor_to_pixel(pixel_to_floor(p)) == p, and the homography agrees with floor_to_pixel."""
    pose = camera.CameraPose(x, y, alt, yaw, roll, pitch)
    fx, fy = camera.pixel_to_floor(u, v, pose)
    assert camera.floor_to_pixel(fx, fy, pose) == pytest.approx((u, v), abs=1e-6)
    h = camera.floor_to_image_homography(pose)
    p = h @ np.array([fx, fy, 1.0])
    assert (p[0] / p[2], p[1] / p[2]) == pytest.approx((u, v), abs=1e-6)


def test_exact_projection_worked_values() -> None:
    """Worked values: level, pitched (nose down looks back), rolled (right down looks left), yawed."""
    alt = 1000.0
    level = camera.CameraPose(0.0, 0.0, alt)
    u, v = camera.floor_to_pixel(0.0, 100.0, level)                     # 100 mm ahead: up the picture
    assert (u, v) == pytest.approx((camera.CX, camera.CY - camera.FY * 0.1))
    east = camera.CameraPose(0.0, 0.0, alt, yaw_deg=90.0)               # nose east: ahead is +X
    assert camera.floor_to_pixel(100.0, 0.0, east) == pytest.approx((u, v))
    assert camera.floor_to_pixel(0.0, -100.0, east)[0] == pytest.approx(camera.CX + camera.FX * 0.1)  # south is right
    t10 = alt * math.tan(math.radians(10.0))
    nose_down = camera.CameraPose(0.0, 0.0, alt, pitch_deg=-10.0)
    assert camera.pixel_to_floor(camera.CX, camera.CY, nose_down) == pytest.approx((0.0, -t10))
    right_down = camera.CameraPose(0.0, 0.0, alt, roll_deg=10.0)
    assert camera.pixel_to_floor(camera.CX, camera.CY, right_down) == pytest.approx((-t10, 0.0))
    with pytest.raises(ValueError):
        camera.floor_to_pixel(0.0, 0.0, camera.CameraPose(0.0, 0.0, -10.0))


def _seed_error(u: float, v: float, roll: float, pitch: float, alt: float = 1000.0) -> float:
    exact = camera.pixel_to_floor(u, v, camera.CameraPose(0.0, 0.0, alt, 0.0, roll, pitch))
    hd, vd = seed_offset(u, v, alt, roll, pitch)
    return math.hypot(exact[0] - hd, exact[1] - vd)


def test_seed_formula_is_exact_level_and_on_the_axes() -> None:
    """Hd = c tan(alpha + roll), Vd = c tan(beta + pitch) is exact for a level drone, for pure
    roll on the picture's middle row and for pure pitch on its middle column."""
    for u, v in [(0.0, 0.0), (175.0, 143.0), (30.0, 120.0)]:
        assert _seed_error(u, v, 0.0, 0.0) < 1e-9
    for u in (0.0, 40.0, 175.0):
        assert _seed_error(u, camera.CY, 9.0, 0.0) < 1e-9
    for v in (0.0, 100.0, 143.0):
        assert _seed_error(camera.CX, v, 0.0, -9.0) < 1e-9


def test_exact_projection_reduces_to_the_seed_formula_for_small_angles() -> None:
    """Over the whole picture the seed's formula departs from the exact one to first order in
    the tilt: under 5 mm at 1 m for tilts up to 1 deg, ten times less at 0.1 deg; at 12 deg
    it is off by several centimetres, which is why the fix uses the exact rotation."""
    rng = np.random.default_rng(1)
    pts = rng.uniform([0, 0], [175, 143], size=(400, 2))
    signs = rng.choice([-1.0, 1.0], size=(400, 2))

    def worst(tilt: float) -> float:
        return max(_seed_error(u, v, sr * tilt, sp * tilt) for (u, v), (sr, sp) in zip(pts, signs))
    w1, w01, w12 = worst(1.0), worst(0.1), worst(12.0)
    assert w1 < 5.0
    assert w01 < 0.12 * w1
    assert w12 > 40.0


@pytest.mark.parametrize("yaw", [0.0, 25.0, 90.0, 135.0, -60.0, 180.0])
def test_seed_rotation_by_mu_matches_the_exact_projection(yaw: float) -> None:
    """For a level drone the seed's mu (black -> top-right circle) is minus the heading, and
    turning (Hd, Vd) by mu gives the world offset to the tag, as the exact projection does."""
    pose = camera.CameraPose(480.0, 1130.0, 1000.0, yaw)
    s = sighting(3, (500.0, 1100.0), pose)
    mu = seed_mu_deg(s.circles[0], s.circles[1])
    assert abs(wrap_deg(mu + yaw)) < 0.01
    hd, vd = seed_offset(s.center[0], s.center[1], pose.altitude, 0.0, 0.0)
    dx, dy = seed_rotate(hd, vd, mu)
    assert (dx, dy) == pytest.approx((500.0 - 480.0, 1100.0 - 1130.0), abs=0.05)


def test_undistorting_a_few_points_gives_the_array_path_bit_for_bit():
    """A tag fix's few circle centres are undistorted on Python floats (the same steps in the
    same order): the results equal the numpy path's exactly, for lenses of both signs."""
    import numpy as np

    from ardrone_gcs.cameramodel import _SCALAR_MAX, NOMINAL, CameraModel

    rng = np.random.default_rng(4)
    lenses = [NOMINAL, CameraModel(k1=0.018, k2=0.052, p1=0.0065, p2=-0.003, k3=-0.01)]
    for model in lenses:
        for n in (1, 4, 16, _SCALAR_MAX):
            xd, yd = rng.uniform(-0.6, 0.6, n), rng.uniform(-0.5, 0.5, n)
            few = model.undistort_normalised(xd, yd)
            reps = _SCALAR_MAX + 1                              # > _SCALAR_MAX points: numpy
            many = model.undistort_normalised(np.tile(xd, reps), np.tile(yd, reps))
            assert np.array_equal(few[0], many[0][:n]) and np.array_equal(few[1], many[1][:n])
            assert few[0].shape == xd.shape and few[0].dtype == np.float64

"""The bottom camera's picture taken the cheap way: the same samples (BGRA remap) or, where the
route differs (Y, Cb, Cr straight from the sensor), within a rounding of the BGR route."""

from __future__ import annotations

import cv2
import numpy as np

from ardrone_gcs.cameramodel import CameraPose
from ardrone_gcs.sim.floor import FloorRenderer
from ardrone_gcs.sim.camera import ycbcr
from ardrone_gcs.sim.optics import CameraEffects, Motion, RealCamera

TAGS = {1: (0.0, 0.0), 2: (400.0, 0.0), 3: (0.0, 400.0), 4: (400.0, 400.0)}


def _poses(n: int) -> list[CameraPose]:
    rng = np.random.default_rng(11)
    return [CameraPose(float(rng.uniform(-100, 500)), float(rng.uniform(-100, 500)),
                       float(rng.uniform(250, 2200)), float(rng.uniform(0, 360)),
                       float(rng.uniform(-8, 8)), float(rng.uniform(-8, 8))) for _ in range(n)]


def test_bgra_levels_remap_to_the_same_bgr_samples():
    """Each BGRA level is its BGR level with alpha 0, and remapping it gives, channel by
    channel, the bytes the 3-channel remap gives (inside and across the floor's edge)."""
    floor = FloorRenderer(TAGS, "wood", seed=2)
    cam = RealCamera(CameraEffects(), seed=2)
    for (bgr, m), (bgra, m4) in zip(floor._levels, floor.bgra_levels()):
        assert m4 is m and bgra.shape == bgr.shape[:2] + (4,)
        assert np.array_equal(bgra[..., :3], bgr) and not bgra[..., 3].any()
    for pose in _poses(12) + [CameraPose(-900.0, -900.0, 1500.0, 10.0, 3.0, 0.0)]:
        src, m = floor.level_pick(pose)
        src4, _ = floor.level_pick_bgra(pose)
        inv = [[float(c) for c in row] for row in np.linalg.inv(m)]
        mx, my = cam._map(pose, Motion(300.0, -200.0, 0.0, 40.0, 0.0, 0.0), 0.0, inv)
        three = cv2.remap(src, mx, my, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT,
                          borderValue=floor.background)
        four = cv2.remap(src4, mx, my, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT,
                         borderValue=floor.background_bgra)
        assert np.array_equal(four[..., :3], three)


def test_planes_straight_from_the_sensor_are_the_bgr_routes_within_a_rounding():
    """``render_ycbcr`` against ``ycbcr(render())`` on the same exposures, auto-gain and noise:
    every sample within 1 grey level (one rounding fewer), no bias, and saturated pictures
    (light 1.6, no washed-out lift: whites and colours clipped per channel) agree as well."""
    floor = FloorRenderer(TAGS, "plain", seed=4)
    for effects, light in ((CameraEffects(), 1.0),
                           (CameraEffects(washed_out=0.0, saturation=1.0, gain_lag_s=0.0), 1.6)):
        old_cam, new_cam = RealCamera(effects, seed=6), RealCamera(effects, seed=6)
        old_rng, new_rng = np.random.default_rng(8), np.random.default_rng(8)
        diffs: list[list[np.ndarray]] = [[], [], []]
        for i, pose in enumerate(_poses(8)):
            motion = Motion(400.0, -300.0, 0.0, 30.0, 0.0, 0.0)
            old = old_cam.render(floor, pose, motion, light=light, rng=old_rng, now=i / 15)
            want = ycbcr(old)
            got = new_cam.render_ycbcr(floor, pose, motion, light=light, rng=new_rng, now=i / 15)
            for p in range(3):
                assert got[p].shape == want[p].shape and got[p].dtype == np.uint8
                assert got[p].flags.c_contiguous
                diffs[p].append(got[p].astype(int) - want[p])
        for p, share in zip(range(3), (0.3, 0.15, 0.15)):
            d = np.concatenate([x.ravel() for x in diffs[p]])
            assert np.abs(d).max() <= 1
            assert 0 < (d != 0).mean() < share
            assert abs(d.mean()) < 0.03


def test_the_floor_map_in_one_product_is_the_reference_map():
    """``RealCamera._map`` (one 3 x 9 product, one stacked resize) against ``_map_reference``
    (the ray-by-ray steps): within 0.002 px (one float32 rounding of a level pixel is
    0.0005 px here) for poses with and without motion, rolling shutter on and off, at
    sub-exposure offsets; a ray near the horizon (a 75 deg tilt) takes the reference's own
    clamped route, so the maps are then the same floats."""
    floor = FloorRenderer(TAGS, "plain", seed=3)
    rng = np.random.default_rng(21)
    for effects in (CameraEffects(), CameraEffects(rolling_shutter_ms=0.0)):
        cam = RealCamera(effects, seed=1)
        for i, pose in enumerate(_poses(24)):
            motion = (Motion(*rng.uniform(-700, 700, 3), *rng.uniform(-80, 80, 3)) if i % 3
                      else Motion())
            s = float(rng.uniform(-0.004, 0.004)) if i % 2 else 0.0
            _, m = floor.level_pick_bgra(pose)
            inv = [[float(c) for c in row] for row in np.linalg.inv(m)]
            got, want = cam._map(pose, motion, s, inv), cam._map_reference(pose, motion, s, inv)
            for g, w in zip(got, want):
                assert g.shape == w.shape == (144, 176) and g.dtype == np.float32
                assert float(np.abs(g - w).max()) < 0.002
    steep = CameraPose(0.0, 0.0, 1000.0, 20.0, 75.0, 0.0)
    _, m = floor.level_pick_bgra(steep)
    inv = [[float(c) for c in row] for row in np.linalg.inv(m)]
    got, want = cam._map(steep, Motion(), 0.0, inv), cam._map_reference(steep, Motion(), 0.0, inv)
    assert all(np.array_equal(g, w) for g, w in zip(got, want))


def test_cameras_of_one_floor_share_it_and_take_the_same_pictures():
    """``shared_floor``: a second camera over the same table, texture and seed gets the floor
    built for the first (read-only), and takes the pictures a camera with a floor of its own
    takes; other arguments build another floor."""
    from ardrone_gcs.sim.camera import BottomCamera, shared_floor

    first = BottomCamera(TAGS, "wood", 4, 2.0)
    first.prepare()
    second = BottomCamera(dict(TAGS), "wood", 4, 2.0)
    second.prepare()
    floor = second._floor()
    assert floor is first._floor()
    assert not floor.raster.flags.writeable
    assert all(not level.flags.writeable for level, _ in floor.bgra_levels())
    own = BottomCamera(TAGS, "wood", 4, 2.0)
    own._renderer = FloorRenderer(TAGS, "wood", seed=4)
    own._renderer.bgra_levels()
    assert np.array_equal(own._renderer.raster, floor.raster)
    for k, pose in enumerate(_poses(6)):
        got = second.picture(pose, 1.0, Motion(200.0, 0.0, 0.0, 20.0, 0.0, 0.0), k / 15)
        want = own.picture(pose, 1.0, Motion(200.0, 0.0, 0.0, 20.0, 0.0, 0.0), k / 15)
        assert all(np.array_equal(g, w) for g, w in zip(got, want))
    assert shared_floor(TAGS, "wood", 5) is not floor
    assert shared_floor(TAGS, "plain", 4) is not floor
    moved = {**TAGS, 1: (10.0, 0.0)}
    assert shared_floor(moved, "wood", 4) is not shared_floor(TAGS, "wood", 4)

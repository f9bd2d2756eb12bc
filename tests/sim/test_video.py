"""The cameras over the wire: 15 fps UVLC pictures, channels, frame numbers paired with navdata,
and tags seen where the camera geometry puts them."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from ardrone_gcs.cameramodel import NOMINAL, floor_to_pixel
from ardrone_gcs.protocol import at
from ardrone_gcs.protocol.uvlc import decode_picture, to_bgr
from ardrone_gcs.sim import Scenario, SimDrone
from ardrone_gcs.sim.camera import Lighting

from .client import CoreClient

HOVER = (lambda s: at.ref(s, takeoff=True), lambda s: at.pcmd(s, None))


def test_front_camera_by_default_bottom_on_channel_one(make_client):
    """Video on 5555 starts with the QVGA front camera (video_channel 0); channel 1 is the QCIF bottom."""
    c = make_client()
    c.boot(video=True)
    c.video.clear()
    c.wait(2.0)
    assert len(c.video) == pytest.approx(30, abs=1)                 # 15 fps
    pictures = [decode_picture(data) for _, data in c.video]
    assert {(p.width, p.height) for p in pictures} == {(320, 240)}
    numbers = [p.frame_number for p in pictures]
    assert numbers == list(range(numbers[0], numbers[0] + len(numbers)))
    c.send(lambda s: at.config(s, "video:video_channel", 1))
    c.wait(0.3)
    c.video.clear()
    c.wait(0.5)
    assert {(decode_picture(d).width, decode_picture(d).height) for _, d in c.video} == {(176, 144)}
    c.send(lambda s: at.zap(s, 0))
    c.wait(0.3)
    assert decode_picture(c.video[-1][1]).width == 320


def test_each_picture_pairs_with_the_navdata_of_its_capture(make_client):
    """The first navdata packet whose num_frames is N was measured on the tick picture N was taken."""
    c = make_client()
    c.boot(video=True)
    c.send(lambda s: at.config(s, "general:navdata_demo", False))     # 200 Hz: the hard case
    c.wait(0.1)
    c.every = HOVER
    c.wait(3.0)
    first_by_frame: dict[int, int] = {}
    for _, nav in c.navdata:
        if nav.demo is not None:
            first_by_frame.setdefault(nav.demo.num_frames, nav.sequence)
    checked = 0
    for cap in c.drone.captures:
        if cap.frame_number in first_by_frame:
            assert first_by_frame[cap.frame_number] == cap.navdata_sequence
            checked += 1
    assert checked > 30
    numbers = {decode_picture(d).frame_number for _, d in c.video}
    assert numbers <= {cap.frame_number for cap in c.drone.captures} | set(range(min(numbers)))


def test_video_loss_drops_pictures_not_frame_numbers():
    """video_loss 0.5 loses about half the pictures; the frame counter still counts every capture."""
    c = CoreClient(SimDrone(Scenario(tags={}, video_loss=0.5, seed=4)))
    c.boot(video=True)
    c.video.clear()
    c.wait(4.0)
    assert 15 <= len(c.video) <= 45
    numbers = [decode_picture(d).frame_number for _, d in c.video]
    assert max(numbers) - min(numbers) >= 50


def test_lighting_changes_slowly():
    """The light gain wanders by the scenario's amplitude and is smooth over a frame."""
    import random

    light = Lighting(0.2, random.Random(1))
    gains = [light.gain(t / 15) for t in range(15 * 60)]
    assert 0.8 <= min(gains) < 0.95 and 1.05 < max(gains) <= 1.2
    assert max(abs(a - b) for a, b in zip(gains, gains[1:])) < 0.02


def _square_centre(bgr: np.ndarray) -> tuple[float, float]:
    """Centroid of the white tag square, circles included (its image is a similarity)."""
    bright = (bgr.min(axis=2) > 200).astype(np.uint8)
    contours, _ = cv2.findContours(bright, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    assert contours, "no tag in the picture"
    big = max(contours, key=cv2.contourArea)
    mask = np.zeros_like(bright)
    cv2.drawContours(mask, [big], -1, 1, thickness=-1)
    m = cv2.moments(mask, binaryImage=True)
    return (m["m10"] / m["m00"], m["m01"] / m["m00"])


@pytest.mark.parametrize("start_yaw", [0.0, 35.0])
def test_tags_appear_where_the_camera_geometry_predicts(start_yaw):
    """Decoded pictures of a level hovering drone show the tag within 1 px of floor_to_pixel,
    by the white square's centroid and by the detector (which also reads value and rotation)."""
    from ardrone_gcs.vision.detector import detect_tags

    tags = {7: (150.0, -120.0)}
    # no flow bias: the hovering drone stays level (the bias makes it drift, tilted a little)
    c = CoreClient(SimDrone(Scenario(tags=tags, start_yaw=start_yaw, seed=2, lighting=0.1,
                                     hover_drift_mm_s=0.0)))
    c.boot(video=True)
    c.send(lambda s: at.config(s, "video:video_channel", 1))
    c.every = HOVER
    c.wait(7.0)
    caps = {cap.frame_number: cap for cap in c.drone.captures}
    checked = 0
    for _, data in c.video[-10:]:
        picture = decode_picture(data)
        cap = caps[picture.frame_number]
        assert abs(cap.pose.roll_deg) < 0.01 and abs(cap.pose.pitch_deg) < 0.01
        assert 900 < cap.pose.altitude < 1100
        expected = floor_to_pixel(*tags[7], cap.pose, NOMINAL)       # the simulated lens
        found = _square_centre(to_bgr(picture))
        assert np.hypot(found[0] - expected[0], found[1] - expected[1]) <= 1.0, (found, expected)
        (sighting,) = detect_tags(to_bgr(picture))
        assert sighting.value == 7
        assert np.hypot(sighting.center[0] - expected[0], sighting.center[1] - expected[1]) <= 1.0
        assert sighting.rotation_deg == pytest.approx(-start_yaw, abs=1.0)
        checked += 1
    assert checked == 10


def test_tilted_pictures_follow_the_true_attitude():
    """Rolling right shifts the tag on the picture as the tilted camera predicts (within 1.5 px)."""
    from ardrone_gcs.messages import Motion

    tags = {3: (0.0, 0.0)}
    c = CoreClient(SimDrone(Scenario(tags=tags, seed=5, lighting=0.0)))
    c.boot(video=True)
    c.send(lambda s: at.config(s, "video:video_channel", 1))
    c.every = HOVER
    c.wait(6.0)
    c.every = (lambda s: at.ref(s, takeoff=True), lambda s: at.pcmd(s, Motion(roll=0.4)))
    c.wait(0.5)
    picture = decode_picture(c.video[-1][1])
    cap = next(k for k in c.drone.captures if k.frame_number == picture.frame_number)
    assert cap.pose.roll_deg > 3
    expected = floor_to_pixel(0.0, 0.0, cap.pose)
    level = floor_to_pixel(0.0, 0.0, type(cap.pose)(cap.pose.x, cap.pose.y, cap.pose.altitude,
                                                     cap.pose.yaw_deg))
    assert abs(expected[0] - level[0]) > 5                          # the tilt matters here
    found = _square_centre(to_bgr(picture))
    assert np.hypot(found[0] - expected[0], found[1] - expected[1]) <= 1.5, (found, expected)

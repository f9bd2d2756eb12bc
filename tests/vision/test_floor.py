"""The simulator's floor renderer: pictures of the right shape, tags where the camera model says."""

from __future__ import annotations

import numpy as np
import pytest

from ardrone_gcs.position.camera import CameraPose, floor_to_pixel
from ardrone_gcs.sim.floor import BASE_COLOUR, TEXTURES, FloorRenderer
from ardrone_gcs.vision import tagcode
from ardrone_gcs.vision.draw import bgr

TABLE = {5: (0.0, 0.0), 9: (1000.0, 0.0)}


@pytest.fixture(scope="module")
def plain() -> FloorRenderer:
    return FloorRenderer(TABLE, "plain", seed=3, margin_mm=1500)


def _pixel(img: np.ndarray, u: float, v: float) -> tuple[int, int, int]:
    return tuple(int(c) for c in img[int(round(v)), int(round(u))])


@pytest.mark.parametrize("yaw", [0.0, 37.0, 90.0, -150.0])
def test_circles_appear_where_floor_to_pixel_puts_them(plain, yaw):
    """Each circle's colour is at floor_to_pixel of its centre, for any heading and a tilt."""
    pose = CameraPose(30.0, -20.0, 800.0, yaw, roll_deg=4.0, pitch_deg=-6.0)
    img = plain.render(pose, noise_sigma=0)
    assert img.shape == (144, 176, 3) and img.dtype == np.uint8
    for k in tagcode.circles(5):
        u, v = floor_to_pixel(k.x_mm, k.y_mm, pose)
        got = np.array(_pixel(img, u, v))
        assert np.abs(got - np.array(bgr(k.colour))).max() <= 12, (k, got)
    u, v = floor_to_pixel(0, 0, pose)
    assert min(_pixel(img, u, v)) >= 240                   # the white centre


def test_level_heading_turns_the_tag_by_minus_psi(plain):
    """With heading +90 (nose along +X) the tag's +Y axis points left on the picture."""
    pose = CameraPose(0.0, 0.0, 1000.0, 90.0)
    img = plain.render(pose, noise_sigma=0)
    ua, va = floor_to_pixel(-50, 50, pose)       # black circle: up-left in the tag -> lower-left
    assert ua < 87.5 and va > 71.5
    assert max(_pixel(img, ua, va)) < 30


def test_outside_the_raster_is_plain_floor(plain):
    """Far away from every tag and beyond the raster the picture is the texture's base colour."""
    img = plain.render(CameraPose(50_000.0, 50_000.0, 1000.0), noise_sigma=0)
    assert np.all(img == np.array(BASE_COLOUR["plain"], np.uint8))


def test_gain_and_noise(plain):
    """Gain scales the picture; noise has about the requested sigma; a given rng repeats."""
    pose = CameraPose(500.0, 0.0, 1000.0)
    base = plain.render(pose, noise_sigma=0).astype(float)
    dim = plain.render(pose, gain=0.6, noise_sigma=0).astype(float)
    assert abs(dim.mean() / base.mean() - 0.6) < 0.01
    a = plain.render(pose, noise_sigma=4.0, rng=np.random.default_rng(1))
    b = plain.render(pose, noise_sigma=4.0, rng=np.random.default_rng(1))
    assert np.array_equal(a, b)
    assert 3.5 < float((a.astype(float) - base).std()) < 4.5


def test_textures_are_seeded_and_differ():
    """The same seed gives the same floor; textures differ from each other and are not flat."""
    pose = CameraPose(0.0, 0.0, 1500.0, 10.0)
    pics = {}
    for t in TEXTURES:
        one = FloorRenderer(None, t, seed=11, margin_mm=1200).render(pose, noise_sigma=0)
        two = FloorRenderer(None, t, seed=11, margin_mm=1200).render(pose, noise_sigma=0)
        assert np.array_equal(one, two)
        pics[t] = one
    def detail(img: np.ndarray) -> float:
        g = img.astype(float).mean(axis=2)
        return float(np.abs(np.diff(g, axis=0)).mean() + np.abs(np.diff(g, axis=1)).mean())

    assert detail(pics["wood"]) > 3 * detail(pics["plain"])
    assert detail(pics["carpet"]) > 3 * detail(pics["plain"])
    assert not np.array_equal(pics["wood"], pics["carpet"])
    with pytest.raises(ValueError):
        FloorRenderer(None, "marble")


def test_high_altitude_picture_is_not_aliased():
    """At 2 m a tag's circles stay solid blobs: the pyramid level is chosen from the altitude."""
    fr = FloorRenderer({0: (0.0, 0.0)}, "plain", seed=1, margin_mm=1000)
    pose = CameraPose(0.0, 0.0, 2000.0, 0.0)
    assert fr.level_for(pose) > fr.level_for(CameraPose(0.0, 0.0, 600.0))
    img = fr.render(pose, noise_sigma=0)
    u, v = floor_to_pixel(-50, 50, pose)
    assert max(_pixel(img, u, v)) < 60


def test_tag_in_view(plain):
    """tag_in_view is true when the whole 200 mm square projects inside the picture."""
    assert plain.tag_in_view(5, CameraPose(0.0, 0.0, 1000.0))
    assert not plain.tag_in_view(5, CameraPose(450.0, 0.0, 1000.0))
    assert not plain.tag_in_view(42, CameraPose(0.0, 0.0, 1000.0))

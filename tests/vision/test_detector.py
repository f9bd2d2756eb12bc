"""The tag detector on synthetic and rendered pictures: value, order, centre, rotation, edges."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from ardrone_gcs.position.camera import CameraPose, floor_to_pixel
from ardrone_gcs.sim.floor import FloorRenderer
from ardrone_gcs.vision import tagcode
from ardrone_gcs.vision.detector import TagSighting, detect_tags, order_circles
from ardrone_gcs.vision.draw import draw_tag

from vision_helpers import ALL_TAGS, angle_diff, true_rotation


def _canvas(values_at: dict[int, tuple[float, float]], px_per_mm: float = 0.18,
            floor=(120, 130, 140), shape=(144, 176)) -> np.ndarray:
    img = np.empty(shape + (3,), np.uint8)
    img[:] = floor
    for value, centre in values_at.items():
        draw_tag(img, value, centre, px_per_mm)
    return img


def seed_order(a, others):
    """Appendix C of the seed, literally, in y-up coordinates: returns (B, C, D)."""
    d = max(others, key=lambda p: math.dist(p, a))
    rest = [p for p in others if p is not d]
    dx, dy = abs(d[0] - a[0]), abs(d[1] - a[1])
    if dx > dy:
        b = max(rest, key=lambda p: p[1]) if d[0] > a[0] else min(rest, key=lambda p: p[1])
    else:
        b = min(rest, key=lambda p: p[0]) if d[1] > a[1] else max(rest, key=lambda p: p[0])
    c = rest[0] if rest[1] is b else rest[1]
    return b, c, d


def test_upright_synthetic_tag():
    """A tag drawn upright reads its value, with A top-left, B top-right, C bottom-left, D bottom-right."""
    img = _canvas({7: (88.0, 70.0)})
    (s,) = detect_tags(img)
    assert isinstance(s, TagSighting) and s.value == 7
    assert s.colours == ("blue", "red", "gray")
    a, b, c, d = s.circles
    assert a[0] < b[0] and a[1] < c[1] and d[0] > c[0] and d[1] > b[1]
    assert math.dist(s.center, (88.0, 70.0)) < 0.3
    assert abs(s.rotation_deg) < 1.0
    assert 4.5 < s.radius_px < 6.0 and 0 < s.confidence <= 1


@pytest.mark.parametrize("seed", range(5))
def test_ordering_matches_the_seeds_appendix_c(seed):
    """On rotated squares our clockwise rule names B, C, D as the seed's rule does (y flipped)."""
    rng = np.random.default_rng(seed)
    for _ in range(200):
        ang = rng.uniform(0, 2 * math.pi)
        ca, sa = math.cos(ang), math.sin(ang)
        tag = [(-1, 1), (1, 1), (-1, -1), (1, -1)]               # A, B, C, D, y up
        pts_up = [(ca * x - sa * y, sa * x + ca * y) for x, y in tag]
        pts_img = [(x, -y) for x, y in pts_up]                     # the picture's y goes down
        perm = list(rng.permutation(4))
        shuffled = [pts_img[i] for i in perm]
        got = order_circles(shuffled, perm.index(0))
        assert [perm[i] for i in got] == [0, 1, 2, 3]
        b, c, d = seed_order(pts_up[0], pts_up[1:])
        assert (b, c, d) == (pts_up[1], pts_up[2], pts_up[3])


def test_all_values_any_heading_level(floors):
    """Every value is read from a level drone at 1 m at any heading; rotation is -psi within 1.5 deg."""
    fr = floors["plain"]
    rng = np.random.default_rng(3)
    for v in range(64):
        x, y = ALL_TAGS[v]
        psi = float(rng.uniform(-180, 180))
        pose = CameraPose(x + 60, y - 40, 1000.0, psi)
        found = [s for s in detect_tags(fr.render(pose, rng=rng)) if s.value == v]
        assert found, v
        s = found[0]
        assert angle_diff(s.rotation_deg, -psi) < 1.5
        assert -180 < s.rotation_deg <= 180
        assert math.dist(s.center, floor_to_pixel(x, y, pose)) < 0.5
        for (u, w), k in zip(s.circles, tagcode.circles(v)):
            assert math.dist((u, w), floor_to_pixel(x + k.x_mm, y + k.y_mm, pose)) < 0.8


def test_rotation_follows_the_picture_under_tilt(floors):
    """With tilt, the reported rotation follows the tag's +Y axis as projected on the picture."""
    fr = floors["wood"]
    x, y = ALL_TAGS[21]
    for roll, pitch, psi in [(10, 0, 30), (0, -12, -120), (-8, 8, 170)]:
        pose = CameraPose(x, y, 1200.0, psi, roll, pitch)
        (s,) = [s for s in detect_tags(fr.render(pose)) if s.value == 21]
        assert angle_diff(s.rotation_deg, true_rotation(x, y, pose)) < 1.5


def test_tag_cut_by_the_edge_is_not_reported(floors):
    """A tag whose circles run off the picture's edge is not reported; fully inside, it is."""
    fr = floors["plain"]
    x, y = ALL_TAGS[36]
    inside = CameraPose(x, y, 1000.0)
    assert 36 in [s.value for s in detect_tags(fr.render(inside))]
    for dx, dy in [(440, 0), (-440, 0), (0, 360), (0, -360)]:
        pose = CameraPose(x + dx, y + dy, 1000.0)
        u, v = floor_to_pixel(x, y, pose)
        assert not (0 <= u < 176 and 0 <= v < 144) or min(u, v, 175 - u, 143 - v) < 15
        assert 36 not in [s.value for s in detect_tags(fr.render(pose))]


def test_several_tags_in_one_picture(floors):
    """At 2 m over the 500 mm grid, every tag wholly in view is reported with its value."""
    fr = floors["carpet"]
    pose = CameraPose(1750.0, 1750.0, 2000.0, 15.0)
    want = {v for v in ALL_TAGS if fr.tag_in_view(v, pose)}
    assert len(want) >= 4
    got = {s.value for s in detect_tags(fr.render(pose))}
    assert want <= got


def test_two_tags_at_minimum_spacing_and_no_phantom():
    """Tags 400 mm apart (and four in a 400 mm square) are all read and form no phantom square."""
    for table in ({3: (0.0, 0.0), 60: (400.0, 0.0)},
                  {3: (0.0, 0.0), 60: (282.9, 282.9)},
                  {10: (0.0, 0.0), 20: (400.0, 0.0), 30: (0.0, 400.0), 40: (400.0, 400.0)}):
        fr = FloorRenderer(table, "plain", seed=2, margin_mm=1000)
        cx = sum(p[0] for p in table.values()) / len(table)
        cy = sum(p[1] for p in table.values()) / len(table)
        for alt, psi in [(1200.0, 0.0), (1500.0, 33.0), (2000.0, -70.0)]:
            pose = CameraPose(cx, cy, alt, psi)
            found = detect_tags(fr.render(pose))
            assert sorted(s.value for s in found) == sorted(table), (table, alt)
            for s in found:
                x, y = table[s.value]
                assert math.dist(s.center, floor_to_pixel(x, y, pose)) < 1.0


def test_colour_cast_and_dim_light_still_read():
    """A strong colour cast and dim light shift every colour; the relative classification holds."""
    values = (0, 27, 45, 54, 63, 17)
    base = _canvas({v: (40.0 + 50 * (i % 3), 40.0 + 60 * (i // 3)) for i, v in enumerate(values)},
                   px_per_mm=0.14)
    for cast in [(0.7, 0.9, 1.15), (1.2, 1.0, 0.75), (0.55, 0.55, 0.55)]:
        img = np.clip(base.astype(float) * np.array(cast), 0, 255).astype(np.uint8)
        assert sorted(s.value for s in detect_tags(img)) == [0, 17, 27, 45, 54, 63], cast


def test_blank_and_degenerate_pictures():
    """Blank, black, saturated and tiny pictures give no tag; a wrong array is a ValueError."""
    for img in (np.zeros((144, 176, 3), np.uint8), np.full((144, 176, 3), 255, np.uint8),
                np.full((144, 176, 3), 128, np.uint8), np.zeros((4, 4, 3), np.uint8)):
        assert detect_tags(img) == []
    with pytest.raises(ValueError):
        detect_tags(np.zeros((144, 176), np.uint8))
    with pytest.raises(ValueError):
        detect_tags(np.zeros((144, 176, 3), np.float32))


def test_circles_without_white_centre_are_no_tag():
    """Four dark disks in a square on the floor (no paper between them) are not a tag."""
    img = np.full((144, 176, 3), 170, np.uint8)
    for (u, v), col in zip([(70, 50), (100, 50), (70, 80), (100, 80)],
                           [(0, 0, 0), (200, 70, 0), (30, 25, 215), (128, 128, 128)]):
        cv2.circle(img, (u, v), 9, col, -1, cv2.LINE_AA)
    img[40:90, 60:110][img[40:90, 60:110].sum(axis=2) > 500] = (90, 90, 90)
    assert detect_tags(img) == []

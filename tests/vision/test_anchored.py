"""The square search from one circle (``vision/anchored.py``): proposals, and what it adds.

Under a 30 ms exposure at 1 m/s and 120 deg/s with a lamp's glare spot beside the tag, the circle
finder gets one or two of a tag's four circles; from one of them the square's geometry says
where the other three are. These tests check the proposal on a drawn tag, and on the realistic
camera that the search reads tags the circle finder alone does not, with no wrong value.
"""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from ardrone_gcs.cameramodel import NOMINAL, CameraPose, floor_to_pixel
from ardrone_gcs.sim.floor import FloorRenderer
from ardrone_gcs.sim.optics import CameraEffects, Motion, RealCamera
from ardrone_gcs.vision import anchored, detector
from ardrone_gcs.vision.circles import background, find_circles, refine
from ardrone_gcs.vision.detector import detect_tags

from vision_helpers import as_in_flight

VALUES = (7, 27, 45, 62)


def _drawn_tag(angle_deg: float, side: float = 22.0, centre=(80.0, 70.0), faint: int = 200):
    """A grey picture of a tag: paper 230 on a floor 110, black A, three circles, one faint."""
    img = np.full((144, 176), 110, np.uint8)
    a = math.radians(angle_deg)
    ux, uy = math.cos(a), math.sin(a)
    vx, vy = -uy, ux
    cx, cy = centre
    half = side                                  # paper: 200 mm for a 100 mm side
    paper = np.array([[cx + s * half * ux + t * half * vx, cy + s * half * uy + t * half * vy]
                      for s, t in ((-1, -1), (1, -1), (1, 1), (-1, 1))], np.float32)
    cv2.fillPoly(img, [np.round(paper * 16).astype(np.int32)], 230, cv2.LINE_AA, 4)
    r = side * 0.3
    pts = [(cx + s * side / 2 * ux + t * side / 2 * vx, cy + s * side / 2 * uy + t * side / 2 * vy)
           for s, t in ((-1, -1), (1, -1), (1, 1), (-1, 1))]         # A, B, D, C in order around
    for (x, y), level in zip(pts, (20, 90, faint, 120)):
        cv2.circle(img, (int(round(x * 16)), int(round(y * 16))), int(round(r * 16)), level, -1, cv2.LINE_AA, 4)
    return cv2.GaussianBlur(img, (0, 0), 0.8), pts, r


@pytest.mark.parametrize("angle", [0.0, 17.0, 45.0, 110.0, 200.0, 333.0])
def test_proposal_finds_the_other_corners(angle):
    """From the black circle alone, the best proposal puts B, D, C on the drawn circles
    (within 0.35 radii after the peak search), one of them faint (an 8 % darker gray)."""
    img, pts, r = _drawn_tag(angle)
    bg = background(img)
    ii = anchored.darkness_integral(img, bg)
    a = [b for b in find_circles(img, bg) if math.dist((b.x, b.y), pts[0]) < r]
    assert a, "the black circle is found"
    a0 = refine(img, bg, a[0])
    (best,) = anchored.propose(ii, [(a0.x, a0.y, a0.r)])
    assert best is not None
    got = anchored.peaks(ii, list(best), a0.r)
    for p, q in zip(got, pts[1:]):
        assert math.dist(p, q) < 0.35 * r, (angle, got, pts)
    assert anchored.ringed(ii, [pts[0]] + got, r)


def test_no_proposal_on_a_bare_floor():
    """A dark speck alone on the floor (no paper, no other circles) proposes nothing."""
    img = np.full((144, 176), 120, np.uint8)
    cv2.circle(img, (88, 72), 5, 40, -1)
    bg = background(img)
    ii = anchored.darkness_integral(img, bg)
    assert anchored.propose(ii, [(88.0, 72.0, 5.0)]) == [None]


@pytest.fixture(scope="module")
def floor() -> FloorRenderer:
    return FloorRenderer({v: (600.0 * i, 0.0) for i, v in enumerate(VALUES)}, "photo-grass", seed=5,
                         margin_mm=1500)


def _where_printed(s, pose: CameraPose) -> bool:
    if s.value not in VALUES:
        return False
    return math.dist(s.center, floor_to_pixel(600.0 * VALUES.index(s.value), 0.0, pose, NOMINAL)) < 4.0


def test_long_exposure_with_glare_reads_more(floor, monkeypatch):
    """30 ms at 1 m/s and 120 deg/s, a glare spot 20 px from the tag (the harsh set's effects
    but the shadow) on the grass photograph, 1.0-1.5 m: the search from one circle reads more
    tags than the circle finder alone, and no wrong value with either (measured 11 and 2 of
    32; a spot 12 px away once gave a wrong value, a square out from the tag's edge circles
    onto the green floor, before the outer-paper tint check)."""
    rng = np.random.default_rng(17)
    cases = []
    for i in range(32):
        value = VALUES[i % 4]
        x = 600.0 * VALUES.index(value)
        alt = float(rng.uniform(1000, 1500))
        pose = CameraPose(x + float(rng.uniform(-150, 150)), float(rng.uniform(-150, 150)), alt,
                          float(rng.uniform(-180, 180)))
        u, v = floor_to_pixel(x, 0.0, pose, NOMINAL)
        ga = float(rng.uniform(0, 2 * math.pi))
        head = float(rng.uniform(0, 2 * math.pi))
        effects = CameraEffects(exposure_ms=30.0, glare=0.5, glare_u=u + 20 * math.cos(ga), glare_v=v + 20 * math.sin(ga))
        motion = Motion(1000.0 * math.cos(head), 1000.0 * math.sin(head), 0.0, 120.0 if i % 2 else -120.0)
        cam = RealCamera(effects, seed=i)
        img = as_in_flight(cam.render(floor, pose, motion, light=1.0, noise_sigma=2.0,
                                      rng=np.random.default_rng(i), now=0.0), i)
        cases.append((img, value, pose))

    def count():
        ok = wrong = 0
        for img, value, pose in cases:
            found = detect_tags(img)
            ok += any(s.value == value and _where_printed(s, pose) for s in found)
            wrong += sum(1 for s in found if not _where_printed(s, pose))
        return ok, wrong

    with_search = count()
    monkeypatch.setattr(detector, "_anchored", lambda *a: [])
    without = count()
    assert with_search[1] == 0 and without[1] == 0, (with_search, without)
    assert with_search[0] >= without[0] + 6, (with_search, without)

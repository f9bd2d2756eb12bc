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


def _twin_case():
    """The drawn tag at 20 deg, its faint circle (gray 200 on paper 230: darkness 0.13) making the
    proposal's weakest corner, and a dark band of floor (50 on 110) beyond its A-B side, where
    the square across that side would have its new corners."""
    img, pts, r = _drawn_tag(20.0)
    a, b, d, c = pts
    out = np.array(a) - np.array(c)                      # from C to A: out of the tag past A-B
    out /= np.linalg.norm(out)
    base = (np.array(a) + np.array(b)) / 2 + 1.05 * math.dist(a, c) * out
    along = (np.array(b) - np.array(a)) / math.dist(a, b)
    band = np.array([base + s * 30 * along + t * 12 * out for s, t in ((-1, -1), (1, -1), (1, 1), (-1, 1))],
                    np.float32)
    cv2.fillPoly(img, [np.round(band).astype(np.int32)], 50)
    return img, pts, r


def test_a_dark_floor_beyond_the_paper_is_no_twin():
    """The twin square's corners must be circles ringed by paper: the dark floor band beyond the
    tag's side is dark at both new corners, but its ring is as dark (before: a twin, and the
    tag's own square was refused; the harsh set lost ~1 in 20 of its true tags so)."""
    img, pts, r = _twin_case()
    bg = background(img)
    ii = anchored.darkness_integral(img, bg)
    a, b, d, c = pts
    mirrored = [2 * np.array(a) - np.array(c), 2 * np.array(b) - np.array(d)]
    half = max(1, int(round(0.5 * r)))
    dark = anchored._box_means(ii, np.array([p[0] for p in mirrored]), np.array([p[1] for p in mirrored]), half)
    own = anchored._box_means(ii, np.array([p[0] for p in pts]), np.array([p[1] for p in pts]), half).min()
    assert (dark >= max(anchored.CORNER_DARK, anchored.TWIN_DARK * own)).all(), "the band is dark there"
    assert not anchored.has_twin(ii, pts, r)


def test_a_square_out_from_the_tag_has_the_tag_as_twin():
    """A square proposed out from the tag's B-D side onto the floor (its new corners on the dark
    band's mirror: here simply the floor) still has the tag itself as its twin: the tag's
    circles A and C are ringed by paper."""
    img, pts, r = _twin_case()
    bg = background(img)
    ii = anchored.darkness_integral(img, bg)
    a, b, d, c = (np.array(p) for p in pts)
    out = [tuple(b), tuple(2 * b - a), tuple(2 * d - c), tuple(d)]      # across B-D, in order around
    assert anchored.has_twin(ii, [(float(x), float(y)) for x, y in out], r)


def _glared_colour_tag(colours_bgr, peak: float = 150.0):
    """A BGR tag (paper 230, black 20, the three coded circles ``colours_bgr`` for B, D, C) with a
    lamp's glare spot over its black circle: +``peak`` at its centre (sigma 1.5 radii), clipped at 255,
    so that the black reads ~0.6 of the (clipped) paper beside it."""
    side, (cx, cy) = 24.0, (88.0, 72.0)
    img = np.full((144, 176, 3), 110.0, np.float32)
    cv2.rectangle(img, (int(cx - side), int(cy - side)), (int(cx + side), int(cy + side)), (230, 230, 230), -1)
    r = side * 0.3
    pts = [(cx - side / 2, cy - side / 2), (cx + side / 2, cy - side / 2), (cx + side / 2, cy + side / 2),
           (cx - side / 2, cy + side / 2)]                      # A, B, D, C in order around
    for (x, y), col in zip(pts, [(20, 20, 20)] + list(colours_bgr)):
        cv2.circle(img, (int(round(x * 16)), int(round(y * 16))), int(round(r * 16)), col, -1, cv2.LINE_AA, 4)
    v, u = np.mgrid[0:144, 0:176]
    spot = peak * np.exp(-((u - pts[0][0]) ** 2 + (v - pts[0][1]) ** 2) / (2 * (1.5 * r) ** 2))
    img = np.clip(img + spot[..., None], 0, 255)
    img = cv2.GaussianBlur(img, (0, 0), 0.8).astype(np.uint8)
    return img, pts, r


BLUE, RED, GREEN, GRAY = (190, 80, 20), (40, 40, 190), (70, 150, 40), (125, 125, 125)


@pytest.mark.parametrize("coded, value", [((RED, GREEN, GREEN), 1 * 16 + 2 * 4 + 2),
                                           ((GREEN, GREEN, BLUE), 2 * 16 + 0 * 4 + 2)])
def test_a_glared_black_circle_alone_without_colour_reads(coded, value):
    """A proposal's black circle lifted by a glare spot above ``ANCHORED_BLACK_MAX`` of its paper
    reads when it is the tag's only colourless circle (before: refused, 0.5 at most)."""
    from ardrone_gcs.vision.circles import Blob

    img, pts, r = _glared_colour_tag(coded)
    bg = background(cv2.cvtColor(img, cv2.COLOR_BGR2GRAY))
    lift = float(cv2.cvtColor(img, cv2.COLOR_BGR2GRAY)[int(pts[0][1]), int(pts[0][0])]) / float(bg[int(pts[0][1]), int(pts[0][0])])
    assert detector.ANCHORED_BLACK_MAX < lift < detector.ANCHORED_LONE_BLACK_MAX, lift
    corners = [Blob(x, y, r, 0.0, 0, (int(x), int(y), 1, 1), detector._NO_LABELS, ring=False) for x, y in pts]
    s = detector._sighting(img, bg, corners, strict=True)
    assert s is not None and s.value == value, s


def test_a_glared_black_circle_beside_a_gray_is_refused():
    """The same glare over the black circle of a tag with a gray one: a gray could be the
    circle taken for black, so the proposal keeps ``ANCHORED_BLACK_MAX`` and is refused (as
    the normal path refuses a gray beside a black this light, ``GRAY_BLACK_MAX``)."""
    from ardrone_gcs.vision.circles import Blob

    img, pts, r = _glared_colour_tag((BLUE, GRAY, GREEN))
    bg = background(cv2.cvtColor(img, cv2.COLOR_BGR2GRAY))
    corners = [Blob(x, y, r, 0.0, 0, (int(x), int(y), 1, 1), detector._NO_LABELS, ring=False) for x, y in pts]
    assert detector._sighting(img, bg, corners, strict=True) is None


def test_a_glared_black_circle_beside_a_gray_reads_on_the_normal_path():
    """A weaker glare spot (+100) lifts the black circle of a tag with a gray one (a light print:
    165 on paper 230, so that it stays clearly lighter than the lifted black) to ~0.47 of its
    paper: above session 4's 0.45 (``GRAY_BLACK_MAX``, made against the dark spots of bare
    photographic floors), below 0.6: it reads."""
    from ardrone_gcs.vision.circles import Blob

    img, pts, r = _glared_colour_tag((BLUE, (165, 165, 165), GREEN), peak=100.0)
    grey = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY)
    bg = background(grey)
    lift = float(grey[int(pts[0][1]), int(pts[0][0])]) / float(bg[int(pts[0][1]), int(pts[0][0])])
    assert 0.45 < lift < 0.6, lift
    corners = [Blob(x, y, r, 0.0, 0, (int(x), int(y), 1, 1), detector._NO_LABELS, ring=False) for x, y in pts]
    s = detector._sighting(img, bg, corners)
    assert s is not None and s.value == 0 * 16 + 2 * 4 + 3, s          # B blue, C green, D gray

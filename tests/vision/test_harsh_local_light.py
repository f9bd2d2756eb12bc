"""The harsh set's light across a tag (session 12): each circle judged under its own light.

Pictures from ``benchmarks/tag_detect.py``'s harsh sets (tests/fixtures/harsh/README.md), each
the case of one rule of ``vision/detector.py`` and ``vision/colour.py``: the black circle scaled
to each coded circle's light (``blacks``), the black the darkest of the colourless circles only,
a weak reading read again against the paper's own colour beside each circle (``_rescue``), and
a rescued reading that never takes out a plain one (``_drop_overlaps``).
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import cv2
import numpy as np

from ardrone_gcs.vision.circles import colour_background
from ardrone_gcs.vision.colour import classify
from ardrone_gcs.vision.detector import TagSighting, _drop_overlaps, detect_tags

FIX = Path(__file__).resolve().parents[1] / "fixtures" / "harsh"


def _found(name: str) -> list[TagSighting]:
    img = cv2.imread(str(FIX / name))
    assert img is not None, name
    return detect_tags(img)


def _read_at(found: list[TagSighting], value: int, at: tuple[float, float]) -> TagSighting | None:
    return next((s for s in found if s.value == value and math.dist(s.center, at) < 3.0), None)


def test_a_circle_in_the_shade_is_judged_against_the_black_in_the_shade():
    """Black (50) and paper (230) in the light; a gray circle under a shadow edge that halves
    the light (62, its paper 115). Against the black in the light the gray reads 0.19 of
    black..white, darker than a printed gray (no tag); against the black halved with its
    paper (25), 0.41: gray."""
    black, white = [50.0, 50.0, 50.0], [230.0, 230.0, 230.0]
    coded = [[190.0, 90.0, 40.0], [60.0, 50.0, 200.0], [62.0, 62.0, 62.0]]      # blue, red, gray
    whites = [white, white, [115.0] * 3]
    lum = [50.0, 62.0]
    assert classify(black, white, coded, lum, whites=whites) is None
    got = classify(black, white, coded, lum, whites=whites, blacks=[black, black, [25.0] * 3])
    assert got is not None and got[0] == ("blue", "red", "gray")


def test_two_reds_in_the_shade_beside_a_black_in_the_light_are_read():
    """shade_black_1637mm.png: tag 5 (blue, red, red) at 1.64 m; the shadow edge leaves its
    black circle in the light and its two reds in the shade. Before: the reds read darker
    than black, and the weaker taken for the other's bleeding (not read)."""
    found = _found("shade_black_1637mm.png")
    assert _read_at(found, 5, (78.2, 61.0)) is not None
    assert {s.value for s in found} == {4, 5}


def test_a_coded_colour_as_dark_as_the_black_is_no_rival():
    """dark_blue_beside_black_1899mm.png: tag 52 (gray, red, blue) at 1.90 m; its blue reads
    0.52 of its paper, its black 0.50: not "clearly the darkest" of the four, but the darkest of
    the two colourless ones (its gray reads 0.74). Before: not read."""
    found = _found("dark_blue_beside_black_1899mm.png")
    assert _read_at(found, 52, (79.8, 58.3)) is not None
    assert {43, 44, 45, 50, 51, 59, 60} <= {s.value for s in found}


def test_a_weak_reading_is_read_again_against_the_paper_beside_each_circle():
    """local_paper_1835mm.png: tag 11 (blue, green, gray) at 1.84 m in the lamp's light; against
    the centre's paper colour its gray reads red (confidence 0.38); against the paper's own
    colour beside each circle (its ring, the colour closing) it reads gray in both: rescued."""
    found = _found("local_paper_1835mm.png")
    s = _read_at(found, 11, (117.9, 120.3))
    assert s is not None and s.rescued
    assert {1, 2, 8, 9, 10, 17, 18, 19, 26} <= {s.value for s in found}


def test_a_rescued_reading_never_takes_out_a_plain_one():
    """Two squares sharing a circle, different values: both go when both are read plainly (or
    both rescued); a rescued one goes alone when the other was read plainly."""
    a = TagSighting(45, (50.0, 50.0), 0.0, ((40.0, 40.0), (60.0, 40.0), (40.0, 60.0), (60.0, 60.0)), 3.0, 0.9)
    b = TagSighting(59, (45.0, 40.0), 0.0, ((40.0, 40.0), (50.0, 30.0), (60.0, 40.0), (50.0, 50.0)), 3.0, 0.6)
    assert _drop_overlaps([a, b]) == []
    assert _drop_overlaps([a, replace(b, rescued=True)]) == [a]
    assert _drop_overlaps([replace(a, rescued=True, confidence=0.95), b]) == [b]
    assert _drop_overlaps([replace(a, rescued=True), replace(b, rescued=True)]) == []


def test_a_plain_tag_beside_a_rescued_square_sharing_its_circles_is_read():
    """rescued_beside_plain_1158mm.png (seed 41): tag 45 read plainly at 1.16 m; a square of its
    A and B circles and two floor points beyond them reads 59 only by the rescue. Before the
    rule above: both dropped (45 not read)."""
    found = _found("rescued_beside_plain_1158mm.png")
    assert _read_at(found, 45, (86.5, 68.6)) is not None
    assert {s.value for s in found} == {44, 45, 46}


def test_the_colour_background_is_the_paper_beside_a_circle():
    """A dark blue disc on a yellowish paper: the colour closing gives the paper's colour at
    the disc's centre, in every channel."""
    img = np.full((60, 60, 3), (180, 220, 235), np.uint8)
    cv2.circle(img, (30, 30), 5, (150, 60, 20), -1)
    closed = colour_background(img)
    assert closed[30, 30].tolist() == [180, 220, 235]

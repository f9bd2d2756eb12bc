"""The tag code: value <-> colours <-> bits, the circles' geometry, and drawing them."""

from __future__ import annotations

import numpy as np
import pytest

from ardrone_gcs.vision import tagcode
from ardrone_gcs.vision.draw import bgr, tag_image


def test_spec_example_is_seven():
    """tags.md: top-right blue, bottom-left red, bottom-right gray -> 00 01 11 = 7."""
    assert tagcode.value_of("blue", "red", "gray") == 7
    assert tagcode.colours(7) == ("blue", "red", "gray")
    assert tagcode.bits(7) == "000111"


def test_every_value_round_trips():
    """All 64 values map to distinct colour triples and back; bits are B's pair first."""
    seen = set()
    for v in range(64):
        c = tagcode.colours(v)
        assert tagcode.value_of(*c) == v
        assert int(tagcode.bits(v), 2) == v
        seen.add(c)
    assert len(seen) == 64
    assert tagcode.colours(63) == ("gray", "gray", "gray")
    assert tagcode.colours(16) == ("red", "blue", "blue")


@pytest.mark.parametrize("bad", [-1, 64, 3.0, True, "7"])
def test_bad_values_are_refused(bad):
    """Anything but an integer 0..63 is a ValueError."""
    with pytest.raises(ValueError):
        tagcode.colours(bad)


def test_circles_geometry_and_colours():
    """Circles A..D sit at (-50,50), (50,50), (-50,-50), (50,-50) mm; A is black."""
    a, b, c, d = tagcode.circles(7)
    assert [(k.label, k.x_mm, k.y_mm) for k in (a, b, c, d)] == [
        ("A", -50, 50), ("B", 50, 50), ("C", -50, -50), ("D", 50, -50)]
    assert [k.colour for k in (a, b, c, d)] == ["black", "blue", "red", "gray"]
    assert d.rgb == (128, 128, 128) and a.radius_mm == 30
    assert tagcode.describe(7) == "7: B blue, C red, D gray (00 01 11)"


def test_drawn_tag_has_the_circles_where_the_code_says():
    """tag_image puts each circle's palette colour at its tag-frame position, white in the middle."""
    px = 2.0
    img = tag_image(45, px)                      # 45 = 10 11 01: green, gray, red
    assert img.shape == (400, 400, 3)
    c = (400 - 1) / 2
    for k in tagcode.circles(45):
        col, row = int(round(c + k.x_mm * px)), int(round(c - k.y_mm * px))
        assert tuple(int(v) for v in img[row, col]) == bgr(k.colour)
    assert tuple(int(v) for v in img[200, 200]) == (255, 255, 255)
    assert tuple(int(v) for v in img[200, 5]) == (255, 255, 255)      # paper margin
    dark = (img.astype(int).sum(axis=2) < 600).sum()
    expected = 4 * np.pi * (30 * px) ** 2
    assert abs(dark - expected) < 0.03 * expected

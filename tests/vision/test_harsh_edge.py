"""The harsh set's tags at the picture's edge (session 12): a square proposed from one circle.

Pictures from ``benchmarks/tag_detect.py``'s harsh sets (tests/fixtures/harsh/README.md). A
square proposed from one circle (``detector._anchored``) needs its whole paper square in the
picture (``ANCHORED_IN_VIEW_RADII``); where the paper comes within ``PAPER_IN_VIEW_RADII``
radii of the picture's edge, its value must also be steady (``detector._steady``).
"""

from __future__ import annotations

import math
from pathlib import Path

import cv2

from ardrone_gcs.vision import detector
from ardrone_gcs.vision.detector import detect_tags

FIX = Path(__file__).resolve().parents[1] / "fixtures" / "harsh"


def _found(name: str) -> list[tuple[int, tuple[float, float]]]:
    img = cv2.imread(str(FIX / name))
    assert img is not None, name
    return [(s.value, s.center) for s in detect_tags(img)]


def test_a_tag_whose_paper_reaches_the_edge_is_read():
    """paper_at_edge_1813mm.png: tag 14 at 1.81 m, two of its circles found; the square from
    one of them has its paper's corner 0.94 radii from the picture's bottom edge, and it reads
    14 steadily (8 of 8 shifted squares). Before: not read (the paper 1 radius inside)."""
    found = _found("paper_at_edge_1813mm.png")
    assert any(v == 14 and math.dist(c, (146.1, 127.1)) < 3.0 for v, c in found)
    assert {12, 13, 19, 20, 21, 22, 28, 29} <= {v for v, _ in found}


def test_an_unsteady_value_at_the_edge_is_not_reported():
    """edge_unsteady_1747mm.png (seed 31): tag 38 in the picture's corner, its paper 0.5 radii
    from the top edge; its green B circle reads gray (chroma 0.07) and the square reads 54, a
    wrong value, but only in 2 of its 8 shifted squares: not reported (without the steadiness
    test: 54 at (22, 13))."""
    found = _found("edge_unsteady_1747mm.png")
    assert not any(math.dist(c, (22.0, 12.7)) < 6.0 for _, c in found)
    assert {36, 37, 43, 44, 45, 53} <= {v for v, _ in found}


def test_steadiness_counts_the_shifted_squares(monkeypatch):
    """``_steady`` reads the square 8 times, moved by ``STEADY_SHIFT`` radii along the axes and
    the diagonals, plainly (without the rescue), and asks ``STEADY_MIN`` of them to read the value."""
    moved: list[tuple[float, float]] = []

    def fake(bgr, bg, quad, strict=False, ghost=-1, paper_colour=None, rescue=True):
        assert not rescue                   # read plainly (test_harsh_local_light.py: the rescue)
        dx, dy = quad[0].x - 10.0, quad[0].y - 20.0
        moved.append((round(dx, 6), round(dy, 6)))
        return detector.TagSighting(5 if dx > 0 else 6, (0.0, 0.0), 0.0, ((0, 0),) * 4, 3.0, 1.0)

    monkeypatch.setattr(detector, "_sighting", fake)
    quad = [(10.0, 20.0), (20.0, 20.0), (20.0, 30.0), (10.0, 30.0)]
    j = detector.STEADY_SHIFT * 3.0
    assert not detector._steady(None, None, quad, 3.0, 5)          # 3 of 8 moved right: not steady
    assert len(moved) == 8 and {abs(m) for d in moved for m in d} == {0.0, round(j, 6)}
    monkeypatch.setattr(detector, "STEADY_MIN", 3)
    assert detector._steady(None, None, quad, 3.0, 5)

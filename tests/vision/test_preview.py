"""The text preview of a sighting: circles in their seen orientation, value, rotation, colours."""

from __future__ import annotations

from ardrone_gcs.vision.detector import TagSighting
from ardrone_gcs.vision.preview import GRID_H, preview_lines, preview_text


def _sighting(rot: str) -> TagSighting:
    pts = {  # A, B, C, D in picture coordinates (y down)
        "upright": ((40.0, 40.0), (60.0, 40.0), (40.0, 60.0), (60.0, 60.0)),
        "half-turn": ((60.0, 60.0), (40.0, 60.0), (60.0, 40.0), (40.0, 40.0)),
    }[rot]
    return TagSighting(value=7, center=(50.0, 50.0), rotation_deg=0.0 if rot == "upright" else 180.0,
                       circles=pts, radius_px=6.0, confidence=0.9, colours=("blue", "red", "gray"))


def _where(lines: list[str], code: str) -> tuple[int, int]:
    for row, line in enumerate(lines[:GRID_H]):
        if code in line:
            return row, line.index(code)
    raise AssertionError(code)


def test_upright_preview_has_black_top_left():
    """Upright: black top-left, blue (B) top-right, red (C) bottom-left, gray (D) bottom-right."""
    lines = preview_lines(_sighting("upright"))
    bk, bl, rd, gy = (_where(lines, c) for c in ("Bk", "Bl", "Rd", "Gy"))
    assert bk[0] == bl[0] < rd[0] == gy[0]
    assert bk[1] == rd[1] < bl[1] == gy[1]
    assert lines[GRID_H] == "tag 7  rot +0 deg  conf 0.90"
    assert lines[GRID_H + 1] == "B blue, C red, D gray"


def test_half_turn_preview_is_upside_down():
    """Turned by 180 deg on the picture, the black circle shows bottom-right."""
    lines = preview_lines(_sighting("half-turn"))
    bk, gy = _where(lines, "Bk"), _where(lines, "Gy")
    assert bk[0] > gy[0] and bk[1] > gy[1]
    assert "rot +180 deg" in lines[GRID_H]


def test_markup_preview_uses_rich_colours():
    """With markup=True the circles are Rich-markup coloured discs, and the text stays the same."""
    text = preview_text(_sighting("upright"), markup=True)
    assert "[bold white on blue]Bl[/]" in text and "[bold white on black]Bk[/]" in text
    assert text.splitlines()[-1] == "B blue, C red, D gray"

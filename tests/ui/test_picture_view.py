"""PictureView skips Textual's ANSI-to-truecolour filter on true-colour rows and keeps it on rows
with named colours (a tag's value over the picture): the lines rendered are the same as a
plain widget's, which goes through the filter everywhere."""

from __future__ import annotations

import numpy as np
import pytest
from rich.style import Style
from textual.app import App, ComposeResult
from textual.filter import ANSIToTruecolor
from textual.geometry import Region
from textual.strip import Strip
from textual.widget import Widget

from ardrone_gcs.ui.camera import PictureView
from ardrone_gcs.ui.picture import picture_strips

pytestmark = pytest.mark.ui

MARK = Style.parse("bold black on yellow")


class Plain(Widget):
    """The same strips through Textual's usual path (every line filter on every line)."""

    DEFAULT_CSS = "Plain { width: 100%; height: 1fr; }"

    def __init__(self) -> None:
        super().__init__()
        self.strips: list[Strip] = []

    def render_line(self, y: int) -> Strip:
        return self.strips[y] if y < len(self.strips) else Strip.blank(self.size.width)


class Two(App[None]):
    def compose(self) -> ComposeResult:
        yield PictureView()
        yield Plain()


def _picture() -> list[Strip]:
    rng = np.random.default_rng(3)
    bgr = rng.integers(0, 256, (24, 32, 3), dtype=np.uint8)
    return picture_strips(bgr, 16, 6, marks=[(5, 2, "42", MARK)])


async def test_picture_lines_are_the_same_as_through_the_filter():
    app = Two()
    async with app.run_test(size=(40, 20)) as pilot:
        view, plain = app.query_one(PictureView), app.query_one(Plain)
        strips = _picture()
        view.set_strips(strips)
        plain.strips = strips
        plain.refresh()
        await pilot.pause()
        assert any(isinstance(f, ANSIToTruecolor) for f in app.get_line_filters())
        assert not any(isinstance(f, ANSIToTruecolor) for f in view.get_line_filters())
        assert view._named_rows == {2}                       # only the row with the mark
        width, height = view.size
        assert width > 16 and height > 6            # padded rows and blank rows below
        for crop in (Region(0, 0, width, height), Region(0, 0, 16, 6), Region(3, 1, 20, 7)):
            ours = view.render_lines(crop)
            theirs = plain.render_lines(crop)
            assert [list(s) for s in ours] == [list(s) for s in theirs], crop
            # and Textual's own styles-cache path for the view itself
            assert [list(s) for s in ours] == [list(s) for s in Widget.render_lines(view, crop)]
        ours = view.render_lines(Region(0, 0, 16, 6))
        # the mark's named colours came out as true colour, as the filter makes them
        mark = [s for s in ours[2] if s.text == "4"][0]
        assert mark.style.color.triplet is not None and mark.style.bgcolor.triplet is not None


async def test_the_rows_named_by_the_caller_are_the_rows_found():
    app = Two()
    async with app.run_test(size=(40, 20)) as pilot:
        view = app.query_one(PictureView)
        strips = _picture()
        view.set_strips(strips)
        found = view._named_rows
        view.set_strips(strips, named_rows={2})
        assert view._named_rows == found == {2}


async def test_a_styled_view_goes_through_textuals_path():
    """With a border (any styling beyond the lines) the view leaves the lines to Textual."""
    app = Two()
    async with app.run_test(size=(40, 20)) as pilot:
        view = app.query_one(PictureView)
        view.styles.border = ("round", "red")
        view.set_strips(_picture())
        await pilot.pause()
        assert not view._plain()
        crop = Region(0, 0, *view.outer_size)
        lines = view.render_lines(crop)
        assert lines[0].text.startswith("╭")
        assert [list(s) for s in lines] == [list(s) for s in Widget.render_lines(view, crop)]


def _reference_strips(rgb: np.ndarray, cols: int, rows: int, marks) -> list[list[tuple]]:
    """The half-block picture cell by cell: each cell ``▀`` with the upper pixel's colour
    over the lower one's (5 bits a channel, the level's centre), runs of one style joined, a
    mark's characters over their cells."""
    def colour(px):
        r, g, b = (int(v) >> 3 for v in px)
        return f"#{r * 8 + 4:02x}{g * 8 + 4:02x}{b * 8 + 4:02x}"

    over = {}
    for col, row, text, style in marks:
        for i, ch in enumerate(text):
            if 0 <= row < rows and 0 <= col + i < cols:
                over[(row, col + i)] = (ch, style)
    lines = []
    for r in range(rows):
        cells = [over.get((r, c)) or ("▀", Style.parse(
            f"{colour(rgb[2 * r, c])} on {colour(rgb[2 * r + 1, c])}")) for c in range(cols)]
        line: list[tuple] = []
        for c, (ch, style) in enumerate(cells):
            if line and (r, c) not in over and (r, c - 1) not in over and line[-1][1] == style:
                line[-1] = (line[-1][0] + ch, style)
            else:
                line.append((ch, style))
        lines.append(line)
    return lines


def test_picture_strips_are_the_cells_of_the_picture():
    from ardrone_gcs.ui.picture import scaled

    rng = np.random.default_rng(7)
    for _ in range(25):
        h, w = int(rng.integers(2, 150)), int(rng.integers(2, 180))
        levels = int(rng.integers(1, 64))                 # few colours: long runs; many: short
        bgr = (rng.integers(0, 256, (h, w, 3)) // levels * levels).astype(np.uint8)
        cols, rows = int(rng.integers(1, 50)), int(rng.integers(1, 25))
        marks = [(int(rng.integers(-2, cols)), int(rng.integers(-1, rows + 1)),
                  str(int(rng.integers(0, 999))), MARK) for _ in range(int(rng.integers(0, 4)))]
        strips = picture_strips(bgr, cols, rows, marks)
        want = _reference_strips(scaled(bgr, cols, rows), cols, rows, marks)
        assert [[(s.text, s.style) for s in strip] for strip in strips] == want
        assert all(strip.cell_length == cols for strip in strips)

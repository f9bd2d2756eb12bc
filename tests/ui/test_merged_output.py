"""The main screen's partial updates write the same cells as Textual's own output, in fewer bytes.

Each frame of a flight (the real simulator in lockstep, a new camera picture at every poll at
120x40, operator keys between polls) is written twice: by ``MergedChopsUpdate.render_segments``
(a style in force goes on over the segments that share it) and by Textual's stock
``ChopsUpdate.render_segments`` for the same update. Both are played, frame after frame, on a
model terminal (cursor moves, style sequences and resets, newlines, characters by cell width),
and every cell, with the style sequences in force when it was written, must be the same.
"""

from __future__ import annotations

import re

import pytest
from rich.cells import cell_len
from rich.console import Console
from rich.segment import Segment
from rich.style import Style
from textual.strip import Strip

from ardrone_gcs.ui.app import GcsApp
from ardrone_gcs.ui.camera import CameraPanel
from ardrone_gcs.ui.textual_private import ChopsUpdate, MergedChopsUpdate, SparseCompositor

pytestmark = pytest.mark.ui

_TOKEN = re.compile(r"\x1b\[([0-9;?]*)([A-Za-z])|\x1b\]8;([^\x1b]*)\x1b\\|(\n)|(\r)|(.)", re.S)


class Terminal:
    """What a terminal shows after some output: per cell, its character and the style sequences
    (and hyperlink) in force when it was written. SGR sequences add up until a reset (ESC[0m)."""

    def __init__(self) -> None:
        self.cells: dict[tuple[int, int], tuple[str, tuple[str, ...], str]] = {}
        self.row = self.col = 0
        self.sgr: tuple[str, ...] = ()
        self.link = ""

    def play(self, data: str) -> None:
        for m in _TOKEN.finditer(data):
            params, final, link, newline, cr, char = m.groups()
            if final == "H":
                row, _, col = params.partition(";")
                self.row, self.col = int(row or 1) - 1, int(col or 1) - 1
            elif final == "m":
                self.sgr = () if params in ("", "0") else self.sgr + (params,)
            elif final is not None:
                continue                    # another control sequence: no cell changes
            elif link is not None:
                self.link = link.partition(";")[2]
            elif newline:
                self.row += 1
            elif cr:
                self.col = 0
            else:
                self.cells[(self.row, self.col)] = (char, self.sgr, self.link)
                self.col += cell_len(char)


def test_the_model_terminal_sees_a_missing_reset():
    """The comparison can fail: a style left in force colours the next cells."""
    red, plain = Style(color="red"), Style(bold=True)
    update = ChopsUpdate([{0: Strip([Segment("ab", red), Segment("cd", plain)]), 4: None}],
                         [(0, 0, 4)], [[4, 10]])
    stock = ChopsUpdate.render_segments
    ours, theirs, broken = Terminal(), Terminal(), Terminal()
    console = Console(color_system="truecolor", force_terminal=True)
    ours.play(MergedChopsUpdate.render_segments(update, console))
    theirs.play(stock(update, console))
    broken.play(stock(update, console).replace("\x1b[0m", "", 1))
    assert ours.cells == theirs.cells
    assert broken.cells != theirs.cells


async def test_each_frame_writes_textuals_cells(sim_runtime):
    app = GcsApp(sim_runtime, poll_s=3600.0)
    ours, theirs = Terminal(), Terminal()
    written = {"ours": 0, "theirs": 0, "frames": 0, "picture": 0}
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.pause()
        compositor = app.screen._compositor
        assert type(compositor) is SparseCompositor
        camera = app.query_one("#camera", CameraPanel)
        console = app.console

        def both() -> object:
            update = SparseCompositor.render_partial_update(compositor)
            if update is not None:
                assert type(update) is MergedChopsUpdate
                merged = update.render_segments(console)
                stock = ChopsUpdate.render_segments(update, console)
                ours.play(merged)
                theirs.play(stock)
                assert ours.cells == theirs.cells, f"frame {written['frames']} differs"
                written["ours"] += len(merged)
                written["theirs"] += len(stock)
                written["frames"] += 1
                rows = {y for y, _, _ in update.spans}
                if rows & set(range(camera.view.region.y, camera.view.region.bottom)):
                    written["picture"] += 1
            return update

        compositor.render_partial_update = both
        assert sim_runtime.start_autopilot()
        for i in range(30):
            sim_runtime.step(0.2)
            camera.governor.max_fps = camera.governor.fps = 1e6   # a picture at every poll
            app.poll()
            await pilot.pause()
            if i % 10 == 5:
                await pilot.press("w")             # a key's small frame between polls
                await pilot.pause()
            if i == 20:
                await pilot.press("question_mark")  # the help over the panels, and away
                await pilot.pause()
                await pilot.press("escape")
                await pilot.pause()
    assert written["frames"] >= 30 and written["picture"] >= 10
    assert len(ours.cells) > 2000                 # the frames covered most of the screen
    assert written["ours"] < 0.9 * written["theirs"], written

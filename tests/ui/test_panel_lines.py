"""A TextView draws the lines Textual's styles cache would (TextView.render_lines).

Through a flight (the real simulator in lockstep, at 120x40 with the camera and at 80x24), every
panel's and the status line's lines are compared, after each poll and key, with what Textual's
own ``Widget.render_lines`` gives for the same widget; a box with more than a border (padding
here) is left to Textual."""

from __future__ import annotations

import pytest
from textual.filter import ANSIToTruecolor
from textual.geometry import Region
from textual.widget import Widget

from ardrone_gcs.ui.app import GcsApp
from ardrone_gcs.ui.panel import Panel, TextView

pytestmark = pytest.mark.ui


def _same_as_textual(app: GcsApp) -> int:
    checked = 0
    for view in app.query(TextView):
        if not view.region:
            continue                                  # not shown (folded away, hidden)
        crop = Region(0, 0, *view.outer_size)
        ours = [list(strip) for strip in view.render_lines(crop)]
        theirs = [list(strip) for strip in Widget.render_lines(view, crop)]
        assert ours == theirs, f"{view.id or type(view).__name__} differs"
        checked += 1
    return checked


@pytest.mark.parametrize("size", [(120, 40), (80, 24)])
async def test_every_panel_line_is_textuals(sim_runtime, size):
    app = GcsApp(sim_runtime, poll_s=3600.0)
    async with app.run_test(size=size) as pilot:
        await pilot.pause()
        assert _same_as_textual(app) >= 9
        assert any(v._box_pieces() is not None and v._box_pieces().top is not None
                   for v in app.query(Panel))          # the fast path is the one compared
        status = app.query_one("#status", TextView)    # one row, no border: the fast path too
        assert status._box_pieces() is not None and status._box_pieces().top is None
        assert sim_runtime.start_autopilot()
        for i in range(16):
            sim_runtime.step(0.25)
            app.poll()
            await pilot.pause()
            if i == 5:
                await pilot.press("w")                 # manual: the autopilot panel's text
            if i == 9:
                await pilot.press("question_mark")     # the help over the panels
            if i == 11:
                await pilot.press("escape")
            await pilot.pause()
            assert _same_as_textual(app) >= 9
        # the usual filter (ANSI colours to truecolour) took the one-filter path
        boxes = [v._box_pieces() for v in app.query(Panel)]
        assert any(box is not None and box.styles and [type(f) for f in box.filters]
                   == [ANSIToTruecolor] for box in boxes)


async def test_a_box_with_padding_is_drawn_by_textual(fake_runtime):
    app = GcsApp(fake_runtime, poll_s=3600.0)
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.pause()
        panel = app.query_one("#telemetry", Panel)
        assert panel._box_pieces() is not None
        panel.styles.padding = (0, 1)
        await pilot.pause()
        assert panel._box_pieces() is None
        assert _same_as_textual(app) >= 9

"""Panels redraw what changed, at the resolution it is drawn (tags' pictures, the map)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from ardrone_gcs.runtime import Runtime
from ardrone_gcs.runtime.snapshot import SightingView
from ardrone_gcs.ui.canvas import Canvas, bounds_of
from ardrone_gcs.ui.map import MapPanel, _points
from ardrone_gcs.ui.tags import THUMB_EVERY_S, TagsPanel

PLAN = Path(__file__).resolve().parents[2] / "plans" / "square.yaml"


def _sighting(value: int, level: int) -> SightingView:
    crop = np.full((24, 24, 3), level, dtype=np.uint8)
    crop.flags.writeable = False
    return SightingView(value, 0.0, (0.0, 0.0), 1.0, 0.0, True, (), crop)


def test_a_tags_picture_is_redrawn_from_a_newer_crop_every_half_second():
    """Each sighting brings a new crop; the tag's picture follows it at THUMB_EVERY_S, and a
    tag seen for the first time is drawn at once."""
    panel = TagsPanel(id="tags")
    dark = panel._thumb(_sighting(7, 0), 4, now=10.0)
    light = _sighting(7, 250)
    assert panel._thumb(light, 4, now=10.0 + THUMB_EVERY_S / 2) is dark
    later = panel._thumb(light, 4, now=10.0 + THUMB_EVERY_S)
    assert later is not dark and later[0].spans != dark[0].spans
    other = panel._thumb(_sighting(8, 250), 4, now=10.0 + THUMB_EVERY_S)
    assert other[0].spans == later[0].spans           # another value: its own picture, now
    back = panel._thumb(_sighting(7, 0), 4, now=9.0)   # the clock went back (a replay's seek):
    assert back[0].spans == dark[0].spans               # drawn from the crop it is given


def test_the_map_is_redrawn_when_the_drone_leaves_its_cell_not_within_it():
    """In flight the estimate changes at every poll; the map's text only when it would look
    different (here: the drone's arrow moves to another cell)."""
    rt = Runtime.lockstep(plan=PLAN, seed=1)
    try:
        rt.step(1.0)
        rt.start_autopilot()
        rt.step(6.0)
        snap = rt.snapshot()
    finally:
        rt.close()
    assert snap.current is not None and snap.current.fix_age_s is not None
    panel = MapPanel(id="map")
    first = panel.render_snapshot(snap)
    canvas = Canvas(panel.inner_width, panel.inner_height, bounds_of(_points(snap)))
    c = snap.current
    step = next(d for d in (30.0, -30.0)       # 30 mm (3 of the old 10 mm steps), same cell
                if canvas.to_cell(c.x + d, c.y) == canvas.to_cell(c.x, c.y))
    nudged = dataclasses.replace(snap, current=dataclasses.replace(
        c, x=c.x + step, time_s=c.time_s + 0.2))
    assert panel.render_snapshot(nudged) is first
    moved = dataclasses.replace(snap, current=dataclasses.replace(snap.current, x=snap.current.x + 800.0))
    redrawn = panel.render_snapshot(moved)
    assert redrawn is not first and redrawn.plain != first.plain


def test_the_map_drawn_over_its_kept_layers_is_the_map_drawn_afresh():
    """The floor, the plan's line and the tags are kept between redraws; drawn over them, the
    trail, waypoints and drone give the very text a new panel draws (characters and styles)."""
    rt = Runtime.lockstep(plan=PLAN, seed=1)
    try:
        rt.step(1.0)
        rt.start_autopilot()
        snaps = []
        for _ in range(4):
            rt.step(3.0)
            snaps.append(rt.snapshot())
    finally:
        rt.close()
    kept = MapPanel(id="map")
    for snap in snaps:
        mine = kept.render_snapshot(snap)
        fresh = MapPanel(id="map2").render_snapshot(snap)
        assert (mine.plain, mine.spans) == (fresh.plain, fresh.spans)
    assert kept._layers is not None


def test_in_the_app_a_poll_with_nothing_new_does_not_redraw_the_map():
    """Through the app's own polls (Panel.show): the map's drawing runs once for two polls of
    the same state (the panel's own key and the base class's view key are distinct)."""
    import asyncio

    from ardrone_gcs.ui.app import GcsApp

    rt = Runtime.lockstep(plan=PLAN, seed=1)
    drawn = []
    original = MapPanel._draw

    def counted(self, snap, canvas):
        drawn.append(snap.time_s)
        return original(self, snap, canvas)

    try:
        rt.step(1.0)
        app = GcsApp(rt, poll_s=3600.0)

        async def run() -> None:
            async with app.run_test(size=(120, 40)) as pilot:
                await pilot.pause()
                MapPanel._draw = counted
                try:
                    app.refresh_panels(["map"])
                    app.refresh_panels(["map"])
                    await pilot.pause()
                finally:
                    MapPanel._draw = original
        asyncio.run(run())
    finally:
        rt.close()
    assert len(drawn) <= 1, drawn

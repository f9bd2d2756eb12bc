"""The layout at several terminal sizes: panels inside the screen, not overlapping, text fitting."""

from __future__ import annotations

import pytest

from ardrone_gcs.ui.app import GcsApp
from ardrone_gcs.ui.panel import Panel

pytestmark = pytest.mark.ui

#: panels whose every line must fit their width (the others may clip long free text)
STRICT = ("telemetry", "position", "waypoints", "checklist", "map", "status", "camera", "tags")


@pytest.mark.parametrize("size", [(80, 24), (100, 30), (200, 50)])
async def test_panels_fit_the_screen(fake_runtime, size):
    """No panel leaves the screen or overlaps another; their text fits their content box."""
    app = GcsApp(fake_runtime)
    async with app.run_test(size=size) as pilot:
        await pilot.press("p")
        for _ in range(60):
            app.runtime.step(0.2)
        app.refresh_panels()
        await pilot.pause()
        screen = app.screen.region
        panels = [p for p in app.query(Panel) if p.region.width and p.region.height]
        shown = {p.id for p in panels}
        # the camera has a column of its own from 120 columns on; narrower, it folds away (v)
        assert len(panels) == (10 if size[0] >= 120 else 9), shown
        assert ("camera" in shown) == (size[0] >= 120)
        for panel in panels:
            r = panel.region
            assert r.width > 0 and r.height > 0, panel.id
            assert screen.contains_region(r), (panel.id, r, screen)
            lines = panel.text.plain.split("\n")
            assert len(lines) <= panel.content_size.height, (panel.id, lines)
            if panel.id in STRICT:
                width = panel.content_size.width
                assert all(len(line) <= width for line in lines), (panel.id, width, lines)
        for i, a in enumerate(panels):
            for b in panels[i + 1:]:
                assert not a.region.overlaps(b.region), (a.id, b.id)


async def test_command_palette_offers_the_emergency(fake_runtime):
    """ctrl+p, 'EMERGENCY', enter: the same emergency as the space key."""
    from ardrone_gcs.messages import Action

    app = GcsApp(fake_runtime)
    link = fake_runtime.fake_link
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("t")
        for _ in range(20):
            app.runtime.step(0.1)
        await pilot.press("ctrl+p")
        await pilot.press(*"EMERGENCY")
        await pilot.pause(0.3)
        await pilot.press("enter")
        await pilot.pause()
        assert link.sent[-1].action is Action.EMERGENCY

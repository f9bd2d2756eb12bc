"""What keeps the TUI's frames small and its garbage collections short (issue 9: key to screen).

No timing here (benchmarks/ui_latency.py and benchmarks/tui_cost.py measure); these tests pin the
causes found by measuring: which panels a key repaints, that an unchanged panel is not repainted,
that screen changes leave no widgets behind, and how the collector is paced.
"""

from __future__ import annotations

import gc

import pytest

from ardrone_gcs.ui.app import FAST_PANELS, KEY_PANELS, SLOW_EVERY, GcsApp, PacedCollector
from ardrone_gcs.ui.panel import Panel

pytestmark = pytest.mark.ui


def _repaints(app: GcsApp) -> dict[str, int]:
    """Count repaints per panel id (its box or its text) from now on: the calls of Textual's
    ``Widget._set_dirty``, which both ``refresh`` and the panels' row repaint
    (``textual_private.repaint_rows``) go through."""
    counts: dict[str, int] = {}
    for panel in app.query(Panel):
        for widget in (panel, panel.body):
            def counted(*args, _id=panel.id, _dirty=widget._set_dirty, **kwargs):
                counts[_id] = counts.get(_id, 0) + 1
                return _dirty(*args, **kwargs)
            widget._set_dirty = counted
    return counts


async def test_a_repeated_manual_key_repaints_only_the_autopilot_panel(fake_runtime):
    app = GcsApp(fake_runtime, poll_s=3600.0)
    async with app.run_test(size=(200, 50)) as pilot:
        await pilot.pause()
        fake_runtime.step(0.5)                   # every panel has something new to show
        counts = _repaints(app)
        await pilot.press("w")                   # taking over: the status line and the log too
        assert "autopilot" in counts and set(counts) <= set(KEY_PANELS)
        assert "gaz +0.10" in app.query_one("#autopilot", Panel).text.plain
        fake_runtime.step(0.1)
        counts.clear()
        await pilot.press("w")                   # the same axis again: only the command grows
        assert set(counts) == {"autopilot"}
        assert "gaz +0.20" in app.query_one("#autopilot", Panel).text.plain


async def test_operator_keys_repaint_their_panels_and_the_poll_the_rest(fake_runtime):
    app = GcsApp(fake_runtime, poll_s=3600.0)
    async with app.run_test(size=(200, 50)) as pilot:
        await pilot.pause()
        fake_runtime.step(0.5)
        counts = _repaints(app)
        await pilot.press("space")
        assert set(counts) <= set(KEY_PANELS) and "events" in counts
        fake_runtime.step(0.5)
        for _ in range(SLOW_EVERY):              # one poll in SLOW_EVERY redraws every panel
            app.poll()                           # the checklist now shows the emergency bit
        assert "checklist" in counts
        assert "✗ emergency" in app.query_one("#checklist", Panel).text.plain


async def test_an_unchanged_panel_is_not_repainted(fake_runtime):
    """Assigning a border title repaints a widget even when it is the same title."""
    app = GcsApp(fake_runtime, poll_s=3600.0)
    async with app.run_test(size=(200, 50)) as pilot:
        await pilot.pause()
        app.poll()
        counts = _repaints(app)
        app.poll()                               # the same snapshot again: nothing changed
        assert counts.get("waypoints", 0) == 0 and counts.get("checklist", 0) == 0
        assert counts.get("map", 0) == 0


def _stray_widget_objects() -> tuple[int, int]:
    """Removed footer keys still alive, and line caches of widgets that no longer exist."""
    from textual.widget import Widget

    from ardrone_gcs.ui.textual_private import FooterKey, StylesCache, styles_cache_of

    gc.collect()
    objects = gc.get_objects()
    widgets = [o for o in objects if isinstance(o, Widget)]
    owned = {id(styles_cache_of(w)) for w in widgets}
    keys = sum(1 for w in widgets if isinstance(w, FooterKey) and not w.is_attached)
    caches = sum(1 for o in objects if isinstance(o, StylesCache) and id(o) not in owned)
    return keys, caches


async def test_screen_changes_leave_no_widgets_behind(fake_runtime):
    """Each screen opened (the help page was one) used to keep ~8 footer keys and their
    rendered lines alive; the help is now an overlay, the event log is a screen.

    Five rounds (20 before): with GcsFooter's watcher pruning taken out, 5 rounds leave 42
    removed keys alive (3 rounds: 21); with its cache clearing taken out, 68 stray caches
    (3 rounds: 30) against the bound of 4; both fixed: 0 and 0."""
    app = GcsApp(fake_runtime, poll_s=3600.0)
    async with app.run_test(size=(200, 50)) as pilot:
        await pilot.pause()
        for _ in range(5):
            await pilot.press("e")
            await pilot.pause()
            await pilot.press("escape")
            await pilot.pause()
            await pilot.press("question_mark")
            await pilot.pause()
            await pilot.press("question_mark")
            await pilot.pause()
        await pilot.pause(0.2)
        keys, caches = _stray_widget_objects()
        assert keys == 0
        assert caches <= 4


def test_paced_collector_turns_off_automatic_full_collections_and_restores_them():
    before = gc.get_threshold()
    collector = PacedCollector()
    collector.collect()                          # before start: nothing (and no error)
    collector.start()
    try:
        assert gc.get_threshold()[:2] == before[:2]
        assert gc.get_threshold()[2] >= 1 << 30
        assert gc.get_freeze_count() > 0
        junk = []
        junk.append(junk)                        # a reference cycle only a collection frees
        del junk
        for _ in range(collector.every):
            collector.collect()                  # a full collection every ``every`` calls
        assert gc.get_count()[2] == 0
        frozen = gc.get_freeze_count()
        kept = [[i] for i in range(1000)]        # made after start: young until ``settle``
        collector.settle()
        assert gc.get_freeze_count() >= frozen + 1000
        del kept
    finally:
        collector.stop()
    assert gc.get_threshold() == before
    assert gc.get_freeze_count() == 0
    collector.stop()                             # twice: harmless


async def test_the_app_paces_the_collector_while_it_runs(fake_runtime):
    before = gc.get_threshold()
    app = GcsApp(fake_runtime, poll_s=0.05)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()                      # the collector starts at mount
        assert gc.get_threshold()[2] >= 1 << 30
    assert gc.get_threshold() == before


async def test_between_full_polls_only_the_fast_panels_are_redrawn(fake_runtime):
    """Status, alerts, autopilot, telemetry and the camera every poll (5 a second); the other
    panels (map, position, plan, checklist, tags, events) every SLOW_EVERY-th one."""
    app = GcsApp(fake_runtime, poll_s=3600.0)
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.pause()
        shown = []
        for panel in app.query(Panel):
            def counted(snap, _id=panel.id, _show=panel.show):
                shown.append(_id)
                return _show(snap)
            panel.show = counted
        for _ in range(SLOW_EVERY):
            fake_runtime.step(0.1)
            app.poll()
        assert {"telemetry", "camera"} <= set(FAST_PANELS)
        slow = [p.id for p in app.query(Panel) if p.id not in FAST_PANELS]
        assert {"map", "position", "tags", "events"} <= set(slow)
        assert all(shown.count(i) == 1 for i in slow)
        assert all(shown.count(i) == SLOW_EVERY for i in FAST_PANELS)

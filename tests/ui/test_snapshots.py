"""Snapshot pictures of the layout at fixed terminal sizes (deterministic: lockstep placeholder parts)."""

from __future__ import annotations

import pytest

from ardrone_gcs.ui.app import GcsApp

pytestmark = pytest.mark.ui


def flying(seconds: float):
    """A run_before that starts the autopilot and advances the lockstep runtime ``seconds``."""
    async def run_before(pilot) -> None:
        app = pilot.app
        await pilot.press("p")
        for _ in range(int(seconds * 10)):
            app.runtime.step(0.1)
        app.refresh_panels()
        await pilot.pause()
    return run_before


def test_landed_80x24(snap_compare, fake_runtime):
    """On the ground, ready: every panel fits 80x24 without overflow."""
    assert snap_compare(GcsApp(fake_runtime), terminal_size=(80, 24))


def test_flying_80x24(snap_compare, fake_runtime):
    """Mid-plan at 80x24: reached waypoint ticked, current highlighted, trail on the map."""
    assert snap_compare(GcsApp(fake_runtime), terminal_size=(80, 24), run_before=flying(12.0))


def test_flying_200x50(snap_compare, fake_runtime):
    """Mid-plan at 200x50: the wide layout (bigger map, detailed checklist, longer log)."""
    assert snap_compare(GcsApp(fake_runtime), terminal_size=(200, 50), run_before=flying(12.0))


def test_emergency_80x24(snap_compare, fake_runtime):
    """After the emergency key in flight: the red banner, autopilot off."""
    async def run_before(pilot) -> None:
        await flying(6.0)(pilot)
        await pilot.press("space")
        pilot.app.runtime.step(0.2)
        pilot.app.refresh_panels()
        await pilot.pause()
    assert snap_compare(GcsApp(fake_runtime), terminal_size=(80, 24), run_before=run_before)


def test_help_80x24(snap_compare, fake_runtime):
    """The help page lists every key and fits 80x24."""
    assert snap_compare(GcsApp(fake_runtime), terminal_size=(80, 24), press=["question_mark"])


def test_flying_120x40_camera(snap_compare, fake_runtime):
    """Mid-plan at 120x40: the camera column (at least 44x18 cells of picture), the tag ringed
    and labelled on it, the tags panel with the tag's picture."""
    async def run_before(pilot) -> None:
        await flying(12.0)(pilot)
        for _ in range(30):                  # over a tag: the fake sees one within 250 mm
            if pilot.app.runtime.snapshot().sightings and \
                    pilot.app.runtime.snapshot().sightings[0].age_s < 0.2:
                break
            pilot.app.runtime.step(0.1)
        pilot.app.refresh_panels()
        await pilot.pause()
    assert snap_compare(GcsApp(fake_runtime), terminal_size=(120, 40), run_before=run_before)


def test_camera_unfolded_80x24(snap_compare, fake_runtime):
    """At 80x24 the camera folds away; v shows it in place of the map."""
    async def run_before(pilot) -> None:
        await flying(6.0)(pilot)
        await pilot.press("v")
        pilot.app.refresh_panels()
        await pilot.pause()
    assert snap_compare(GcsApp(fake_runtime), terminal_size=(80, 24), run_before=run_before)

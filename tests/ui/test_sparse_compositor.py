"""The main screen's SparseCompositor writes the same frames as Textual's own partial update.

Each frame of a flight (the real simulator in lockstep, the camera panel showing at 120x40, and
operator keys between polls) is rendered by the SparseCompositor and then, from the same changed
regions, by Textual's stock ``Compositor.render_partial_update``; what each writes to the
terminal (every non-empty piece inside the frame's spans, with its position and styles) must be
the same. The test reads the compositor's ``_dirty_regions`` (Textual's private name, checked
for the Textual range of ui/textual_private.py).
"""

from __future__ import annotations

import pytest

from ardrone_gcs.ui.app import GcsApp
from ardrone_gcs.ui.camera import CameraPanel
from ardrone_gcs.ui.textual_private import Compositor, SparseCompositor

pytestmark = pytest.mark.ui


def _writes(update) -> list[tuple[int, int, tuple]]:
    """What a ChopsUpdate writes: (row, column, segments) per non-empty piece, in order (the
    same selection and cropping as ``ChopsUpdate.render_segments``)."""
    if update is None:
        return []
    out = []
    for y, x1, x2 in update.spans:
        for end, (x, strip) in zip(update.chop_ends[y], update.chops[y].items()):
            if strip is None or x > x2 or end <= x1:
                continue
            if not (x2 > x >= x1 and end <= x2):
                strip = strip.crop(0, min(end, x2) - x)
            if strip.cell_length:
                out.append((y, x, tuple((s.text, s.style) for s in strip)))
    return out


async def test_the_sparse_update_writes_what_textuals_own_writes(sim_runtime):
    app = GcsApp(sim_runtime, poll_s=3600.0)
    frames: list[tuple[list, list]] = []
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.pause()
        compositor = app.screen._compositor
        assert type(compositor) is SparseCompositor

        def both() -> object:
            regions = set(compositor._dirty_regions)
            sparse = SparseCompositor.render_partial_update(compositor)
            compositor._dirty_regions.update(regions)
            stock = Compositor.render_partial_update(compositor)
            frames.append((_writes(sparse), _writes(stock)))
            return sparse

        compositor.render_partial_update = both
        assert sim_runtime.start_autopilot()
        camera = app.query_one("#camera", CameraPanel)
        for i in range(30):
            sim_runtime.step(0.2)
            camera.governor.max_fps = camera.governor.fps = 1e6   # a picture at every poll
            if i % 3 == 0:           # the camera's top row and its picture's rows change: the
                camera.set_title(f"Camera {i}")   # panel behind the picture is not rendered
            app.poll()
            await pilot.pause()
            if i % 10 == 5:
                await pilot.press("w")             # a key's small frame between polls
                await pilot.pause()
        assert camera.drawn >= 10
        picture_rows = set(range(camera.view.region.y, camera.view.region.bottom))
        telemetry = app.query_one("#telemetry").region
    assert len(frames) >= 30
    assert sum(1 for sparse, _ in frames if {y for y, _, _ in sparse} & picture_rows) >= 10
    # a panel's changed rows reach the screen (textual_private.repaint_rows) and are written
    assert sum(1 for sparse, _ in frames
               if any(telemetry.y < y < telemetry.bottom - 1
                      and telemetry.x <= x < telemetry.right for y, x, _ in sparse)) >= 10
    for n, (sparse, stock) in enumerate(frames):
        assert sparse == stock, f"frame {n} differs"


async def test_only_the_main_screen_gets_it_and_full_updates_are_textuals(fake_runtime):
    app = GcsApp(fake_runtime, poll_s=3600.0)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        main = app.screen
        assert type(main._compositor) is SparseCompositor
        await pilot.press("e")                      # the event log: a screen of its own
        await pilot.pause()
        assert app.screen is not main and type(app.screen._compositor) is Compositor
        assert SparseCompositor.render_full_update is Compositor.render_full_update


async def test_frames_leave_no_reference_cycles(sim_runtime):
    """A one-piece ``Strip.divide`` keeps the strip in its own cache (a cycle only a full
    collection frees: ~1,500 objects a second in the live station); the sparse update makes
    none, so flying frames with a new picture each leave (almost) nothing for the collector."""
    import gc

    app = GcsApp(sim_runtime, poll_s=3600.0)
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.pause()
        app._collector.every = 10 ** 9                # no paced collection in between
        assert sim_runtime.start_autopilot()
        camera = app.query_one("#camera", CameraPanel)
        camera.governor.max_fps = camera.governor.fps = 1e6
        for _ in range(5):
            sim_runtime.step(0.2)
            app.poll()
            await pilot.pause()
        gc.collect()
        drawn = camera.drawn
        for _ in range(20):
            sim_runtime.step(0.2)
            app.poll()
            await pilot.pause()
        left = gc.collect()
        assert camera.drawn - drawn >= 15
    assert left < 100, f"{left} objects in reference cycles after 20 frames"

"""Helpers of the UI tests: read a panel's text, step the lockstep runtime and redraw."""

from __future__ import annotations


def text(app, panel_id: str) -> str:
    """The plain text a panel shows."""
    return app.query_one(f"#{panel_id}").text.plain


async def step(app, pilot, seconds: float, dt: float) -> None:
    """Advance the app's lockstep runtime by ``seconds`` in steps of ``dt``, then redraw every
    panel (by their ids: a plain ``refresh_panels()`` counts as a poll and draws the slow panels
    only every ``SLOW_EVERY``-th, so what it drew depended on how many timer polls had run)."""
    from ardrone_gcs.ui.panel import Panel

    t = 0.0
    while t < seconds - 1e-9:
        app.runtime.step(dt)
        t += dt
    app.refresh_panels([p.id for p in app.query(Panel) if p.id])
    await pilot.pause()

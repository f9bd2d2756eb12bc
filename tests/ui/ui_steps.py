"""Helpers of the UI tests: read a panel's text, step the lockstep runtime and redraw."""

from __future__ import annotations


def text(app, panel_id: str) -> str:
    """The plain text a panel shows."""
    return app.query_one(f"#{panel_id}").text.plain


async def step(app, pilot, seconds: float, dt: float) -> None:
    """Advance the app's lockstep runtime by ``seconds`` in steps of ``dt``, then redraw."""
    t = 0.0
    while t < seconds - 1e-9:
        app.runtime.step(dt)
        t += dt
    app.refresh_panels()
    await pilot.pause()

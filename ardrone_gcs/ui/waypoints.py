"""WaypointPanel: the plan's queue, reached ones ticked, current and next highlighted."""

from __future__ import annotations

from rich.text import Text

from ardrone_gcs.runtime.snapshot import Snapshot
from ardrone_gcs.ui.panel import Panel

_MARKS = {"reached": ("✓", "green"), "current": ("▶", "bold black on cyan"),
          "next": ("›", "bold cyan"), "pending": (" ", "")}


class WaypointPanel(Panel):
    """The waypoints, scrolled so that the current one stays in view."""

    TITLE = "Waypoints"

    def view_key(self, snap: Snapshot) -> object:
        return ("plan", snap.plan)

    def render_snapshot(self, snap: Snapshot) -> Text:
        t = Text(no_wrap=True, overflow="crop")
        plan = snap.plan
        if plan is None:
            t.append("no plan: press o to load one", "yellow")
            return t
        self.set_title(f"Plan {plan.name}")
        rows = self.inner_height
        wps = plan.waypoints
        focus = plan.current if plan.current is not None else len(wps)
        first = max(0, min(focus - 1, len(wps) - rows))
        shown = wps[first:first + rows]
        for i, wp in enumerate(shown):
            mark, style = _MARKS[wp.status]
            z = "" if wp.z is None else f" z{wp.z:.0f}"
            t.append(f"{mark}{wp.index + 1:2d} ({wp.x:.0f},{wp.y:.0f}){z}", style)
            if i < len(shown) - 1:
                t.append("\n")
        if plan.current is None and wps:
            t.append("\n" if shown else "")
            t.append("plan done", "bold green")
        return t

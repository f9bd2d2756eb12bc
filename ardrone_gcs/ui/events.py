"""EventPanel: the last events of the log (state changes, warnings, errors), newest at the bottom."""

from __future__ import annotations

from rich.text import Text

from ardrone_gcs.runtime.snapshot import Snapshot
from ardrone_gcs.ui.panel import Panel

_STYLES = {"info": "", "warning": "yellow", "error": "bold red"}


class EventPanel(Panel):
    """As many of the newest events as fit."""

    TITLE = "Events"

    def render_snapshot(self, snap: Snapshot) -> Text:
        t = Text(no_wrap=True, overflow="crop")
        shown = snap.events[-self.inner_height:]
        for i, e in enumerate(shown):
            t.append(f"{e.time_s:7.1f} ", "dim")
            t.append(e.text, _STYLES.get(e.level, ""))
            if i < len(shown) - 1:
                t.append("\n")
        return t

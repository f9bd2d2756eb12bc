"""EventPanel: the last events of the log (state changes, warnings, errors), newest at the bottom."""

from __future__ import annotations

from rich.text import Text

from ardrone_gcs.runtime.snapshot import Event, Snapshot
from ardrone_gcs.ui.panel import Panel

_STYLES = {"info": "", "warning": "yellow", "error": "bold red"}


class EventPanel(Panel):
    """As many of the newest events as fit."""

    TITLE = "Events"

    def view_key(self, snap: Snapshot) -> object:
        events = snap.events
        return (len(events), events[-1] if events else None)

    def render_snapshot(self, snap: Snapshot) -> Text:
        return event_lines(snap.events[-self.inner_height:])


def event_lines(events: tuple[Event, ...]) -> Text:
    """Events as lines of Rich Text: time, then the text in its level's colour."""
    t = Text(no_wrap=True, overflow="crop")
    for i, e in enumerate(events):
        t.append(f"{e.time_s:7.1f} ", "dim")
        t.append(e.text, _STYLES.get(e.level, ""))
        if i < len(events) - 1:
            t.append("\n")
    return t

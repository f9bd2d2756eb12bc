"""ChecklistPanel: the pre-flight checklist the autopilot's start respects."""

from __future__ import annotations

from rich.text import Text

from ardrone_gcs.runtime.snapshot import Snapshot
from ardrone_gcs.ui.panel import Panel

_SHORT = {"battery": "bat", "emergency clear": "emg", "navdata flowing": "nav",
          "video flowing": "vid", "tag in view": "tag", "plan valid": "plan",
          "table valid": "tbl", "settings applied": "set", "camera calibrated": "cam"}


class ChecklistPanel(Panel):
    """✓/✗ per item; short names when narrow, details when there is room."""

    TITLE = "Pre-flight"

    def view_key(self, snap: Snapshot) -> object:
        return (snap.checklist, snap.ready)

    def render_snapshot(self, snap: Snapshot) -> Text:
        t = Text(no_wrap=True, overflow="crop")
        self.set_title("Pre-flight: READY" if snap.ready else "Pre-flight")
        wide = self.inner_height >= len(snap.checklist)
        col = 0
        for i, item in enumerate(snap.checklist):
            if item.deferred:                   # holds for the start, checked later: no tick
                mark, style = "◌", "yellow"
            else:
                mark, style = ("✓", "green") if item.ok else ("✗", "bold red")
            if wide:
                line = Text(f"{mark} {item.name}: ", style)
                line.append(item.detail, "dim")
                line.truncate(self.inner_width)
                t.append_text(line)
                if i < len(snap.checklist) - 1:
                    t.append("\n")
            else:
                word = f"{mark}{_SHORT.get(item.name, item.name)} "
                if col + len(word) > self.inner_width + 1 and col:
                    t.append("\n")
                    col = 0
                t.append(word, style)
                col += len(word)
        return t

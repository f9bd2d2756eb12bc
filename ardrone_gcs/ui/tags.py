"""TagsPanel: the tags seen lately, with value, rotation, age and their ASCII previews."""

from __future__ import annotations

from rich.errors import MarkupError
from rich.text import Text

from ardrone_gcs.runtime.snapshot import Snapshot
from ardrone_gcs.ui.panel import Panel


class TagsPanel(Panel):
    """Newest sighting first; previews side by side while they fit."""

    TITLE = "Tags seen"

    def render_snapshot(self, snap: Snapshot) -> Text:
        t = Text(no_wrap=True, overflow="crop")
        if not snap.sightings:
            t.append("no tag seen yet", "dim")
            return t
        # one line per distinct value (newest first), then the newest previews that fit
        seen: dict[int, object] = {}
        for s in snap.sightings:
            seen.setdefault(s.value, s)
        rows = self.inner_height
        heads = list(seen.values())
        room_for_preview = rows - min(len(heads), 2)
        newest = snap.sightings[0]
        lines_used = 0
        for s in heads[: max(1, rows if room_for_preview < 3 else 2)]:
            style = "bold green" if s.known and s.age_s < 1 else "green" if s.known else "bold red"
            t.append(f"#{s.value:<3d} rot {s.rotation_deg:+6.1f}° {s.age_s:4.1f}s", style)
            if not s.known:
                t.append(" ?", "bold red")
            lines_used += 1
            if lines_used < rows:
                t.append("\n")
        preview = list(newest.preview)
        if len(preview) > rows - lines_used:          # short of room: drop the grid's blank rows
            preview = [line for line in preview if line.strip()]
        if room_for_preview >= 2 and preview:
            for i, line in enumerate(preview[: rows - lines_used]):
                try:
                    part = Text.from_markup(line)
                except MarkupError:
                    part = Text(line)
                part.truncate(self.inner_width)
                t.append_text(part)
                if lines_used + i + 1 < rows:
                    t.append("\n")
        return t

"""TagsPanel: the tags seen lately, each as its picture (cut out of the camera's) and its reading."""

from __future__ import annotations

import numpy as np
from rich.text import Text

from ardrone_gcs.runtime.snapshot import SightingView, Snapshot
from ardrone_gcs.ui.panel import Panel
from ardrone_gcs.ui.picture import picture_strips

#: rows of a tag's picture (its width is twice that: square pixels)
CROP_ROWS = 4
#: a tag's picture is redrawn from a newer crop at most this often (seconds of the runtime's
#: clock): each sighting brings a new crop, ~0.3 ms to draw, and a tag in view is seen at
#: every picture; its reading (value, age, rotation) is redrawn at every poll
THUMB_EVERY_S = 0.5


#: the last crops drawn (id -> (crop, rows, lines)): a sighting's crop is one read-only array
#: shown at every poll while the tag is listed; drawing it is ~0.3 ms
_DRAWN: dict[int, tuple[np.ndarray, int, list[Text]]] = {}
_DRAWN_MAX = 16


def crop_lines(crop: np.ndarray | None, rows: int) -> list[Text]:
    """A tag's crop as ``rows`` lines of ``2 rows`` half-block cells (blank when there is none);
    the lines of a crop already drawn are reused: copy a line before changing it."""
    cols = 2 * rows
    if crop is None or crop.ndim != 3 or min(crop.shape[:2]) < 2:
        return [Text(" " * cols) for _ in range(rows)]
    hit = _DRAWN.get(id(crop))
    if hit is not None and hit[0] is crop and hit[1] == rows and not crop.flags.writeable:
        return hit[2]
    lines = _draw_crop(crop, rows, cols)
    if not crop.flags.writeable:          # (a writeable array could change under the same id)
        if len(_DRAWN) >= _DRAWN_MAX:
            _DRAWN.pop(next(iter(_DRAWN)))
        _DRAWN[id(crop)] = (crop, rows, lines)
    return lines


def _draw_crop(crop: np.ndarray, rows: int, cols: int) -> list[Text]:
    lines = []
    for strip in picture_strips(crop, cols, rows):
        line = Text()
        for seg in strip:
            line.append(seg.text, seg.style)
        lines.append(line)
    return lines


class TagsPanel(Panel):
    """Newest value first: its picture, value, whether the table knows it, age, rotation, colours."""

    TITLE = "Tags seen"

    def __init__(self, *, id: str | None = None) -> None:
        super().__init__(id=id)
        #: per tag value: (runtime time drawn, rows, the picture's lines)
        self._thumbs: dict[int, tuple[float, int, list[Text]]] = {}

    def _thumb(self, s: SightingView, rows: int, now: float) -> list[Text]:
        """The tag's picture: the one drawn less than ``THUMB_EVERY_S`` ago, else its crop's."""
        hit = self._thumbs.get(s.value)
        if hit is not None and hit[1] == rows and 0.0 <= now - hit[0] < THUMB_EVERY_S:
            return hit[2]
        lines = crop_lines(s.crop, rows)
        if len(self._thumbs) >= _DRAWN_MAX and s.value not in self._thumbs:
            self._thumbs.pop(next(iter(self._thumbs)))
        self._thumbs[s.value] = (now, rows, lines)
        return lines

    def render_snapshot(self, snap: Snapshot) -> Text:
        t = Text(no_wrap=True, overflow="crop")
        if not snap.sightings:
            t.append("no tag seen yet" if _airborne(snap) else "no tag seen yet:\n"
                     "checked after take-off", "dim")
            return t
        seen: dict[int, SightingView] = {}
        for s in snap.sightings:
            seen.setdefault(s.value, s)
        rows = self.inner_height
        pic = max(1, min(CROP_ROWS, rows))
        width = self.inner_width
        lines: list[Text] = []
        for s in seen.values():
            if len(lines) + pic > rows and lines:
                break
            style = "bold green" if s.known and s.age_s < 1 else "green" if s.known else "bold red"
            colours = [f"{k} {c}" for k, c in zip("BCD", s.colours)]
            words = [Text(f"#{s.value:<2d} {s.age_s:4.1f}s rot {s.rotation_deg:+.0f}°", style),
                     Text("in table" if s.known else "NOT in table", "" if s.known else "bold red"),
                     Text(" ".join(colours[:2]), "dim"), Text(" ".join(colours[2:]), "dim")]
            if width < 2 * pic + 8:              # too narrow for the picture: words only
                lines.append(words[0])
                continue
            for i, line in enumerate(self._thumb(s, pic, snap.time_s)):
                row = line.copy()
                if i < len(words):
                    row.append(" ")
                    row.append_text(words[i])
                lines.append(row)
        # always ``rows`` lines: a text whose height changes costs a layout pass of the whole
        # screen (tags come and go several times a second in flight)
        lines = (lines + [Text()] * rows)[:rows]
        for i, line in enumerate(lines):
            line.truncate(width)
            t.append_text(line)
            if i < rows - 1:
                t.append("\n")
        return t


def _airborne(snap: Snapshot) -> bool:
    nav = snap.navdata
    return nav is not None and nav.control_state in ("FLYING", "HOVERING", "TRANS_GOTOFIX",
                                                     "TRANS_TAKEOFF", "TRANS_LANDING")

"""TextLines: a Rich Text cut into lines of Segments, each line rendered only when it changed.

``TextView.update`` needs a panel's Text as one list of Segments per line: what
``Segment.split_lines(text.render(console))`` gives. Rich renders the whole Text at each call
(every span's style looked up and combined, a Segment per style run, then the runs cut at the
newlines): ~0.5 ms for the map's or the tags' text, ~0.3 ms for the telemetry's, at each
change, although a poll changes two or three lines of each panel. ``TextLines.render`` finds
each line's characters and the spans over them, reuses the last render's line where both are
the same, and renders the others the way ``Text.render`` does: a segment between consecutive
span boundaries, styled by the text's style combined with the spans over it in their order
(``Style.combine``; styles looked up with ``console.get_style`` as Rich does, each name once).
``tests/ui/test_text_lines.py`` compares it with Rich's own on random texts and on the
panels' texts through a flight. A Text whose spans reach outside it is left to Rich.
"""

from __future__ import annotations

from bisect import bisect_right
from typing import Any

from rich.segment import Segment
from rich.style import Style
from rich.text import Text

__all__ = ["TextLines", "rich_lines"]


def rich_lines(text: Text, console: Any) -> list[list[Segment]]:
    """Rich's own lines of ``text`` (the reference ``TextLines`` is checked against): one list of
    Segments per line, an empty line after a final newline, at least one line."""
    lines = list(Segment.split_lines(text.render(console)))
    if text.plain.endswith("\n") or not lines:
        lines.append([])
    return lines


class TextLines:
    """The lines of the Texts given to ``render`` in turn, each line kept until it changes."""

    def __init__(self) -> None:
        self._keys: list[object] = []
        self._lines: list[list[Segment]] = []
        self._base: object = None
        self._console: Any = None
        self._styles: dict[object, Style] = {}            # a span's style -> Rich's Style
        self._combined: dict[tuple[object, ...], Style] = {}   # styles in force -> combined

    def render(self, text: Text, console: Any) -> list[list[Segment]]:
        """``rich_lines(text, console)``, with the lines equal to the last render's reused (the
        same list objects)."""
        plain = text.plain
        spans = text.spans
        size = len(plain)
        if any(not 0 <= span.start <= span.end <= size for span in spans):
            self._keys = []                     # (outside the text: Rich's own handling)
            self._lines = rich_lines(text, console)
            return self._lines
        if console is not self._console or text.style != self._base:
            self._console, self._base = console, text.style
            self._styles.clear()
            self._combined.clear()
            self._keys = []
        pieces = plain.split("\n")
        starts = []
        at = 0
        for piece in pieces:
            starts.append(at)
            at += len(piece) + 1
        # per line: the spans over it (positions relative to the line, clipped to it), in order
        on_line: list[list[tuple[int, int, object]]] = [[] for _ in pieces]
        if spans:
            for span in spans:
                start, end, style = span
                first = bisect_right(starts, start) - 1
                if start == end:                # an empty span still ends a Rich segment
                    rel = start - starts[first]
                    if 0 < rel < len(pieces[first]):
                        on_line[first].append((rel, rel, style))
                    continue
                line = first
                while line < len(pieces) and starts[line] < end:
                    ls = starts[line]
                    le = ls + len(pieces[line])
                    if start < le:
                        on_line[line].append((max(start, ls) - ls, min(end, le) - ls, style))
                    line += 1
        old_keys, old_lines = self._keys, self._lines
        keys: list[object] = []
        lines: list[list[Segment]] = []
        for n, piece in enumerate(pieces):
            key = (piece, tuple(on_line[n])) if spans else piece
            if n < len(old_keys) and old_keys[n] == key:
                lines.append(old_lines[n])
            else:
                lines.append(self._line(piece, on_line[n]) if spans
                             else [Segment(piece)] if piece else [])
            keys.append(key)
        if not spans and plain == "":
            lines = [[Segment("")]]             # (Rich: the empty text's one empty segment)
            keys = [None]
        self._keys, self._lines = keys, lines
        return lines

    def _line(self, piece: str, spans: list[tuple[int, int, object]]) -> list[Segment]:
        """One line's segments: a segment between consecutive span boundaries, in the text's
        style combined with the styles of the spans over it (``Text.render``)."""
        if not piece:
            return []
        points = {0, len(piece)}
        for start, end, _ in spans:
            points.add(start)
            points.add(end)
        cuts = sorted(points)
        out = []
        combined = self._combined
        for a, b in zip(cuts, cuts[1:]):
            key = tuple(style for start, end, style in spans if start <= a < end)
            style = combined.get(key)
            if style is None:
                style = combined[key] = Style.combine(
                    [self._style(self._base), *(self._style(s) for s in key)])
            out.append(Segment(piece[a:b], style))
        return out

    def _style(self, name: object) -> Style:
        """``console.get_style(name, default=Style.null())``, as ``Text.render`` looks it up."""
        style = self._styles.get(name)
        if style is None:
            style = self._styles[name] = self._console.get_style(name, default=Style.null())
        return style

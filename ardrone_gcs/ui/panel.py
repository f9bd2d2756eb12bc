"""Panel: the base of every snapshot widget (a box whose text redraws only when it changes)."""

from __future__ import annotations

from rich.text import Text
from textual.app import ComposeResult
from textual.containers import Container
from textual.widgets import Static

from ardrone_gcs.runtime.snapshot import Snapshot


class Panel(Container):
    """A bordered box showing one part of a Snapshot; subclasses implement ``render_snapshot``.

    The box (border, title, the blank rows below the text) and the text are two widgets: a new
    text repaints only its own rows (``body``, as tall as the text), not the whole box. At 200x50
    the position box is 26 rows for 9 rows of text; Textual repaints every row of a widget that
    changes, ~0.1 ms a row, ten times a second.
    """

    TITLE = ""

    def __init__(self, *, id: str | None = None) -> None:
        super().__init__(id=id, classes="panel")
        self.border_title = self._title = self.TITLE
        self.body = Static("", classes="panel-body")
        self._last: str | None = None
        self._rows = 0
        self.snapshot: Snapshot | None = None
        self.text = Text()              # what the panel shows now (tests read ``text.plain``)

    def compose(self) -> ComposeResult:
        yield self.body

    def show(self, snap: Snapshot) -> None:
        """Redraw from ``snap`` (no-op when nothing visible changed)."""
        self.snapshot = snap
        text = self.render_snapshot(snap)
        self.text = text
        key = text.plain + "|" + repr(text.spans)
        if key != self._last:
            self._last = key
            rows = text.plain.count("\n")
            # a layout pass of the whole screen only when the text's height changes
            self.body.update(text, layout=rows != self._rows)
            self._rows = rows

    def set_title(self, title: str) -> None:
        """Change the border title; only a real change repaints the box (any assignment would)."""
        if title != self._title:
            self._title = self.border_title = title

    def on_resize(self) -> None:
        if self.snapshot is not None:
            self._last = None
            self.show(self.snapshot)

    def render_snapshot(self, snap: Snapshot) -> Text:
        raise NotImplementedError

    @property
    def inner_width(self) -> int:
        """Columns available for content (at least 10 before the first layout)."""
        return max(10, self.content_size.width or 24)

    @property
    def inner_height(self) -> int:
        """Rows available for content (at least 3 before the first layout)."""
        return max(3, self.content_size.height or 6)


def fmt(value: float | None, spec: str = ".0f", none: str = "-") -> str:
    """A number formatted with ``spec``, or ``none`` for None / NaN / infinity."""
    if value is None or value != value or value in (float("inf"), float("-inf")):
        return none
    return format(value, spec)

"""Panel: the base of every snapshot widget (a box whose text redraws only when it changes)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

from rich.segment import Segment
from rich.style import Style
from rich.text import Text
from textual.color import Color
from textual.filter import ANSIToTruecolor, LineFilter
from textual.geometry import Region, Size
from textual.strip import Strip
from textual.widget import Widget

from ardrone_gcs.runtime.snapshot import Snapshot
from ardrone_gcs.ui.text_lines import TextLines
from ardrone_gcs.ui.textual_private import repaint_rows


def repaint_changed_rows(widget: Widget, old: Sequence[object], new: Sequence[object],
                         *, identity: bool = False, left: int | None = None) -> list[int]:
    """Mark dirty the rows of ``widget`` whose line differs between ``old`` and ``new`` (of one
    length): Textual then re-renders those rows only. Returns them. ``identity``: a line
    differs when it is another object (``TextLines`` keeps each unchanged line's object; a
    line rendered again has other characters or spans). ``left``: the widget's outer left
    edge in content coordinates when the caller knows it (else from ``content_offset``).

    A row is marked over the widget's whole width, its border cells too: a row of the content
    only is narrower than the widget's piece of the screen line, which Textual's output then
    crops (a new Strip per changed row, ~3 % of the main thread in flight) to write the
    content without the two border cells."""
    rows = [y for y, (a, b) in enumerate(zip(old, new)) if (a is not b if identity else a != b)]
    if rows:
        if left is None:
            left = -widget.content_offset.x        # (the regions are content-relative)
        width = widget.outer_size.width
        repaint_rows(widget, [Region(left, y, width, 1) for y in rows])
    return rows


class _Box(NamedTuple):
    """What Textual draws around a TextView's lines (``TextView._box_pieces``)."""

    top: Strip | None                 # the top border row (None: no border)
    bottom: Strip | None
    left: Segment | None              # the border cell left of each line
    right: Segment | None
    filters: list[LineFilter]
    background: Color
    #: with one ANSIToTruecolor filter (the usual case): a text style -> its final style (the
    #: widget's style added, the filter's truecolour), and the filtered border cells
    styles: dict[Style | None, Style | None]
    sides: list[Segment]


class TextView(Widget):
    """A panel's text as one Strip per line (Textual's line API), without wrapping.

    What ``Static`` does with the same Rich ``Text`` costs ~0.2 ms a line at each change (its
    Content conversion, style resolution and wrapping); here the Text is cut into lines of
    segments as Rich renders it (``TextLines``: only the lines whose characters or spans
    changed are rendered again), and each line is cropped to the width, under the widget's
    own style (colour and background from the stylesheet). Measured mid-flight at 120x40: the
    telemetry panel's 8 lines 1.9 ms -> ~0.2 ms per change (benchmarks/tui_cost.py).
    """

    DEFAULT_CSS = "TextView { width: 100%; height: auto; }"

    def __init__(self, *, id: str | None = None, classes: str | None = None) -> None:
        super().__init__(id=id, classes=classes)
        self.text = Text()
        self._text_lines = TextLines()
        self._lines: list[list[Segment]] = [[]]
        self._strips: list[Strip | None] = []      # per line, None: to render (lazily)
        self._width = -1
        self._base: Style | None = None
        #: the box around the lines as Textual draws it (see ``render_lines``): key, pieces
        self._box: tuple[object, _Box | None] | None = None
        #: row -> (the text's line of segments, None for a blank row; the final line)
        self._final: dict[int, tuple[list[Segment] | None, Strip]] = {}

    def update(self, text: Text, *, layout: bool = False) -> None:
        """Show ``text``; ``layout`` when its number of lines changed (the box's height).

        Only the lines that changed are repainted: Textual re-renders (styles, filters) each
        dirty line of a widget, so a panel whose numbers change on two of its eight lines
        costs two lines, not eight."""
        self.text = text
        old = self._lines
        # Rich's lines of the text (text_lines.rich_lines), only the changed ones rendered
        lines = self._text_lines.render(text, self.app.console)
        self._lines = lines
        if layout or len(lines) != len(old) or len(self._strips) != len(lines):
            self._strips = [None] * len(lines)
            self.refresh(layout=layout)
            return
        box = self._box[1] if self._box is not None else None
        # a plain box has no padding: its content starts after the border cell, if any
        left = None if box is None else -1 if box.left is not None else 0
        for y in repaint_changed_rows(self, old, lines, identity=True, left=left):
            self._strips[y] = None

    def get_content_height(self, container: Size, viewport: Size, width: int) -> int:
        return len(self._lines)

    def get_content_width(self, container: Size, viewport: Size) -> int:
        return max((Segment.get_line_length(line) for line in self._lines), default=0)

    def notify_style_update(self) -> None:
        self._base = None                    # a new colour or background from the stylesheet
        self._box = None
        super().notify_style_update()

    def _box_pieces(self) -> _Box | None:
        """The pieces Textual draws around the lines (top and bottom border rows, the left and
        right border cells, the line filters), taken from Textual's own rendering once per
        size, title and style; None when the box has more than a border (padding, outline,
        tint, opacity, hatch, a border on some sides only, a border on a box too small for
        one): Textual then draws every line. A box without a border may have any size (the
        one-row status line and alert banner: Textual's styles cache took ~1 ms a poll for
        the status line's one row)."""
        size = self.outer_size
        styles = self.styles
        # (a stylesheet change resets the box in notify_style_update; a style set in code
        # changes the key)
        key = (size, self.border_title, self.border_subtitle, styles.border, styles.padding,
               styles.outline, styles.tint, styles.opacity, styles.text_opacity,
               styles.background, styles.color)
        if self._box is not None and self._box[0] == key:
            return self._box[1]
        self._final.clear()
        box = None
        edges = [edge for edge, _ in styles.border]
        width, height = size
        if (not any(styles.padding) and not any(edge for edge, _ in styles.outline)
                and not styles.tint.a and self.opacity == 1.0 and styles.text_opacity == 1.0
                and not (styles.has_rule("hatch") and styles.hatch != "none")
                and not self.BLANK and width >= 1 and height >= 1
                and (not any(edges) or (all(edges) and width >= 3 and height >= 3))):
            filters = list(self.get_line_filters())
            background = self.background_colors[1]
            if all(edges):
                top, probe = Widget.render_lines(self, Region(0, 0, width, 2))
                bottom = Widget.render_lines(self, Region(0, height - 1, width, 1))[0]
                segments = list(probe)
                box = _Box(top, bottom, segments[0], segments[-1], filters, background, {}, [])
            else:
                box = _Box(None, None, None, None, filters, background, {}, [])
        self._box = (key, box)
        return box

    def render_lines(self, crop: Region) -> list[Strip]:
        """Textual's lines for the widget, without its styles cache for a plain box.

        Textual's styles cache re-draws each changed line with the box's border, padding and
        effects, and works out the widget's colours at each call (~0.1 ms a call and ~0.07 ms a
        line in the live station, for the ~50 panel lines that change a second). A box with a
        border and nothing else (every panel; the status line: no border at all) gets its
        border pieces from Textual once (``_box_pieces``) and each line is the left cell, the
        text's line and the right cell under the same filters, as Textual makes it
        (``tests/ui/test_panel_lines.py`` compares every panel's lines with Textual's own),
        built as one list of segments and one Strip.
        """
        box = self._box_pieces()
        if box is None or (self.auto_links and self.hover_style.link_id
                           and "@click" in self.hover_style.meta):
            return super().render_lines(crop)           # (a link under the mouse: Textual's)
        width, height = self.outer_size
        top, bottom, left, right = box.top, box.bottom, box.left, box.right   # all or none
        bordered = top is not None
        inner = width - 2 if bordered else width
        out: list[Strip] = []
        for y in crop.line_range:
            if top is not None and y == 0:
                out.append(top)
                continue
            if bottom is not None and y == height - 1:
                out.append(bottom)
                continue
            row = y - 1 if bordered else y
            self._fresh(inner)
            lines = self._lines
            segments = lines[row] if row < len(lines) else None
            kept = self._final.get(row)
            if kept is not None and kept[0] is segments and segments is not None:
                out.append(kept[1])                 # (the same line object: TextLines keeps it)
                continue
            length = -1 if segments is None else Segment.get_line_length(segments)
            if segments is not None and length <= inner:
                # what Strip(line).adjust_cell_length(inner).apply_style(base), the border
                # cells and Strip.apply_filter give, built as one list and one Strip (each
                # Strip makes seven caches: four Strips a changed line were ~5 % of the main
                # thread in flight)
                base = self._base
                filters = box.filters
                if len(filters) == 1 and type(filters[0]) is ANSIToTruecolor:
                    final = Strip(self._truecolour_row(segments, length, inner, box), width)
                else:
                    if base:
                        styled = [Segment(text, None if control else base + style, control)
                                  for text, style, control in segments]
                    else:
                        styled = list(segments)
                    if length < inner:
                        styled.append(Segment(" " * (inner - length), base if base else None))
                    pieces = [left, *styled, right] if left is not None and right is not None \
                        else styled
                    for line_filter in filters:
                        pieces = line_filter.apply(pieces, box.background)
                    final = Strip(pieces, width)
            else:                                   # a blank row, a line cropped: Strip's own
                line = self._line(row, inner)
                final = Strip([left, *line, right], width) if left is not None and right is not None \
                    else line
                for line_filter in box.filters:
                    final = final.apply_filter(line_filter, box.background)
            self._final[row] = (segments, final)
            out.append(final)
        if crop.column_span != (0, width):
            x1, x2 = crop.column_span
            out = [strip.crop(x1, x2) for strip in out]
        return out

    def _truecolour_row(self, segments: list[Segment], length: int, inner: int,
                        box: _Box) -> list[Segment]:
        """A row's final segments under one ANSIToTruecolor filter: each text segment in its
        style plus the widget's (``Segment.apply_style``), then the filter's truecolour style
        (``ANSIToTruecolor.apply``: no control codes), each style worked out once per box.
        The padding is a segment without a style before the widget's (so that of ``None``)."""
        styles = box.styles
        line_filter = box.filters[0]
        assert isinstance(line_filter, ANSIToTruecolor)
        out: list[Segment] = []
        append = out.append
        if box.left is not None and box.right is not None:
            if not box.sides:
                box.sides.extend(line_filter.apply([box.left, box.right], box.background))
            append(box.sides[0])
        for text, style, control in segments:
            if control:                           # (no style, and the filter drops the code)
                append(Segment(text, None, None))
                continue
            try:
                final = styles[style]
            except KeyError:
                final = styles[style] = self._final_style(style, line_filter, box)
            append(Segment(text, final, None))
        if length < inner:
            try:
                final = styles[None]
            except KeyError:
                final = styles[None] = self._final_style(None, line_filter, box)
            append(Segment(" " * (inner - length), final))
        if box.sides:
            append(box.sides[1])
        return out

    def _final_style(self, style: Style | None, line_filter: ANSIToTruecolor,
                     box: _Box) -> Style | None:
        base = self._base
        if base:
            style = base + style
        return None if style is None else line_filter.truecolor_style(
            style, box.background.rich_color)

    def render_line(self, y: int) -> Strip:
        return self._line(y, self.size.width)

    def _fresh(self, width: int) -> None:
        """The widget's own style looked up again after a change of style or width, and the
        lines drawn before it forgotten."""
        if self._base is None or width != self._width or len(self._strips) != len(self._lines):
            self._base = self.rich_style
            self._width = width
            self._strips = [None] * len(self._lines)
            self._final.clear()
            if self._box is not None and self._box[1] is not None:
                self._box[1].styles.clear()       # (they hold the widget's style)

    def _line(self, y: int, width: int) -> Strip:
        """``render_line`` at the content width ``width`` (looked up once per call of
        ``render_lines``: ``size`` is worked out from the region at each access)."""
        self._fresh(width)
        base = self._base if self._base is not None else self.rich_style
        if y >= len(self._lines):
            return Strip.blank(width, base)
        strip = self._strips[y]
        if strip is None:
            strip = self._strips[y] = Strip(self._lines[y]).adjust_cell_length(width) \
                .apply_style(base)
        return strip


class Panel(TextView):
    """A bordered box showing one part of a Snapshot; subclasses implement ``render_snapshot``.

    The box draws its own text (it is a ``TextView``; ``body`` is the panel itself): a new text
    repaints only the lines that changed, and the box is one widget, not a box around a text.
    Textual's compositor renders every widget over the rows of each frame's update (at 120x40
    the camera changes most rows at each picture), so each widget less is a cost less per
    frame. Panels with children (the camera) lay them out under their text.
    """

    TITLE = ""

    def __init__(self, *, id: str | None = None) -> None:
        super().__init__(id=id, classes="panel")
        self.border_title = self._title = self.TITLE
        self.body: TextView = self              # the text is drawn by the box itself
        self._last: Text | None = None
        self._view_key: object = None           # view_key of the text shown (None: none)
        self._rows = 0
        self.snapshot: Snapshot | None = None
        self.text = Text()              # what the panel shows now (tests read ``text.plain``)

    def show(self, snap: Snapshot) -> None:
        """Redraw from ``snap`` (no-op when nothing visible changed)."""
        self.snapshot = snap
        key = self.view_key(snap)
        if key is not None:
            key = (key, self.inner_width, self.inner_height)
            if key == self._view_key and self._last is not None:
                return                          # the same inputs: the same text, not rebuilt
        self._view_key = key
        text = self.render_snapshot(snap)
        self.text = text
        if text != self._last:                  # the same characters and spans: nothing to draw
            self._last = text
            rows = text.plain.count("\n")
            # a layout pass of the whole screen only when the text's height changes
            self.update(text, layout=rows != self._rows)
            self._rows = rows

    def set_title(self, title: str) -> None:
        """Change the border title; only a real change repaints the box (any assignment would)."""
        if title != self._title:
            self._title = self.border_title = title

    def on_resize(self) -> None:
        if self.snapshot is not None:
            self._last = None
            self._view_key = None
            self.show(self.snapshot)

    def render_snapshot(self, snap: Snapshot) -> Text:
        raise NotImplementedError

    def view_key(self, snap: Snapshot) -> object:
        """What ``render_snapshot`` reads of ``snap``, for a panel whose text changes seldom
        (the checklist in flight, the plan between waypoints): an equal key at the same size
        skips the rebuild (~0.1-0.5 ms a poll each). None (the default): always rebuilt."""
        return None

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

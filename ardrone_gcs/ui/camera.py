"""CameraPanel: the live camera picture in half-blocks, with the tags found drawn over it.

The picture is a widget of its own (``PictureView``, Textual's line API: one Strip per row), so
that a new picture repaints its rows and nothing else, and the panel draws at its own pace
(``FrameGovernor``): at most ``max_fps`` and never faster than pictures arrive, halved while the
event loop lags behind its polls (a busy terminal), back up once it keeps up again.
"""

from __future__ import annotations

import math
from typing import Iterable

import cv2
import numpy as np
from rich.style import Style
from rich.text import Text
from textual.app import ComposeResult
from textual.filter import ANSIToTruecolor, LineFilter
from textual.geometry import Region
from textual.strip import Strip
from textual.style import Style as TextualStyle
from textual.widget import Widget

from ardrone_gcs.runtime.snapshot import CameraView, Snapshot
from ardrone_gcs.ui.panel import Panel, repaint_changed_rows
from ardrone_gcs.ui.picture import fit, picture_strips, scaled

#: pictures drawn per second at most (the video runs at 15 fps; the UI polls 10 times a second)
CAMERA_MAX_FPS = 5.0
#: the slowest the governor goes when the terminal lags
CAMERA_MIN_FPS = 1.0
#: a poll later than this behind its schedule counts as lag (seconds)
LAG_S = 0.05

_KNOWN = Style.parse("bold black on yellow")
_UNKNOWN = Style.parse("bold white on red")
_RING_KNOWN = (255, 230, 0)
_RING_UNKNOWN = (255, 40, 40)


class FrameGovernor:
    """When to draw the next picture: at most ``max_fps``, slower while the loop lags."""

    def __init__(self, max_fps: float = CAMERA_MAX_FPS, min_fps: float = CAMERA_MIN_FPS) -> None:
        self.max_fps = max_fps
        self.min_fps = min_fps
        self.fps = max_fps
        self._last = -math.inf
        self._calm_since: float | None = None

    def lagged(self, now: float, lag_s: float) -> None:
        """Tell how late the last poll ran; halves the rate on lag, doubles it after 2 s calm."""
        if lag_s > LAG_S:
            self.fps = max(self.min_fps, self.fps / 2)
            self._calm_since = None
        elif self._calm_since is None:
            self._calm_since = now
        elif now - self._calm_since >= 2.0 and self.fps < self.max_fps:
            self.fps = min(self.max_fps, self.fps * 2)
            self._calm_since = now

    def due(self, now: float) -> bool:
        """True (and the time noted) when a picture may be drawn now."""
        if now - self._last >= 1.0 / self.fps - 1e-3:
            self._last = now
            return True
        return False


class PictureView(Widget):
    """Shows a list of Strips (one per row), repainted only when a new picture is set.

    A picture's cells are in true colour already, so Textual's ANSI-to-truecolour line filter
    is not run over them: it rebuilt every segment of every new picture (~400 segments, 1.5-3
    ms a picture, more than drawing it). Only the rows with a cell in a named colour (a tag's
    value over the picture: ``bold black on yellow``) go through it, in ``render_line``.

    The view has no border, padding, tint or opacity, so what Textual's styles cache does to
    each of its lines comes down to padding it to the width with the background; ``render_lines``
    does that itself (~22 new rows a picture, each ~0.05 ms less of the live station's main
    thread) and leaves any other styling to Textual (``tests/ui/test_picture_view.py``: the
    same lines as Textual's own path).
    """

    DEFAULT_CSS = "PictureView { width: 100%; height: 1fr; }"

    def __init__(self) -> None:
        super().__init__(classes="picture")
        self.strips: list[Strip] = []
        self._named_rows: frozenset[int] = frozenset()   # rows with a style in named colours
        self._pad: tuple[Style, list[LineFilter]] | None = None    # (padding style, filters)

    def set_strips(self, strips: list[Strip], named_rows: Iterable[int] | None = None) -> None:
        """Show ``strips``; repaints only the rows that differ from the picture shown (the
        blank rows below a picture are not repainted at all). ``named_rows``: the rows with a
        style in named colours when the caller knows them (else each strip is looked at)."""
        old, self.strips = self.strips, strips
        self._named_rows = frozenset(
            named_rows if named_rows is not None
            else (y for y, strip in enumerate(strips) if _has_named_colour(strip)))
        if len(old) != len(strips):
            self.refresh()
            return
        repaint_changed_rows(self, old, strips)

    @property
    def text(self) -> str:
        """The characters shown (the picture's cells are ``▀``; tag values over them)."""
        return "\n".join(strip.text for strip in self.strips)

    def get_line_filters(self) -> list[LineFilter]:
        return [f for f in super().get_line_filters() if not isinstance(f, ANSIToTruecolor)]

    def notify_style_update(self) -> None:
        self._pad = None                    # a new background, theme or filter set
        super().notify_style_update()

    def _plain(self) -> bool:
        """Nothing for Textual's styles cache to draw but the lines themselves: no border,
        padding, outline, tint, opacity or hatch."""
        styles = self.styles
        return (not any(styles.gutter) and not any(edge for edge, _ in styles.outline)
                and not styles.tint.a and self.opacity == 1.0 and styles.text_opacity == 1.0
                and not (styles.has_rule("hatch") and styles.hatch != "none") and not self.BLANK)

    def render_lines(self, crop: Region) -> list[Strip]:
        if not self._plain():
            return super().render_lines(crop)
        if self._pad is None:
            base, background = self.background_colors
            # what Textual's styles cache pads a line with: the view's background over
            # its parent's
            self._pad = (TextualStyle(background=base + background).rich_style,
                         list(self.get_line_filters()))
        pad, filters = self._pad
        filter_background = self.background_colors[1] if filters else None
        width = self.size.width
        out = []
        for y in crop.line_range:
            strip = self.render_line(y).adjust_cell_length(width, pad)
            if filter_background is not None:          # (None: no filters)
                for line_filter in filters:
                    strip = strip.apply_filter(line_filter, filter_background)
            out.append(strip)
        if crop.column_span != (0, width):
            x1, x2 = crop.column_span
            out = [strip.crop(x1, x2) for strip in out]
        return out

    def render_line(self, y: int) -> Strip:
        if y >= len(self.strips):
            return Strip.blank(self.size.width)
        strip = self.strips[y]
        if y in self._named_rows:
            background = self.background_colors[1]
            for line_filter in super().get_line_filters():
                if isinstance(line_filter, ANSIToTruecolor):
                    strip = strip.apply_filter(line_filter, background)
        return strip


def _has_named_colour(strip: Strip) -> bool:
    """Whether a segment of ``strip`` has a colour that is not true colour (a named one)."""
    for segment in strip:
        style = segment.style
        if style is not None and (
                (style.color is not None and style.color.triplet is None)
                or (style.bgcolor is not None and style.bgcolor.triplet is None)):
            return True
    return False


class CameraPanel(Panel):
    """The camera picture, the tags found in it, and a caption: which camera, its rate, age."""

    TITLE = "Camera"
    #: the picture under the caption (the panel's own first line of text)
    DEFAULT_CSS = "CameraPanel PictureView { margin: 1 0 0 0; }"

    def __init__(self, *, id: str | None = None) -> None:
        super().__init__(id=id)
        self.view = PictureView()
        self.governor = FrameGovernor()
        self._stamp: float | None = None
        self._shape: tuple[int, int] = (0, 0)
        self.drawn = 0                      # pictures drawn so far (tests, benchmarks)
        self.clock = 0.0                    # the app's monotonic time of the last poll

    def compose(self) -> ComposeResult:
        yield self.view                         # under the caption (the panel's own text)

    def render_snapshot(self, snap: Snapshot) -> Text:
        cam = snap.camera
        t = Text(no_wrap=True, overflow="crop")
        if cam is None:
            t.append("no camera", "dim")
            return t
        t.append(cam.channel, "bold cyan")
        t.append(f" {snap.link.video_fps:4.1f}fps", "")
        if cam.frame is None:
            t.append("  no picture yet", "yellow")
        elif cam.age_s is not None and cam.age_s > 1.0:
            t.append(f"  {cam.age_s:.1f}s old", "bold yellow")
        if cam.channel == "front":
            t.append("  c: bottom", "dim")
        elif cam.marks:
            t.append("  " + " ".join(f"#{m.value}" for m in cam.marks), "bold yellow")
        else:
            t.append("  no tag", "dim")
        return t

    def show(self, snap: Snapshot) -> None:
        super().show(snap)
        cam = snap.camera
        if cam is None or cam.frame is None:
            if self.view.strips:
                self._stamp = None
                self.view.set_strips([])
            return
        size = self.view.size
        shape = (size.width, size.height)
        if not size.width or not size.height:       # folded away (or not laid out yet)
            return
        if cam.stamp == self._stamp and shape == self._shape:
            return
        if shape == self._shape and not self.governor.due(self.clock):
            return
        self._stamp, self._shape = cam.stamp, shape
        cols, rows = fit(cam.frame.shape, size.width, size.height)
        if cols <= 0:
            return
        strips, marked = draw_marked(cam, cols, rows)
        self.view.set_strips(strips, named_rows=marked)
        self.drawn += 1

    def on_resize(self) -> None:
        self._shape = (0, 0)
        super().on_resize()


def draw(cam: CameraView, cols: int, rows: int) -> list[Strip]:
    """The camera picture at ``cols`` x ``rows`` cells with rings around the circles found and
    each tag's value at its centre (yellow: in the table, red: unknown)."""
    return draw_marked(cam, cols, rows)[0]


def draw_marked(cam: CameraView, cols: int, rows: int) -> tuple[list[Strip], set[int]]:
    """``draw``'s picture and the rows with a tag's value over them (in named colours)."""
    frame = cam.frame
    if frame is None:                       # (the panel draws a picture only when it has one)
        return [], set()
    h, w = frame.shape[:2]
    rgb = np.ascontiguousarray(scaled(frame, cols, rows))
    sx, sy = cols / w, 2 * rows / h
    marks = []
    for m in cam.marks:
        ring = _RING_KNOWN if m.known else _RING_UNKNOWN
        radius = int(round(m.radius_px * sx)) + 1      # around the circle, not over it
        for u, v in m.circles:
            cv2.circle(rgb, (int(u * sx), int(v * sy)), radius, ring, 1)
        label = str(m.value)
        col = int(m.center[0] * sx) - len(label) // 2
        row = int(m.center[1] * sy) // 2
        marks.append((max(0, min(cols - len(label), col)), max(0, min(rows - 1, row)), label,
                      _KNOWN if m.known else _UNKNOWN))
    return picture_strips(frame, cols, rows, marks, rgb=rgb), {row for _, row, _, _ in marks}

"""Canvas: a braille-dot drawing surface with glyph overlays, rendered to Rich Text (pure)."""

from __future__ import annotations

import math

import numpy as np
from rich.text import Span, Text

#: bit of each braille dot, indexed [row][column] within a 2x4 cell (Unicode U+2800 layout)
_DOT_BITS = ((0x01, 0x08), (0x02, 0x10), (0x04, 0x20), (0x40, 0x80))
_BIT_TABLE = np.array(_DOT_BITS, dtype=np.int64)
_ARROWS = "↑↗→↘↓↙←↖"


def heading_arrow(yaw_deg: float) -> str:
    """An arrow for a heading (0 = +Y up the page, clockwise positive)."""
    return _ARROWS[int(round((yaw_deg % 360.0) / 45.0)) % 8]


class Canvas:
    """``width`` x ``height`` character cells showing a world rectangle with square dots.

    Each cell has 2x4 dots in layers (later layers win the colour) and may carry a glyph that
    replaces the dots. World: x right, y up; mm.
    """

    def __init__(self, width: int, height: int,
                 bounds: tuple[float, float, float, float]) -> None:
        self.width = max(1, width)
        self.height = max(1, height)
        x0, y0, x1, y1 = bounds
        dots_w, dots_h = 2 * self.width, 4 * self.height
        span_x = max(x1 - x0, 1.0)
        span_y = max(y1 - y0, 1.0)
        self.scale = min((dots_w - 1) / span_x, (dots_h - 1) / span_y)   # dots per mm
        # centre the world rectangle in the dot grid
        self.ox = x0 - ((dots_w - 1) / self.scale - span_x) / 2.0
        self.oy = y0 - ((dots_h - 1) / self.scale - span_y) / 2.0
        self._dots: dict[tuple[int, int], tuple[int, str]] = {}
        self._glyphs: dict[tuple[int, int], tuple[str, str]] = {}
        self._shaded: set[tuple[int, int]] = set()
        self.shade_style = "on grey19"

    def copy(self) -> "Canvas":
        """Another canvas with the same frame and what has been drawn so far."""
        other = Canvas.__new__(Canvas)
        other.__dict__.update(self.__dict__)
        other._dots = dict(self._dots)
        other._glyphs = dict(self._glyphs)
        other._shaded = set(self._shaded)
        return other

    def to_dot(self, x: float, y: float) -> tuple[int, int]:
        """World (x, y) in mm -> dot (column, row), row 0 at the top."""
        col = int(round((x - self.ox) * self.scale))
        row = int(round((4 * self.height - 1) - (y - self.oy) * self.scale))
        return col, row

    def to_cell(self, x: float, y: float) -> tuple[int, int]:
        """World (x, y) -> character cell (column, row)."""
        col, row = self.to_dot(x, y)
        return col // 2, row // 4

    def dot(self, x: float, y: float, style: str) -> None:
        """Set the dot nearest the world point (ignored outside the canvas)."""
        col, row = self.to_dot(x, y)
        self._set(col, row, style)

    def _set(self, col: int, row: int, style: str) -> None:
        if not (0 <= col < 2 * self.width and 0 <= row < 4 * self.height):
            return
        key = (col // 2, row // 4)
        bits, _ = self._dots.get(key, (0, style))
        self._dots[key] = (bits | _DOT_BITS[row % 4][col % 2], style)

    def line(self, a: tuple[float, float], b: tuple[float, float], style: str) -> None:
        """A dotted straight line between two world points."""
        c0, r0 = self.to_dot(*a)
        c1, r1 = self.to_dot(*b)
        n = max(abs(c1 - c0), abs(r1 - r0), 1)
        for i in range(n + 1):
            self._set(round(c0 + (c1 - c0) * i / n), round(r0 + (r1 - r0) * i / n), style)

    def polyline(self, points: list[tuple[float, float]] | tuple[tuple[float, float], ...],
                 style: str) -> None:
        """Consecutive points joined by lines: the dots ``line`` sets for each pair, computed
        for all pairs at once (a map's 600-point trail: ~1.5 ms -> ~0.2 ms a redraw). Pairs
        with a non-finite end are skipped."""
        if len(points) == 1:
            self.dot(*points[0], style)
            return
        if len(points) < 2:
            return
        pts = np.asarray(points, dtype=np.float64)
        # to_dot, for every point (numpy rounds half to even, as round() does)
        fc = np.round((pts[:, 0] - self.ox) * self.scale)
        fr = np.round((4 * self.height - 1) - (pts[:, 1] - self.oy) * self.scale)
        ok = np.isfinite(fc) & np.isfinite(fr)
        pair = ok[:-1] & ok[1:]
        if not pair.any():
            return
        fc = np.where(ok, fc, 0.0).astype(np.int64)
        fr = np.where(ok, fr, 0.0).astype(np.int64)
        c0, c1, r0, r1 = fc[:-1][pair], fc[1:][pair], fr[:-1][pair], fr[1:][pair]
        dc, dr = c1 - c0, r1 - r0
        n = np.maximum(np.maximum(np.abs(dc), np.abs(dr)), 1)
        counts = n + 1
        seg = np.repeat(np.arange(len(n)), counts)
        i = np.arange(int(counts.sum())) - np.repeat(np.cumsum(counts) - counts, counts)
        # line(): round(c0 + (c1 - c0) * i / n), the product in integers, then true division
        cols = np.round(c0[seg] + (dc[seg] * i) / n[seg]).astype(np.int64)
        rows = np.round(r0[seg] + (dr[seg] * i) / n[seg]).astype(np.int64)
        inside = (cols >= 0) & (cols < 2 * self.width) & (rows >= 0) & (rows < 4 * self.height)
        cols, rows = cols[inside], rows[inside]
        cells = (rows // 4) * self.width + cols // 2
        acc = np.zeros(self.width * self.height, dtype=np.int64)
        np.bitwise_or.at(acc, cells, _BIT_TABLE[rows % 4, cols % 2])
        dots = self._dots
        for cell in np.flatnonzero(acc).tolist():
            key = (cell % self.width, cell // self.width)
            bits, _ = dots.get(key, (0, style))
            dots[key] = (bits | int(acc[cell]), style)

    def glyph(self, x: float, y: float, char: str, style: str) -> None:
        """Put one character at the cell of a world point (replaces the dots there)."""
        col, row = self.to_cell(x, y)
        if 0 <= col < self.width and 0 <= row < self.height:
            self._glyphs[(col, row)] = (char[:1], style)

    def shade_disc(self, x: float, y: float, radius: float) -> None:
        """Give the cells whose centre lies within ``radius`` mm of (x, y) a background."""
        c0, r0 = self.to_cell(x - radius, y + radius)
        c1, r1 = self.to_cell(x + radius, y - radius)
        for row in range(max(0, r0), min(self.height, r1 + 1)):
            for col in range(max(0, c0), min(self.width, c1 + 1)):
                cx = self.ox + (2 * col + 0.5) / self.scale
                cy = self.oy + ((4 * self.height - 1) - (4 * row + 1.5)) / self.scale
                if (cx - x) ** 2 + (cy - y) ** 2 <= radius ** 2:
                    self._shaded.add((col, row))

    def render(self) -> Text:
        """The canvas as Rich Text, ``height`` lines of ``width`` cells (runs of one style joined).

        Built as one string and its spans (what ``Text.append`` of each run gives, without its
        per-call checks: the map redraws a few times a second)."""
        parts: list[str] = []
        spans: list[Span] = []
        pos = 0
        glyphs, dots, shaded = self._glyphs, self._dots, self._shaded
        shade = self.shade_style
        for row in range(self.height):
            run: list[str] = []
            run_style = ""
            for col in range(self.width):
                key = (col, row)
                if key in glyphs:
                    char, style = glyphs[key]
                elif key in dots:
                    bits, style = dots[key]
                    char = chr(0x2800 + bits)
                else:
                    char, style = " ", ""
                if key in shaded:
                    style = f"{style} {shade}".strip()
                if style != run_style and run:
                    chunk = "".join(run)
                    if run_style:
                        spans.append(Span(pos, pos + len(chunk), run_style))
                    parts.append(chunk)
                    pos += len(chunk)
                    run = []
                run_style = style
                run.append(char)
            if run:
                chunk = "".join(run)
                if run_style:
                    spans.append(Span(pos, pos + len(chunk), run_style))
                parts.append(chunk)
                pos += len(chunk)
            if row < self.height - 1:
                parts.append("\n")
                pos += 1
        return Text("".join(parts), no_wrap=True, overflow="crop", spans=spans)


def bounds_of(points: list[tuple[float, float]], margin: float = 300.0,
              minimum: float = 1000.0) -> tuple[float, float, float, float]:
    """A world rectangle around ``points`` with a margin (at least ``minimum`` mm wide)."""
    if not points:
        return (-minimum / 2, -minimum / 2, minimum / 2, minimum / 2)
    xs = [p[0] for p in points if math.isfinite(p[0])]
    ys = [p[1] for p in points if math.isfinite(p[1])]
    if not xs or not ys:
        return (-minimum / 2, -minimum / 2, minimum / 2, minimum / 2)
    x0, x1, y0, y1 = min(xs), max(xs), min(ys), max(ys)
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    half_w = max((x1 - x0) / 2 + margin, minimum / 2)
    half_h = max((y1 - y0) / 2 + margin, minimum / 2)
    return (cx - half_w, cy - half_h, cx + half_w, cy + half_h)

"""Pictures in a terminal: half-block cells in true colour (two pixel rows per cell), as Strips.

``picture_strips(bgr, cols, rows, marks)`` scales a BGR picture to ``cols`` x ``2 rows`` pixels
and returns one Textual ``Strip`` per cell row: each cell is ``▀`` with the upper pixel as its
foreground and the lower one as its background. Colours are rounded to 5 bits per channel
(32 levels, invisible at this size) so that neighbouring cells often share a style: runs of
one style become one segment, and styles are cached between pictures. ``marks`` put text over
cells (tag values). ``fit`` gives the largest cell size of a picture's shape inside a box.
"""

from __future__ import annotations

from typing import Iterable

import cv2
import numpy as np
from rich.color import Color
from rich.segment import Segment
from rich.style import Style
from textual.strip import Strip

HALF = "▀"
_STYLES: dict[int, Style] = {}
_COLOURS: dict[int, Color] = {}            # at most 32,768 (5 bits a channel)
_MAX_STYLES = 8192
#: the segments of the runs drawn lately, by cell key << 16 | run length (a picture is at most
#: 65535 cells wide): a new picture's runs are mostly ones of the last pictures (the same
#: colours at 5 bits a channel), and a lookup is several times cheaper than a new Segment
_RUNS: dict[int, Segment] = {}
_MAX_RUNS = 32768


def _style(key: int) -> Style:
    """The style of a cell key (upper colour << 15 | lower colour, 5 bits per channel)."""
    style = _STYLES.get(key)
    if style is None:
        if len(_STYLES) >= _MAX_STYLES:
            _STYLES.clear()
        style = Style(color=_colour(key >> 15), bgcolor=_colour(key & 0x7FFF))
        _STYLES[key] = style
    return style


def _colour(c: int) -> Color:
    """The Color of a 15-bit colour, one object per colour: the styles of a flight's pictures
    (~3,700 after 50 s) share ~900 colours, and each Color (with its triplet) is two more
    objects every full garbage collection scans (the picture's caches were ~75 % of them)."""
    colour = _COLOURS.get(c)
    if colour is None:
        colour = _COLOURS[c] = Color.from_rgb(*_rgb(c))
    return colour


def _rgb(c: int) -> tuple[int, int, int]:
    return ((c >> 10) * 8 + 4, ((c >> 5) & 31) * 8 + 4, (c & 31) * 8 + 4)


def fit(shape: tuple[int, ...], cols: int, rows: int) -> tuple[int, int]:
    """(cols, rows) of the largest cell block keeping the picture's aspect inside cols x rows."""
    h, w = int(shape[0]), int(shape[1])
    if h <= 0 or w <= 0 or cols <= 0 or rows <= 0:
        return (0, 0)
    by_width = (cols, max(1, round(cols * h / w / 2)))
    if by_width[1] <= rows:
        return by_width
    return (max(1, round(rows * 2 * w / h)), rows)


def scaled(bgr: np.ndarray, cols: int, rows: int) -> np.ndarray:
    """The picture as RGB, ``cols`` x ``2 rows`` pixels (area averaging when shrinking)."""
    h, w = bgr.shape[:2]
    inter = cv2.INTER_AREA if cols < w else cv2.INTER_NEAREST
    img = cv2.resize(np.ascontiguousarray(bgr), (cols, 2 * rows), interpolation=inter)
    return img[:, :, ::-1]


def cell_keys(rgb: np.ndarray) -> np.ndarray:
    """Per cell (rows x cols) the style key of its two pixels."""
    q = (rgb >> 3).astype(np.int64)
    colour = (q[:, :, 0] << 10) | (q[:, :, 1] << 5) | q[:, :, 2]
    return (colour[0::2] << 15) | colour[1::2]


def picture_strips(bgr: np.ndarray, cols: int, rows: int,
                   marks: Iterable[tuple[int, int, str, Style]] = (),
                   rgb: np.ndarray | None = None) -> list[Strip]:
    """``rows`` Strips of ``cols`` half-block cells showing ``bgr``; ``marks`` (col, row, text,
    style) are written over the cells they cover. ``rgb``: an already scaled picture.

    The runs of equal cells are found with numpy (where a row's key changes) and each run's
    segment is looked up by (key, length) among the runs drawn lately: the Python work is a
    lookup per run (~420 for a 44x22 camera picture) instead of a few steps per cell (~970)
    and a new Segment per run."""
    if rgb is None:
        rgb = scaled(bgr, cols, rows)
    cols = min(cols, 0xFFFF)
    keys = cell_keys(rgb)[:, :cols]
    over: dict[int, dict[int, tuple[str, Style]]] = {}
    for col, row, text, style in marks:
        for i, ch in enumerate(text):
            if 0 <= row < rows and 0 <= col + i < cols:
                over.setdefault(row, {})[col + i] = (ch, style)
    if len(_RUNS) >= _MAX_RUNS:
        _RUNS.clear()
    # per row: where a run starts (col 0 and each change), its key and its length
    starts = np.ones(keys.shape, dtype=bool)
    starts[:, 1:] = keys[:, 1:] != keys[:, :-1]
    rr, cc = np.nonzero(starts)
    ends = np.empty_like(cc)
    ends[:-1] = cc[1:]
    last = np.ones(len(cc), dtype=bool)
    last[:-1] = rr[1:] != rr[:-1]
    ends[last] = cols
    run_ids = ((keys[rr, cc] << 16) | (ends - cc)).tolist()
    per_row = np.searchsorted(rr, np.arange(rows + 1)).tolist()
    key_rows = keys.tolist()
    get = _RUNS.get
    strips = []
    for r in range(rows):
        on_row = over.get(r)
        if on_row:
            strips.append(Strip(_row_with_marks(key_rows[r], cols, on_row), cols))
            continue
        segments: list[Segment] = []
        append = segments.append
        for run_id in run_ids[per_row[r]:per_row[r + 1]]:
            segment = get(run_id)
            if segment is None:
                segment = _run(run_id)
            append(segment)
        strips.append(Strip(segments, cols))
    return strips


def _run(run_id: int) -> Segment:
    """The segment of a run: ``run_id`` is its cell key << 16 | its length in cells."""
    segment = _RUNS[run_id] = Segment(HALF * (run_id & 0xFFFF), _style(run_id >> 16))
    return segment


def _row_with_marks(line: list[int], cols: int,
                    on_row: dict[int, tuple[str, Style]]) -> list[Segment]:
    """One row's segments, cell by cell, with the marks' characters over their cells."""
    segments: list[Segment] = []
    start, run_key = 0, None
    for c in range(cols + 1):
        key = line[c] if c < cols and c not in on_row else None
        if key != run_key or c == cols or c in on_row:
            if run_key is not None and c > start:
                segments.append(Segment(HALF * (c - start), _style(run_key)))
            if c < cols and c in on_row:
                ch, style = on_row[c]
                segments.append(Segment(ch, style))
                start, run_key = c + 1, None
                continue
            start, run_key = c, key
    return segments


def strips_text(strips: list[Strip]) -> str:
    """The characters of some strips, one line each (tests, the snapshot's plain text)."""
    return "\n".join(strip.text for strip in strips)

"""Every use of Textual's private API, in one module, for the Textual range it was tested with.

Textual does not promise these names: a new Textual may move them. ``TESTED_TEXTUAL`` is the
range pyproject.toml pins and ``tests/ui/test_textual_private.py`` fails loudly outside it, so
that whoever moves Textual on reads this module first. Used by ``ui/footer.py`` (the footer's
leak of recomposed keys), ``ui/app.py`` (whether the app died of an exception, the main
screen's ``SparseCompositor``) and the frame-cost tests (counting stray widgets).
"""

from __future__ import annotations

from bisect import bisect_left
from typing import Any

from rich.color import ColorSystem
from rich.control import Control
from textual._compositor import ChopsUpdate, Compositor
from textual._styles_cache import StylesCache
from textual.geometry import Region
from textual.strip import Strip
from textual.widgets._footer import FooterKey

#: the Textual versions this module was checked against (pyproject.toml pins the same range)
TESTED_TEXTUAL = ("8.2", "8.3")          # >= first, < second

__all__ = ["TESTED_TEXTUAL", "ChopsUpdate", "Compositor", "FooterKey", "MergedChopsUpdate", "SparseCompositor",
           "StylesCache", "app_exception",
           "clear_styles_cache", "drop_watchers_of_removed", "repaint_rows", "sparse_compositor", "styles_cache_of"]


def drop_watchers_of_removed(widget: Any) -> None:
    """Forget the reactive watchers ``widget`` keeps for nodes that were removed (Textual's
    ``__watchers`` attribute, filled by ``reactive._watch``, pruned only on a change)."""
    watchers = getattr(widget, "__watchers", None)
    for entries in (watchers or {}).values():
        entries[:] = [(node, callback) for node, callback in entries
                      if not (getattr(node, "_closing", False) or getattr(node, "_closed", False))]


def clear_styles_cache() -> None:
    """Empty ``StylesCache.get_inner_outer``'s lru_cache (its key holds widgets' caches)."""
    clear = getattr(StylesCache.get_inner_outer, "cache_clear", None)
    if clear is not None:
        clear()


def repaint_rows(widget: Any, regions: list[Region]) -> None:
    """Mark ``regions`` of ``widget`` dirty and tell its screen at once.

    ``Widget.refresh(*regions)`` does the same through the widget's own message loop: it
    prompts the widget, whose idle handler then posts ``Update`` to the screen (two task
    wake-ups and four messages per widget and poll). For rows whose content changed but not
    the widget's size, the screen only needs the widget among its dirty widgets (what
    ``Screen._on_update`` does with that message). Anything else (not mounted, not shown, no
    screen yet) goes through ``refresh``."""
    try:
        screen = widget.screen
    except Exception:                      # NoScreen: not mounted yet
        screen = None
    if screen is None or not widget._is_mounted or not widget.display \
            or screen not in screen._compositor:
        widget.refresh(*regions)
        return
    widget._set_dirty(*regions)
    screen._dirty_widgets.add(widget)
    screen.check_idle()


def app_exception(app: Any) -> BaseException | None:
    """The exception the app died of (Textual's ``App._exception``), None if it did not."""
    exc = getattr(app, "_exception", None)
    return exc if isinstance(exc, BaseException) else None


def styles_cache_of(widget: Any) -> Any:
    """A widget's own line cache (Textual's ``Widget._styles_cache``)."""
    return widget._styles_cache


class SparseCompositor(Compositor):
    """Textual's compositor with a partial update that renders only what it writes.

    Textual's ``render_partial_update`` renders every widget that overlaps the bounding box of
    the frame's changed regions, each over its whole height. At 120x40 the camera's picture
    spans the body's rows, so every frame rendered ~18 widgets over ~350 lines to write ~20
    changed rows (each widget call costs ~0.13 ms before its first line). This one renders a
    widget only over the rows where it overlaps a changed region and a cut it would write is
    still empty (in runs of consecutive rows), and not at all when it overlaps none or when
    the widgets in front of it already cover every such cut (the screen and the containers
    under the panels, the camera panel under its picture). The written frame is the same: Textual
    writes only the cuts inside the changed spans, front to back, and those are the ones
    filled here (``tests/ui/test_sparse_compositor.py`` compares both, frame by frame).
    Full updates (resize, a new screen, snapshots) are Textual's own.
    """

    def render_partial_update(self) -> ChopsUpdate | None:
        screen = self.size.region
        regions = [r for r in (screen.intersection(r) for r in self._dirty_regions) if r]
        self._dirty_regions.clear()
        if not regions:
            return None
        spans = list(self._regions_to_spans(regions))
        row_spans: dict[int, list[tuple[int, int]]] = {}
        for y, x1, x2 in spans:
            row_spans.setdefault(y, []).append((x1, x2))
        cuts = self.cuts
        chops: list[dict[int, Any]] = [dict.fromkeys(cut_set[:-1]) for cut_set in cuts]
        # per row, the cuts Textual writes something of (``ChopsUpdate.render_segments``:
        # those overlapping a span of the row; a cut at a span's end is cropped to nothing
        # there, so it is left empty here: filling it rendered the body container under a
        # panel's whole changed row); a widget is rendered when one of them is still empty
        written: dict[int, list[int]] = {}
        for y, ranges in row_spans.items():
            line = cuts[y]
            written[y] = row = []
            for cut, end in zip(line, line[1:]):
                for x1, x2 in ranges:
                    if cut < x2 and end > x1:
                        row.append(cut)
                        break
        span_rows = sorted(row_spans)
        for widget, (region, clip) in self.visible_widgets.items():
            visible = region.intersection(clip)
            if not visible:
                continue
            left, top, width, height = visible
            right = left + width
            # the rows where the widget overlaps a changed region (a span: their union per row)
            hit = []
            for y in span_rows[bisect_left(span_rows, top):bisect_left(span_rows, top + height)]:
                for x1, x2 in row_spans[y]:
                    if x1 < right and x2 > left:
                        hit.append(y)
                        break
            if not hit:
                continue                       # nothing of this widget changes
            first_cut, last_cut = visible.column_span
            # the rows where a cut Textual writes of this widget is still empty; on the others
            # it is hidden behind the widgets in front of it (the screen and the containers
            # behind the panels, the camera panel behind its picture), rendered in runs of
            # consecutive rows (the camera's caption and its bottom rows changed: not the
            # twenty rows of the panel behind the picture between them)
            need = [y for y in hit if any(chops[y][cut] is None for cut in written[y]
                                          if first_cut <= cut < last_cut)]
            if not need:
                continue
            runs: list[tuple[int, int]] = []
            start = end = need[0]
            for y in need[1:]:
                if y != end + 1:
                    runs.append((start, end + 1))
                    start = y
                end = y
            runs.append((start, end + 1))
            for top, bottom in runs:
                strips = widget.render_lines(Region(visible.x - region.x, top - region.y,
                                                    visible.width, bottom - top))
                for y, strip in zip(range(top, bottom), strips):
                    chops_line = chops[y]
                    final_cuts = [cut for cut in cuts[y] if last_cut >= cut >= first_cut]
                    if len(final_cuts) == 2 and final_cuts[1] - first_cut == strip.cell_length:
                        # one piece: the strip itself. (Strip.divide would return [self] and
                        # keep it in the strip's own cache: a reference cycle per line,
                        # ~1,500 objects a second left for the full collection, which then
                        # took ~40 ms)
                        if chops_line.get(first_cut) is None:
                            chops_line[first_cut] = strip
                        continue
                    pieces = strip.divide([cut - first_cut for cut in final_cuts[1:]])
                    for cut, piece in zip(final_cuts, pieces):
                        if chops_line.get(cut) is None:
                            chops_line[cut] = piece
        chop_ends = [cut_set[1:] for cut_set in cuts]
        return MergedChopsUpdate(chops, spans, chop_ends)


#: the cursor moves written so far, by (column, row): Rich's ``Control.move_to`` builds a
#: Control and its Segment for each of the ~60 pieces a frame writes
_MOVES: dict[tuple[int, int], str] = {}


class MergedChopsUpdate(ChopsUpdate):
    """Textual's partial update, written with fewer bytes: the same cells on the terminal.

    ``ChopsUpdate.render_segments`` writes each piece of a line after a cursor move, and each
    segment inside its own style sequence and reset (``ESC[...m text ESC[0m``): at 120x40 in
    flight ~500 segments and ~60 moves a frame, many of them neighbours in one style (a
    panel's border and its blank runs, a title's pieces). Here the pieces, their cuts and
    their cursor moves are Textual's (``ChopsUpdate.render_segments``'s selection and
    cropping), and so the characters and their places; but a segment in the style of the one
    before it on the row goes on in that style, without a reset and a new sequence (a move
    does not change the style in force; each row ends with a reset). Each segment's style
    sequence is Textual's (``Strip.render_ansi``, hyperlinks ``Strip.render_style``); the
    moves are kept from frame to frame. ``tests/ui/test_merged_output``
    plays both outputs on a model terminal, frame by frame, and compares every cell.
    """

    def render_segments(self, console: Any) -> str:
        sequences: list[str] = []
        append = sequences.append
        moves = _MOVES
        color_system = console._color_system or ColorSystem.TRUECOLOR   # (Strip.render's)
        render_ansi = Strip.render_ansi
        render_style = Strip.render_style
        chops = self.chops
        chop_ends = self.chop_ends
        last_y = self.spans[-1][0]
        for y, x1, x2 in self.spans:
            line = chops[y]
            ends = chop_ends[y]
            open_ansi = ""                     # the style sequence in force ("": none)
            for end, (x, strip) in zip(ends, line.items()):
                if strip is None or x > x2 or end <= x1:
                    continue
                if not (x2 > x >= x1 and end <= x2):
                    strip = strip.crop(0, min(end, x2) - x)
                move = moves.get((x, y))
                if move is None:
                    move = moves[(x, y)] = Control.move_to(x, y).segment.text
                append(move)                    # (a style in force stays across a move)
                for text, style, _ in strip._segments:
                    if style is None:
                        ansi = ""
                    else:
                        if style._link:                 # a hyperlink: Textual's own sequence
                            if open_ansi:
                                append("\x1b[0m")
                                open_ansi = ""
                            append(render_style(style, text, color_system))
                            continue
                        known: str | None = style._ansi
                        ansi = render_ansi(style, color_system) if known is None else known
                    if ansi != open_ansi:
                        if open_ansi:
                            append("\x1b[0m")
                        if ansi:
                            append(f"\x1b[{ansi}m")
                        open_ansi = ansi
                    append(text)
            if open_ansi:
                append("\x1b[0m")
            if y != last_y:
                append("\n")
        if len(_MOVES) > 65536:
            _MOVES.clear()
        return "".join(sequences)


def sparse_compositor(screen: Any) -> None:
    """Give ``screen`` (Textual's ``Screen._compositor``) the ``SparseCompositor``'s partial
    update; everything else of its compositor (layout, full updates) is unchanged."""
    compositor = screen._compositor
    if type(compositor) is Compositor:
        compositor.__class__ = SparseCompositor

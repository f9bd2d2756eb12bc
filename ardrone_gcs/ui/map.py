"""MapPanel: a live top-down map of the tag table, the plan, the estimate and its trail."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

from rich.text import Text

from ardrone_gcs.runtime.snapshot import Snapshot
from ardrone_gcs.ui.canvas import Canvas, bounds_of, heading_arrow
from ardrone_gcs.ui.panel import Panel


class MapPanel(Panel):
    """Braille dots for lines and trail; glyphs for tags (·, an arrow when laid rotated, ✗ when
    found moved), waypoints (digits), the drone (arrow); a dark background where, at the plan's
    altitude, a tag is wholly in the bottom camera's view (the covered floor).

    The estimate is drawn only once it has a tag fix when the simulator's truth (×) is shown:
    before a fix it is in the odometry frame, not on this map.
    """

    TITLE = "Map"

    _key: object = None
    _text: Text | None = None
    _layers_key: object = None
    _layers: Canvas | None = None

    def render_snapshot(self, snap: Snapshot) -> Text:
        canvas = Canvas(self.inner_width, self.inner_height, bounds_of(_points(snap)))
        c = snap.current
        trail = snap.trail
        # what the drawing shows, at the resolution it is drawn: a move within a dot or a cell,
        # a trail point added on the dot of the last one, redraw nothing (in flight the
        # estimate changes at every poll; the map changes a few times a second)
        key = (self.inner_width, self.inner_height,
               (_at(canvas.to_dot, trail[0]), _at(canvas.to_dot, trail[-1])) if trail else None,
               None if c is None else (_at(canvas.to_cell, (c.x, c.y)),
                                       heading_arrow(c.yaw_deg) if math.isfinite(c.yaw_deg)
                                       else None, c.fix_age_s is None),
               None if snap.truth is None else _at(canvas.to_cell, snap.truth[:2]),
               snap.table, snap.plan)              # the plan with its waypoints' statuses
        if key != self._key or self._text is None:      # redraw only what could look different
            self._key, self._text = key, self._draw(snap, canvas)
        return self._text

    def _draw(self, snap: Snapshot, canvas: Canvas) -> Text:
        base_key = (canvas.width, canvas.height, canvas.scale, canvas.ox, canvas.oy, snap.table,
                    None if snap.plan is None else tuple((w.x, w.y) for w in snap.plan.waypoints))
        if base_key != self._layers_key or self._layers is None:
            self._layers_key, self._layers = base_key, self._draw_base(snap, canvas)
        canvas = self._layers.copy()              # the fixed layers, then what moves over them
        if snap.trail:
            canvas.polyline(list(snap.trail), "cyan")
        if snap.plan is not None:
            for w in snap.plan.waypoints:
                style = {"reached": "green", "current": "bold black on cyan",
                         "next": "bold cyan"}.get(w.status, "white")
                canvas.glyph(w.x, w.y, str((w.index + 1) % 10), style)
        if snap.truth is not None:                       # simulator only: where it really is
            canvas.glyph(snap.truth[0], snap.truth[1], "×", "bold magenta")
            self.set_title("Map  [magenta]×[/] sim truth")
        c = snap.current
        if c is not None and (c.fix_age_s is not None or snap.truth is None):
            fixed = c.fix_age_s is not None
            canvas.glyph(c.x, c.y, heading_arrow(c.yaw_deg), "bold yellow" if fixed else "dim yellow")
        text = canvas.render()
        return text

    @staticmethod
    def _draw_base(snap: Snapshot, canvas: Canvas) -> Canvas:
        """The layers that stay while the drone flies: the covered floor, the plan's line and
        the tags (drawn first, as before: the trail's dots go over the plan's, and glyphs over
        dots whatever their order)."""
        if snap.table is not None and snap.table.cover_mm > 0:   # floor where a tag is in view
            for _, x, y in snap.table.tags:
                canvas.shade_disc(x, y, snap.table.cover_mm)
        if snap.plan is not None:
            canvas.polyline([(w.x, w.y) for w in snap.plan.waypoints], "grey50")
        if snap.table is not None:
            yaws, untrusted = dict(snap.table.yaws), set(snap.table.untrusted)
            for v, x, y in snap.table.tags:
                if v in untrusted:                       # found moved in flight: not used
                    canvas.glyph(x, y, "✗", "bold red")
                elif v in yaws:                          # laid rotated: its +Y arrow
                    canvas.glyph(x, y, heading_arrow(yaws[v]), "grey62")
                else:
                    canvas.glyph(x, y, "·", "grey62")
        return canvas


def _points(snap: Snapshot) -> list[tuple[float, float]]:
    """What the map's bounds take in: the tags and the waypoints (else the estimate)."""
    points: list[tuple[float, float]] = []
    if snap.table is not None:
        points += [(x, y) for _, x, y in snap.table.tags]
    if snap.plan is not None:
        points += [(w.x, w.y) for w in snap.plan.waypoints]
    if not points and snap.current is not None:
        points.append((snap.current.x, snap.current.y))
    return points


def _at(to: Callable[[float, float], tuple[int, int]], point: Sequence[float]
        ) -> tuple[int, int] | None:
    """``to(x, y)`` (a dot or a cell of the canvas), None for a point that is not finite."""
    x, y = point[0], point[1]
    return to(x, y) if math.isfinite(x) and math.isfinite(y) else None

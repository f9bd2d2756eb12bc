"""Flight plans: waypoints over a tag table, loaded from YAML, and the queue of destinations.

A plan file (``plans/*.yaml``) names itself, points at its tag table (a path relative to the
plan file) and lists waypoints ``{x, y}`` in mm with optional ``z`` (mm) and ``hold_s``. An
optional ``area: {x0, y0, x1, y1}`` (mm) widens the floor it may fly over beyond the table's tags
(a survey plan over a table that holds only its origin tag); the geofence follows it.
Loading checks everything and reports every problem as ``path:line: message``. The
``FlightPlanQueue`` is the seed's flight plan module (4.4): a queue of destinations with the
current and next one, their validity, and listeners told of every change.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ardrone_gcs.errors import UserFileError
from ardrone_gcs.yamlfile import YamlDoc, load_yaml

if TYPE_CHECKING:                      # (the loader imports it when a plan names a table)
    from ardrone_gcs.plan.tag_table import TagTable

#: a waypoint may lie this far (mm) outside the rectangle of the table's tags
AREA_MARGIN_MM = 500.0
#: altitudes a waypoint may ask for (mm)
Z_RANGE_MM = (200.0, 5000.0)
#: x and y a waypoint may have at all (mm), table or not: 100 m either way of the origin
XY_LIMIT_MM = 100_000.0
#: the longest hold at one waypoint (s): an hour is longer than any AR.Drone battery lasts
HOLD_MAX_S = 3600.0
_PLAN_KEYS = {"name", "tags", "waypoints", "description", "area"}
_AREA_KEYS = ("x0", "y0", "x1", "y1")
_POINT_KEYS = {"x", "y", "z", "hold_s"}


@dataclass(frozen=True, slots=True)
class Waypoint:
    """A destination in the tag table's frame: x, y in mm, optional altitude z (mm), hold time."""

    x: float
    y: float
    z: float | None = None
    hold_s: float = 0.0


@dataclass(frozen=True, slots=True)
class FlightPlan:
    """A validated plan: its name, file, tag table (a ``TagTable``) and waypoints."""

    name: str
    path: str
    table: "TagTable | None"
    waypoints: tuple[Waypoint, ...]
    area: tuple[float, float, float, float] | None = None   # the floor a survey flies over


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _load_table(doc: YamlDoc, ref: Any, problems: list[tuple[int | None, str]]) -> "TagTable | None":
    from ardrone_gcs.plan.tag_table import load_tag_table
    line = doc.line("tags")
    if not isinstance(ref, str) or not ref.strip():
        problems.append((line, "'tags' must be the path of a tag table, relative to this plan"))
        return None
    table_path = Path(doc.path).parent / ref
    try:
        table_path.stat()
    except FileNotFoundError:
        pass
    except (OSError, ValueError) as exc:        # a name too long, a NUL in it, a loop of links
        why = getattr(exc, "strerror", None) or str(exc)
        problems.append((line, f"tag table {ref[:80]!r} cannot be opened: {why}"))
        return None
    if table_path.is_dir():
        problems.append((line, f"tag table '{ref}' is a directory, not a file ({table_path})"))
        return None
    if not table_path.exists():
        problems.append((line, f"tag table '{ref}' does not exist (looked for {table_path})"))
        return None
    try:
        return load_tag_table(table_path)
    except UserFileError as exc:
        for text in exc.lines():
            problems.append((line, f"tag table '{ref}' is invalid: {text}"))
        return None


def _waypoint(doc: YamlDoc, i: int, item: Any, problems: list[tuple[int | None, str]]) -> Waypoint | None:
    where = doc.line("waypoints", i)
    if not isinstance(item, dict):
        problems.append((where, f"waypoint {i + 1}: expected a mapping like {{x: 0, y: 0}}, got {item!r}"))
        return None
    ok = True
    for key in item:
        if key not in _POINT_KEYS:
            problems.append((doc.line("waypoints", i, key), f"waypoint {i + 1}: unknown key '{key}' "
                             f"(allowed: {', '.join(sorted(_POINT_KEYS))})"))
            ok = False
    values: dict[str, float] = {}
    for key in ("x", "y", "z", "hold_s"):
        if key not in item:
            if key in ("x", "y"):
                problems.append((where, f"waypoint {i + 1}: missing coordinate '{key}'"))
                ok = False
            continue
        v = item[key]
        if not _is_number(v):
            problems.append((doc.line("waypoints", i, key), f"waypoint {i + 1}: '{key}' must be a number, got {v!r}"))
            ok = False
            continue
        values[key] = float(v)
    for key in ("x", "y"):
        if key in values and abs(values[key]) > XY_LIMIT_MM:
            problems.append((doc.line("waypoints", i, key), f"waypoint {i + 1}: {key} = "
                             f"{values[key]:.6g} mm is outside -{XY_LIMIT_MM:g}..{XY_LIMIT_MM:g} mm"))
            ok = False
    if "z" in values and not Z_RANGE_MM[0] <= values["z"] <= Z_RANGE_MM[1]:
        problems.append((doc.line("waypoints", i, "z"), f"waypoint {i + 1}: z = {values['z']:g} mm is outside "
                         f"{Z_RANGE_MM[0]:g}..{Z_RANGE_MM[1]:g} mm"))
        ok = False
    hold = values.get("hold_s", 0.0)
    if not 0.0 <= hold <= HOLD_MAX_S:
        why = "must not be negative" if hold < 0 else f"= {hold:.6g} s is longer than {HOLD_MAX_S:g} s"
        problems.append((doc.line("waypoints", i, "hold_s"), f"waypoint {i + 1}: hold_s {why}"))
        ok = False
    if not ok:
        return None
    return Waypoint(values["x"], values["y"], values.get("z"), values.get("hold_s", 0.0))


def _area(doc: YamlDoc, raw: Any, problems: list[tuple[int | None, str]]) -> tuple[float, float, float, float] | None:
    """The plan's ``area: {x0, y0, x1, y1}`` (mm): the floor it may fly over beyond its tags."""
    line = doc.line("area")
    if not isinstance(raw, dict) or set(raw) != set(_AREA_KEYS) \
            or not all(_is_number(raw[k]) for k in _AREA_KEYS):
        problems.append((line, "'area' must be {x0: mm, y0: mm, x1: mm, y1: mm} (numbers)"))
        return None
    x0, y0, x1, y1 = (float(raw[k]) for k in _AREA_KEYS)
    if not (x1 > x0 and y1 > y0):
        problems.append((line, f"'area': x1 must exceed x0 and y1 exceed y0 (got {x0:g}..{x1:g}, {y0:g}..{y1:g})"))
        return None
    if max(x1 - x0, y1 - y0) > 100_000.0:
        problems.append((line, "'area' is wider than 100 m: not a room an AR.Drone surveys"))
        return None
    return (x0, y0, x1, y1)


def table_area(table: Any) -> tuple[float, float, float, float]:
    """(xmin, ymin, xmax, ymax) of the tag centres of a table."""
    xs = [p[0] for p in table.tags.values()]
    ys = [p[1] for p in table.tags.values()]
    return (min(xs), min(ys), max(xs), max(ys))


def load_flight_plan(path: str | Path, margin_mm: float = AREA_MARGIN_MM) -> FlightPlan:
    """Read and check a plan file; raises UserFileError listing every problem found."""
    doc = load_yaml(path)
    problems: list[tuple[int | None, str]] = []
    data = doc.data
    if not isinstance(data, dict):
        doc.fail_if([(doc.line(), "a flight plan is a mapping with name, tags, waypoints")])
    if "waypoints" not in data and isinstance(data.get("tags"), dict):
        doc.fail_if([(doc.line(), "this is a tag table, not a flight plan (a plan has 'waypoints' "
                      "and names its table with 'tags: FILE')")])
    for key in data:
        if key not in _PLAN_KEYS:
            problems.append((doc.line(key), f"unknown key '{key}' (allowed: {', '.join(sorted(_PLAN_KEYS))})"))
    name = data.get("name")
    if not isinstance(name, str) or not name.strip():
        problems.append((doc.line("name"), "'name' must be a non-empty string"))
    table = None
    if "tags" not in data:
        problems.append((doc.line(), "missing 'tags': the tag table this plan flies over"))
    else:
        table = _load_table(doc, data["tags"], problems)
    area = _area(doc, data["area"], problems) if "area" in data else None
    if area is not None and table is not None and hasattr(table, "yaws"):
        from dataclasses import replace

        table = replace(table, area=area)       # its bounds (and the geofence) cover the area
    raw = data.get("waypoints")
    points: list[tuple[int, Waypoint]] = []
    if raw is None or raw == []:
        problems.append((doc.line("waypoints"), "the plan is empty: 'waypoints' needs at least one point"))
    elif not isinstance(raw, list):
        problems.append((doc.line("waypoints"), "'waypoints' must be a list of {x, y} points"))
    else:
        for i, item in enumerate(raw):
            wp = _waypoint(doc, i, item, problems)
            if wp is not None:
                points.append((i, wp))
    if table is not None and getattr(table, "tags", None):
        xmin, ymin, xmax, ymax = table.bounds() if hasattr(table, "bounds") else table_area(table)
        for i, wp in points:
            dx = max(xmin - wp.x, 0.0, wp.x - xmax)
            dy = max(ymin - wp.y, 0.0, wp.y - ymax)
            if math.hypot(dx, dy) > margin_mm:
                problems.append((doc.line("waypoints", i), f"waypoint {i + 1} ({wp.x:g}, {wp.y:g}) is "
                                 f"{math.hypot(dx, dy):.0f} mm outside the tag table's area "
                                 f"x {xmin:g}..{xmax:g}, y {ymin:g}..{ymax:g} (margin {margin_mm:g} mm)"))
    doc.fail_if(problems)
    return FlightPlan(name=str(name), path=doc.path, table=table, waypoints=tuple(wp for _, wp in points),
                      area=area)


@dataclass(frozen=True, slots=True)
class PlanState:
    """The queue at one instant: current and next destination, their validity, progress."""

    current: Waypoint | None
    next: Waypoint | None
    remaining: tuple[Waypoint, ...]
    reached: tuple[Waypoint, ...]
    version: int
    reason: str = ""

    @property
    def valid_current(self) -> bool:
        """The seed's ValidCD: there is a current destination."""
        return self.current is not None

    @property
    def valid_next(self) -> bool:
        """The seed's ValidND: there is a destination after the current one."""
        return self.next is not None


Listener = Callable[[PlanState], None]


class FlightPlanQueue:
    """The queue of destinations (seed 4.4); every change is told to the listeners.

    Not thread-safe on purpose (plan/ holds no threads): its owner, the runtime, serialises
    the calls. Readers that live elsewhere take ``state()``, a frozen value.
    """

    def __init__(self, waypoints: Iterable[Waypoint] = (), name: str = "") -> None:
        self._pending: list[Waypoint] = list(waypoints)
        self._reached: list[Waypoint] = []
        self._listeners: list[Listener] = []
        self._version = 0
        self.name = name
        self.listener_errors = 0
        self.last_listener_error: BaseException | None = None

    @classmethod
    def from_plan(cls, plan: FlightPlan) -> "FlightPlanQueue":
        """A queue holding a loaded plan's waypoints."""
        return cls(plan.waypoints, plan.name)

    # -- listeners ---------------------------------------------------------------------------
    def add_listener(self, listener: Listener) -> Callable[[], None]:
        """Call ``listener(state)`` after every change; returns a function that removes it."""
        self._listeners.append(listener)
        return lambda: self.remove_listener(listener)

    def remove_listener(self, listener: Listener) -> None:
        """Stop telling ``listener`` (no error if it was not there)."""
        if listener in self._listeners:
            self._listeners.remove(listener)

    def _changed(self, reason: str) -> PlanState:
        self._version += 1
        state = self._state(reason)
        listeners = list(self._listeners)
        for listener in listeners:              # a copy: a listener may add or remove listeners
            try:
                listener(state)
            except Exception as exc:            # counted and kept, never fatal to the queue
                self.listener_errors += 1
                self.last_listener_error = exc
        return state

    # -- reading -----------------------------------------------------------------------------
    def _state(self, reason: str = "") -> PlanState:
        p = self._pending
        return PlanState(current=p[0] if p else None, next=p[1] if len(p) > 1 else None,
                         remaining=tuple(p), reached=tuple(self._reached), version=self._version,
                         reason=reason)

    def state(self) -> PlanState:
        """A frozen view of the queue now."""
        return self._state()

    @property
    def current(self) -> Waypoint | None:
        """The current destination (CurrDest), None when the plan is done or empty."""
        return self.state().current

    @property
    def next(self) -> Waypoint | None:
        """The destination after the current one (NextDest), or None."""
        return self.state().next

    @property
    def reached(self) -> tuple[Waypoint, ...]:
        """The destinations reached so far, in order."""
        return tuple(self._reached)

    def __len__(self) -> int:
        return len(self._pending)

    # -- changing ----------------------------------------------------------------------------
    def advance(self) -> Waypoint | None:
        """Mark the current destination reached and move on; returns the new current one."""
        if not self._pending:
            return None
        self._reached.append(self._pending.pop(0))
        return self._changed("advance").current

    def append(self, waypoint: Waypoint) -> None:
        """Add a destination at the end."""
        self._pending.append(waypoint)
        self._changed("append")

    def insert(self, index: int, waypoint: Waypoint) -> None:
        """Add a destination before the pending one at ``index`` (0 = make it current)."""
        self._pending.insert(index, waypoint)
        self._changed("insert")

    def remove(self, index: int) -> Waypoint:
        """Remove the pending destination at ``index`` (IndexError if there is none)."""
        wp = self._pending.pop(index)
        self._changed("remove")
        return wp

    def replace(self, waypoints: Iterable[Waypoint], name: str = "") -> None:
        """Load a new list of destinations, forgetting the old ones and the reached ones."""
        self._pending = list(waypoints)
        self._reached = []
        self.name = name
        self._changed("replace")

    def clear(self) -> None:
        """Drop every pending destination (the reached ones are kept)."""
        self._pending = []
        self._changed("clear")

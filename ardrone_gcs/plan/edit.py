"""Changing a plan in flight: the pilot's edit commands, checked, then applied to the queue.

One line per command (the TUI's plan prompt and its command palette speak it):

* ``add X,Y[,Z]`` / ``add tag N``: a waypoint at the end (over tag N of the table);
* ``insert K X,Y[,Z]`` / ``insert K tag N``: a waypoint before waypoint K;
* ``delete K``: drop waypoint K (not yet reached); ``skip``: drop the current one;
* ``hold``: stop here (the position now) until ``skip``; ``hold S``: for S seconds;
* ``fly to tag N``: tag N becomes the current destination, the plan goes on after it;
* ``return home``: the rest of the plan is dropped; the first waypoint is the last one.

Waypoints are numbered as the plan panel shows them (reached ones included, from 1). Every new
point is checked as a plan file's are: inside the tag table's area plus the plan margin (the
geofence the autopilot flies in), ``z`` in range, tag N in the table. ``parse_edit`` is pure;
``apply_edit`` changes a ``FlightPlanQueue`` (whose listeners, the autopilot's Flight Route
device among them, are told). Errors are ``PlanEditError`` with a message for the pilot.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from ardrone_gcs.errors import ArdroneError
from ardrone_gcs.plan.flight_plan import AREA_MARGIN_MM, Z_RANGE_MM, Waypoint, table_area

#: what the prompt shows as a reminder
SYNTAX = ("add X,Y[,Z] | add tag N | insert K X,Y | delete K | skip | hold [S] | "
          "fly to tag N | return home | save FILE")


class PlanEditError(ArdroneError):
    """A plan edit that cannot be done (bad syntax, outside the area, unknown tag...)."""


@dataclass(frozen=True)
class PlanEdit:
    """One checked edit: ``op`` is add, insert, delete, skip, hold, goto or home."""

    op: str
    waypoint: Waypoint | None = None
    number: int | None = None          # the waypoint K of insert / delete (1-based)
    text: str = ""                     # what it does, for the event log


_NUM = r"[-+]?\d+(?:\.\d+)?"
_POINT = re.compile(rf"^\(?\s*({_NUM})\s*[, ]\s*({_NUM})(?:\s*[, ]\s*({_NUM}))?\s*\)?$")
_TAG = re.compile(r"^(?:at\s+)?tag\s+#?(\d+)$")


def parse_edit(text: str, table: Any, here: tuple[float, float] | None = None) -> PlanEdit:
    """The edit a command line asks for, checked against ``table`` (PlanEditError if wrong).

    ``here``: the drone's position now (for ``hold``), None when unknown.
    """
    line = " ".join(text.strip().lower().split())
    if not line:
        raise PlanEditError("empty command; " + SYNTAX)
    word, _, rest = line.partition(" ")
    if word == "add":
        wp = _where(rest, table)
        return PlanEdit("add", wp, text=f"waypoint ({wp.x:.0f}, {wp.y:.0f}) added at the end")
    if word == "insert":
        k, _, where = rest.partition(" ")
        number = _number(k)
        wp = _where(where, table)
        return PlanEdit("insert", wp, number,
                        f"waypoint ({wp.x:.0f}, {wp.y:.0f}) inserted before waypoint {number}")
    if word in ("delete", "del", "remove"):
        number = _number(rest)
        return PlanEdit("delete", None, number, f"waypoint {number} deleted")
    if line in ("skip", "next", "skip to next"):
        return PlanEdit("skip", text="current waypoint skipped")
    if word == "hold":
        rest = rest.removeprefix("here").strip()
        seconds = math.inf
        if rest:
            try:
                seconds = float(rest.removesuffix("s"))
            except ValueError:
                raise PlanEditError(f"hold: {rest!r} is not a number of seconds") from None
            if not 0 < seconds <= 3600:
                raise PlanEditError("hold: seconds must be between 0 and 3600")
        if here is None:
            raise PlanEditError("hold: the position is not known yet")
        wp = Waypoint(float(here[0]), float(here[1]), None, seconds)
        how = "until skip" if math.isinf(seconds) else f"for {seconds:g} s"
        return PlanEdit("hold", wp, text=f"hold at ({wp.x:.0f}, {wp.y:.0f}) {how}")
    m = re.match(r"^(?:fly to|goto|go to)\s+(.*)$", line)
    if m:
        wp = _where(m.group(1), table)
        return PlanEdit("goto", wp, text=f"flying to ({wp.x:.0f}, {wp.y:.0f}) now, then the plan")
    if line in ("return home", "home", "return"):
        return PlanEdit("home", text="returning home: the first waypoint, then land")
    raise PlanEditError(f"unknown command {text.strip()!r}; " + SYNTAX)


def _number(text: str) -> int:
    try:
        number = int(text.strip().lstrip("#"))
    except ValueError:
        raise PlanEditError(f"{text.strip()!r} is not a waypoint number") from None
    if number < 1:
        raise PlanEditError("waypoints are numbered from 1")
    return number


def _where(text: str, table: Any) -> Waypoint:
    """A checked waypoint from ``X,Y[,Z]`` or ``tag N``."""
    text = text.strip()
    tags = dict(getattr(table, "tags", {}) or {})
    m = _TAG.match(text)
    if m:
        value = int(m.group(1))
        if value not in tags:
            known = ", ".join(str(v) for v in sorted(tags)) or "none"
            raise PlanEditError(f"tag {value} is not in the table (its tags: {known})")
        x, y = tags[value][0], tags[value][1]
        return _checked(Waypoint(float(x), float(y)), table)
    m = _POINT.match(text)
    if not m:
        raise PlanEditError(f"{text!r}: expected X,Y[,Z] in mm or 'tag N'")
    z = float(m.group(3)) if m.group(3) is not None else None
    return _checked(Waypoint(float(m.group(1)), float(m.group(2)), z), table)


def _checked(wp: Waypoint, table: Any) -> Waypoint:
    """``wp`` if it may be flown: inside the table's area plus the plan margin, z in range."""
    if wp.z is not None and not Z_RANGE_MM[0] <= wp.z <= Z_RANGE_MM[1]:
        raise PlanEditError(f"z = {wp.z:g} mm is outside {Z_RANGE_MM[0]:g}..{Z_RANGE_MM[1]:g} mm")
    if getattr(table, "tags", None):
        xmin, ymin, xmax, ymax = table_area(table)
        dx = max(xmin - wp.x, 0.0, wp.x - xmax)
        dy = max(ymin - wp.y, 0.0, wp.y - ymax)
        if math.hypot(dx, dy) > AREA_MARGIN_MM:
            raise PlanEditError(
                f"({wp.x:g}, {wp.y:g}) is {math.hypot(dx, dy):.0f} mm outside the tag table's "
                f"area x {xmin:g}..{xmax:g}, y {ymin:g}..{ymax:g} (margin {AREA_MARGIN_MM:g} mm)")
    return wp


def apply_edit(queue: Any, edit: PlanEdit, first: Waypoint | None = None) -> str:
    """Change ``queue`` (a FlightPlanQueue) as ``edit`` says; returns what was done.

    ``first``: the plan's first waypoint (home) for ``return home``.
    """
    state = queue.state()
    done = len(state.reached)
    pending = len(state.remaining)
    if edit.op == "add":
        queue.append(edit.waypoint)
    elif edit.op in ("insert", "delete"):
        assert edit.number is not None
        k = edit.number - 1 - done
        if k < 0:
            raise PlanEditError(f"waypoint {edit.number} is already reached")
        if edit.op == "delete":
            if k >= pending:
                raise PlanEditError(f"there is no waypoint {edit.number} (last: {done + pending})")
            queue.remove(k)
        else:
            if k > pending:
                raise PlanEditError(f"there is no waypoint {edit.number} (last: {done + pending})")
            queue.insert(k, edit.waypoint)
    elif edit.op == "skip":
        if not pending:
            raise PlanEditError("nothing to skip: the plan is done")
        queue.remove(0)
    elif edit.op in ("hold", "goto"):
        queue.insert(0, edit.waypoint)
    elif edit.op == "home":
        home = first or (state.reached[0] if state.reached else
                         state.remaining[0] if state.remaining else None)
        if home is None:
            raise PlanEditError("no home: the plan has no waypoint")
        queue.clear()
        queue.append(Waypoint(home.x, home.y, home.z))
    else:
        raise PlanEditError(f"unknown edit {edit.op!r}")
    return edit.text


def plan_yaml(name: str, table_path: str | Path | None, waypoints: list[Waypoint],
              folder: Path) -> str:
    """A plan file's text (``tags`` relative to ``folder``); a hold until skip is left out."""
    import os

    points = []
    for wp in waypoints:
        point: dict[str, float] = {"x": round(wp.x, 1), "y": round(wp.y, 1)}
        if wp.z is not None:
            point["z"] = round(wp.z, 1)
        if wp.hold_s and math.isfinite(wp.hold_s):
            point["hold_s"] = round(wp.hold_s, 2)
        points.append(point)
    data: dict[str, Any] = {"name": name}
    if table_path:
        data["tags"] = os.path.relpath(Path(table_path).resolve(), folder.resolve())
    data["waypoints"] = points
    return yaml.safe_dump(data, sort_keys=False, default_flow_style=None)

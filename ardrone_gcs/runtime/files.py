"""Reading plans and tag tables for the pipeline: errors as path:line events, nothing lost."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import TypeVar

from ardrone_gcs.errors import UserFileError
from ardrone_gcs.plan.flight_plan import FlightPlan
from ardrone_gcs.plan.tag_table import TagTable
from ardrone_gcs.runtime.events import EventLog
from ardrone_gcs.runtime.parts import PartsFactory

T = TypeVar("T")


def read_files(factory: PartsFactory, events: EventLog, now: float, plan_path: Path | None,
               tags_path: Path | None
               ) -> tuple[FlightPlan | None, TagTable | None, str | None, str | None]:
    """(plan, table, plan_error, table_error); each problem is logged as path:line."""
    plan: FlightPlan | None = None
    table: TagTable | None = None
    plan_error = table_error = None
    if plan_path is not None:
        plan, plan_error = _load(factory.load_plan, plan_path, events, now)
    else:
        plan_error = "no plan (use --plan FILE)"
    if tags_path is not None:
        table, table_error = _load(factory.load_table, tags_path, events, now)
        area = plan.area if plan is not None else None
        if table is not None and area is not None:
            table = replace(table, area=area)        # the plan's survey area widens the geofence
    elif plan is not None:
        table = plan.table
    if table is None and table_error is None:
        table_error = "no tag table"
    return plan, table, plan_error, table_error


def _load(loader: Callable[[Path], T], path: Path, events: EventLog, now: float
          ) -> tuple[T | None, str | None]:
    """(loaded object, None), or (None, first problem) with every problem logged as path:line."""
    try:
        return loader(path), None
    except UserFileError as exc:
        for line in exc.lines():
            events.error(now, line)
        return None, exc.lines()[0]


def shown_path(path: str | Path) -> str:
    """A path as a pilot reads it: relative to the working directory when it lies below it."""
    p = Path(path)
    try:
        return str(p.resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(p)

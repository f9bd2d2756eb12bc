"""Loading plans and tag tables into the pipeline: errors as path:line events, nothing lost."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from ardrone_gcs.cameramodel import CameraModel
from ardrone_gcs.errors import ArdroneError, UserFileError
from ardrone_gcs.plan.tag_table import tag_poses
from ardrone_gcs.runtime.events import EventLog
from ardrone_gcs.runtime.parts import PartsFactory

if TYPE_CHECKING:
    from ardrone_gcs.runtime.pipeline import Pipeline


def read_files(factory: PartsFactory, events: EventLog, now: float, plan_path: Path | None,
               tags_path: Path | None) -> tuple[Any, Any, str | None, str | None]:
    """(plan, table, plan_error, table_error); each problem is logged as path:line."""
    plan = table = None
    plan_error = table_error = None
    if plan_path is not None:
        plan, plan_error = _load(factory.load_plan, plan_path, events, now)
    else:
        plan_error = "no plan (use --plan FILE)"
    if tags_path is not None:
        table, table_error = _load(factory.load_table, tags_path, events, now)
        area = getattr(plan, "area", None)
        if table is not None and area is not None and hasattr(table, "yaws"):
            from dataclasses import replace

            table = replace(table, area=area)        # the plan's survey area widens the geofence
    elif plan is not None:
        table = getattr(plan, "table", None)
    if table is None and table_error is None:
        table_error = "no tag table"
    return plan, table, plan_error, table_error


def _load(loader: Any, path: Path, events: EventLog, now: float) -> tuple[Any, str | None]:
    """(loaded object, None), or (None, first problem) with every problem logged as path:line."""
    try:
        return loader(path), None
    except UserFileError as exc:
        for line in exc.lines():
            events.error(now, line)
        return None, exc.lines()[0]


def install(p: "Pipeline", factory: PartsFactory, events: EventLog, now: float, plan: Any,
            table: Any, plan_error: str | None, table_error: str | None) -> None:
    """Make ``plan`` and ``table`` the current ones: queue, autopilot, estimator."""
    if plan is not None:
        events.info(now, f"plan {shown_path(plan.path)}: {len(plan.waypoints)} waypoints")
    same_table = (p.estimator is not None and p.table is not None and table is not None
                  and tag_poses(p.table) == tag_poses(table))
    p.plan, p.table, p.plan_error, p.table_error = plan, table, plan_error, table_error
    p.queue, p.autopilot, p.reached = None, None, 0
    if not same_table:              # a new floor: the estimate starts again
        p.estimator = factory.make_estimator(table if table is not None else {},
                                             p.config.station.estimator_config(),
                                             CameraModel.from_config(p.config.station.camera))
    if plan is not None:
        p.queue = factory.make_queue(plan)
        try:
            p.autopilot = factory.make_autopilot(p.queue, table,
                                                 p.config.station.autopilot_config())
            p.autopilot_error = None
        except ArdroneError as exc:     # fly by hand (and cut the motors) without it
            p.autopilot_error = str(exc).splitlines()[0]
            events.error(now, f"autopilot unavailable: {p.autopilot_error}")


def shown_path(path: str | Path) -> str:
    """A path as a pilot reads it: relative to the working directory when it lies below it."""
    p = Path(path)
    try:
        return str(p.resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(p)

"""Assembling Snapshots: the pipeline's state at one instant, frozen into views for the UI."""

from __future__ import annotations

from typing import Any

from ardrone_gcs.runtime import checklist
from ardrone_gcs.runtime.config import RuntimeConfig
from ardrone_gcs.runtime.parts import autopilot_report
from ardrone_gcs.runtime.pipeline import Pipeline, shown_autopilot
from ardrone_gcs.runtime.snapshot import (AutopilotView, CameraView, CheckItem, Event,
                                          SightingView, Snapshot, TagMark)
from ardrone_gcs.protocol.navdata import is_airborne
from ardrone_gcs.runtime.views import (command_text, link_view, navdata_view, plan_view,
                                       table_view, cover_radius_mm)


def build_checklist(p: Pipeline, config: RuntimeConfig, now: float) -> tuple[CheckItem, ...]:
    """The pre-flight checklist of the pipeline's state at ``now``."""
    demo = getattr(p.nav, "demo", None) if p.nav is not None else None
    inp = checklist.ChecklistInput(
        battery_pct=int(demo.battery_pct) if demo is not None else None,
        emergency=bool(int(p.nav.state) & (1 << 31)) if p.nav is not None else None,
        navdata_age_s=p.nav_rate.age(now), picture_age_s=p.detect_rate.age(now),
        tag_age_s=None if p.last_tag_time is None else now - p.last_tag_time,
        plan_ok=p.plan is not None and p.plan_error is None,
        plan_detail=p.plan_error or (f"{p.plan.name}: {len(p.plan.waypoints)} waypoints"
                                     if p.plan is not None else "none"),
        table_ok=p.table is not None and p.table_error is None,
        table_detail=p.table_error or (f"{len(p.table.tags)} tags" if p.table is not None
                                       else "none"),
        airborne=demo is not None and is_airborne(demo.ctrl_state),
        profile=p.bundle.link.profile(), camera=config.station.camera)
    ui = config.station.ui
    return checklist.evaluate(inp, battery_floor=ui.takeoff_battery_pct, silence_s=config.silence_s,
                              video_silence_s=ui.video_silence_s, tag_recent_s=ui.tag_recent_s)


def build_snapshot(p: Pipeline, config: RuntimeConfig, now: float, events: tuple[Event, ...], *,
                   running: bool, clock_now: float) -> Snapshot:
    """The frozen Snapshot of the pipeline's state at runtime time ``now``."""
    link = link_view(p, now, config)
    target = distance = None
    engaged = p.engaged
    if p.autopilot is not None:
        report = autopilot_report(p.autopilot)
        target, distance = report.target, report.distance_mm
        _, state, monitor, failsafes = shown_autopilot(p, report)
    else:
        state, monitor, failsafes = "-", p.autopilot_error or "no plan", ()
    if p.recorded_ap is not None:               # a replay: the autopilot as it was recorded
        engaged, state, monitor, failsafes = p.recorded_ap
    manual = p.manual if p.manual is not None and now <= p.manual_deadline else None
    ap = AutopilotView(engaged=engaged, state=state, monitor=monitor, failsafes=failsafes,
                       command=command_text(p.last_sent), manual=manual, target=target,
                       distance_mm=distance)
    sightings = tuple(
        SightingView(value=int(s.value), rotation_deg=float(s.rotation_deg),
                     center=(float(s.center[0]), float(s.center[1])),
                     confidence=float(getattr(s, "confidence", 1.0)), age_s=now - t,
                     known=known, preview=preview, crop=crop,
                     colours=tuple(getattr(s, "colours", ()) or ()))
        for t, s, preview, known, crop in p.sightings)
    truth = None
    if p.bundle.truth is not None:
        truth = _truth_tuple(p.bundle.truth(clock_now))
    return Snapshot(
        time_s=now, mode=config.mode, target=config.target,
        running=running,
        navdata=navdata_view(p.nav, now - (p.nav_time or now)) if p.nav is not None else None,
        link=link, current=p.current, autopilot=ap,
        plan=plan_view(p.plan, p.queue) if p.plan is not None else None,
        table=table_view(p.table, p.untrusted_tags(), cover_radius_mm(p.plan)) if p.table is not None else None,
        sightings=sightings, trail=tuple(p.trail), odometry_trail=tuple(p.odo_trail),
        events=events, checklist=build_checklist(p, config, now), last_command=p.last_sent,
        truth=truth, errors=p.errors, camera=camera_view(p, now), alerts=p.alerts.pending(),
        replay=p.replay_view() if p.replay_view is not None else None,
        profile=p.bundle.link.profile(), camera_model=config.station.camera)


def camera_view(p: Pipeline, now: float) -> CameraView:
    """The camera panel's picture: the latest frame and the tags found in it."""
    channel = "bottom" if p.video_channel == 1 else "front"
    if p.frame is None:
        return CameraView(channel=channel, frame=None, age_s=None, marks=())
    t, frame, sightings = p.frame
    known = set(p.table.tags) if p.table is not None else set()
    marks = tuple(
        TagMark(value=int(s.value), known=int(s.value) in known,
                center=(float(s.center[0]), float(s.center[1])),
                circles=tuple((float(c[0]), float(c[1])) for c in getattr(s, "circles", ()) or ()),
                radius_px=float(getattr(s, "radius_px", 0.0)))
        for s in sightings)
    return CameraView(channel=channel, frame=frame, age_s=now - t, marks=marks, stamp=t)


def _truth_tuple(truth: Any) -> tuple[float, float, float, float] | None:
    if truth is None:
        return None
    if isinstance(truth, tuple):
        return tuple(float(v) for v in truth[:4])  # type: ignore[return-value]
    return (float(truth.x), float(truth.y), float(getattr(truth, "z", 0.0)),
            float(getattr(truth, "yaw_deg", getattr(truth, "psi_deg", 0.0))))

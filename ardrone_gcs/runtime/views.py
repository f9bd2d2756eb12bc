"""Building Snapshots (the one module that does): the pipeline's state at one instant, frozen.

``build_snapshot`` reads the pipeline through its read-only properties; the functions below it
are the pure conversions from the layers' values (Navdata, plans, tables, commands, link
counters) to the Snapshot's views. ``build_checklist`` is the pre-flight checklist of the
same state (the autopilot's start asks it too).
"""

from __future__ import annotations

import functools

from ardrone_gcs.link.profile import DroneProfile
from ardrone_gcs.messages import DroneCommand
from ardrone_gcs.plan.flight_plan import FlightPlan, FlightPlanQueue
from ardrone_gcs.plan.tag_table import TagTable
from ardrone_gcs.protocol.navdata import (AIRBORNE_STATES, EMERGENCY_BIT, FLY_BIT, Navdata,
                                          NavdataState, control_name,
                                          is_airborne as ctrl_airborne)
from ardrone_gcs.runtime import checklist
from ardrone_gcs.runtime.config import RuntimeConfig
from ardrone_gcs.runtime.pipeline import Pipeline
from ardrone_gcs.runtime.protocols import TruePose
from ardrone_gcs.runtime.snapshot import (AutopilotView, CameraView, CheckItem, Event, LinkView,
                                          NavdataView, PlanView, SightingView, Snapshot,
                                          TableView, TagMark, WaypointView)

_AIRBORNE_NAMES = frozenset(s.name for s in AIRBORNE_STATES)


# -- the snapshot ------------------------------------------------------------------------------
def build_snapshot(p: Pipeline, config: RuntimeConfig, now: float, events: tuple[Event, ...], *,
                   running: bool, clock_now: float) -> Snapshot:
    """The frozen Snapshot of the pipeline's state at runtime time ``now``."""
    (engaged, state, monitor, failsafes), report = p.shown_autopilot()
    ap = AutopilotView(engaged=engaged, state=state, monitor=monitor, failsafes=failsafes,
                       command=command_text(p.last_sent), manual=p.manual_now(now),
                       target=report.target if report is not None else None,
                       distance_mm=report.distance_mm if report is not None else None)
    sightings = tuple(
        SightingView(value=int(s.value), rotation_deg=float(s.rotation_deg),
                     center=(float(s.center[0]), float(s.center[1])),
                     confidence=float(s.confidence), age_s=now - t,
                     known=known, preview=preview, crop=crop, colours=tuple(s.colours))
        for t, s, preview, known, crop in p.sightings)
    truth = None
    if p.bundle.truth is not None:
        truth = _truth_tuple(p.bundle.truth(clock_now))
    nav, plan, table = p.nav, p.plan, p.table
    profile = p.link.profile()                 # once: the checklist reads it too
    return Snapshot(
        time_s=now, mode=config.mode, target=config.target,
        running=running,
        navdata=navdata_view(nav, now - (p.nav_time or now)) if nav is not None else None,
        link=link_view(p, now, config), current=p.current, autopilot=ap,
        plan=plan_view(plan, p.queue) if plan is not None else None,
        table=table_view(table, p.untrusted_tags(), cover_radius_mm(plan)) if table is not None
        else None,
        sightings=sightings, trail=p.trail, odometry_trail=p.odometry_trail,
        events=events, checklist=build_checklist(p, config, now, profile), last_command=p.last_sent,
        truth=truth, errors=p.errors, camera=camera_view(p, now), alerts=p.alerts.pending(),
        replay=p.replay_view(), profile=profile, camera_model=config.station.camera)


def build_checklist(p: Pipeline, config: RuntimeConfig, now: float,
                    profile: DroneProfile | None = None) -> tuple[CheckItem, ...]:
    """The pre-flight checklist of the pipeline's state at ``now`` (``profile``: the link's,
    when the caller has it already)."""
    nav, plan, table = p.nav, p.plan, p.table
    demo = nav.demo if nav is not None else None
    slot = p.slot
    inp = checklist.ChecklistInput(
        battery_pct=int(demo.battery_pct) if demo is not None else None,
        emergency=bool(int(nav.state) & EMERGENCY_BIT) if nav is not None else None,
        navdata_age_s=p.meters.nav_rate.age(now), picture_age_s=p.meters.detect_rate.age(now),
        tag_age_s=None if p.last_tag_time is None else now - p.last_tag_time,
        plan_ok=plan is not None and slot.plan_error is None,
        plan_detail=slot.plan_error or (f"{plan.name}: {len(plan.waypoints)} waypoints"
                                        if plan is not None else "none"),
        table_ok=table is not None and slot.table_error is None,
        table_detail=slot.table_error or (f"{len(table.tags)} tags" if table is not None
                                          else "none"),
        airborne=demo is not None and ctrl_airborne(demo.ctrl_state),
        profile=p.link.profile() if profile is None else profile, camera=config.station.camera)
    ui = config.station.ui
    return checklist.evaluate(inp, battery_floor=ui.takeoff_battery_pct, silence_s=config.silence_s,
                              video_silence_s=ui.video_silence_s, tag_recent_s=ui.tag_recent_s)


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
                circles=tuple((float(c[0]), float(c[1])) for c in s.circles),
                radius_px=float(s.radius_px))
        for s in sightings)
    return CameraView(channel=channel, frame=frame, age_s=now - t, marks=marks, stamp=t)


def _truth_tuple(truth: TruePose | None) -> tuple[float, float, float, float] | None:
    if truth is None:
        return None
    return (float(truth.x), float(truth.y), float(truth.z), float(truth.yaw_deg))


# -- the pure conversions ----------------------------------------------------------------------
def is_airborne(name: str) -> bool:
    """True for the names of the control states in which the drone is in the air."""
    return name in _AIRBORNE_NAMES


@functools.lru_cache(maxsize=64)
def flag_names(state: int) -> tuple[str, ...]:
    """Names of the set bits of a navdata ``state`` word (NavdataState names when known;
    cached: a flight shows a handful of state words, and a flag member per bit costs)."""
    names = []
    for i in range(32):
        if state >> i & 1:
            try:
                names.append(str(NavdataState(1 << i).name))
            except ValueError:
                names.append(f"bit{i}")
    return tuple(names)


def navdata_view(nav: Navdata, age_s: float) -> NavdataView:
    """A NavdataView of a decoded Navdata (demo option may be missing)."""
    state = int(nav.state)
    demo = nav.demo
    if demo is not None:
        ctrl = control_name(demo.ctrl_state)
        return NavdataView(
            sequence=int(nav.sequence), battery_pct=int(demo.battery_pct), control_state=ctrl,
            flags=flag_names(state), emergency=bool(state & EMERGENCY_BIT),
            flying=bool(state & FLY_BIT), altitude_mm=int(demo.altitude_mm),
            theta_deg=demo.theta_mdeg / 1000.0, phi_deg=demo.phi_mdeg / 1000.0,
            psi_deg=demo.psi_mdeg / 1000.0, vx_mm_s=float(demo.vx_mm_s),
            vy_mm_s=float(demo.vy_mm_s), vz_mm_s=float(demo.vz_mm_s), age_s=age_s)
    return NavdataView(
        sequence=int(nav.sequence), battery_pct=0, control_state="?", flags=flag_names(state),
        emergency=bool(state & EMERGENCY_BIT), flying=bool(state & FLY_BIT), altitude_mm=0,
        theta_deg=0.0, phi_deg=0.0, psi_deg=0.0, vx_mm_s=0.0, vy_mm_s=0.0, vz_mm_s=0.0,
        age_s=age_s)


def plan_view(plan: FlightPlan, queue: FlightPlanQueue | None) -> PlanView:
    """The plan as the queue holds it: reached waypoints, then current, next and pending."""
    state = queue.state() if queue is not None else None
    reached = tuple(state.reached) if state is not None else ()
    remaining = tuple(state.remaining) if state is not None else tuple(plan.waypoints)
    items = []
    for i, wp in enumerate(reached + remaining):
        k = i - len(reached)
        status = "reached" if k < 0 else "current" if k == 0 else "next" if k == 1 else "pending"
        items.append(WaypointView(i, float(wp.x), float(wp.y),
                                  None if wp.z is None else float(wp.z), status))
    current = len(reached) if remaining else None
    nxt = len(reached) + 1 if len(remaining) > 1 else None
    return PlanView(name=str(plan.name), path=str(plan.path), waypoints=tuple(items),
                    current=current, next=nxt)


def link_view(p: Pipeline, now: float, config: RuntimeConfig) -> LinkView:
    """The LinkView of a pipeline at ``now`` (runtime time), from its meters and link stats."""
    meters = p.meters
    try:
        stats = p.link.stats()
    except Exception:                               # no counters now: the runtime's own
        stats = None
    connected = p.nav_time is not None and now - p.nav_time <= config.silence_s
    if connected:
        status = "ok"
    elif p.nav_time is None:
        status = f"no answer from {config.target}: still trying"
    else:
        status = f"navdata lost {now - p.nav_time:.1f} s ago: still trying"
    if stats is None:
        return LinkView(
            connected=connected, status=status, navdata_hz=meters.nav_rate.rate(now),
            video_fps=meters.pic_rate.rate(now), detect_fps=meters.detect_rate.rate(now),
            navdata_loss_pct=meters.loss.loss_pct(), video_dropped=0, latency_ms=None,
            picture_age_s=meters.pic_rate.age(now), decode_ms=None, commands=0,
            errors=p.detect_errors, last_error=p.last_detect_error)
    nav, video = stats.navdata, stats.video
    accepted, lost = nav.accepted, nav.lost
    loss = 100.0 * lost / (accepted + lost) if accepted + lost else meters.loss.loss_pct()
    return LinkView(
        connected=connected, status=status, navdata_hz=float(nav.rate_hz),
        video_fps=float(video.rate_hz), detect_fps=meters.detect_rate.rate(now),
        navdata_loss_pct=loss, video_dropped=int(video.dropped),
        latency_ms=None if nav.latency_s is None else 1000.0 * float(nav.latency_s),
        picture_age_s=meters.pic_rate.age(now), decode_ms=video.decode_ms_mean,
        commands=int(stats.sender.commands), errors=int(stats.errors) + p.detect_errors,
        last_error=stats.last_error or p.last_detect_error)


def cover_radius_mm(plan: FlightPlan | None) -> float:
    """How far from a tag the drone may be, at the plan's altitude and any heading, with the tag
    still wholly in the bottom camera's view (the map shades that floor)."""
    from ardrone_gcs.position.coverage import DEFAULT_ALTITUDE_MM, camera_footprint
    from ardrone_gcs.vision.tagcode import TAG_SIZE_MM

    zs = [w.z for w in (plan.waypoints if plan is not None else ()) if w.z is not None]
    across, along = camera_footprint(float(zs[0]) if zs else DEFAULT_ALTITUDE_MM)
    return max(0.0, (min(across, along) - TAG_SIZE_MM * 2 ** 0.5) / 2.0)


def table_view(table: TagTable, untrusted: tuple[int, ...] = (), cover_mm: float = 0.0) -> TableView:
    """The tag table as sorted (value, x, y) triples, the rotated tags' yaws, the untrusted tags."""
    tags = tuple(sorted((int(v), float(p[0]), float(p[1])) for v, p in table.tags.items()))
    yaws = tuple(sorted((int(v), float(y)) for v, y in table.yaws.items()))
    return TableView(name=str(table.name), path=str(table.path), tags=tags, yaws=yaws,
                     untrusted=tuple(sorted(untrusted)), cover_mm=cover_mm)


def command_text(cmd: DroneCommand | None) -> str:
    """A DroneCommand in a few words: "takeoff", "hover", "pitch -0.20 roll +0.10 ..."."""
    if cmd is None:
        return "-"
    parts = []
    if cmd.action is not None:
        parts.append(cmd.action.value)
    if cmd.motion is not None:
        m = cmd.motion
        for name, v in (("pitch", m.pitch), ("roll", m.roll), ("gaz", m.gaz), ("yaw", m.yaw)):
            if abs(v) >= 0.005:                     # what shows as +0.00 is left out
                parts.append(f"{name} {v:+.2f}")
        if len(parts) == (1 if cmd.action else 0):
            parts.append("level")
    if not parts:
        parts.append("hover")
    return " ".join(parts)

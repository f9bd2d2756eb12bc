"""Pure conversions from the layers' values (Navdata, plans, tables, commands) to Snapshot views."""

from __future__ import annotations

from typing import Any

from ardrone_gcs.messages import DroneCommand
from ardrone_gcs.protocol.navdata import AIRBORNE_STATES, NavdataState, control_name
from ardrone_gcs.runtime.snapshot import LinkView, NavdataView, PlanView, TableView, WaypointView

EMERGENCY_BIT = int(NavdataState.EMERGENCY)
FLY_BIT = int(NavdataState.FLY)
_AIRBORNE_NAMES = frozenset(s.name for s in AIRBORNE_STATES)


def is_airborne(name: str) -> bool:
    """True for the names of the control states in which the drone is in the air."""
    return name in _AIRBORNE_NAMES


def flag_names(state: int) -> tuple[str, ...]:
    """Names of the set bits of a navdata ``state`` word (NavdataState names when known)."""
    names = []
    for i in range(32):
        if state >> i & 1:
            try:
                names.append(str(NavdataState(1 << i).name))
            except ValueError:
                names.append(f"bit{i}")
    return tuple(names)


def navdata_view(nav: Any, age_s: float) -> NavdataView:
    """A NavdataView of a decoded Navdata (demo option may be missing)."""
    state = int(nav.state)
    demo = getattr(nav, "demo", None)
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


def plan_view(plan: Any, queue: Any) -> PlanView:
    """The plan as the queue holds it: reached waypoints, then current, next and pending."""
    state = queue.state() if queue is not None else None
    reached = tuple(state.reached) if state is not None else ()
    remaining = tuple(state.remaining) if state is not None else tuple(plan.waypoints)
    items = []
    for i, wp in enumerate(reached + remaining):
        k = i - len(reached)
        status = "reached" if k < 0 else "current" if k == 0 else "next" if k == 1 else "pending"
        z = getattr(wp, "z", None)
        items.append(WaypointView(i, float(wp.x), float(wp.y), None if z is None else float(z),
                                  status))
    current = len(reached) if remaining else None
    nxt = len(reached) + 1 if len(remaining) > 1 else None
    return PlanView(name=str(getattr(plan, "name", "")), path=str(getattr(plan, "path", "")),
                    waypoints=tuple(items), current=current, next=nxt)


def link_view(pipe: Any, now: float, config: Any) -> LinkView:
    """The LinkView of a pipeline at ``now`` (runtime time), from its meters and link stats."""
    try:
        stats = pipe.bundle.link.stats()
    except Exception:
        stats = None
    connected = pipe.nav_time is not None and now - pipe.nav_time <= config.silence_s
    if connected:
        status = "ok"
    elif pipe.nav_time is None:
        status = f"no answer from {config.target}: still trying"
    else:
        status = f"navdata lost {now - pipe.nav_time:.1f} s ago: still trying"
    nav, video = getattr(stats, "navdata", None), getattr(stats, "video", None)
    sender = getattr(stats, "sender", None)
    latency = getattr(nav, "latency_s", None)
    accepted, lost = getattr(nav, "accepted", 0), getattr(nav, "lost", 0)
    loss = 100.0 * lost / (accepted + lost) if accepted + lost else pipe.loss.loss_pct()
    errors = int(getattr(stats, "errors", 0)) + pipe.detect_errors
    return LinkView(
        connected=connected, status=status,
        navdata_hz=float(getattr(nav, "rate_hz", pipe.nav_rate.rate(now))),
        video_fps=float(getattr(video, "rate_hz", pipe.pic_rate.rate(now))),
        detect_fps=pipe.detect_rate.rate(now), navdata_loss_pct=loss,
        video_dropped=int(getattr(video, "dropped", 0)),
        latency_ms=None if latency is None else 1000.0 * float(latency),
        picture_age_s=pipe.pic_rate.age(now), decode_ms=getattr(video, "decode_ms_mean", None),
        commands=int(getattr(sender, "commands", 0)), errors=errors,
        last_error=getattr(stats, "last_error", None) or pipe.last_detect_error)


def cover_radius_mm(plan: Any) -> float:
    """How far from a tag the drone may be, at the plan's altitude and any heading, with the tag
    still wholly in the bottom camera's view (the map shades that floor)."""
    from ardrone_gcs.position.coverage import DEFAULT_ALTITUDE_MM, camera_footprint
    from ardrone_gcs.vision.tagcode import TAG_SIZE_MM

    zs = [w.z for w in getattr(plan, "waypoints", ()) if getattr(w, "z", None) is not None]
    across, along = camera_footprint(float(zs[0]) if zs else DEFAULT_ALTITUDE_MM)
    return max(0.0, (min(across, along) - TAG_SIZE_MM * 2 ** 0.5) / 2.0)


def table_view(table: Any, untrusted: tuple[int, ...] = (), cover_mm: float = 0.0) -> TableView:
    """The tag table as sorted (value, x, y) triples, the rotated tags' yaws, the untrusted tags."""
    tags = tuple(sorted((int(v), float(p[0]), float(p[1])) for v, p in table.tags.items()))
    yaws = tuple(sorted((int(v), float(y)) for v, y in getattr(table, "yaws", {}).items()))
    return TableView(name=str(getattr(table, "name", "")), path=str(getattr(table, "path", "")),
                     tags=tags, yaws=yaws, untrusted=tuple(sorted(untrusted)), cover_mm=cover_mm)


def command_text(cmd: DroneCommand | None) -> str:
    """A DroneCommand in a few words: "takeoff", "hover", "pitch -0.20 roll +0.10 ..."."""
    if cmd is None:
        return "-"
    parts = []
    if cmd.action is not None:
        parts.append(cmd.action.value)
    if cmd.motion is not None:
        m = cmd.motion
        for name in ("pitch", "roll", "gaz", "yaw"):
            v = getattr(m, name)
            if abs(v) >= 0.005:                     # what shows as +0.00 is left out
                parts.append(f"{name} {v:+.2f}")
        if len(parts) == (1 if cmd.action else 0):
            parts.append("level")
    if not parts:
        parts.append("hover")
    return " ".join(parts)

"""Pure conversions from the layers' values (Navdata, plans, tables, commands) to Snapshot views."""

from __future__ import annotations

import math
from typing import Any

from ardrone_gcs.messages import DroneCommand
from ardrone_gcs.runtime.snapshot import NavdataView, PlanView, TableView, WaypointView

_CONTROL_NAMES = {0: "DEFAULT", 1: "INIT", 2: "LANDED", 3: "FLYING", 4: "HOVERING", 5: "TEST",
                  6: "TRANS_TAKEOFF", 7: "TRANS_GOTOFIX", 8: "TRANS_LANDING"}
_AIRBORNE = {"FLYING", "HOVERING", "TRANS_TAKEOFF", "TRANS_GOTOFIX", "TRANS_LANDING"}
EMERGENCY_BIT = 1 << 31
FLY_BIT = 1 << 0


def control_name(ctrl_state: int) -> str:
    """The major control state's name of a raw demo ``ctrl_state``."""
    major = (int(ctrl_state) >> 16) & 0xFFFF
    return _CONTROL_NAMES.get(major, f"?{major}")


def is_airborne(name: str) -> bool:
    """True for the control states in which the drone is in the air."""
    return name in _AIRBORNE


def flag_names(state: int) -> tuple[str, ...]:
    """Names of the set bits of a navdata ``state`` word (NavdataState names when known)."""
    try:
        from ardrone_gcs.protocol.navdata import NavdataState
    except ImportError:
        return tuple(f"bit{i}" for i in range(32) if state >> i & 1)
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


def plan_view(plan: Any, reached: int, current: int | None) -> PlanView:
    """The plan with each waypoint's status: ``reached`` waypoints are done, then current, next."""
    nxt = None if current is None or current + 1 >= len(plan.waypoints) else current + 1
    items = []
    for i, wp in enumerate(plan.waypoints):
        if current is not None and i == current:
            status = "current"
        elif nxt is not None and i == nxt:
            status = "next"
        elif i < reached:
            status = "reached"
        else:
            status = "pending"
        z = getattr(wp, "z", None)
        items.append(WaypointView(i, float(wp.x), float(wp.y), None if z is None else float(z),
                                  status))
    return PlanView(name=str(getattr(plan, "name", "")), path=str(getattr(plan, "path", "")),
                    waypoints=tuple(items), current=current, next=nxt)


def table_view(table: Any) -> TableView:
    """The tag table as sorted (value, x, y) triples."""
    tags = tuple(sorted((int(v), float(p[0]), float(p[1])) for v, p in table.tags.items()))
    return TableView(name=str(getattr(table, "name", "")), path=str(getattr(table, "path", "")),
                     tags=tags)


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
            if not math.isclose(v, 0.0, abs_tol=1e-4):
                parts.append(f"{name} {v:+.2f}")
        if len(parts) == (1 if cmd.action else 0):
            parts.append("level")
    if not parts:
        parts.append("hover")
    return " ".join(parts)

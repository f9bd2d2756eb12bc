"""FlightRecorder: writes one flight's log from what the runtime publishes (an observer).

``FlightRecorder.attach(runtime, path)`` subscribes a recorder to the runtime
(``Runtime.subscribe``): every datagram the link received from the drone and every AT datagram
it sent (with its time), each pipeline cycle (TICK with what the cycle used, then ESTIMATE +
TRUTH at each new navdata), each accepted tag fix with its correction, each event. Times in the
log are runtime times, so a replay sees the very numbers the pipeline saw. Thread-safe; a
failing disk stops the recording (one error event), never the flight. The runtime knows nothing
of it: it publishes, the recorder subscribes.
"""

from __future__ import annotations

import datetime as _dt
import json
import math
import os
import threading
import time
from pathlib import Path
from collections.abc import Callable, Collection, Sequence
from typing import Any

from ardrone_gcs import __version__
from ardrone_gcs.config import config_text
from ardrone_gcs.link.interface import Capture, Wire
from ardrone_gcs.messages import DroneCommand
from ardrone_gcs.position.current import CurrentData
from ardrone_gcs.position.tagfix import TagFix
from ardrone_gcs.protocol.navdata import Navdata
from ardrone_gcs.record.log import TICK_PAYLOAD, Kind, LogWriter
from ardrone_gcs.resources import LOG_DIR, LOG_SUFFIX, default_log_path
from ardrone_gcs.runtime import Runtime, TruePose
from ardrone_gcs.runtime.events import EventLog
from ardrone_gcs.runtime.observer import CycleReport, FixReport, SightingsReport
from ardrone_gcs.runtime.snapshot import Event
from ardrone_gcs.vision.sighting import Sighting

SUFFIX = LOG_SUFFIX
#: the log's record kind of each wire direction
WIRE_KINDS = {Wire.NAVDATA_RX: Kind.NAVDATA_RX, Wire.VIDEO_RX: Kind.VIDEO_RX, Wire.AT_TX: Kind.AT_TX}
#: every flight log this process opened, in order (the command line names the last one when an
#: internal error stops it)
LOGS_WRITTEN: list[Path] = []

__all__ = ["LOG_DIR", "SUFFIX", "FlightRecorder", "default_log_path", "estimate_payload",
           "fix_info", "flight_meta", "sightings_info", "tick_payload", "truth_payload"]


def _num(v: float | None) -> float | None:
    """A float for JSON (None stays None; inf/nan become None)."""
    if v is None:
        return None
    f = float(v)
    return f if math.isfinite(f) else None


def estimate_payload(c: CurrentData, nav: Navdata, nav_t: float | None,
                     reached: int) -> dict[str, Any]:
    """The ESTIMATE record of one CurrentData (documented in docs/flight-log.md)."""
    return {
        "tn": nav_t, "seq": int(nav.sequence),
        "x": float(c.x), "y": float(c.y), "yaw": float(c.yaw_deg), "alt": float(c.altitude_mm),
        "vx": float(c.vx), "vy": float(c.vy),
        "ox": float(c.odometry_x), "oy": float(c.odometry_y), "oyaw": float(c.odometry_yaw_deg),
        "fix": _num(c.fix_age_s), "sxy": _num(c.sigma_xy_mm), "syaw": _num(c.sigma_yaw_deg),
        "k": _num(c.odometry_scale),
        "acc": int(c.fixes_accepted), "rej": int(c.fixes_rejected),
        "bat": int(c.battery_pct), "ctrl": int(c.control_state), "fly": bool(c.flying),
        "em": bool(c.emergency), "wp": int(reached),
    }


def tick_payload(nav: Navdata | None, capture: Capture | None, t0: float) -> bytes:
    """What a cycle used: the navdata's sequence, the picture's receive time (runtime time) and
    the sequence of the navdata paired with it (-1 / NaN for none); see docs/flight-log.md."""
    cap_t = math.nan
    cap_seq = -1
    if capture is not None:
        cap_t = float(capture.received_at) - t0
        paired = capture.navdata
        cap_seq = int(paired.sequence) if paired is not None else -1
    return TICK_PAYLOAD.pack(int(nav.sequence) if nav is not None else -1, cap_t, cap_seq)


def truth_payload(t: TruePose) -> dict[str, Any]:
    """The TRUTH record of the simulator's true state."""
    return {"x": float(t.x), "y": float(t.y), "z": float(t.z), "yaw": float(t.yaw_deg),
            "roll": _num(t.roll_deg), "pitch": _num(t.pitch_deg), "ground": bool(t.on_ground),
            "bat": _num(t.battery_pct)}


class FlightRecorder:
    """One flight log being written; every method is thread-safe and never raises."""

    def __init__(self, path: str | Path, meta: dict[str, Any], *, t0: float,
                 truth: Callable[[float], TruePose | None] | None = None,
                 events: EventLog | None = None, overwrite: bool = False) -> None:
        self.path = Path(path)
        self.writer = LogWriter(self.path, meta, t0=t0, overwrite=overwrite)
        LOGS_WRITTEN.append(self.path)
        self.t0 = t0
        self._truth = truth
        self._events = events           # where a failing disk is reported
        self._lock = threading.Lock()
        self._last_nav: Navdata | None = None
        self._last_ap: tuple[bool, str, str, tuple[str, ...]] | None = None
        self.failed: str | None = None
        self.busy_s = 0.0               # CPU seconds spent inside the recorder (thread time)

    # -- attaching to a runtime ------------------------------------------------------------
    @classmethod
    def attach(cls, runtime: Runtime, path: str | Path) -> "FlightRecorder":
        """Record ``runtime`` (built, not started) into ``path``: a subscriber of it. An existing
        file there is refused unless the runtime's config says ``record_overwrite``."""
        overwrite = runtime.config.record_overwrite
        rec = cls(path, flight_meta(runtime), t0=0.0, truth=runtime.truth_at,
                  events=runtime.events, overwrite=overwrite)
        runtime.subscribe(rec)
        runtime.events.info(runtime.time_s(), f"recording to {rec.path}")
        return rec

    # -- the runtime's publications (runtime times) ----------------------------------------
    def on_datagram(self, kind: Wire, data: bytes, t: float) -> None:
        """A datagram that crossed the wire at runtime time ``t``."""
        self.datagram(WIRE_KINDS[kind], data, t + self.t0)

    def on_cycle(self, cycle: CycleReport) -> None:
        """A pipeline cycle: TICK, and ESTIMATE (+ TRUTH) when it took a new navdata."""
        self.after_cycle(cycle.now, cycle)

    def on_sightings(self, seen: SightingsReport) -> None:
        """Every tag of a searched picture (known to the table or not)."""
        self.sightings(seen.now, sightings_info(seen.sightings, seen.nav, seen.t_capture,
                                                seen.known))

    def on_fix(self, fix: FixReport) -> None:
        """An accepted tag fix and the correction it made."""
        self.fix(fix.now, fix_info(fix.result, fix.before, fix.after, fix.sightings,
                                   fix.t_capture))

    def on_command(self, now: float, command: DroneCommand) -> None:
        """A command decided (its AT datagrams are recorded as they leave)."""

    def on_event(self, event: Event) -> None:
        """An event of the log, as it happens."""
        self._write_json(Kind.EVENT, float(event.time_s),
                         {"type": "event", "level": event.level, "text": event.text})

    def on_close(self, now: float) -> None:
        """The runtime is closing: the closing record, flushed."""
        self.close(now)

    # -- writing -----------------------------------------------------------------------------
    def datagram(self, kind: Kind, data: bytes, t_link: float) -> None:
        """A datagram received (NAVDATA_RX, VIDEO_RX) or sent (AT_TX) at link time ``t_link``."""
        start = time.thread_time()
        self._write(kind, t_link - self.t0, bytes(data))
        self.add_cost(time.thread_time() - start)

    def after_cycle(self, now: float, cycle: CycleReport) -> None:
        """After the cycle at ``now``: TICK (with the navdata and picture the cycle used), the
        estimate (and truth) when it took a new navdata."""
        if self.failed is not None:
            return
        start = time.thread_time()
        self._write(Kind.TICK, now, tick_payload(cycle.nav, cycle.capture, cycle.link_t0))
        ap = cycle.autopilot
        if ap is not None and ap != self._last_ap:
            self._last_ap = ap                     # the autopilot as the pilot saw it
            self._write_json(Kind.EVENT, now, {"type": "autopilot", "engaged": ap[0],
                                               "state": ap[1], "monitor": ap[2],
                                               "failsafes": list(ap[3])})
        nav = cycle.nav
        if nav is not None and nav is not self._last_nav and cycle.current is not None:
            self._last_nav = nav
            self._write_json(Kind.ESTIMATE, now,
                             estimate_payload(cycle.current, nav, cycle.nav_time, cycle.reached))
            if self._truth is not None:
                try:
                    truth = self._truth(now)
                except Exception:                  # the truth is a nicety, never fatal
                    truth = None
                if truth is not None:
                    self._write_json(Kind.TRUTH, now, truth_payload(truth))
        self.add_cost(time.thread_time() - start)

    def fix(self, now: float, info: dict[str, Any]) -> None:
        """An accepted tag fix and the correction it made (an EVENT of type "fix")."""
        start = time.thread_time()
        self._write_json(Kind.EVENT, now, dict(info, type="fix"))
        self.add_cost(time.thread_time() - start)

    def sightings(self, now: float, info: dict[str, Any]) -> None:
        """Every tag of one picture, known or not (an EVENT of type "sightings": what
        ``survey table`` maps the floor from)."""
        self._write_json(Kind.EVENT, now, dict(info, type="sightings"))

    def add_cost(self, seconds: float) -> None:
        """Count CPU time spent for the recorder (also by the taps' extra work)."""
        with self._lock:
            self.busy_s += seconds

    def close(self, now: float | None = None) -> None:
        """Write a closing META record, flush and close (idempotent)."""
        with self._lock:
            if self.writer.closed:
                return
        if now is not None:
            self._write_json(Kind.META, now, {"type": "end", "records": self.writer.records})
        with self._lock:
            try:
                self.writer.close()
            except OSError as exc:
                self._fail(exc)

    # -- internals -------------------------------------------------------------------------
    def _write_json(self, kind: Kind, t: float, obj: Any) -> None:
        self._write(kind, t, json.dumps(obj, separators=(",", ":")).encode("utf-8"))

    def _write(self, kind: Kind, t: float, payload: bytes) -> None:
        if self.failed is not None:
            return
        with self._lock:
            if self.writer.closed:
                return
            try:
                self.writer.write_at(kind, t, payload)
            except (OSError, ValueError) as exc:
                self._fail(exc)

    def _fail(self, exc: Exception) -> None:
        self.failed = f"{type(exc).__name__}: {exc}"
        if self._events is not None:
            self._events.error(0.0, f"recording stopped: {self.failed}")


def sightings_info(sightings: Sequence[Sighting], nav: Navdata | None, t_capture: float,
                   known: Collection[int]) -> dict[str, Any]:
    """What a sightings record holds: every tag of one picture, known to the table or not, with
    its four circle centres (px) and the attitude and altitude of the capture's navdata."""
    demo = nav.demo if nav is not None else None
    info: dict[str, Any] = {"t_capture": float(t_capture), "nav": None, "tags": []}
    if nav is not None and demo is not None:
        info["nav"] = {"seq": int(nav.sequence), "alt": float(demo.altitude_mm),
                       "roll": float(demo.phi_mdeg) / 1000.0, "pitch": float(demo.theta_mdeg) / 1000.0,
                       "psi": float(demo.psi_mdeg) / 1000.0}
    for s in sightings:
        circles = [[float(u), float(v)] for u, v in s.circles]
        info["tags"].append({"v": int(s.value), "c": circles, "conf": float(s.confidence),
                             "known": int(s.value) in known})
    return info


def fix_info(result: TagFix | bool | None, before: CurrentData | None, after: CurrentData | None,
             sightings: Sequence[Sighting], t_capture: float) -> dict[str, Any]:
    """What a fix record holds: the tags, the fix pose and the correction of the estimate (the
    seed's fix is only True: its tags are the picture's)."""
    fix = result if isinstance(result, TagFix) else None
    tags = fix.tags if fix is not None else [int(s.value) for s in sightings]
    info: dict[str, Any] = {"t_capture": t_capture, "tags": [int(v) for v in tags]}
    if fix is not None:
        for key, value in (("x", fix.x), ("y", fix.y), ("yaw", fix.yaw_deg),
                           ("residual", fix.residual_mm)):
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                info[key] = float(value)
    if before is not None and after is not None:
        anchor = before.fix_age_s is None
        info["anchor"] = bool(anchor)
        info["dx"] = float(after.x - before.x)
        info["dy"] = float(after.y - before.y)
        info["dyaw"] = float((after.yaw_deg - before.yaw_deg + 180.0) % 360.0 - 180.0)
        info["since_fix_s"] = None if anchor or before.fix_age_s is None \
            or not math.isfinite(before.fix_age_s) else float(before.fix_age_s)
    return info


def flight_meta(runtime: Runtime) -> dict[str, Any]:
    """The header of a runtime's log: what flew where, with the plan and table texts embedded."""
    cfg = runtime.config
    plan, table = runtime.plan, runtime.table
    plan_path = Path(plan.path) if plan is not None and plan.path else cfg.plan
    table_path = cfg.tags or (Path(table.path) if table is not None and table.path else None)
    return {
        "format": "ardrone-gcs flight log", "program": f"ardrone-gcs {__version__}",
        "started": _dt.datetime.now().astimezone().isoformat(timespec="seconds"),
        "mode": cfg.mode, "target": cfg.target, "sim": bool(cfg.sim or cfg.mode == "lockstep"),
        "seed": cfg.seed, "tick_s": cfg.tick_s,
        "sim_config": str(cfg.sim_config) if cfg.sim_config else None,
        "plan": str(plan_path) if plan_path else None, "plan_yaml": _text(plan_path),
        "tags": str(table_path) if table_path else None, "tags_yaml": _text(table_path),
        "drone_host": runtime.drone_host,
        "estimator": runtime.estimator_name,
        "config": config_text(cfg.station, title="the configuration of this flight"),
    }


def _text(path: Path | None) -> str | None:
    if path is None:
        return None
    try:
        return Path(path).read_text(encoding="utf-8")
    except OSError:
        return None

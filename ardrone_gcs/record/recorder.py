"""FlightRecorder: writes one flight's log from the runtime (datagrams, cycles, estimates, events).

``FlightRecorder.attach(runtime, path)`` wraps the runtime's link sessions, command sender and
estimator (``record.taps``) so that every datagram received from the drone and every AT datagram
sent is written with its link time; the runtime calls ``after_cycle(now, pipe)`` after each
pipeline cycle (TICK with what the cycle used, then ESTIMATE + TRUTH at each new navdata, and
the EventLog's new lines). Times in the log are runtime times (link time minus the runtime's
t0), so a replay sees the very numbers the pipeline saw. Thread-safe; a failing disk stops the
recording (one error event), never the flight.
"""

from __future__ import annotations

import datetime as _dt
import json
import math
import threading
import time
from pathlib import Path
from typing import Any, Callable

from ardrone_gcs import __version__
from ardrone_gcs.record.log import TICK_PAYLOAD, Kind, LogWriter

#: the folder of the automatic logs, relative to the working directory
LOG_DIR = Path("logs")
SUFFIX = ".gcslog"


def default_log_path(label: str, when: _dt.datetime | None = None, folder: Path = LOG_DIR) -> Path:
    """``logs/2026-12-13T05-40-12-sim.gcslog``: a dated name (local time) that sorts by date."""
    stamp = (when or _dt.datetime.now()).strftime("%Y-%m-%dT%H-%M-%S")
    safe = "".join(c if c.isalnum() or c in "-_" else "-" for c in label) or "flight"
    path = folder / f"{stamp}-{safe}{SUFFIX}"
    n = 1
    while path.exists():
        n += 1
        path = folder / f"{stamp}-{safe}-{n}{SUFFIX}"
    return path


def _num(v: Any) -> Any:
    """A float for JSON (None stays None; inf/nan become None)."""
    if v is None:
        return None
    f = float(v)
    return f if math.isfinite(f) else None


def estimate_payload(c: Any, nav: Any, nav_t: float | None, reached: int) -> dict[str, Any]:
    """The ESTIMATE record of one CurrentData (documented in docs/flight-log.md)."""
    return {
        "tn": nav_t, "seq": int(getattr(nav, "sequence", 0)),
        "x": float(c.x), "y": float(c.y), "yaw": float(c.yaw_deg), "alt": float(c.altitude_mm),
        "vx": float(c.vx), "vy": float(c.vy),
        "ox": float(c.odometry_x), "oy": float(c.odometry_y), "oyaw": float(c.odometry_yaw_deg),
        "fix": _num(c.fix_age_s), "sxy": _num(c.sigma_xy_mm), "syaw": _num(c.sigma_yaw_deg),
        "k": _num(getattr(c, "odometry_scale", None)),
        "acc": int(getattr(c, "fixes_accepted", 0)), "rej": int(getattr(c, "fixes_rejected", 0)),
        "bat": int(c.battery_pct), "ctrl": int(c.control_state), "fly": bool(c.flying),
        "em": bool(c.emergency), "wp": int(reached),
    }


def tick_payload(nav: Any, capture: Any, t0: float) -> bytes:
    """What a cycle used: the navdata's sequence, the picture's receive time (runtime time) and
    the sequence of the navdata paired with it (-1 / NaN for none); see docs/flight-log.md."""
    cap_t = math.nan
    cap_seq = -1
    if capture is not None and getattr(capture, "received_at", None) is not None:
        cap_t = float(capture.received_at) - t0
        paired = getattr(capture, "navdata", None)
        cap_seq = int(paired.sequence) if paired is not None else -1
    return TICK_PAYLOAD.pack(int(nav.sequence) if nav is not None else -1, cap_t, cap_seq)


def truth_payload(t: Any) -> dict[str, Any]:
    """The TRUTH record of the simulator's true state."""
    return {"x": float(t.x), "y": float(t.y), "z": float(getattr(t, "z", 0.0)),
            "yaw": float(getattr(t, "yaw_deg", 0.0)), "roll": _num(getattr(t, "roll_deg", None)),
            "pitch": _num(getattr(t, "pitch_deg", None)),
            "ground": bool(getattr(t, "on_ground", False)),
            "bat": _num(getattr(t, "battery_pct", None))}


class FlightRecorder:
    """One flight log being written; every method is thread-safe and never raises."""

    def __init__(self, path: str | Path, meta: dict[str, Any], *, t0: float,
                 truth: Callable[[float], Any] | None = None, events: Any = None) -> None:
        self.path = Path(path)
        self.writer = LogWriter(self.path, meta, t0=t0)
        self.t0 = t0
        self._truth = truth
        self._events = events
        self._lock = threading.Lock()
        self._last_nav: Any = None
        self._seen_event: Any = None
        self.failed: str | None = None
        self.busy_s = 0.0               # CPU seconds spent inside the recorder (thread time)

    # -- attaching to a runtime ------------------------------------------------------------
    @classmethod
    def attach(cls, runtime: Any, path: str | Path) -> "FlightRecorder":
        """Record ``runtime`` (built, not started) into ``path``; returns the recorder."""
        from ardrone_gcs.record.taps import wrap_estimator, wrap_factory, wrap_link

        pipe = runtime.pipe
        bundle = pipe.bundle
        meta = flight_meta(runtime)
        rec = cls(path, meta, t0=getattr(runtime, "_t0", 0.0), truth=bundle.truth, events=runtime.events)
        wrap_link(bundle.link, rec)
        pipe.estimator = wrap_estimator(pipe.estimator, rec)
        runtime.factory = wrap_factory(runtime.factory, rec)
        runtime.events.info(runtime.time_s(), f"recording to {rec.path}")
        return rec

    # -- what the taps and the runtime call ------------------------------------------------
    def datagram(self, kind: Kind, data: bytes, t_link: float) -> None:
        """A datagram received (NAVDATA_RX, VIDEO_RX) or sent (AT_TX) at link time ``t_link``."""
        start = time.thread_time()
        self._write(kind, t_link - self.t0, bytes(data))
        self.add_cost(time.thread_time() - start)

    def after_cycle(self, now: float, pipe: Any) -> None:
        """After the cycle at ``now``: TICK (with the navdata and picture the cycle used), the
        estimate (and truth) when it took a new navdata, and the EventLog's new lines."""
        if self.failed is not None:
            return
        start = time.thread_time()
        self._write(Kind.TICK, now, tick_payload(pipe.nav, pipe.pic_token, self.t0))
        nav = pipe.nav
        if nav is not None and nav is not self._last_nav and pipe.current is not None:
            self._last_nav = nav
            self._write_json(Kind.ESTIMATE, now,
                             estimate_payload(pipe.current, nav, pipe.nav_time, pipe.reached))
            if self._truth is not None:
                try:
                    truth = self._truth(now + self.t0)
                except Exception:                  # the truth is a nicety, never fatal
                    truth = None
                if truth is not None:
                    self._write_json(Kind.TRUTH, now, truth_payload(truth))
        self._poll_events()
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
        """Write the last events and a closing META record, flush and close (idempotent)."""
        with self._lock:
            if self.writer.closed:
                return
        self._poll_events()
        if now is not None:
            self._write_json(Kind.META, now, {"type": "end", "records": self.writer.records})
        with self._lock:
            try:
                self.writer.close()
            except OSError as exc:
                self._fail(exc)

    # -- internals -------------------------------------------------------------------------
    def _poll_events(self) -> None:
        events = self._events
        if events is None:
            return
        all_events = events.events()
        if not all_events or all_events[-1] is self._seen_event:
            return
        start = 0
        for i in range(len(all_events) - 1, -1, -1):
            if all_events[i] is self._seen_event:
                start = i + 1
                break
        self._seen_event = all_events[-1]
        for e in all_events[start:]:
            self._write_json(Kind.EVENT, float(e.time_s),
                             {"type": "event", "level": e.level, "text": e.text})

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


def flight_meta(runtime: Any) -> dict[str, Any]:
    """The header of a runtime's log: what flew where, with the plan and table texts embedded."""
    cfg = runtime.config
    pipe = runtime.pipe
    plan_path = Path(pipe.plan.path) if pipe.plan is not None and getattr(pipe.plan, "path", None) \
        else cfg.plan
    table_path = cfg.tags or (Path(pipe.table.path) if pipe.table is not None
                              and getattr(pipe.table, "path", None) else None)
    link = pipe.bundle.link
    drone = getattr(getattr(link, "navdata", None), "drone", None)
    return {
        "format": "ardrone-gcs flight log", "program": f"ardrone-gcs {__version__}",
        "started": _dt.datetime.now().astimezone().isoformat(timespec="seconds"),
        "mode": cfg.mode, "target": cfg.target, "sim": bool(cfg.sim or cfg.mode == "lockstep"),
        "seed": cfg.seed, "tick_s": cfg.tick_s,
        "sim_config": str(cfg.sim_config) if cfg.sim_config else None,
        "plan": str(plan_path) if plan_path else None, "plan_yaml": _text(plan_path),
        "tags": str(table_path) if table_path else None, "tags_yaml": _text(table_path),
        "drone_host": drone[0] if drone else None,
        "estimator": type(pipe.estimator).__name__ if pipe.estimator is not None else None,
    }


def _text(path: Path | None) -> str | None:
    if path is None:
        return None
    try:
        return Path(path).read_text(encoding="utf-8")
    except OSError:
        return None

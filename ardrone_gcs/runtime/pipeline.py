"""Pipeline: one cycle of navdata -> position -> autopilot -> command, and video -> tags -> position."""

from __future__ import annotations

import collections
from pathlib import Path
from dataclasses import dataclass
from typing import Any, Callable

from ardrone_gcs.messages import Action, DroneCommand, Motion
from ardrone_gcs.runtime import files
from ardrone_gcs.runtime.config import RuntimeConfig
from ardrone_gcs.runtime.events import AlertBoard, EventLog
from ardrone_gcs.runtime.meters import RateMeter, SequenceLoss
from ardrone_gcs.runtime.protocols import AutopilotPart, Estimator
from ardrone_gcs.runtime.observer import CycleReport, FixReport, Observer, SightingsReport
from ardrone_gcs.runtime.parts import LinkBundle, PartsFactory, autopilot_report
from ardrone_gcs.protocol.navdata import control_name
from ardrone_gcs.runtime.views import EMERGENCY_BIT


@dataclass(frozen=True)
class Decoded:
    """A picture searched for tags outside the runtime's lock."""

    token: Any                    # the link's Capture (identity tells new from old)
    t_capture: float | None       # link time of the capture (its navdata), None: unknown
    sightings: tuple[Any, ...]
    previews: tuple[tuple[str, ...], ...]
    error: str | None = None
    nav: Any = None               # the navdata of the capture instant, if the link paired one
    frame: Any = None             # the picture as BGR (numpy, read-only) for the camera panel
    crops: tuple[Any, ...] = ()   # per sighting: its tag cut out of the picture (BGR), or None


def decode(factory: PartsFactory, capture: Any, *, detect: bool = True) -> Decoded:
    """Convert one captured picture, detect its tags (unless ``detect`` is False: the front
    camera sees no floor), cut out and preview each tag (pure, unlocked)."""
    picture = getattr(capture, "picture", capture)
    t = getattr(capture, "navdata_at", None)
    if t is None:
        t = getattr(capture, "received_at", None)
    nav = getattr(capture, "navdata", None)
    try:
        bgr = factory.to_bgr(picture)
        frame = _frozen(bgr)
        sightings = tuple(factory.detect_tags(bgr)) if detect else ()
        previews, crops = [], []
        for s in sightings:
            try:
                previews.append(tuple(factory.preview(bgr, s)))
            except Exception:                     # a preview is decoration, never fatal
                previews.append(())
            crops.append(tag_crop(frame, s))
        return Decoded(capture, t, sightings, tuple(previews), None, nav, frame, tuple(crops))
    except Exception as exc:
        return Decoded(capture, t, (), (), f"{type(exc).__name__}: {exc}", nav)


def _frozen(image: Any) -> Any:
    """``image`` marked read-only when it is a numpy array (snapshots share it with the UI)."""
    flags = getattr(image, "flags", None)
    if flags is not None and getattr(image, "ndim", 0) == 3:
        flags.writeable = False
        return image
    return None


def tag_crop(frame: Any, sighting: Any) -> Any:
    """The square of the picture around a sighting's four circles (a read-only view), or None."""
    circles = getattr(sighting, "circles", None)
    if frame is None or not circles:
        return None
    radius = float(getattr(sighting, "radius_px", 0.0))
    xs = [c[0] for c in circles]
    ys = [c[1] for c in circles]
    cx, cy = (min(xs) + max(xs)) / 2, (min(ys) + max(ys)) / 2
    half = max(max(xs) - min(xs), max(ys) - min(ys)) / 2 + 2.2 * radius
    h, w = frame.shape[:2]
    x0, x1 = max(0, int(cx - half)), min(w, int(cx + half) + 1)
    y0, y1 = max(0, int(cy - half)), min(h, int(cy + half) + 1)
    if x1 - x0 < 2 or y1 - y0 < 2:
        return None
    return frame[y0:y1, x0:x1]


class Pipeline:
    """The runtime's mutable state and the cycle that moves it; callers hold the runtime lock."""

    def __init__(self, config: RuntimeConfig, factory: PartsFactory, events: EventLog,
                 t0: float, observers: list[Observer] | None = None) -> None:
        self.config = config
        self.observers: list[Observer] = observers if observers is not None else []
        self.factory = factory
        self.bundle = LinkBundle(link=None)
        self.t0 = t0                  # link times minus t0 = runtime times
        self.events = events
        self.estimator: Estimator | None = None
        self.autopilot: AutopilotPart | None = None
        self.autopilot_error: str | None = None
        self.plan: Any = None
        self.queue: Any = None
        self.table: Any = None
        self.plan_error: str | None = None
        self.table_error: str | None = None
        self.reached = 0
        self.nav: Any = None
        self.nav_time: float | None = None
        self.started_at: float | None = None    # runtime time the link was started
        self.nav_rate = RateMeter()
        self.loss = SequenceLoss()
        self.pic_token: Any = None
        self.pic_rate = RateMeter()
        self.detect_rate = RateMeter()
        self.detect_errors = 0
        self.last_detect_error: str | None = None
        self.sightings: collections.deque[tuple[float, Any, tuple[str, ...], bool, Any]] = \
            collections.deque(maxlen=config.station.ui.sightings_len)
        #: the camera being shown: 1 = bottom (the tags), 0 = front (spec: video:video_channel)
        self.video_channel = 1
        #: the latest picture for the camera panel: (runtime time, BGR frame, its sightings)
        self.frame: tuple[float, Any, tuple[Any, ...]] | None = None
        self.last_tag_time: float | None = None
        self.trail: collections.deque[tuple[float, float]] = collections.deque(maxlen=config.station.ui.trail_len)
        self.odo_trail: collections.deque[tuple[float, float]] = collections.deque(maxlen=config.station.ui.trail_len)
        self.last_trail_t = -1e9
        self.current: Any = None
        self.engaged = False
        self.manual: Motion | None = None
        self.manual_deadline = 0.0
        self.last_sent: DroneCommand | None = None
        self.last_step_t = -1e9
        self.errors = 0
        self.alerts = AlertBoard()
        #: the autopilot as shown: (engaged, state, monitor, failsafes), for the flight log
        self.ap_seen: tuple[bool, str, str, tuple[str, ...]] | None = None
        #: a replay: where it stands (a callable giving a ReplayView), None when live
        self.replay_view: Any = None
        #: a replay's recorded autopilot view (shown instead of this pipeline's own)
        self.recorded_ap: tuple[bool, str, str, tuple[str, ...]] | None = None
        self.plan_edited = False
        #: why the autopilot is off after finishing ("plan done: landed"), until it is on again
        self.finished: str | None = None
        self._prev: dict[str, Any] = {}
        self._now = 0.0                   # the time of the cycle running (for observers)

    # -- files -----------------------------------------------------------------------------
    def read_files(self, now: float, plan_path: Path | None, tags_path: Path | None
                   ) -> tuple[Any, Any, str | None, str | None]:
        """(plan, table, plan_error, table_error) of the files; each problem an event."""
        return files.read_files(self.factory, self.events, now, plan_path, tags_path)

    def install(self, now: float, plan: Any, table: Any, plan_error: str | None = None,
                table_error: str | None = None) -> None:
        """Make ``plan`` and ``table`` the current ones: queue, autopilot, estimator."""
        files.install(self, self.factory, self.events, now, plan, table, plan_error,
                      table_error)

    # -- sense to act -----------------------------------------------------------------------
    def answer_navdata(self, now: float) -> None:
        """A navdata was just accepted (the link's navdata callback, in its wake-up): the
        position calculator takes it and the autopilot's answer leaves at once (``send_now``);
        the sender's 30 ms grid repeats it. Events and the rest wait for ``tick``."""
        self._now = now
        try:
            if self._take_navdata(now):
                self._update_current(now)
                self._step_autopilot(now, new_nav=True)
        except Exception as exc:                    # counted and reported, never fatal
            self.errors += 1
            self.events.error(now, f"pipeline: {type(exc).__name__}: {exc}")

    # -- one cycle -------------------------------------------------------------------------
    def tick(self, now: float, decoded: Decoded | None) -> None:
        """Take what the link received (a navdata not answered yet, a searched picture), update
        position, run the autopilot when due, watch the state for events."""
        self._now = now
        try:
            new_nav = self._take_navdata(now)
            if decoded is not None:
                self._take_picture(now, decoded)
            self._update_current(now)
            self._update_queue()
            if self.manual is not None and now > self.manual_deadline:
                self.manual = None
                self.send(DroneCommand())
                self.events.info(now, "manual released: hover")
            self._step_autopilot(now, new_nav=new_nav)
            self._watch(now)
        except Exception as exc:                    # counted and reported, never fatal
            self.errors += 1
            self.events.error(now, f"pipeline: {type(exc).__name__}: {exc}")

    def _step_autopilot(self, now: float, *, new_nav: bool) -> None:
        """One autopilot step on a new navdata (its answer leaves at once), else every 0.1 s."""
        if not (self.engaged and self.autopilot is not None and self.current is not None):
            return
        if not new_nav and now - self.last_step_t < 0.1:
            return
        self.last_step_t = now
        cmd = self.autopilot.step(self.current, now)
        if cmd is not None and cmd != self.last_sent:
            self.send(cmd)
        if new_nav and cmd is not None and cmd.action not in _SENT_AT_ONCE:
            self.bundle.link.send_now()          # the answer: REF + PCMD now, off the grid

    def send(self, cmd: DroneCommand, now: float | None = None) -> None:
        """Hand one command to the link's command sender (and tell the observers)."""
        self.bundle.link.send(cmd)
        self.last_sent = cmd
        if self.observers:
            self.tell(lambda o: o.on_command(self._now if now is None else now, cmd))

    def tell(self, call: Callable[[Observer], None]) -> None:
        """``call`` each observer; an observer's error is counted and reported, never raised."""
        for observer in self.observers:
            try:
                call(observer)
            except Exception as exc:
                self.errors += 1
                self.events.error(self._now, f"observer {type(observer).__name__}: "
                                              f"{type(exc).__name__}: {exc}")

    def cycle_report(self, now: float) -> CycleReport:
        """What the cycle at ``now`` used and estimated (for the observers)."""
        return CycleReport(now, self.nav, self.nav_time, self.pic_token, self.current,
                           self.reached, self.t0, self.ap_seen)

    def wants_picture(self) -> Any:
        """The link's latest capture if it is one this pipeline has not handled yet."""
        token = self.bundle.link.latest_capture()
        if token is None or token is self.pic_token:
            return None
        return token

    def _take_navdata(self, now: float) -> bool:
        latest = self.bundle.link.latest_navdata()
        if latest is None or latest[0] is self.nav:
            return False
        nav, t = latest
        t = min(now, t - self.t0)
        self.nav = nav
        self.nav_time = t
        self.nav_rate.mark(t)
        self.loss.see(int(nav.sequence))
        if self.estimator is not None:
            self.estimator.on_navdata(nav, t)
        return True

    def _take_picture(self, now: float, decoded: Decoded) -> None:
        self.pic_token = decoded.token
        t_capture = now if decoded.t_capture is None else min(now, decoded.t_capture - self.t0)
        self.pic_rate.mark(now)
        if decoded.error is not None:
            self.detect_errors += 1
            self.last_detect_error = decoded.error
            if self.detect_errors in (1, 10, 100) or self.detect_errors % 1000 == 0:
                self.events.warning(now, f"tags: {decoded.error} ({self.detect_errors} so far)")
            return
        self.detect_rate.mark(now)
        if decoded.frame is not None:
            self.frame = (now, decoded.frame, decoded.sightings)
        if not decoded.sightings:
            return
        self.last_tag_time = now
        known = set(self.table.tags) if self.table is not None else set()
        crops = decoded.crops or (None,) * len(decoded.sightings)
        for s, preview, crop in zip(decoded.sightings, decoded.previews, crops):
            self.sightings.appendleft((now, s, preview, int(s.value) in known, crop))
        if self.estimator is not None and self.nav is not None:
            sightings = list(decoded.sightings)
            if self.observers:
                seen = SightingsReport(now, tuple(sightings), decoded.nav, t_capture,
                                       frozenset(known))
                self.tell(lambda o: o.on_sightings(seen))
            before = self.estimator.current(now) if self.observers else None
            result = self.estimator.on_sightings(sightings, decoded.nav, t_capture, now)
            if result and self.observers:    # current() is pure: asking it changes nothing
                report = FixReport(now, result, before, self.estimator.current(now),
                                   tuple(sightings), t_capture)
                self.tell(lambda o: o.on_fix(report))
            self._report_moved(now)

    def _report_moved(self, now: float) -> None:
        """A tag the estimator found moved (no longer used) becomes a warning event, once."""
        moved = getattr(self.estimator, "moved", None)
        if not isinstance(moved, dict):
            return
        told = self._prev.setdefault("moved", set())
        for value, tag in moved.items():
            if value not in told:
                told.add(value)
                self.events.warning(now, tag.text())
        revoked = getattr(self.estimator, "revoked", ())
        for m, by, _ in revoked[self._prev.get("revoked", 0):]:
            told.discard(m.value)
            self.events.warning(now, f"tag {m.value} trusted again: tag {by} disagrees the same way, "
                                     f"so the estimate, not the tags, had drifted (re-anchored)")
        self._prev["revoked"] = len(revoked)

    def untrusted_tags(self) -> tuple[int, ...]:
        """The tags found moved in this flight (the estimator no longer uses them)."""
        moved = getattr(self.estimator, "moved", None)
        return tuple(sorted(moved)) if isinstance(moved, dict) else ()

    def _update_current(self, now: float) -> None:
        if self.estimator is None or self.nav is None:
            return
        self.current = self.estimator.current(now)
        c = self.current
        if now - self.last_trail_t >= self.config.station.ui.trail_every_s:
            self.last_trail_t = now
            self.odo_trail.append((float(c.odometry_x), float(c.odometry_y)))
            if c.fix_age_s is not None:        # before a first fix x, y are not world coordinates
                self.trail.append((float(c.x), float(c.y)))
        if c.fix_age_s is not None and "fixed" not in self._prev:
            self._prev["fixed"] = True
            self.events.info(now, f"first tag fix: x {c.x:.0f} y {c.y:.0f} yaw {c.yaw_deg:.1f}")

    def _landed(self) -> bool:
        demo = getattr(self.nav, "demo", None) if self.nav is not None else None
        return demo is not None and control_name(demo.ctrl_state) == "LANDED"

    def _update_queue(self) -> None:
        self.reached = len(self.queue.state().reached) if self.queue is not None else 0

    # -- state changes become events -------------------------------------------------------
    def _changed(self, key: str, value: Any) -> bool:
        old = self._prev.get(key, _UNSET)
        self._prev[key] = value
        return old is not _UNSET and old != value

    def _watch(self, now: float) -> None:
        connected = self.nav_time is not None and now - self.nav_time <= self.config.silence_s
        target = self.config.target
        if self._changed("connected", connected):
            if connected:
                again = self._prev.get("lost_at")
                self.events.info(now, f"navdata from {target}" if again is None else
                                 f"navdata from {target} again after {now - again:.1f} s")
            else:
                self._prev["lost_at"] = now
                self.events.warning(now, f"navdata lost: nothing from {target} for "
                                         f"{self.config.silence_s:.1f} s: still trying")
                self.alerts.raise_(now, "link", f"LINK LOST: no navdata from {target}")
        elif (self.nav_time is None and "warned" not in self._prev and self.started_at is not None
              and now - self.started_at >= self.config.bringup_s):
            self._prev["warned"] = True         # once: the drone never answered
            self.events.warning(now, f"no answer from {target} after "
                                     f"{self.config.bringup_s:.0f} s: still trying")
        if self.nav is not None:
            state = int(self.nav.state)
            demo = getattr(self.nav, "demo", None)
            if demo is not None:
                ctrl = control_name(demo.ctrl_state)
                old = self._prev.get("ctrl")
                if self._changed("ctrl", ctrl):
                    self.events.info(now, f"drone {old} -> {ctrl}")
                low = demo.battery_pct < self.config.station.ui.takeoff_battery_pct
                if self._changed("low", low) and low:
                    self.events.warning(now, f"battery low: {demo.battery_pct}%")
                    self.alerts.raise_(now, "battery", f"LOW BATTERY: {demo.battery_pct}%")
            emergency = bool(state & EMERGENCY_BIT)
            if self._changed("emergency", emergency) or (emergency and "em0" not in self._prev):
                self._prev["em0"] = True
                if emergency:
                    self.events.error(now, "EMERGENCY: motors cut")
                else:
                    self.events.info(now, "emergency cleared")
        pic_age = self.pic_rate.age(now)
        video = pic_age is not None and pic_age <= self.config.station.ui.video_silence_s
        if self._changed("video", video):
            self.events.info(now, "video flowing") if video else self.events.warning(now, "video stopped")
        if self.autopilot is not None:
            report = autopilot_report(self.autopilot)
            ap_state, monitor, failsafes, on = report.state, report.monitor, report.failsafes, report.on
            self.ap_seen = shown_autopilot(self, report)
            if self.engaged and on is False:          # the monitor switched itself off
                self.engaged = False
                self.events.warning(now, f"autopilot switched itself off: {monitor}")
            old = self._prev.get("ap")
            if self._changed("ap", ap_state):
                self.events.info(now, f"autopilot {old} -> {ap_state}")
            old_fs = self._prev.get("fs", ())
            if self._changed("fs", failsafes) and failsafes:
                self.events.warning(now, "failsafe: " + ", ".join(failsafes))
                new = [f for f in failsafes if f not in old_fs and f != "pilot_stop"]
                if new:
                    self.alerts.raise_(now, "failsafe", f"FAILSAFE {', '.join(new)}: {monitor}")
        if self.engaged and self.queue is not None and self.reached and \
                self.queue.state().current is None and self._landed():
            # the plan is flown and the drone is down: the switch goes off, so that the status
            # line, the autopilot panel and the plan panel all say the same thing
            self.engaged = False
            if self.autopilot is not None:
                self.autopilot.set_enabled(False)
            self.finished = "plan done: landed"
            self.events.info(now, "plan done: landed, autopilot off")
        if self.queue is not None and self._changed("reached", self.reached) and self.reached:
            state = self.queue.state()
            wp = state.reached[-1]
            left = len(state.remaining)
            self.events.info(now, f"waypoint {self.reached} reached ({wp.x:.0f}, {wp.y:.0f}), "
                                  f"{left} to go")


_UNSET = object()


def shown_autopilot(p: "Pipeline", report: Any) -> tuple[bool, str, str, tuple[str, ...]]:
    """(engaged, state, monitor, failsafes) as the pilot sees them (the snapshot's view)."""
    state, monitor = report.state, report.monitor
    if not p.engaged and report.on:
        # switched off by the pilot (a key, manual flight): the autopilot is not stepped
        # while off, so its switch and its last status wait for the next cycle
        state, monitor = "Off", "off: the pilot flies"
    if not p.engaged and p.finished is not None:
        state, monitor = "Off", p.finished
    return (bool(p.engaged), str(state), str(monitor), tuple(report.failsafes))
#: actions the sender sends at once by itself (and repeats until confirmed)
_SENT_AT_ONCE = (Action.LAND, Action.EMERGENCY)

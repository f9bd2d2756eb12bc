"""Runtime: builds, starts and stops the pipeline in real time or lockstep; makes Snapshots."""

from __future__ import annotations

import argparse
import dataclasses
import threading
import time
from pathlib import Path
from typing import TYPE_CHECKING, Callable

from ardrone_gcs.clock import Clock, ManualClock, MonotonicClock
from ardrone_gcs.errors import InternalError
from ardrone_gcs.link.interface import Capture, Wire
from ardrone_gcs.link.realtime import raise_thread_priority
from ardrone_gcs.messages import Action, DroneCommand, Motion
from ardrone_gcs.plan.flight_plan import FlightPlan, Waypoint
from ardrone_gcs.plan.tag_table import TagTable
from ardrone_gcs.protocol.navdata import EMERGENCY_BIT, Navdata, control_name
from ardrone_gcs.runtime.config import RuntimeConfig, config_from_args
from ardrone_gcs.runtime.events import EventLog
from ardrone_gcs.runtime.observer import Observer
from ardrone_gcs.runtime.parts import PartsFactory
from ardrone_gcs.runtime.pipeline import Decoded, Pipeline, ShownAutopilot, decode
from ardrone_gcs.runtime.protocols import TruePose
from ardrone_gcs.runtime.snapshot import Event, ReplayView, Snapshot
from ardrone_gcs.runtime.views import build_checklist, build_snapshot, is_airborne
from ardrone_gcs.threads import NamedThread

if TYPE_CHECKING:
    from ardrone_gcs.sim.scenario import Scenario

#: leaving while airborne: LAND is repeated until the navdata says landed, at most this long
#: (the drone's own landing takes 2-4 s from 1 m)
LEAVE_LAND_TIMEOUT_S = 8.0
_WATCHDOG = ("the drone's own watchdog will act: without commands for general:com_watchdog "
             "(2 s) it hovers, then lands")

#: real time: the pipeline's cycle runs on each picture and operator command (the navdata's
#: answer runs in the link's navdata callback), and at least this often: the manual dead-man,
#: the autopilot's 0.1 s step without navdata, the link-lost watch. 5 ms cost ~200 idle cycles
#: a second (issue 19 measured the station's CPU); 20 ms ~60 cycles a second, 40 ms ~45 (each
#: 0.15-0.4 ms); at 0.1 s the 15 fps pictures make most cycles (~20 a second)
IDLE_CYCLE_S = 0.1
#: the detector's longest sleep between pictures (the link wakes it at each new one; this
#: bounds how long ``close`` waits for it)
DETECT_WAIT_S = 0.05


class Runtime:
    """Owns the link (or simulator), decoder, detector, estimator and autopilot.

    Real time: ``start()`` starts the link and two named workers. A navdata goes through the
    position calculator and the autopilot in the link's navdata callback (its own wake-up, on
    ``link-navdata``), so the answer leaves at once; ``runtime-detector`` converts each new
    picture and searches it for tags, never in a navdata's way; ``runtime-pipeline`` applies
    the sightings, runs the dead-man, the 0.1 s autopilot step without navdata and the
    events. Lockstep: ``step(dt)`` advances a ManualClock, the in-process simulator and the
    pipeline; nothing else moves. Operator methods are thread-safe.
    """

    def __init__(self, config: RuntimeConfig, factory: PartsFactory | None = None) -> None:
        self.config = config
        self.factory = factory or PartsFactory()
        self._observers: list[Observer] = []
        self.events = EventLog(config.station.ui.event_len, listener=self._on_event)
        self._lock = threading.RLock()
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._detector: threading.Thread | None = None
        self._decoded: Decoded | None = None     # the detector's latest result, not yet applied
        self.priority = "normal"                 # what runtime-pipeline got (fifo, nice -10)
        self._started = False
        self._closed = False
        self.clock: Clock = ManualClock() if config.mode == "lockstep" else MonotonicClock()
        self._t0 = self.clock.now()
        self.pipe = Pipeline(config, self.factory, self.events, self._t0, self._observers)
        now = self.time_s()
        self.pipe.install(now, *self.pipe.read_files(now, config.plan, config.tags))
        plan = self.pipe.plan
        first = plan.waypoints[0] if plan is not None and plan.waypoints else None
        start = (first.x, first.y) if first is not None else None
        scenario = None
        if config.mode == "lockstep" or config.sim:
            scenario = self.factory.load_scenario(config.sim_config, config.seed, start)
            scenario = _floor_of_table(scenario, config.sim_config, self.pipe.table)
        if config.mode == "lockstep":
            assert isinstance(self.clock, ManualClock)
            bundle = self.factory.make_lockstep_link(scenario, self.clock, config.station,
                                                     on_navdata=self._on_navdata)
        else:
            address = config.sim_address if config.sim else config.drone_address
            bundle = self.factory.make_realtime_link(
                address, scenario, config.station, on_navdata=self._on_navdata)
        self.pipe.attach(bundle)
        bundle.link.watch(self._on_wire)
        if config.record is not None:
            if config.recorder is None:
                self.events.warning(self.time_s(), f"no recorder given: {config.record} is not "
                                                   "written")
            else:
                config.recorder(self, config.record)

    # -- observers ---------------------------------------------------------------------------
    def subscribe(self, observer: Observer) -> None:
        """Tell ``observer`` from now on what crosses the wire, each cycle, fix, command and
        event, and the end (``runtime.observer``)."""
        self._observers.append(observer)

    @property
    def observers(self) -> tuple[Observer, ...]:
        """The subscribers, in subscription order."""
        return tuple(self._observers)

    @property
    def plan(self) -> FlightPlan | None:
        """The flight plan in place (None without one)."""
        return self.pipe.plan

    @property
    def table(self) -> TagTable | None:
        """The tag table in place (None without one)."""
        return self.pipe.table

    @property
    def estimator_name(self) -> str | None:
        """The class name of the position calculator in place."""
        return type(self.pipe.estimator).__name__ if self.pipe.estimator is not None else None

    @property
    def drone_host(self) -> str:
        """The address the link talks to (the simulator's in lockstep and with --sim)."""
        c = self.config
        return c.sim_address if c.sim or c.mode == "lockstep" else c.drone_address

    def truth_at(self, now: float) -> TruePose | None:
        """The simulator's true pose at runtime time ``now`` (None: no simulator, or not yet)."""
        truth = self.pipe.bundle.truth
        return None if truth is None else truth(self._t0 + now)

    def _on_wire(self, kind: Wire, data: bytes, t_link: float) -> None:
        """The link's wire listener (its threads): every datagram, in runtime time."""
        if self._observers:
            t = t_link - self._t0
            self.pipe.tell(lambda o: o.on_datagram(kind, data, t))

    def _on_event(self, event: Event) -> None:
        if self._observers:
            self.pipe.tell(lambda o: o.on_event(event))

    def _published_cycle(self, now: float) -> None:
        if self._observers:
            report = self.pipe.cycle_report(now)
            self.pipe.tell(lambda o: o.on_cycle(report))

    # -- construction helpers --------------------------------------------------------------
    @classmethod
    def lockstep(cls, plan: str | Path | None = None, tags: str | Path | None = None,
                 sim_config: str | Path | None = None, seed: int | None = None,
                 factory: PartsFactory | None = None, **options: object) -> "Runtime":
        """A started lockstep runtime with the simulator in-process (deterministic with a seed)."""
        config = RuntimeConfig(mode="lockstep", sim=True, plan=_path(plan), tags=_path(tags),
                               sim_config=_path(sim_config), seed=seed,
                               **options)  # type: ignore[arg-type]  # RuntimeConfig checks names
        runtime = cls(config, factory)
        runtime.start()
        return runtime

    @classmethod
    def from_args(cls, args: argparse.Namespace, *, mode: str = "realtime",
                  factory: PartsFactory | None = None) -> "Runtime":
        """A runtime (not started) from the command line's session options."""
        return cls(config_from_args(args, mode=mode), factory)

    # -- life cycle ------------------------------------------------------------------------
    def start(self) -> None:
        """Start the link (and in real time the worker thread); idempotent."""
        with self._lock:
            if self._started:
                return
            if self._closed:
                raise InternalError("a closed runtime cannot start again")
            self._started = True
            self.pipe.started(self.time_s())
            self.pipe.link.start()
            for note in self.pipe.link.notes():
                self.events.info(self.time_s(), note)
            if self.pipe.bundle.poller is not None:
                self.pipe.bundle.poller.start()
            self.events.info(self.time_s(), f"started: {self.config.target}")
        if self.config.mode == "realtime":
            self._thread = NamedThread(target=self._run, name="runtime-pipeline", daemon=True)
            self._detector = NamedThread(target=self._detect_loop, name="runtime-detector",
                                              daemon=True)
            self._thread.start()
            self._detector.start()

    def close(self) -> None:
        """Stop the workers, the link and the simulator server; idempotent, bounded in time.

        The link is closed without the runtime's lock held: its navdata thread may be waiting
        for that lock in the navdata callback, and the link joins it."""
        self._stop.set()
        self._wake.set()
        for thread in (self._thread, self._detector):
            if thread is not None:
                thread.join(timeout=2.0)
        self._thread = self._detector = None
        with self._lock:
            if self._closed:
                return
            self._closed = True
        bundle = self.pipe.bundle
        closers: list[Callable[[], object]] = [bundle.link.close]
        if bundle.poller is not None:
            closers.insert(0, bundle.poller.close)
        if bundle.server is not None:
            closers.append(bundle.server.close)
        for closer in closers:
            try:
                closer()
            except Exception as exc:            # closing must go on with the rest
                with self._lock:
                    self.events.error(self.time_s(), f"close: {type(exc).__name__}: {exc}")
        with self._lock:
            now = self.time_s()
            self.pipe.tell(lambda o: o.on_close(now))

    def land_before_leaving(self, timeout_s: float = LEAVE_LAND_TIMEOUT_S,
                            say: Callable[[str], None] | None = None) -> str | None:
        """If the drone is in the air, land it before the station goes: None if it was not.

        Sends LAND (the link repeats it until the drone confirms) and waits until the navdata
        says LANDED, at most ``timeout_s`` (real or, in lockstep, simulated seconds). ``say``
        is told once that the landing started. Returns one line for the pilot: landed, still in
        the air after the timeout, or the link lost (then the drone's own com watchdog acts:
        it hovers, then lands, spec 4.6). Never raises: leaving must go on.
        """
        try:
            return self._land_before_leaving(timeout_s, say)
        except Exception as exc:                # the station leaves anyway; say what happened
            return f"landing before leaving failed ({type(exc).__name__}: {exc}): " + _WATCHDOG

    def _land_before_leaving(self, timeout_s: float, say: Callable[[str], None] | None) -> str | None:
        snap = self.snapshot()
        nav = snap.navdata
        if nav is None or not is_airborne(nav.control_state) or nav.emergency:
            return None
        if not self._started or self._closed:
            return "the drone is in the air and the station is closed: " + _WATCHDOG
        self.land()
        if say is not None:
            say(f"the drone is in the air ({nav.control_state}): landing before leaving "
                f"(at most {timeout_s:.0f} s)")
        start = self.time_s()
        while True:
            if self.config.mode == "lockstep":
                self.step(0.05)
            else:
                time.sleep(0.05)
            snap = self.snapshot()
            waited = self.time_s() - start
            nav = snap.navdata
            if nav is not None and nav.control_state == "LANDED" and nav.age_s < 0.5:
                return f"landed before leaving ({waited:.1f} s after LAND)"
            if nav is not None and nav.emergency:
                return f"the drone went into emergency {waited:.1f} s after LAND (motors cut)"
            if not snap.link.connected:
                return (f"the link is lost ({snap.link.status}): LAND was sent; " + _WATCHDOG)
            if waited >= timeout_s:
                state = nav.control_state if nav is not None else "unknown"
                return (f"LAND sent for {timeout_s:.0f} s and the drone still reports {state}: "
                        "land it by hand or cut it with emergency")

    def __enter__(self) -> "Runtime":
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @property
    def threads(self) -> tuple[threading.Thread, ...]:
        """The runtime's own live threads (the link and server have theirs)."""
        return tuple(t for t in (self._thread, self._detector) if t is not None and t.is_alive())

    def time_s(self) -> float:
        """Seconds since the runtime was built, on its clock."""
        return self.clock.now() - self._t0

    # -- running ---------------------------------------------------------------------------
    def _on_navdata(self, nav: Navdata, t: float) -> None:
        """The link's navdata callback (its navdata thread, or lockstep's step): position and
        autopilot now, so that the answer leaves in this wake-up. Returns None: the pipeline
        hands its command to the link itself."""
        if self._closed:
            return None
        with self._lock:
            # real time: now, on the runtime's clock (the log's cycle times never go back);
            # lockstep: the navdata's own simulated time inside the step
            now = self.time_s() if self.config.mode == "realtime" else \
                min(self.time_s(), t - self._t0)
            self.pipe.answer_navdata(now)
            self._published_cycle(now)       # a cycle too: a replay feeds the same navdata
        return None

    def _run(self) -> None:
        # it holds the runtime's lock the navdata's answer waits for: preempted while holding
        # it (a loaded machine), it would delay that answer; so it runs at the link threads'
        # priority (best effort; short cycles, it cannot starve anything)
        self.priority = raise_thread_priority()
        while not self._stop.is_set():
            self._wake.wait(IDLE_CYCLE_S)
            self._wake.clear()
            if self._stop.is_set():
                break
            try:
                decoded, self._decoded = self._decoded, None
                self._cycle(decoded)
            except Exception as exc:                # the loop never dies of one bad cycle
                with self._lock:
                    self.pipe.count_error(self.time_s(), "runtime", exc)

    def _detect_loop(self) -> None:
        """``runtime-detector``: each new picture converted and searched for tags, without the
        runtime's lock; the result waits in one slot for ``runtime-pipeline``."""
        last: Capture | None = None
        link = self.pipe.link
        while not self._stop.is_set():
            link.wait_capture(DETECT_WAIT_S)         # woken by the link at each new picture
            try:
                token = link.latest_capture()
                if token is None or token is last:
                    continue
                last = token
                self._decoded = decode(self.factory, token,
                                       detect=self.pipe.video_channel == 1)
                self._wake.set()
            except Exception as exc:                # counted and reported, never fatal
                with self._lock:
                    self.pipe.count_error(self.time_s(), "detector", exc)

    def _cycle(self, decoded: Decoded | None = None, *, search: bool = False) -> None:
        """One pipeline cycle with ``decoded`` (real time: the detector's); ``search``: look for
        a new picture and search it here first (lockstep, where nothing else runs)."""
        if search:
            token = self.pipe.wants_picture()
            decoded = decode(self.factory, token, detect=self.pipe.video_channel == 1) \
                if token is not None else None
        with self._lock:
            now = self.time_s()
            self.pipe.tick(now, decoded)
            self._published_cycle(now)

    def step(self, dt: float) -> None:
        """Lockstep only: advance simulated time by ``dt`` seconds, in ticks of ``tick_s``."""
        if self.config.mode != "lockstep":
            raise InternalError("step() is for a lockstep runtime")
        if not self._started:
            self.start()
        clock = self.clock
        assert isinstance(clock, ManualClock)
        remaining = float(dt)
        while remaining > 1e-12:
            h = min(self.config.tick_s, remaining)
            remaining -= h
            with self._lock:
                now = clock.advance(h)
                if self.pipe.bundle.advance is not None:
                    self.pipe.bundle.advance(now)
                self._cycle(search=True)

    def step_to(self, t: float) -> None:
        """Lockstep only: one cycle at exactly runtime time ``t`` (replays recorded cycle times)."""
        if self.config.mode != "lockstep":
            raise InternalError("step_to() is for a lockstep runtime")
        if not self._started:
            self.start()
        clock = self.clock
        assert isinstance(clock, ManualClock)
        with self._lock:
            clock.set(self._t0 + t)
            if self.pipe.bundle.advance is not None:
                self.pipe.bundle.advance(clock.now())
            self._cycle(search=True)

    def run_until(self, predicate: Callable[[Snapshot], bool], *, timeout_s: float,
                  dt: float = 0.1) -> Snapshot:
        """Lockstep: step until ``predicate(snapshot)`` holds or ``timeout_s`` of sim time pass."""
        end = self.time_s() + timeout_s
        snap = self.snapshot()
        while not predicate(snap):
            if self.time_s() >= end:
                raise TimeoutError(f"condition not met after {timeout_s:.1f} s of simulated time")
            self.step(dt)
            snap = self.snapshot()
        return snap

    # -- the operator ----------------------------------------------------------------------
    def start_autopilot(self) -> bool:
        """Engage the autopilot if the pre-flight checklist holds; False (and an event) if not."""
        with self._lock:
            now = self.time_s()
            if self.pipe.autopilot is None:
                why = self.pipe.slot.autopilot_error or "no valid plan loaded"
                self.events.warning(now, f"autopilot not started: {why}")
                return False
            failed = [i for i in build_checklist(self.pipe, self.config, now) if not i.ok]
            if failed:
                self.events.warning(now, "autopilot not started: " +
                                    "; ".join(f"{i.name} ({i.detail})" for i in failed))
                return False
            nav = self.pipe.nav
            if nav is not None and nav.demo is not None and \
                    control_name(nav.demo.ctrl_state) == "LANDED":
                # the take-off the autopilot orders next starts from a fresh flat trim: the
                # tilt the tag fix corrects for is the navdata's, and an untrimmed attitude
                # offset of 1 deg moves every fix by 17 mm at 1 m (spec: FTRIM only when landed)
                self.pipe.send(DroneCommand(action=Action.FLAT_TRIM), now)
                self.events.info(now, "flat trim before the autopilot's take-off")
            self.pipe.engage(now)
            self.events.info(now, "autopilot ON")
        self._wake.set()
        return True

    def stop_autopilot(self) -> None:
        """Disengage the autopilot and hover."""
        with self._lock:
            self.pipe.disengage(self.time_s(), "autopilot OFF")
            self.pipe.send(DroneCommand(), self.time_s())
        self._wake.set()

    def _operator(self, action: Action | None, text: str) -> None:
        with self._lock:
            self.pipe.disengage(self.time_s(), f"autopilot OFF ({text})")
            self.pipe.release_manual()
            self.pipe.send(DroneCommand(action=action), self.time_s())
            self.events.info(self.time_s(), f"operator: {text}")
        self._wake.set()

    def takeoff(self) -> None:
        """Take off (the autopilot stays off)."""
        self._operator(Action.TAKEOFF, "take off")

    def land(self) -> None:
        """Land now; the autopilot is switched off."""
        self._operator(Action.LAND, "land")

    def hover(self) -> None:
        """Hold position; the autopilot is switched off."""
        self._operator(Action.HOVER, "hover")

    def flat_trim(self) -> None:
        """Calibrate the horizontal plane (on the ground)."""
        self._operator(Action.FLAT_TRIM, "flat trim")

    def emergency(self) -> None:
        """Cut the motors at once, from any state (does nothing more while already in emergency)."""
        with self._lock:
            nav = self.pipe.nav
            if nav is not None and int(nav.state) & EMERGENCY_BIT:
                self.events.warning(self.time_s(), "emergency: already in emergency (motors cut)")
                return
        self._operator(Action.EMERGENCY, "EMERGENCY")

    def reset_emergency(self) -> None:
        """Leave the emergency state (only when the drone reports it)."""
        with self._lock:
            nav = self.pipe.nav
            if nav is None or not int(nav.state) & EMERGENCY_BIT:
                self.events.info(self.time_s(), "reset emergency: not in emergency")
                return
        self._operator(Action.EMERGENCY, "reset emergency")

    def manual(self, motion: Motion) -> None:
        """Fly by hand: takes over from the autopilot; falls back to hover unless renewed."""
        with self._lock:
            self.pipe.disengage(self.time_s(), "autopilot OFF (manual)")
            motion = motion.clipped()
            self.pipe.hold_manual(motion, self.time_s() + self.config.station.ui.deadman_s)
            self.pipe.send(DroneCommand(motion=motion), self.time_s())
        self._wake.set()

    # -- the plan in flight -----------------------------------------------------------------
    def edit_plan(self, command: str) -> tuple[bool, str]:
        """Change the running plan (``plan.edit``'s commands: add, insert, delete, skip, hold,
        fly to tag N, return home); checked against the tag table and its area. Applied to the
        queue the autopilot flies (its Flight Route device is told at the next cycle). Returns
        (done, what happened or why not); both go to the event log."""
        from ardrone_gcs.plan.edit import PlanEditError, apply_edit, parse_edit

        with self._lock:
            now = self.time_s()
            pipe = self.pipe
            if pipe.queue is None or pipe.plan is None:
                self.events.warning(now, "plan edit: no plan loaded")
                return False, "no plan loaded"
            c = pipe.current
            here = (float(c.x), float(c.y)) if c is not None and c.fix_age_s is not None else None
            try:
                edit = parse_edit(command, pipe.table, here)
                text = apply_edit(pipe.queue, edit, first=pipe.plan.waypoints[0]
                                  if pipe.plan.waypoints else None)
            except PlanEditError as exc:
                self.events.warning(now, f"plan edit refused: {exc}")
                return False, str(exc)
            pipe.mark_plan_edited()
            self.events.info(now, f"plan edit: {text}")
        self._wake.set()
        return True, text

    @property
    def plan_edit_syntax(self) -> str:
        """The plan commands in one line (the UI's reminder)."""
        from ardrone_gcs.plan.edit import SYNTAX

        return SYNTAX

    def edited_waypoints(self) -> list[Waypoint]:
        """The plan as it stands: the waypoints reached, then the ones still to fly."""
        with self._lock:
            q = self.pipe.queue
            if q is None:
                return []
            state = q.state()
            return list(state.reached) + list(state.remaining)

    def save_plan(self, path: str | Path, *, overwrite: bool = False) -> tuple[bool, str]:
        """Write the plan as it stands to ``path`` (YAML, the table's path relative to it).

        An existing file (the plan's own above all) is written only with ``overwrite``."""
        from ardrone_gcs.plan.edit import plan_yaml

        target = Path(path)
        with self._lock:
            now = self.time_s()
            plan = self.pipe.plan
            if plan is None:
                return False, "no plan loaded"
            if target.exists() and not overwrite:
                return False, f"{target} exists"
            table_path = self.pipe.table.path if self.pipe.table is not None else None
            name = plan.name if not self.pipe.plan_edited else f"{plan.name} (edited)"
            text = plan_yaml(name, table_path, self.edited_waypoints(), target.parent)
            try:
                target.parent.mkdir(parents=True, exist_ok=True)
                target.write_text(text, encoding="utf-8")
            except OSError as exc:
                self.events.error(now, f"plan not saved: {target}: {exc.strerror or exc}")
                return False, f"{target}: {exc.strerror or exc}"
            self.events.info(now, f"plan saved: {target}")
        return True, str(target)

    def is_plan_file(self, path: str | Path) -> bool:
        """True when ``path`` is the loaded plan's own file."""
        plan = self.pipe.plan
        try:
            return plan is not None and Path(path).resolve() == Path(plan.path).resolve()
        except OSError:
            return False

    def acknowledge_alerts(self) -> int:
        """The pilot has seen every alert so far: the banner goes; returns how many."""
        with self._lock:
            return self.pipe.alerts.acknowledge(self.time_s())

    def switch_camera(self) -> bool:
        """Show the other camera (AT*CONFIG ``video:video_channel``: 1 bottom, 0 front).

        Refused (False, an event) while the autopilot flies: it needs the bottom camera's tags.
        On the front camera no tag is searched for (it sees walls, not the floor).
        """
        with self._lock:
            now = self.time_s()
            if self.pipe.engaged and self.pipe.video_channel == 1:
                self.events.warning(now, "front camera: refused while the autopilot flies "
                                         "(it needs the bottom camera's tags)")
                return False
            channel = 0 if self.pipe.video_channel == 1 else 1
            try:
                self.pipe.link.configure("video:video_channel", channel)
            except Exception as exc:            # a link that cannot configure: say so, no crash
                self.events.error(now, f"camera switch failed: {type(exc).__name__}: {exc}")
                return False
            self.pipe.select_camera(channel)    # the other camera's first picture comes next
            self.events.info(now, f"camera: {'bottom' if channel == 1 else 'front'}"
                                  " (video:video_channel " f"{channel})")
        self._wake.set()
        return True

    def load_plan(self, path: str | Path, tags: str | Path | None = None) -> bool:
        """Load another plan (and table); refused while the autopilot is engaged.

        A plan or table with errors is reported (path:line) and changes nothing: the current
        plan stays. Returns True when the new plan is in place.
        """
        with self._lock:
            now = self.time_s()
            if self.pipe.engaged:
                self.events.warning(now, "load plan: stop the autopilot first")
                return False
            plan, table, plan_error, table_error = self.pipe.read_files(
                now, Path(path), _path(tags) or self.config.tags)
            if plan is None or plan_error is not None or table_error is not None:
                kept = self.pipe.plan.name if self.pipe.plan is not None else "no plan"
                self.events.warning(now, f"plan {path} not loaded; kept {kept}")
                return False
            self.pipe.install(now, plan, table)
            return True

    def show_recorded(self, command: DroneCommand | None,
                      events: list[tuple[float, str, str]], reached: int | None,
                      autopilot: ShownAutopilot | None = None) -> None:
        """A replay's view of what was recorded: the command sent, events (time, level, text),
        the waypoints reached by then (the queue advances to that count) and the autopilot
        as the pilot saw it (engaged, state, monitor, failsafes)."""
        with self._lock:
            for t, level, text in events:
                self.events.add(t, level, text)
            self.pipe.show_recorded(command, reached, autopilot)

    def follow_replay(self, view: Callable[[], ReplayView], own_events: EventLog) -> None:
        """A replay drives this runtime: the status line shows ``view()``; what the replayed
        pipeline would say again about the recorded data goes to ``own_events``, not the
        screen's log (each recorded event is shown once, by ``show_recorded``)."""
        with self._lock:
            self.pipe.follow_replay(view, own_events)

    # -- what the UI sees ------------------------------------------------------------------
    def snapshot(self) -> Snapshot:
        """Everything the UI shows, frozen now."""
        with self._lock:
            now = self.time_s()
            return build_snapshot(self.pipe, self.config, now, self.events.events(),
                                  running=self._started and not self._closed,
                                  clock_now=self.clock.now())


def _path(value: str | Path | None) -> Path | None:
    return None if value is None else Path(value)


__all__ = ["Runtime"]


def _floor_of_table(scenario: "Scenario | None", sim_config: Path | None,
                    table: TagTable | None) -> "Scenario | None":
    """Unless the scenario file names a table, the simulator's floor is the plan's own one."""
    table_path = table.path if table is not None else None
    if scenario is None or table_path is None or (sim_config is not None and scenario.tags_set):
        return scenario
    # a file without ``tags`` had the default table loaded: load the plan's instead; a scenario
    # built in code keeps the tags it was given (a test's true floor)
    if sim_config is not None:
        return dataclasses.replace(scenario, tags_path=Path(table_path), tags=None)
    return dataclasses.replace(scenario, tags_path=Path(table_path))

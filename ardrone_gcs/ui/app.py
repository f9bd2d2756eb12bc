"""GcsApp: the Textual ground station (composition, key bindings, snapshot polling) and run_app."""

from __future__ import annotations

import argparse
import asyncio
import gc
import signal
import sys
import threading
import time
from pathlib import Path
from typing import Callable, Iterable

from textual.app import App, ComposeResult, SystemCommand
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import Screen

from ardrone_gcs.messages import Motion
from ardrone_gcs.runtime import Runtime
from ardrone_gcs.runtime.signals import land_before_leaving
from ardrone_gcs.ui.alerts import AlertBanner
from ardrone_gcs.ui.autopilot import AutopilotPanel
from ardrone_gcs.ui.calibration_screen import calibration_hook
from ardrone_gcs.ui.camera import CameraPanel
from ardrone_gcs.ui.checklist import ChecklistPanel
from ardrone_gcs.ui.events import EventPanel
from ardrone_gcs.ui.footer import GcsFooter
from ardrone_gcs.ui.map import MapPanel
from ardrone_gcs.ui.panel import Panel
from ardrone_gcs.ui.position import PositionPanel
from ardrone_gcs.ui.profile import ProfileScreen
from ardrone_gcs.ui.events import event_lines
from ardrone_gcs.ui.plan_prompt import ConfirmScreen, PlanEditScreen
from ardrone_gcs.ui.screens import EventLogScreen, HelpOverlay, LoadPlanScreen
from ardrone_gcs.ui.status import StatusBar
from ardrone_gcs.ui.tags import TagsPanel
from ardrone_gcs.ui.telemetry import TelemetryPanel
from ardrone_gcs.ui.waypoints import WaypointPanel
from ardrone_gcs.ui.textual_private import app_exception, sparse_compositor

MANUAL_STEP = 0.1          # each key press (or key repeat) adds this much to its axis
MANUAL_MAX = 0.5           # a manual axis never goes beyond this fraction
MANUAL_HOLD_S = 0.5        # presses further apart than this start again from one step

#: the panels every poll (5 a second) redraws; the others (position, map, plan, checklist, tags,
#: events) every ``SLOW_EVERY``-th poll: their figures change too little in 0.2 s for a pilot to
#: read, and their rows are most of a frame's cost (docs/STATUS.md, issue 19). The camera is
#: offered every poll; its own governor decides whether a new picture is drawn.
FAST_PANELS = ("status", "alerts", "autopilot", "telemetry", "camera")
SLOW_EVERY = 2

#: while a screen covers the panels (the plan prompt, the event log, the profile, ...), a poll
#: redraws them only every COVERED_EVERY-th time: a tinted screen repaints every segment of the
#: panels below it at each change (~50 ms of the event loop at 120x40 in flight), so five
#: redraws a second took a quarter of a core while the pilot typed; alerts still ring at once
COVERED_EVERY = 5

#: the panels an operator key changes at once (the autopilot switch in the status line and the
#: autopilot panel, the event log); what the drone does in answer arrives with its navdata and
#: shows at the next poll, so a key's frame repaints a few boxes, not the whole screen
KEY_PANELS = ("status", "alerts", "autopilot", "events")

#: seconds between the paced full garbage collections. Each one scans every live tracked
#: object (~10,000 after the start-up freeze: 6-7 ms headless, ~20 ms of the live station's
#: main thread in flight at 120x40). The live station left ~1,500 objects a second in
#: reference cycles (the compositor's one-piece ``Strip.divide`` keeps the strip in its own
#: cache); ``SparseCompositor`` makes none of them and a flight at 120x40 then left no cyclic
#: garbage in 8 s (session 7), so a collection every 3 s was ~0.8 % of a core for nothing; at
#: 10 s it was still ~4 % of the main thread's samples in flight (session 8, py-spy), each one
#: scanning the picture's style and run caches (~16,000 tracked objects after 50 s) to free
#: nothing: every 30 s
FULL_COLLECTION_S = 30.0

#: the actions a key may still run while the help shows over the panels: closing it, the
#: emergency (a priority binding, always), landing, quitting (asks first in flight), the palette
HELP_OPEN_ACTIONS = frozenset({"help", "close_help", "emergency", "land", "quit", "command_palette"})


class GcsApp(App[int]):
    """Shows Snapshots of a Runtime 5 times a second (``ui.poll_s``) and turns keys into
    operator commands (each key redraws what it changes at once, not at the next poll)."""

    CSS_PATH = "app.tcss"
    TITLE = "ardrone-gcs"
    BINDINGS = [
        Binding("space", "emergency", "EMERGENCY", priority=True),
        Binding("p", "autopilot", "autopilot"),
        Binding("t", "takeoff", "take off"),
        Binding("l", "land", "land"),
        Binding("h", "hover", "hover"),
        Binding("o", "load_plan", "plan"),
        Binding("colon", "edit_plan", "edit plan", show=False),   # i: the drone profile
        Binding("x", "acknowledge", "ack alert", show=False),
        Binding("c", "camera", "camera", show=False),
        Binding("v", "fold_camera", "picture", show=False),
        Binding("e", "event_log", "events", show=False),
        Binding("i", "profile", "drone profile", show=False),
        Binding("b", "calibrate", "calibrate camera", show=False),
        Binding("question_mark,f1", "help", "help"),
        Binding("escape,q", "close_help", "close help", show=False),
        Binding("f", "flat_trim", "flat trim", show=False),
        Binding("r", "reset_emergency", "reset emergency", show=False),
        Binding("up", "manual('pitch', -1)", "forward", show=False),
        Binding("down", "manual('pitch', 1)", "back", show=False),
        Binding("left", "manual('roll', -1)", "left", show=False),
        Binding("right", "manual('roll', 1)", "right", show=False),
        Binding("w", "manual('gaz', 1)", "climb", show=False),
        Binding("s", "manual('gaz', -1)", "descend", show=False),
        Binding("a", "manual('yaw', -1)", "turn left", show=False),
        Binding("d", "manual('yaw', 1)", "turn right", show=False),
    ]

    def __init__(self, runtime: Runtime, *, poll_s: float = 0.2,
                 drive_lockstep: float | None = None) -> None:
        """``drive_lockstep``: step a lockstep runtime by this many simulated seconds per real one."""
        super().__init__()
        self.runtime = runtime
        self.poll_s = poll_s
        self.drive_lockstep = drive_lockstep
        self._axes: dict[str, tuple[float, float]] = {}
        self._quit_asked = -1e9
        self.stop_signal: int | None = None      # SIGINT/SIGTERM that ended the app, if one did
        self.polls = 0
        # a full collection every FULL_COLLECTION_S, whatever the poll period: each one scans
        # every object the UI keeps alive and frees almost nothing (see FULL_COLLECTION_S)
        self._collector = PacedCollector(every=max(1, round(FULL_COLLECTION_S / poll_s)))
        self._panels: dict[str, Panel] = {}
        self._help = HelpOverlay(classes="overlay")
        self._last_poll: float | None = None
        self._rung = 0                      # the newest alert the bell has rung for
        #: narrow screens show the map, or (``v``) the camera in its place; wide ones both,
        #: unless folded away
        self.camera_shown: bool | None = None
        self.calibration_state: dict[str, object] = {}    # the live calibration's views (b)

    # -- composition and polling -----------------------------------------------------------
    def compose(self) -> ComposeResult:
        yield StatusBar(id="status")
        yield AlertBanner(id="alerts")
        with Horizontal(id="body"):
            with Vertical(classes="column"):
                yield TelemetryPanel(id="telemetry")
                yield PositionPanel(id="position")
            with Vertical(classes="column"):
                yield AutopilotPanel(id="autopilot")
                yield WaypointPanel(id="waypoints")
                yield ChecklistPanel(id="checklist")
            with Vertical(classes="column", id="map-column"):
                yield MapPanel(id="map")
                yield TagsPanel(id="tags")
            with Vertical(id="camera-column"):
                yield CameraPanel(id="camera")
        yield EventPanel(id="events")
        yield GcsFooter(compact=True)
        yield self._help

    def on_mount(self) -> None:
        self._panels = {panel.id: panel for panel in self.query(Panel) if panel.id}   # looked up per poll
        sparse_compositor(self.screen)      # a frame renders the rows it writes, not ~18 widgets
        self._adapt(self.size.width, self.size.height)
        self.set_interval(self.poll_s, self.poll)
        self.poll()
        # before the first frame: the start-up collection (~40 ms) delays the first paint, not a
        # key; a second freeze once the first frames have filled Textual's caches
        self._collector.start()
        self.set_timer(1.0, self._collector.settle)
        self._catch_stop_signals()

    def _catch_stop_signals(self) -> None:
        """SIGTERM (and a SIGINT from outside: in the TUI ctrl+c is a key) end the app cleanly,
        so that ``run_app`` lands the drone before the station leaves (exit 128 + signal)."""
        try:
            loop = asyncio.get_running_loop()
            for signum in (signal.SIGINT, signal.SIGTERM):
                loop.add_signal_handler(signum, self._stop_signal, signum)
        except (RuntimeError, NotImplementedError, ValueError):   # not the main thread (tests)
            pass

    def _stop_signal(self, signum: int) -> None:
        self.stop_signal = signum
        self.exit(return_code=128 + signum)

    def on_unmount(self) -> None:
        self._collector.stop()

    def on_resize(self, event: object) -> None:
        self._adapt(self.size.width, self.size.height)

    def _adapt(self, width: int, height: int) -> None:
        screen = self.screen if isinstance(self.screen, Screen) else None
        if screen is None:
            return
        wide = width >= 120
        screen.set_class(wide, "-wide")
        screen.set_class(width >= 160, "-huge")
        screen.set_class(height >= 40, "-tall")
        screen.set_class(height >= 48, "-taller")
        shown = wide if self.camera_shown is None else self.camera_shown
        screen.set_class(shown, "-camera")
        screen.set_class(shown and not wide, "-camera-only")

    def action_fold_camera(self) -> None:
        """Show or fold away the camera picture (narrow screens: in place of the map)."""
        screen = self.screen if isinstance(self.screen, Screen) else None
        if screen is None:
            return
        self.camera_shown = not screen.has_class("-camera")
        self._adapt(self.size.width, self.size.height)
        self.refresh_panels(("camera",))

    def action_camera(self) -> None:
        """Switch between the bottom and the front camera (AT*CONFIG video:video_channel)."""
        if not self.runtime.switch_camera():
            self.notify("camera not switched (see the events)", severity="warning", timeout=3)
        self.refresh_panels(KEY_PANELS + ("camera",))

    def poll(self) -> None:
        """Step (when driving a lockstep runtime), take a snapshot, redraw every panel."""
        self._collector.collect()            # the frame of the last poll is long done
        now = time.monotonic()
        camera = self._panels.get("camera")
        if isinstance(camera, CameraPanel):
            if self._last_poll is not None:
                camera.governor.lagged(now, now - self._last_poll - self.poll_s)
            camera.clock = now
        self._last_poll = now
        if self.drive_lockstep is not None:
            self.runtime.step(self.drive_lockstep * self.poll_s)
        self.refresh_panels()

    def refresh_panels(self, only: Iterable[str] | None = None) -> None:
        """Redraw every panel (or the panels of ids ``only``) from a fresh snapshot.

        Keys call this with the few panels they change, for an immediate effect that costs the
        event loop a small frame; the regular poll redraws the rest.
        """
        snap = self.runtime.snapshot()
        if only is None:
            self.polls += 1
            if len(self.screen_stack) > 1 and self.polls % COVERED_EVERY:
                only = ()
            else:
                only = self._panels if self.polls % SLOW_EVERY == 1 or SLOW_EVERY <= 1 \
                    else FAST_PANELS
        for panel_id in only:
            self._panels[panel_id].show(snap)
        if snap.alerts and snap.alerts[-1].seq > self._rung:
            self._rung = snap.alerts[-1].seq
            self.bell()                          # once per new alert; the banner stays

    def action_acknowledge(self) -> None:
        """The pilot has seen the alerts: the banner goes (until the next one)."""
        self.runtime.acknowledge_alerts()
        self.refresh_panels(("alerts",))

    # -- the plan in flight ----------------------------------------------------------------
    def action_edit_plan(self, initial: str = "") -> None:
        if not isinstance(self.screen, PlanEditScreen):
            self.push_screen(PlanEditScreen(initial, self.runtime.plan_edit_syntax),
                             self._edit_plan)

    def _edit_plan(self, command: str | None) -> None:
        if not command:
            return
        word, _, rest = command.strip().partition(" ")
        if word.lower() == "save":
            self.save_plan(rest.strip())
            return
        ok, text = self.runtime.edit_plan(command)
        self.notify(text if ok else f"plan not changed: {text}",
                    severity="information" if ok else "error", timeout=4)
        self.refresh_panels()

    def save_plan(self, path: str) -> None:
        """Save the plan as it stands; an existing file (the original plan above all) is
        overwritten only after a yes."""
        if not path:
            self.notify("save: give a file name (save plans/edited.yaml)", severity="error")
            return
        target = Path(path)
        if target.exists():
            whose = "the original plan" if self.runtime.is_plan_file(target) else "a file"
            self.push_screen(ConfirmScreen(f"{target} is {whose}: overwrite it?"),
                             lambda yes: self._save(target, bool(yes)))
            return
        self._save(target, False)

    def _save(self, target: Path, overwrite: bool) -> None:
        if target.exists() and not overwrite:
            self.notify(f"plan not saved: {target} kept as it was", timeout=3)
            return
        ok, text = self.runtime.save_plan(target, overwrite=overwrite)
        self.notify(f"plan saved: {text}" if ok else f"plan not saved: {text}",
                    severity="information" if ok else "error", timeout=4)
        self.refresh_panels(KEY_PANELS)

    def _plan_command(self, command: str) -> None:
        ok, text = self.runtime.edit_plan(command)
        self.notify(text if ok else f"plan not changed: {text}",
                    severity="information" if ok else "error", timeout=4)
        self.refresh_panels()

    # -- operator actions ------------------------------------------------------------------
    def action_emergency(self) -> None:
        self.runtime.emergency()
        self.refresh_panels(KEY_PANELS)

    def action_reset_emergency(self) -> None:
        self.runtime.reset_emergency()
        self.refresh_panels(KEY_PANELS)

    def action_autopilot(self) -> None:
        if self.runtime.snapshot().autopilot.engaged:
            self.runtime.stop_autopilot()
        elif not self.runtime.start_autopilot():
            failed = ", ".join(self.runtime.snapshot().failed_checks) or "no plan"
            self.notify(f"autopilot not started: {failed}", severity="warning", timeout=4)
        self.refresh_panels(KEY_PANELS)

    def action_takeoff(self) -> None:
        self.runtime.takeoff()
        self.refresh_panels(KEY_PANELS)

    def action_land(self) -> None:
        self.runtime.land()
        self.refresh_panels(KEY_PANELS)

    def action_hover(self) -> None:
        self._axes.clear()
        self.runtime.hover()
        self.refresh_panels(KEY_PANELS)

    def action_flat_trim(self) -> None:
        self.runtime.flat_trim()
        self.refresh_panels(KEY_PANELS)

    def action_manual(self, axis: str, sign: int) -> None:
        """Progressive manual flight: repeated presses grow the axis; the runtime's dead-man
        falls back to hover when the presses stop."""
        now = self.runtime.time_s()
        value, last = self._axes.get(axis, (0.0, -1e9))
        if now - last <= MANUAL_HOLD_S and value * sign > 0:
            value = sign * round(min(MANUAL_MAX, abs(value) + MANUAL_STEP), 3)
        else:
            value = sign * MANUAL_STEP
        self._axes[axis] = (value, now)
        self._axes = {k: v for k, v in self._axes.items() if now - v[1] <= MANUAL_HOLD_S}
        motion = Motion(**{k: v for k, (v, _) in self._axes.items()})
        shown = self._panels["autopilot"].snapshot
        taking_over = shown is None or shown.autopilot.manual is None
        self.runtime.manual(motion)
        # the first press switches the autopilot off (status line, event log); a repeat only
        # changes the command
        self.refresh_panels(KEY_PANELS if taking_over else ("autopilot",))

    async def action_quit(self) -> None:
        """Quit; while the drone is in the air, only when asked twice within 3 s."""
        nav = self.runtime.snapshot().navdata
        airborne = nav is not None and nav.flying and not nav.emergency
        now = self.runtime.time_s()
        if airborne and now - self._quit_asked > 3.0:
            self._quit_asked = now
            self.notify("the drone is flying: ctrl+q again to land it and quit (or l to land)",
                        severity="warning", timeout=3)
            return
        self.exit()

    def action_help(self) -> None:
        """Show or hide the keys (``HelpOverlay``: a layer over the panels, not a screen)."""
        if self._help.shown:
            self._help.hide()
        elif self.screen is self.screen_stack[0]:
            self._help.show(self.size.width, self.size.height)

    def action_close_help(self) -> None:
        self._help.hide()

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        """While the help shows, a key only closes it (escape, q, ?, F1) or cuts the motors."""
        if self._help is not None and self._help.shown:
            return action in HELP_OPEN_ACTIONS
        return action != "close_help"

    def action_event_log(self) -> None:
        if not isinstance(self.screen, EventLogScreen):
            self.push_screen(EventLogScreen(event_lines(self.runtime.snapshot().events)))

    def action_profile(self) -> None:
        if not isinstance(self.screen, ProfileScreen):
            self.push_screen(ProfileScreen(self.runtime.snapshot))

    def action_calibrate(self) -> None:
        """The camera calibration over the link (ui/calibration_screen.py)."""
        calibration_hook(self, self.runtime, self.calibration_state)

    def action_load_plan(self) -> None:
        plan = self.runtime.snapshot().plan
        self.push_screen(LoadPlanScreen(plan.path if plan is not None else ""), self._load_plan)

    def _load_plan(self, path: Path | None) -> None:
        if path is None:
            return
        if self.runtime.load_plan(path):
            self.notify(f"plan loaded: {path}", timeout=3)
        else:
            self.notify(f"plan not loaded: {path} (see the events)", severity="error", timeout=5)
        self.refresh_panels()

    def get_system_commands(self, screen: Screen) -> Iterable[SystemCommand]:
        yield from super().get_system_commands(screen)
        yield SystemCommand("EMERGENCY", "cut the motors now (key: space)", self.action_emergency)
        yield SystemCommand("Autopilot on/off", "start (checklist permitting) or stop (key: p)",
                            self.action_autopilot)
        yield SystemCommand("Take off", "take off, autopilot off (key: t)", self.action_takeoff)
        yield SystemCommand("Land", "land now, autopilot off (key: l)", self.action_land)
        yield SystemCommand("Hover", "hold position, autopilot off (key: h)", self.action_hover)
        yield SystemCommand("Flat trim", "calibrate level, on the ground (key: f)",
                            self.action_flat_trim)
        yield SystemCommand("Reset emergency", "leave the emergency state (key: r)",
                            self.action_reset_emergency)
        yield SystemCommand("Load plan", "load another flight plan (key: o)", self.action_load_plan)
        yield SystemCommand("Plan: change it", "add X,Y / add tag N / insert K ... / delete K / "
                            "skip / hold / save FILE (key: i or :)", self.action_edit_plan)
        yield SystemCommand("Plan: skip to the next waypoint", "drop the current one",
                            lambda: self._plan_command("skip"))
        yield SystemCommand("Plan: hold here", "stop at the position now until skip",
                            lambda: self._plan_command("hold"))
        yield SystemCommand("Return home", "fly to the first waypoint and land there",
                            lambda: self._plan_command("return home"))
        yield SystemCommand("Plan: save as...", "write the plan as it stands (YAML)",
                            lambda: self.action_edit_plan("save "))
        table = self.runtime.snapshot().table
        for value, x, y in table.tags if table is not None else ():
            yield SystemCommand(f"Fly to tag {value}", f"({x:.0f}, {y:.0f}) now, then the plan",
                                lambda v=value: self._plan_command(f"fly to tag {v}"))
        yield SystemCommand("Acknowledge alerts", "the red banner goes (key: x)",
                            self.action_acknowledge)
        yield SystemCommand("Camera: bottom / front", "switch the camera shown (key: c)",
                            self.action_camera)
        yield SystemCommand("Camera picture: show / fold", "the camera panel (key: v)",
                            self.action_fold_camera)
        yield SystemCommand("Event log", "every event kept so far (key: e)", self.action_event_log)
        yield SystemCommand("Calibrate the camera", "chessboard views from the live picture "
                            "(key: b)", self.action_calibrate)
        yield SystemCommand("Keys", "the help page (key: ?)", self.action_help)


class PacedCollector:
    """Full garbage collections at a time the UI chooses, short and never in the middle of a key.

    Textual leaves a few thousand objects a second in reference cycles (cache entries, strips,
    messages). Left to itself, Python's collector runs a full collection every few seconds, from
    whichever thread allocates, over all of them at once: 5-30 ms of held GIL, 50-70 ms when the
    machine is busy. That stalls the event loop (a key's effect came later than 100 ms) and the
    link's threads alike. Once the app is up, ``start`` collects, freezes the start-up objects
    (widgets, numpy, OpenCV, the codecs: never scanned again), and turns off automatic full
    collections; ``collect`` (called by each poll, right before it redraws) then does a full
    collection every ``every`` calls: measured in flight at 200x50, 5-8 ms each, most of it the
    scan of the ~10,000 objects the UI keeps alive, so not every poll. The young generations
    keep collecting by themselves. ``stop`` restores the collector's thresholds (the app may run
    inside a longer-lived process, as in the tests).
    """

    def __init__(self, every: int = 5) -> None:
        self.every = every
        self._calls = 0
        self._thresholds: tuple[int, int, int] | None = None

    def start(self) -> None:
        if self._thresholds is not None:
            return
        gc.collect()
        gc.freeze()
        self._thresholds = gc.get_threshold()
        young, middle, _ = self._thresholds
        gc.set_threshold(young, middle, 1 << 30)        # no automatic full collection

    def settle(self) -> None:
        """Freeze what the first frames made (caches, the runtime's first state) as well: left
        young, it doubled every later full collection (13-23 ms instead of 5-9 ms)."""
        if self._thresholds is not None:
            gc.collect()
            gc.freeze()

    def collect(self) -> None:
        if self._thresholds is not None:
            self._calls += 1
            if self._calls % self.every == 0:
                gc.collect(2)

    def stop(self) -> None:
        if self._thresholds is not None:
            gc.set_threshold(*self._thresholds)
            self._thresholds = None
            gc.unfreeze()


def run_app(args: argparse.Namespace) -> int:
    """``ardrone-gcs`` without a subcommand: build the runtime, run the TUI, stop everything."""
    return serve(Runtime.from_args(args), lambda app: app.run())


def serve(runtime: Runtime, run: Callable[["GcsApp"], object]) -> int:
    """Start ``runtime``, ``run`` the app on it, then land first if airborne and stop everything.

    ``run`` is ``app.run`` for a terminal; tests give one that drives the app with a Pilot.
    """
    why = "the station failed"
    try:
        runtime.start()
        app = GcsApp(runtime, poll_s=runtime.config.station.ui.poll_s)
        run(app)
        code = app.return_code or 0
        if app.stop_signal is not None:
            why = signal.Signals(app.stop_signal).name
        elif (died := app_exception(app)) is not None:   # Textual printed it; the drone lands
            why = f"the UI failed ({type(died).__name__})"
            code = code or 1
        else:
            why = "quit"
    finally:
        land_before_leaving(runtime, why)      # after the TUI is gone: the terminal restored
        runtime.close()
        if runtime.config.record is not None:
            print(f"flight log: {runtime.config.record}", flush=True)
    left = [t.name for t in threading.enumerate()
            if t is not threading.main_thread() and t.is_alive() and not t.daemon]
    if left:
        print(f"ardrone-gcs: threads still running after close: {', '.join(left)}",
              file=sys.stderr)
        return code or 1
    return code

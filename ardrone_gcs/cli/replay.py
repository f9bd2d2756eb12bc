"""``ardrone-gcs replay LOG``: a flight log through the decoders, detector, estimator and TUI again.

In recorded time by default (``--speed`` to change it), as fast as possible with ``--fast``;
``--headless`` prints progress and a summary instead of the TUI. ``--estimator seed`` or
``--set NAME=VALUE`` (an EstimatorConfig field) replays with other estimator settings and prints
both estimates' error against the simulator's truth when the log has it. Nothing is sent.
"""

from __future__ import annotations

import argparse
import sys
import threading
import time
from pathlib import Path
from typing import Callable

from ardrone_gcs.cli import _options
from ardrone_gcs.config import resolve_station_config
from ardrone_gcs.errors import UserFileError
from ardrone_gcs.record.compare import first_difference, truth_errors
from ardrone_gcs.record.replay import ESTIMATORS, Replay, ReplayOptions, parse_settings
from ardrone_gcs.threads import NamedThread

HELP = "replay a flight log through the decoders, detector, position calculator and TUI (sends nothing)"
PROGRESS_EVERY_S = 5.0


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("log", metavar="LOG", help="the flight log (logs/*.gcslog)")
    parser.add_argument("--fast", action="store_true", help="as fast as possible (default: recorded time)")
    parser.add_argument("--headless", action="store_true", help="no TUI: progress lines and a summary")
    parser.add_argument("--speed", type=_options.speed, default=None, metavar="X",
                        help="replay X times faster than recorded (default 1; > 0; not with --fast)")
    parser.add_argument("--estimator", choices=ESTIMATORS, default="ours",
                        help="position calculator: ours (default) or the seed's method")
    parser.add_argument("--set", dest="settings", action="append", default=[], metavar="NAME=VALUE",
                        help="an estimator setting (EstimatorConfig field), e.g. --set gate=20")
    parser.add_argument("--plan", dest="replay_plan", metavar="FILE", default=None,
                        help="another flight plan (default: the recorded one)")
    parser.add_argument("--tags", dest="replay_tags", metavar="FILE", default=None,
                        help="another tag table (default: the recorded one)")
    parser.add_argument("--config", dest="replay_config", metavar="FILE", default=None,
                        help="the station's configuration to replay with (its estimator section; "
                             "default: $ARDRONE_GCS_CONFIG or the per-user file, else the defaults)")


def _check_files(args: argparse.Namespace) -> None:
    """``--plan`` and ``--tags`` are read now: a missing or bad file is an error (every problem
    of it), not a replay without fixes."""
    if args.replay_plan:
        from ardrone_gcs.plan.flight_plan import load_flight_plan

        load_flight_plan(args.replay_plan)
    if args.replay_tags:
        from ardrone_gcs.plan.tag_table import load_tag_table

        load_tag_table(args.replay_tags)


class ReplayDriver:
    """The thread that steps a replay in recorded time (scaled by ``speed``; 0 = as fast as
    possible), with the pilot's controls: pause, step, seek, speed (``toggle_pause``,
    ``step_once``, ``seek``, ``faster``, ``slower``; called from the UI, done on this thread).

    Seeking back replays from the start (a new ``Replay`` from ``rebuild``, stepped at once to
    the time asked for) and hands its runtime to ``on_swap``.
    """

    MAX_SPEED = 16.0
    MIN_SPEED = 0.125

    def __init__(self, replay: Replay, speed: float,
                 rebuild: Callable[[], Replay] | None = None) -> None:
        self.replay = replay
        self.speed = speed
        self.rebuild = rebuild
        self.on_swap: Callable[[Replay], None] | None = None
        self._stop = threading.Event()
        self._orders: list[tuple[str, float]] = []
        self._lock = threading.Lock()
        self._thread = NamedThread(target=self._run, name="replay-driver", daemon=True)
        self.error: str | None = None
        self._show()

    def start(self) -> None:
        self._thread.start()

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=1.0)

    # -- the pilot's controls (any thread) ---------------------------------------------------
    def toggle_pause(self) -> None:
        self._order("pause")

    def step_once(self) -> None:
        self._order("step")

    def seek(self, seconds: float) -> None:
        self._order("seek", seconds)

    def faster(self) -> None:
        self._order("speed", 2.0)

    def slower(self) -> None:
        self._order("speed", 0.5)

    @property
    def paused(self) -> bool:
        return self.replay.paused

    def _order(self, what: str, value: float = 0.0) -> None:
        with self._lock:
            self._orders.append((what, value))

    # -- the thread ------------------------------------------------------------------------
    def _show(self) -> None:
        self.replay.speed = self.speed

    def _run(self) -> None:
        try:
            self._loop()
        except Exception as exc:                  # shown by the caller, never a hung UI
            self.error = f"{type(exc).__name__}: {exc}"

    def _loop(self) -> None:
        anchor_wall, anchor_t = time.monotonic(), self.replay.now
        while not self._stop.is_set():
            with self._lock:
                orders, self._orders = self._orders, []
            for what, value in orders:
                self._obey(what, value)
            if orders:
                anchor_wall, anchor_t = time.monotonic(), self.replay.now
            rp = self.replay
            if rp.paused or rp.done:
                self._stop.wait(0.03)
                anchor_wall, anchor_t = time.monotonic(), rp.now
                continue
            if self.speed > 0:
                t_next = rp.next_t or rp.now
                delay = anchor_wall + (t_next - anchor_t) / self.speed - time.monotonic()
                if delay > 0:
                    self._stop.wait(min(delay, 0.03))
                    continue
            elif rp.cycles % 50 == 0:
                time.sleep(0)                     # let the UI thread poll now and then
            rp.step()

    def _obey(self, what: str, value: float) -> None:
        rp = self.replay
        if what == "pause":
            rp.paused = not rp.paused
            rp.runtime.events.info(rp.now, "replay paused" if rp.paused else "replay goes on")
        elif what == "step":
            rp.paused = True
            rp.step()
        elif what == "speed":
            base = self.speed if self.speed > 0 else 1.0
            self.speed = max(self.MIN_SPEED, min(self.MAX_SPEED, base * value))
            self._show()
        elif what == "seek":
            target = max(0.0, rp.now + value)
            if target < rp.now and self.rebuild is not None:
                fresh = self.rebuild()
                fresh.paused = rp.paused
                while not fresh.done and fresh.now < target:
                    fresh.step()
                self.replay = fresh
                self._show()
                if self.on_swap is not None:
                    self.on_swap(fresh)
                rp.close()
                rp = fresh
            else:
                while not rp.done and rp.now < target:
                    rp.step()
            rp.runtime.events.info(rp.now, f"replay at {rp.now:.1f} s")


def pace(replay: Replay, speed: float, stop: threading.Event | None = None,
         progress: Callable[[Replay], None] | None = None) -> None:
    """Step ``replay`` to the end: in recorded time / ``speed``, or at once when ``speed`` <= 0."""
    start_wall = time.monotonic()
    start_t = replay.now
    next_report = start_t + PROGRESS_EVERY_S
    while not replay.done and not (stop is not None and stop.is_set()):
        if speed > 0:
            t_next = replay.next_t or replay.now
            delay = start_wall + (t_next - start_t) / speed - time.monotonic()
            if delay > 0:
                if stop is not None:
                    stop.wait(delay)
                else:
                    time.sleep(delay)
        elif stop is not None and replay.cycles % 50 == 0:
            time.sleep(0)                         # let the UI thread poll now and then
        replay.step()
        if progress is not None and replay.now >= next_report:
            next_report += PROGRESS_EVERY_S
            progress(replay)


def progress_line(replay: Replay) -> str:
    """One line of where the replay is."""
    snap = replay.runtime.snapshot()
    c = snap.current
    where = f"x {c.x:6.0f} y {c.y:6.0f} yaw {c.yaw_deg:6.1f}" if c is not None and c.has_fix else "no fix"
    truth = f"  truth x {snap.truth[0]:6.0f} y {snap.truth[1]:6.0f}" if snap.truth else ""
    nav = replay.link.navdata
    fixes = c.fixes_accepted if c is not None else 0
    return (f"{replay.now:7.1f} s  navdata {nav.accepted:5d}  pictures {replay.link.video.decoded:5d}  "
            f"fixes {fixes:4d}  {where}{truth}  sent: {replay.link.recorded_text}")


def summary(replay: Replay) -> list[str]:
    """The end-of-replay summary: what was fed, and how the estimates compare."""
    link = replay.link
    lines = [f"replay of {replay.path}: {replay.now:.1f} s of {replay.end_t:.1f} s recorded, "
             f"{replay.cycles} cycles",
             f"  navdata {link.navdata.accepted} accepted of {link.navdata.received}, pictures "
             f"{link.video.decoded} decoded of {link.video.received}, AT datagrams {link.at_datagrams} "
             f"shown, not sent (operator commands dropped: {link.not_sent})"]
    if replay.truncation:
        lines.append(f"  {replay.truncation}")
    name = replay.meta.get("estimator") or "recorded"
    new = replay.sink.estimates
    rec = replay.recorded
    if not replay.options.changed:
        n = min(len(rec), len(new)) if replay.truncation else max(len(rec), len(new))
        diff = first_difference(rec[:n], new[:n])     # a cut log may lose the last estimate
        same = "identical, sample for sample" + (f" (the {n} both have)" if replay.truncation else "")
        lines.append(f"  estimates: {len(new)} replayed, {len(rec)} recorded: " +
                     (same if diff is None else f"differ at {diff}"))
    else:
        lines.append(f"  estimates: {len(new)} replayed with {_label(replay.options)}, "
                     f"{len(rec)} recorded")
    if replay.truth:
        lines.append("  error against the simulator's truth (samples with a fix, airborne):")
        lines.append(f"    recorded ({name}): {truth_errors(rec, replay.truth).line()}")
        lines.append(f"    replayed ({_label(replay.options)}): "
                     f"{truth_errors(new, replay.truth).line()}")
    else:
        lines.append("  no truth in this log (a real flight): no error figures")
    return lines


def _label(options: ReplayOptions) -> str:
    label = "seed method" if options.estimator == "seed" else "PositionEstimator"
    if options.settings:
        label += " " + " ".join(f"{k}={v}" for k, v in options.settings)
    return label


def run(args: argparse.Namespace) -> int:
    if args.fast and args.speed is not None:
        return _options.refuse("ardrone-gcs replay", "--speed and --fast do not go together "
                               "(--fast replays as fast as possible)")
    try:
        settings = parse_settings(args.settings)
    except UserFileError as exc:
        return _options.refuse("ardrone-gcs replay", f"argument --set: {exc.problems[0][1]}")
    _check_files(args)
    options = ReplayOptions(
        estimator=args.estimator, settings=settings,
        plan=Path(args.replay_plan) if args.replay_plan else None,
        tags=Path(args.replay_tags) if args.replay_tags else None,
        station=resolve_station_config(args.replay_config or getattr(args, "config", None)))
    replay = Replay(args.log, options)
    speed = 0.0 if args.fast else (args.speed if args.speed is not None else 1.0)
    try:
        if replay.truncation:
            print(replay.truncation, file=sys.stderr)
        if args.headless:
            pace(replay, speed, progress=lambda rp: print(progress_line(rp), flush=True))
            for line in summary(replay):
                print(line)
            return 0
        return _tui(replay, speed, rebuild=lambda: Replay(args.log, options))
    finally:
        replay.close()


def _tui(replay: Replay, speed: float, rebuild: Callable[[], Replay] | None = None) -> int:
    from ardrone_gcs.ui.replay_app import ReplayApp

    driver = ReplayDriver(replay, speed, rebuild)
    app = ReplayApp(replay.runtime, driver)
    app.sub_title = f"replay of {replay.path.name} (nothing is sent)"
    driver.on_swap = lambda fresh: setattr(app, "runtime", fresh.runtime)
    driver.start()
    try:
        app.run()
    finally:
        driver.close()
    if driver.replay is not replay:             # a seek back replaced it: close the last one
        driver.replay.close()
    for line in summary(driver.replay):
        print(line)
    if driver.error:
        print(f"ardrone-gcs replay: {driver.error}", file=sys.stderr)
        return 1
    return app.return_code or 0

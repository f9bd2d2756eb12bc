"""``ardrone-gcs fly PLAN``: fly a plan without the TUI, print progress, write a JSON report.

The pipeline is the runtime's (``ardrone_gcs.runtime.Runtime``): ``--fast`` runs it in lockstep
with the simulator in-process; ``--sim`` alone serves the simulator over UDP on loopback and flies
it in real time; without ``--sim`` it flies the real drone at ``--drone``. ``run_mission`` is
also what the scenario tests and ``benchmarks/missions.py`` call.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from ardrone_gcs.autopilot import AutopilotConfig
from ardrone_gcs.autopilot.ideal import ideal_flight
from ardrone_gcs.cli import _options
from ardrone_gcs.config import AUTOPILOT_PRESETS, StationConfig, resolve_station_config
from ardrone_gcs.runtime.signals import land_before_leaving, signal_name, signals_raise
from ardrone_gcs.errors import ArdroneError
from ardrone_gcs.record.recorder import FlightRecorder
from ardrone_gcs.resources import default_log_path
from ardrone_gcs.runtime import Runtime
from ardrone_gcs.runtime.config import RuntimeConfig
from ardrone_gcs.runtime.parts import PartsFactory
from ardrone_gcs.autopilot.autopilot import AutopilotStatus
from ardrone_gcs.plan.flight_plan import FlightPlanQueue, Waypoint
from ardrone_gcs.plan.tag_table import TagTable
from ardrone_gcs.position.current import CurrentData
from ardrone_gcs.runtime.protocols import AutopilotPart, TruePose
from ardrone_gcs.runtime.snapshot import Snapshot
from ardrone_gcs.sim.scenario import Scenario

HELP = "fly a flight plan without the TUI (progress lines, --report JSON); tests always pass --sim"

#: bring-up: without any navdata this long after start, fly gives up (nothing flown)
CONNECT_TIMEOUT_S = 15.0


class FlyFactory(PartsFactory):
    """The runtime's parts, with a given scenario and an autopilot config (else the station's)."""

    def __init__(self, scenario: Scenario | None = None,
                 config: AutopilotConfig | None = None) -> None:
        self.scenario = scenario
        self.config = config

    def load_scenario(self, sim_config: Path | None, seed: int | None,
                      start: tuple[float, float] | None) -> Scenario | None:
        if self.scenario is not None:
            return self.scenario
        return super().load_scenario(sim_config, seed, start)

    def make_autopilot(self, queue: FlightPlanQueue, table: TagTable | None,
                       config: AutopilotConfig) -> AutopilotPart:
        return super().make_autopilot(queue, table, self.config or config)


@dataclass
class _Track:
    """What the mission loop measures as it goes."""

    closest: dict[int, float] = field(default_factory=dict)
    reached_t: dict[int, float] = field(default_factory=dict)
    est_sq: list[float] = field(default_factory=list)
    yaw_sq: list[float] = field(default_factory=list)


def _truth(rt: Runtime) -> TruePose | None:
    bundle = rt.pipe.bundle
    if bundle.truth is not None:
        return bundle.truth(rt.clock.now())
    return bundle.server.truth() if bundle.server is not None else None


def _wrap(a: float) -> float:
    return (a + 180.0) % 360.0 - 180.0


def run_mission(plan: str | Path, *, fast: bool = True, sim: bool = True,
                sim_config: str | Path | None = None, scenario: Scenario | None = None,
                seed: int | None = None,
                timeout_s: float = 300.0, connect_timeout_s: float = CONNECT_TIMEOUT_S,
                config: AutopilotConfig | None = None,
                drone: str | None = None, progress: Callable[[str], None] | None = None,
                runtime_hook: Callable[[Runtime], None] | None = None,
                record: str | Path | None = None, record_overwrite: bool = False,
                station: StationConfig | None = None, excite: bool = False) -> dict[str, Any]:
    """Fly ``plan`` to the end (or ``timeout_s``) and return the report as a dict.

    ``record``: write the flight log there (None: no recording); an existing file there is
    refused unless ``record_overwrite``. ``station``: the configuration (default: the built-in
    one); ``config``, when given, replaces its autopilot numbers. ``excite``: instead of the
    plan's waypoints, take off where the plan starts, fly the identification steps and turns
    of ``plan/excite.py`` by hand, land (for ``identify``).
    """
    station = station or StationConfig()
    cfg = config or station.autopilot_config()
    factory = FlyFactory(scenario, cfg)
    options: dict[str, Any] = dict(plan=Path(plan), sim_config=Path(sim_config) if sim_config else None,
                                   seed=seed, record=Path(record) if record else None,
                                   recorder=FlightRecorder.attach,
                                   record_overwrite=record_overwrite, station=station)
    if fast:
        rt = Runtime(RuntimeConfig(mode="lockstep", sim=True, **options), factory)
    else:
        rt = Runtime(RuntimeConfig(mode="realtime", sim=sim, drone=drone or None, **options),
                     factory)
    say = progress or (lambda line: None)
    try:
        rt.start()
        if excite:
            report = _excite(rt, fast, timeout_s, connect_timeout_s, say)
        else:
            report = _fly(rt, fast, timeout_s, connect_timeout_s, cfg, say, runtime_hook)
        if report["airborne_at_end"]:          # --timeout expired in the air
            report["left"] = land_before_leaving(rt, f"--timeout {timeout_s:g} s expired")
        return report
    except BaseException as exc:               # Ctrl-C, SIGTERM, an error of any layer
        why = (signal_name(exc) if isinstance(exc, KeyboardInterrupt)
               else f"{type(exc).__name__}: {exc}")
        land_before_leaving(rt, why)
        raise
    finally:
        rt.close()


def _fly(rt: Runtime, fast: bool, timeout_s: float, connect_s: float, cfg: AutopilotConfig,
         say: Callable[[str], None], hook: Callable[[Runtime], None] | None) -> dict[str, Any]:
    pipe = rt.pipe
    if pipe.plan is None or pipe.queue is None:
        raise ArdroneError(pipe.slot.plan_error or "no plan")
    waypoints = list(pipe.plan.waypoints)
    seen_events = 0
    track = _Track()
    start_pose = None
    t_start = t_end = None
    flown = landed = False
    deadline = rt.time_s() + timeout_s

    def wait(dt: float) -> None:
        if fast:
            rt.step(dt)
        else:
            time.sleep(dt)

    bring_up = BringUp(rt.config.target, say)
    while rt.time_s() < deadline:
        wait(0.05)
        snap = rt.snapshot()
        for e in snap.events[seen_events:] if len(snap.events) >= seen_events else snap.events:
            say(f"{e.time_s:7.2f} s  {e.level:7s} {e.text}")
        seen_events = len(snap.events)
        truth = _truth(rt)
        if t_start is None:
            if start_pose is None and truth is not None:
                start_pose = (truth.x, truth.y, truth.yaw_deg)
            if bring_up.ready(snap) and rt.start_autopilot():
                t_start = rt.time_s()
            elif snap.navdata is None and rt.time_s() >= connect_s:
                break                          # the drone never answered
            continue
        if hook is not None:
            hook(rt)
        state = pipe.queue.state()
        k = len(state.reached)
        for i in range(len(track.reached_t), min(k, len(waypoints))):
            track.reached_t[i] = rt.time_s() - t_start
        ctrl = snap.navdata.control_state if snap.navdata is not None else "?"
        airborne = ctrl in ("FLYING", "HOVERING", "TRANS_GOTOFIX")
        flown = flown or airborne
        if truth is not None and state.current is not None and k < len(waypoints):
            d = math.hypot(truth.x - state.current.x, truth.y - state.current.y)
            track.closest[k] = min(track.closest.get(k, math.inf), d)
        c = snap.current
        if truth is not None and c is not None and airborne and c.fix_age_s is not None:
            track.est_sq.append((c.x - truth.x) ** 2 + (c.y - truth.y) ** 2)
            track.yaw_sq.append(_wrap(c.yaw_deg - truth.yaw_deg) ** 2)
        if flown and ctrl == "LANDED":
            landed = True
            t_end = rt.time_s()
            break
        if snap.navdata is not None and snap.navdata.emergency and flown:
            break
    snap = rt.snapshot()
    if t_start is None and snap.navdata is None:
        limit = f"--connect-timeout {connect_s:g}" if connect_s < timeout_s else f"--timeout {timeout_s:g}"
        raise NoAnswer(f"no answer from {rt.config.target} after {rt.time_s():.1f} s "
                       f"({limit}): nothing was flown. {NO_ANSWER_HINT}")
    truth = _truth(rt)
    reached = len(pipe.queue.state().reached)
    last = waypoints[-1]
    final_error = math.hypot(truth.x - last.x, truth.y - last.y) if truth is not None else None
    start_pose = start_pose or (0.0, 0.0, 0.0)
    ideal = ideal_flight(start_pose, waypoints, cfg, cfg.takeoff_s, cfg.landing_s)
    duration = (t_end if t_end is not None else rt.time_s()) - (t_start if t_start is not None else 0.0)
    ap = pipe.autopilot.status() if pipe.autopilot is not None else None
    report: dict[str, Any] = {
        "plan": str(pipe.plan.path),
        "success": landed and reached == len(waypoints),
        "landed": landed,
        "reached": reached,
        "duration_s": round(duration, 3),
        "ideal_duration_s": round(ideal.total_s, 3),
        "time_ratio": round(duration / ideal.total_s, 3) if ideal.total_s > 0 else None,
        "sim_time_s": round(rt.time_s(), 3),     # the clock at the end, bring-up included
        "waypoints": [
            {"x": wp.x, "y": wp.y, "reached": i < reached,
             "t_s": round(track.reached_t[i], 3) if i in track.reached_t else None,
             "error_mm": round(track.closest[i], 1) if i in track.closest else None}
            for i, wp in enumerate(waypoints)],
        "final_error_mm": round(final_error, 1) if final_error is not None else None,
        "final_estimated_error_mm": _estimated_error(snap, last),
        "airborne_at_end": bool(snap.navdata is not None and snap.navdata.flying
                                and not landed and not snap.navdata.emergency),
        "estimate_rms_error_mm": _rms(track.est_sq),
        "heading_rms_error_deg": _rms(track.yaw_sq),
        "monitor": ap.monitor if ap is not None else None,
        "failsafes": list(ap.failsafes) if ap is not None else [],
        "failsafe": _failsafe(ap, cfg, truth, pipe.current),
        "start": {"x": start_pose[0], "y": start_pose[1], "yaw": start_pose[2]},
        "mode": "lockstep" if fast else "realtime",
        "untrusted_tags": _moved_tags(rt),
    }
    return report


def _excite(rt: Runtime, fast: bool, timeout_s: float, connect_s: float,
            say: Callable[[str], None]) -> dict[str, Any]:
    """Bring-up, take-off, the excitation flown by hand (renewed every 50 ms), landing."""
    from ardrone_gcs.plan.excite import DURATION_S, motion_at

    def wait(dt: float) -> None:
        if fast:
            rt.step(dt)
        else:
            time.sleep(dt)

    deadline = rt.time_s() + timeout_s
    bring_up = BringUp(rt.config.target, say)
    phase, t0 = "bring-up", None
    landed = completed = False
    while rt.time_s() < deadline:
        wait(0.05)
        snap = rt.snapshot()
        ctrl = snap.navdata.control_state if snap.navdata is not None else "?"
        if phase == "bring-up":
            if bring_up.ready(snap):
                rt.takeoff()
                phase = "take-off"
                say(f"{rt.time_s():7.2f} s  take-off for the identification steps "
                    f"({DURATION_S:.0f} s)")
            elif snap.navdata is None and rt.time_s() >= connect_s:
                break
        elif phase == "take-off" and ctrl == "HOVERING":
            phase, t0 = "excite", rt.time_s()
        elif phase == "excite":
            assert t0 is not None
            t = rt.time_s() - t0
            if t >= DURATION_S:
                completed = True
                rt.land()
                phase = "landing"
                say(f"{rt.time_s():7.2f} s  steps done: landing")
            else:
                m = motion_at(t)
                if m is None:
                    rt.hover()
                else:
                    rt.manual(m)
        elif phase == "landing" and ctrl == "LANDED":
            landed = True
            break
        if snap.navdata is not None and snap.navdata.emergency and phase != "bring-up":
            break
    snap = rt.snapshot()
    if phase == "bring-up" and snap.navdata is None:
        raise NoAnswer(f"no answer from {rt.config.target} after {rt.time_s():.1f} s: nothing "
                       f"was flown. {NO_ANSWER_HINT}")
    return {"plan": str(rt.pipe.plan.path) if rt.pipe.plan is not None else None,
            "excite": True, "success": completed and landed, "landed": landed,
            "completed": completed, "duration_s": round(rt.time_s(), 3),
            "airborne_at_end": bool(snap.navdata is not None and snap.navdata.flying
                                    and not landed and not snap.navdata.emergency),
            "mode": "lockstep" if fast else "realtime"}


#: what a pilot checks when the drone does not answer
NO_ANSWER_HINT = ("Is the drone switched on, and this computer on its Wi-Fi network? "
                  "(A simulated drone: is `ardrone-gcs sim --bind ADDR` running?)")


class NoAnswer(ArdroneError):
    """The drone never answered: nothing was flown."""


class BringUp:
    """Waits for the link and the pre-flight checklist before the autopilot is started.

    Says once that it is connecting, once when the drone answers, and the checklist's failures
    only when they change (a second after the first navdata: video and a fix come just after).
    """

    GRACE_S = 1.0

    def __init__(self, target: str, say: Callable[[str], None]) -> None:
        self.say = say
        self.up_at: float | None = None
        self.failing: tuple[str, ...] = ()     # names of the items last reported
        say(f"connecting to {target} ...")

    def ready(self, snap: Snapshot) -> bool:
        if snap.navdata is None:
            return False
        if self.up_at is None:
            self.up_at = snap.time_s
            self.say(f"{snap.time_s:7.2f} s  link up: the drone answers")
        if snap.ready:
            return True
        failing = snap.failed_checks
        if snap.time_s - self.up_at >= self.GRACE_S and failing != self.failing:
            self.failing = failing
            self.say(f"{snap.time_s:7.2f} s  waiting for the pre-flight checklist: " +
                     "; ".join(f"{i.name} ({i.detail})" for i in snap.checklist if not i.ok))
        return False


def _estimated_error(snap: Snapshot, last: Waypoint) -> float | None:
    """The station's own estimate of the final distance to the last waypoint (no truth needed)."""
    c = snap.current
    if c is None or c.fix_age_s is None:
        return None
    return round(math.hypot(c.x - last.x, c.y - last.y), 1)


def _moved_tags(rt: Runtime) -> list[dict[str, Any]]:
    """The tags the estimator found moved in this flight (value, where they were seen)."""
    estimator = rt.pipe.estimator
    if estimator is None:
        return []
    moved = estimator.moved
    return [{"value": m.value, "t_s": round(m.t_s, 3), "dx_mm": round(m.dx_mm, 1),
             "dy_mm": round(m.dy_mm, 1), "distance_mm": round(m.distance_mm, 1),
             "sightings": m.sightings, "evidence": m.evidence} for m in moved.values()]


def _failsafe(ap: AutopilotStatus | None, cfg: AutopilotConfig, truth: TruePose | None,
              current: CurrentData | None) -> dict[str, Any] | None:
    """The failsafe that ended the flight: its name, its configured action and where the drone
    landed (the simulator's truth, else the estimate); None when none did."""
    name = ap.landed_by if ap is not None else None
    if name is None:
        return None
    where: TruePose | CurrentData | None = truth if truth is not None else current
    x = round(float(where.x), 1) if where is not None else None
    y = round(float(where.y), 1) if where is not None else None
    return {"name": name, "action": cfg.action(name), "landed_x": x, "landed_y": y}


def _rms(values: list[float]) -> float | None:
    return round(math.sqrt(sum(values) / len(values)), 2) if values else None


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("plan_file", metavar="PLAN", help="the flight plan (plans/*.yaml)")
    parser.add_argument("--sim", dest="fly_sim", action="store_true",
                        help="fly the built-in simulator (UDP on loopback; lockstep with --fast)")
    parser.add_argument("--fast", action="store_true",
                        help="lockstep: the simulator in-process, in simulated time (needs --sim)")
    parser.add_argument("--sim-config", dest="fly_sim_config", metavar="FILE", default=None,
                        help="simulator scenario YAML (seed, start, wind, odometry_scale, ...)")
    parser.add_argument("--drone", dest="fly_drone", metavar="ADDR", default=None,
                        help="the drone's address without --sim (default 192.168.1.1, the "
                             "AR.Drone's own Wi-Fi address)")
    parser.add_argument("--seed", type=_options.seed, default=None,
                        help="simulator seed, 0..2^32-1 (overrides the scenario's; needs --sim)")
    parser.add_argument("--report", metavar="FILE", default=None,
                        help="write the JSON report here (checked before the flight)")
    parser.add_argument("--timeout", type=_options.duration, default=300.0, metavar="S",
                        help="give up after S seconds (simulated with --fast; default 300)")
    parser.add_argument("--connect-timeout", type=_options.duration, default=CONNECT_TIMEOUT_S,
                        metavar="S", help="give up when the drone has not answered after S seconds "
                                          f"(nothing is flown; default {CONNECT_TIMEOUT_S:g})")
    parser.add_argument("--force", dest="fly_force", action="store_true",
                        help="let --record and --report replace an existing file or flight log")
    parser.add_argument("--quiet", action="store_true", help="no progress lines")
    parser.add_argument("--config", dest="fly_config", metavar="FILE", default=None,
                        help="the station's configuration (YAML; 'ardrone-gcs config --default' "
                             "writes one); default: $ARDRONE_GCS_CONFIG or the per-user file")
    parser.add_argument("--autopilot", metavar="PRESET", choices=AUTOPILOT_PRESETS, default=None,
                        help="the autopilot preset: default (the station's numbers) or seed "
                             "(the seed's own, chapter 5); overrides the configuration's")
    parser.add_argument("--excite", action="store_true",
                        help="fly the identification steps and turns (about 90 s, within about "
                             "a metre of the plan's start) instead of the plan's waypoints; "
                             "then 'ardrone-gcs identify LOG'")
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--record", dest="fly_record", metavar="FILE", default=None,
                       help="write the flight log here (default: logs/<date>-<sim|drone>.gcslog)")
    group.add_argument("--no-record", dest="fly_no_record", action="store_true",
                       help="do not record this flight")


def _check_files(args: argparse.Namespace, sim: bool, sim_config: str | None,
                 record: Path | None, force: bool) -> None:
    """Read the plan and the scenario and check every output before anything flies: a bad
    file (every problem of it) or an output that would lose data is a UserFileError now."""
    from ardrone_gcs.outputs import check_output
    from ardrone_gcs.plan.flight_plan import load_flight_plan

    plan = load_flight_plan(args.plan_file)
    inputs: list[Any] = [args.plan_file, plan.table.path if plan.table is not None else None]
    if sim and sim_config:
        from ardrone_gcs.sim.scenario import load_scenario

        scenario = load_scenario(sim_config)
        inputs += [sim_config, scenario.tags_path if scenario.tags_set else None]
    if record is not None:
        check_output(record, inputs=inputs, force=force, what="flight log", make_parents=True)
        if record.exists() and record.stat().st_size > 0 and not force:
            from ardrone_gcs.errors import UserFileError

            raise UserFileError.single(str(record), None, "already exists: a flight log is never "
                                       "written over another file (another name, or --force)")
    if args.report:
        check_output(args.report, inputs=inputs, force=force, what="report")
        if record is not None and Path(args.report).resolve() == record.resolve():
            from ardrone_gcs.errors import UserFileError

            raise UserFileError.single(args.report, None, "is also the flight log (--record): "
                                       "the report would overwrite it")


def run(args: argparse.Namespace) -> int:
    sim = bool(args.fly_sim or getattr(args, "sim", False))
    sim_config = args.fly_sim_config or getattr(args, "sim_config", None)
    force = bool(args.fly_force or getattr(args, "force", False))
    if args.fast and not sim:
        print("ardrone-gcs fly: --fast needs --sim (lockstep flies only the simulator)", file=sys.stderr)
        return 2
    for given, flag in ((sim_config, "--sim-config"), (args.seed is not None, "--seed")):
        if given and not sim:
            return _options.refuse("ardrone-gcs fly", f"{flag} sets up the simulator: it needs --sim")
    say = None if args.quiet else (lambda line: print(line, flush=True))
    record = None
    explicit = args.fly_record or getattr(args, "record", None)
    if not (args.fly_no_record or getattr(args, "no_record", False)):
        record = Path(explicit) if explicit else None
    _check_files(args, sim, sim_config, record, force)
    if record is None and not (args.fly_no_record or getattr(args, "no_record", False)):
        from ardrone_gcs.resources import default_log_path

        record = default_log_path("sim" if sim else "drone")
    station = resolve_station_config(args.fly_config or getattr(args, "config", None))
    station = station.with_preset(args.autopilot)
    with signals_raise():
        report = run_mission(args.plan_file, fast=args.fast, sim=sim, sim_config=sim_config,
                             seed=args.seed, timeout_s=args.timeout,
                             connect_timeout_s=args.connect_timeout,
                             drone=getattr(args, "fly_drone", None) or getattr(args, "drone", None),
                             progress=say, record=record, record_overwrite=force, station=station,
                             excite=args.excite)
    if record is not None:
        print(f"flight log: {record}")
    text = json.dumps(report, indent=2)
    if args.report:
        from ardrone_gcs.outputs import atomic_write

        atomic_write(args.report, text + "\n")
    if args.excite:
        print(f"{'success' if report['success'] else 'FAILED'}: identification steps "
              f"{'flown' if report['completed'] else 'not completed'}, landed={report['landed']}"
              + (f"; next: ardrone-gcs identify {record}" if record and report["success"] else ""))
        return 0 if report["success"] else 1
    verdict = "success" if report["success"] else "FAILED"
    print(f"{verdict}: {report['reached']}/{len(report['waypoints'])} waypoints, "
          f"landed={report['landed']}, {report['duration_s']:.1f} s "
          f"(ideal {report['ideal_duration_s']:.1f} s), final error {_final_error(report)}")
    for m in report["untrusted_tags"]:
        print(f"moved tag {m['value']}: seen {m['distance_mm']:.0f} mm from its table position "
              f"(dx {m['dx_mm']:+.0f}, dy {m['dy_mm']:+.0f} mm); not used after {m['t_s']:.1f} s")
    return 0 if report["success"] else 1


def _final_error(report: dict[str, Any]) -> str:
    """The summary's final error: the simulator's truth when there is one, else the estimate."""
    if report["final_error_mm"] is not None:
        return f"{report['final_error_mm']:.1f} mm"
    estimated = report["final_estimated_error_mm"]
    if estimated is None:
        return "unknown (no ground truth, no tag fix)"
    return f"{estimated:.1f} mm (estimated by the station; no ground truth)"

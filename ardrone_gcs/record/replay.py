"""Replay: a recorded flight fed through the runtime's pipeline again, cycle by cycle.

``Replay(path, options)`` builds a lockstep ``Runtime`` whose link is a ``ReplayLink`` over the
log, with the plan and tag table of the flight (the paths recorded, or the texts embedded in the
log's header when the files changed or are gone). ``step()`` runs one pipeline cycle at the next
recorded cycle time (TICK records), so with the recorded estimator settings the estimates come
out sample for sample as recorded; with other settings (``ReplayOptions``) they show how those
would have done. Nothing is sent anywhere; the recorded commands and events are shown.
"""

from __future__ import annotations

import bisect
import tempfile
from dataclasses import dataclass, field, replace
from pathlib import Path
from collections.abc import Mapping
from typing import Any

import yaml

from ardrone_gcs.cameramodel import CameraModel
from ardrone_gcs.clock import ManualClock
from ardrone_gcs.config import EstimatorConfig, StationConfig
from ardrone_gcs.errors import UserFileError
from ardrone_gcs.record.log import Kind, LogReader, decoded
from ardrone_gcs.record.recorder import estimate_payload, fix_info
from ardrone_gcs.record.replay_link import ReplayLink
from ardrone_gcs.runtime.events import EventLog
from ardrone_gcs.runtime.snapshot import ReplayView
from ardrone_gcs.runtime import Estimator, LinkBundle, PartsFactory, Runtime, RuntimeConfig
from ardrone_gcs.runtime.observer import CycleReport, FixReport, NullObserver
from ardrone_gcs.link.interface import NavdataCallback
from ardrone_gcs.plan.tag_table import TagTable
from ardrone_gcs.protocol.navdata import Navdata
from ardrone_gcs.yamlfile import parse_yaml

ESTIMATORS = ("ours", "seed")


@dataclass(frozen=True)
class RecordedTruth:
    """A TRUTH record of the log (the simulator's true pose then): a ``TruePose``."""

    x: float
    y: float
    z: float
    yaw_deg: float
    roll_deg: float
    pitch_deg: float
    on_ground: bool
    battery_pct: float


@dataclass(frozen=True)
class ReplayOptions:
    """What to change in the replay: the estimator, its settings, the plan or table."""

    estimator: str = "ours"                               # "ours" or "seed"
    settings: tuple[tuple[str, float], ...] = ()          # EstimatorConfig field -> value
    plan: Path | None = None
    tags: Path | None = None
    station: StationConfig = field(default_factory=StationConfig)   # the configuration to replay with

    @property
    def changed(self) -> bool:
        """True when the replay's estimator differs from the default one."""
        return self.estimator != "ours" or bool(self.settings)


@dataclass(frozen=True)
class ReplayConfig(RuntimeConfig):
    """The replay runtime's config: lockstep, and its target says it is a replay."""

    label: str = "replay"

    @property
    def target(self) -> str:
        return self.label


class EstimateSink(NullObserver):
    """The replay runtime's subscriber: keeps the estimates and fixes in memory, writes nothing."""

    def __init__(self) -> None:
        self.estimates: list[tuple[float, dict[str, Any]]] = []
        self.fixes: list[tuple[float, dict[str, Any]]] = []
        self._last_nav: Navdata | None = None

    def on_cycle(self, cycle: CycleReport) -> None:
        nav = cycle.nav
        if nav is not None and nav is not self._last_nav and cycle.current is not None:
            self._last_nav = nav
            self.estimates.append((cycle.now, estimate_payload(cycle.current, nav,
                                                               cycle.nav_time, cycle.reached)))

    def on_fix(self, fix: FixReport) -> None:
        self.fixes.append((fix.now, fix_info(fix.result, fix.before, fix.after, fix.sightings,
                                             fix.t_capture)))


class ReplayFactory(PartsFactory):
    """The runtime's parts for a replay: the ReplayLink, the chosen estimator, recorded truth."""

    def __init__(self, replay: "Replay", options: ReplayOptions) -> None:
        self.replay = replay
        self.options = options
        self.link: ReplayLink | None = None

    def load_scenario(self, sim_config: Path | None, seed: int | None,
                      start: tuple[float, float] | None) -> None:
        """No simulator: the recorded wire is the drone."""
        return None

    def make_lockstep_link(self, scenario: object, clock: ManualClock,
                           station: StationConfig,
                           on_navdata: NavdataCallback | None = None) -> LinkBundle:
        rp = self.replay
        self.link = ReplayLink(rp.records, drone_host=rp.meta.get("drone_host"),
                               link_timeout_s=station.link.navdata_silence_s)
        return LinkBundle(link=self.link, advance=self.link.step,
                          truth=rp.truth_at if rp.truth else None)

    def make_estimator(self, table: TagTable | Mapping[int, tuple[float, float]],
                       config: EstimatorConfig, camera: CameraModel | None = None) -> Estimator:
        if self.options.estimator == "seed":
            from ardrone_gcs.record.seed_estimator import SeedEstimator

            return SeedEstimator(table, config.link_timeout_s)
        from ardrone_gcs.position.estimator import PositionEstimator

        if self.options.settings:
            config = replace(config, **dict(self.options.settings))  # type: ignore[arg-type]
        return PositionEstimator(table, config, camera)


def parse_settings(items: list[str]) -> tuple[tuple[str, float], ...]:
    """``["gate=20", "pixel_sigma=1"]`` -> pairs, checked against EstimatorConfig's fields."""
    from dataclasses import fields

    known = {f.name: f.type for f in fields(EstimatorConfig)}
    out = []
    for item in items:
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep or name not in known:
            raise UserFileError.single("--set", None, f"{item!r}: expected NAME=VALUE with NAME one of "
                                       + ", ".join(sorted(known)))
        try:
            number: float = int(value) if "int" in str(known[name]) else float(value)
        except ValueError:
            raise UserFileError.single("--set", None, f"{item!r}: {value!r} is not a number") from None
        if number != number or abs(number) == float("inf"):
            raise UserFileError.single("--set", None, f"{item!r}: expected a finite number")
        out.append((name, number))
    return tuple(out)


class Replay:
    """One recorded flight being replayed; ``step()`` until it returns False, then ``close()``."""

    def __init__(self, path: str | Path, options: ReplayOptions | None = None) -> None:
        self.options = options or ReplayOptions()
        reader = LogReader.open(path)
        self.path = reader.path
        self.meta = reader.meta
        self.records = list(reader)
        self.truncation = reader.truncation_message()
        self.recorded = [(r.t, e) for r in self.records if r.kind is Kind.ESTIMATE
                         for e in (decoded(r),) if e is not None]
        self.truth = [(r.t, e) for r in self.records if r.kind is Kind.TRUTH
                      for e in (decoded(r),) if e is not None]
        self._truth_t = [t for t, _ in self.truth]
        self.events = [(r.t, e) for r in self.records if r.kind is Kind.EVENT
                       for e in (decoded(r),) if e is not None and e.get("type") == "event"]
        self.autopilot = [(r.t, e) for r in self.records if r.kind is Kind.EVENT
                          for e in (decoded(r),) if e is not None and e.get("type") == "autopilot"]
        ticks = [r for r in self.records if r.kind is Kind.TICK]
        end = max((r.t for r in self.records), default=0.0)
        step = float(self.meta.get("tick_s") or 0.01)
        self.ticks = [r.t for r in ticks] or [i * step for i in range(1, int(end / step) + 2)]
        self._choices: list[bytes | None] = [r.payload for r in ticks] or [None] * len(self.ticks)
        self._tmp: tempfile.TemporaryDirectory[str] | None = None
        plan, tags = self._files()
        self.factory = ReplayFactory(self, self.options)
        self.runtime = Runtime(ReplayConfig(mode="lockstep", sim=False, plan=plan, tags=tags,
                                            station=self.options.station,
                                            label=f"replay of {self.path.name}"), self.factory)
        assert self.factory.link is not None
        self.link: ReplayLink = self.factory.link
        self.sink = EstimateSink()
        rt = self.runtime
        rt.subscribe(self.sink)
        self._k = 0
        self._event_i = 0
        self._recorded_i = 0
        self._ap_i = 0
        self.speed = 1.0                        # what the driver paces at (the status line)
        self.paused = False
        # each event once: the recorded ones are shown; what the replayed pipeline would say
        # again about the same data goes to a log of its own (``own_events``), not the screen
        self.own_events = EventLog(rt.config.station.ui.event_len)
        rt.follow_replay(self.view, self.own_events)
        rt.events.info(0.0, f"replay of {self.path.name}"
                       + (f" ({self.options.estimator} estimator)" if self.options.changed else ""))
        if self.truncation:
            rt.events.warning(0.0, self.truncation)

    # -- files -----------------------------------------------------------------------------
    def _files(self) -> tuple[Path | None, Path | None]:
        o, m = self.options, self.meta
        if o.plan is not None:
            return o.plan, o.tags
        plan, text = m.get("plan"), m.get("plan_yaml")
        tags, tags_text = m.get("tags"), m.get("tags_yaml")
        if plan and _same(plan, text) and (not tags or _same(tags, tags_text)):
            return Path(plan), o.tags or (Path(tags) if tags else None)
        if not text:
            return (Path(plan) if plan and Path(plan).is_file() else None), o.tags
        self._tmp = tempfile.TemporaryDirectory(prefix="gcs-replay-")
        folder = Path(self._tmp.name)
        try:
            data = parse_yaml(text, "the plan recorded in the log").data
        except UserFileError:                   # the replay says "no plan" and goes on
            data = None
        if not isinstance(data, dict):
            return None, o.tags
        if tags_text:
            (folder / "tags.yaml").write_text(tags_text, encoding="utf-8")
            data["tags"] = "tags.yaml"
        (folder / "plan.yaml").write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
        return folder / "plan.yaml", o.tags

    # -- running ---------------------------------------------------------------------------
    @property
    def done(self) -> bool:
        """True once every recorded cycle has been replayed."""
        return self._k >= len(self.ticks)

    @property
    def now(self) -> float:
        """The recorded time reached."""
        return self.ticks[self._k - 1] if self._k else 0.0

    @property
    def next_t(self) -> float | None:
        """The recorded time of the next cycle (None when done)."""
        return None if self.done else self.ticks[self._k]

    @property
    def cycles(self) -> int:
        """How many recorded cycles have been replayed."""
        return self._k

    @property
    def end_t(self) -> float:
        """The recorded time of the last cycle."""
        return self.ticks[-1] if self.ticks else 0.0

    def step(self) -> bool:
        """Run the next recorded cycle; False when there is none left."""
        if self.done:
            return False
        t = self.ticks[self._k]
        self.link.choose(self._choices[self._k])
        self._k += 1
        self.runtime.step_to(t)
        self._show_recorded(t)
        return True

    def run(self) -> None:
        """Every remaining cycle, as fast as possible."""
        while self.step():
            pass

    def _show_recorded(self, t: float) -> None:
        """The recorded command, events and plan progress up to ``t``, into the runtime's view."""
        events = []
        while self._event_i < len(self.events) and self.events[self._event_i][0] <= t:
            et, e = self.events[self._event_i]
            self._event_i += 1
            events.append((et, str(e.get("level", "info")), str(e.get("text", ""))))
        reached = None
        while self._recorded_i < len(self.recorded) and self.recorded[self._recorded_i][0] <= t:
            reached = self.recorded[self._recorded_i][1].get("wp")
            self._recorded_i += 1
        ap = None
        while self._ap_i < len(self.autopilot) and self.autopilot[self._ap_i][0] <= t:
            a = self.autopilot[self._ap_i][1]
            self._ap_i += 1
            ap = (bool(a.get("engaged")), str(a.get("state", "-")), str(a.get("monitor", "")),
                  tuple(str(f) for f in a.get("failsafes", ())))
        if self.done:
            events.append((t, "info", f"replay finished: {self.end_t:.1f} s replayed"))
        self.runtime.show_recorded(self.link.recorded_command, events, reached, ap)

    def view(self) -> ReplayView:
        """Where the replay stands, for the status line."""
        return ReplayView(t_s=self.now, end_s=self.end_t, speed=self.speed,
                          paused=self.paused, finished=self.done)

    def truth_at(self, now: float) -> "RecordedTruth | None":
        """The recorded true pose at or before ``now`` (None before the first)."""
        i = bisect.bisect_right(self._truth_t, now + 1e-9) - 1
        if i < 0:
            return None
        d = self.truth[i][1]
        return RecordedTruth(x=d["x"], y=d["y"], z=d.get("z", 0.0), yaw_deg=d.get("yaw", 0.0),
                             roll_deg=d.get("roll") or 0.0, pitch_deg=d.get("pitch") or 0.0,
                             on_ground=bool(d.get("ground", False)),
                             battery_pct=d.get("bat") or 0.0)

    def close(self) -> None:
        """Close the runtime and remove the temporary plan files."""
        self.runtime.close()
        if self._tmp is not None:
            self._tmp.cleanup()
            self._tmp = None

    def __enter__(self) -> "Replay":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _same(path: str, text: str | None) -> bool:
    p = Path(path)
    try:
        return p.is_file() and (text is None or p.read_text(encoding="utf-8") == text)
    except OSError:
        return False

"""Localisation benchmark: our position estimator against the seed's, on lockstep sim flights.

Each flight drives the sans-I/O ``SimDrone`` directly, through the real codecs: AT bytes from
``protocol.at`` in; navdata decoded by ``protocol.navdata``, pictures by ``protocol.uvlc`` and
read by ``vision.detect_tags`` out. A picture is paired with the navdata measured when it was
captured (``Demo.num_frames``, DESIGN.md) and handed to the estimators ``--delay-ms`` later (the
ground station's decode and detection time). The route is flown by a small follower steered on
the simulator's truth, so that both methods see exactly the same flight: rows of tags, then a
leg between two rows (no tag in view) long enough for a 3 s gap, and turns.

Figures, per method, after its first fix: RMS position and yaw error against truth at the
first navdata after a picture with a known tag was applied ("in view"), and the position error
at the first navdata 3 s after the capture of the last picture with a tag ("after a 3 s gap",
RMS over all gaps). The lockstep loop runs event by event, so the truth is that of the instant
the navdata was measured. Simulator defaults but the
yaw drift: odometry scale 0.87, yaw drift 0.3 deg/s (the issue's figures).

    python benchmarks/localisation.py [--json] [--flights N] [--seed S] [--delay-ms D]
        [--navdata-loss F] [--video-loss F] [--latency-ms L [--tell-latency]] [--wind V]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path

from ardrone_gcs.errors import VideoError
from ardrone_gcs.messages import Motion
from ardrone_gcs.plan.tag_table import load_tag_table
from ardrone_gcs.position.estimator import EstimatorConfig, PositionEstimator
from ardrone_gcs.position.seed import SeedPositionCalculator
from ardrone_gcs.position.tagfix import wrap_deg
from ardrone_gcs.protocol import at
from ardrone_gcs.protocol.navdata import NavdataState, decode_navdata
from ardrone_gcs.protocol.uvlc import decode_picture, to_bgr
from ardrone_gcs.sim import Scenario, SimDrone
from ardrone_gcs.vision.detector import detect_tags

ROOT = Path(__file__).resolve().parents[1]
NAV, VID, ATS = ("127.0.0.1", 45554), ("127.0.0.1", 45555), ("127.0.0.1", 45556)
STEP_S = 0.03                       # the command period, and the lockstep step
GAP_S = 3.0
#: (x, y, yaw, hold_s): over row y=1000, a turn, along y=1500 between rows (no tag), row y=2000
ROUTE = [(1000, 1000, 0, 3.0), (3000, 1000, 0, 1.0), (3000, 1000, 90, 1.0), (3000, 1500, 90, 0.5),
         (3000, 1500, 0, 0.5), (1000, 1500, 0, 0.5), (1000, 2000, 0, 1.0), (1000, 2000, -90, 1.0),
         (3000, 2000, -90, 1.0), (3000, 2500, -90, 0.5), (2000, 2500, -90, 0.5), (2000, 3000, 0, 2.0)]


@dataclass
class Errors:
    """Error samples of one method."""

    in_view: list[float] = field(default_factory=list)
    yaw_in_view: list[float] = field(default_factory=list)
    after_gap: list[float] = field(default_factory=list)

    def summary(self) -> dict[str, float | int | None]:
        def rms(v: list[float]) -> float | None:
            return round(math.sqrt(sum(e * e for e in v) / len(v)), 2) if v else None
        return {"rms_in_view_mm": rms(self.in_view), "yaw_rms_in_view_deg": rms(self.yaw_in_view),
                "error_after_3s_gap_mm": rms(self.after_gap), "samples_in_view": len(self.in_view),
                "gaps": len(self.after_gap),
                "max_in_view_mm": round(max(self.in_view), 1) if self.in_view else None}


class Follower:
    """Steers the drone along ROUTE on the truth (the flight, not the thing measured)."""

    def __init__(self, route: list[tuple[float, float, float, float]] | None = None) -> None:
        self.route = route if route is not None else ROUTE
        self.i = 0
        self.hold_until: float | None = None

    def done(self) -> bool:
        return self.i >= len(self.route)

    def motion(self, truth, now: float, speed: float = 450.0) -> Motion:
        x, y, yaw, hold = self.route[min(self.i, len(self.route) - 1)]
        ex, ey = x - truth.x, y - truth.y
        eyaw = wrap_deg(yaw - truth.yaw_deg)
        dist = math.hypot(ex, ey)
        if dist < 60 and abs(eyaw) < 3 and math.hypot(truth.vx, truth.vy) < 120:
            if self.hold_until is None:
                self.hold_until = now + hold
            if now >= self.hold_until:
                self.i, self.hold_until = self.i + 1, None
        v = min(speed, 1.2 * dist)
        vx_d, vy_d = (ex / dist * v, ey / dist * v) if dist > 1e-6 else (0.0, 0.0)
        h = math.radians(truth.yaw_deg)
        fwd_d = vx_d * math.sin(h) + vy_d * math.cos(h)
        right_d = vx_d * math.cos(h) - vy_d * math.sin(h)
        fwd = truth.vx * math.sin(h) + truth.vy * math.cos(h)
        right = truth.vx * math.cos(h) - truth.vy * math.sin(h)
        k, emax = 2500.0 / 12.0, 12.0
        pitch_deg = -(fwd_d + 2.5 * (fwd_d - fwd)) / k
        roll_deg = (right_d + 2.5 * (right_d - right)) / k
        return Motion(roll=roll_deg / emax, pitch=pitch_deg / emax, yaw=eyaw / 40.0).clipped()


class Flight:
    """One lockstep flight feeding both methods and scoring them."""

    def __init__(self, seed: int, delay_s: float, table, config: EstimatorConfig | None = None,
                 **faults: float) -> None:
        sc = Scenario(seed=seed, start_x=1000.0, start_y=1000.0, start_yaw=0.0, odometry_scale=0.87,
                      yaw_drift_deg_s=0.3, tags=dict(table.tags), **faults)
        self.drone = SimDrone(sc)
        self.t = 0.0
        self.seq = 0
        self.delay_s = delay_s
        self.methods = {"ours": PositionEstimator(table, config), "seed": SeedPositionCalculator(table)}
        self.errors = {name: Errors() for name in self.methods}
        self.nav_by_frame: dict[int, tuple[float, object]] = {}
        self.pending: deque[tuple[float, list, object, float]] = deque()
        self.last_seen_capture: float | None = None
        self.gap_scored = True
        self.fresh_fix = False
        self.cpu = {name: [0.0, 0.0] for name in self.methods}     # seconds in on_navdata, on_sightings
        self.fix_calls = 0
        self.pictures = self.detections = 0
        self.stats = {"nav": 0, "unpaired": 0}

    def send(self, *makers) -> None:
        data = b""
        for make in makers:
            self.seq += 1
            data += make(self.seq)
        self.drone.on_datagram(5556, data, ATS, self.t)

    def step(self, *makers) -> None:
        """Send one command datagram, then run to the next command time event by event, so
        that every navdata is handled (and scored) at the instant the drone measured it."""
        if makers:
            self.send(*makers)
        end = self.t + STEP_S
        while True:
            t = min(end, self.drone.next_event_time())
            if self.pending:
                t = min(t, max(self.pending[0][0], self.t))
            self.t = t
            self.drone.advance(t)
            for port, data, _dst in self.drone.outgoing():
                if port == 5554:
                    self._navdata(data)
                elif port == 5555:
                    self._picture(data)
            while self.pending and self.pending[0][0] <= self.t + 1e-9:
                self._apply(*self.pending.popleft())
            if t >= end - 1e-9:
                break

    def _navdata(self, data: bytes) -> None:
        nav = decode_navdata(data)
        if not nav.checksum_ok or nav.demo is None:
            return
        self.stats["nav"] += 1
        self.nav_by_frame.setdefault(nav.demo.num_frames, (self.t, nav))
        for name, m in self.methods.items():
            t0 = time.perf_counter()
            m.on_navdata(nav, self.t)
            self.cpu[name][0] += time.perf_counter() - t0
        if len(self.nav_by_frame) > 64:
            for k in sorted(self.nav_by_frame)[:-32]:
                del self.nav_by_frame[k]
        if self.fresh_fix:
            self.fresh_fix = False
            self._score_in_view()
        self._score_gap()

    def _picture(self, data: bytes) -> None:
        try:
            pic = decode_picture(data)
        except VideoError:
            self.stats["bad_pictures"] = self.stats.get("bad_pictures", 0) + 1
            return
        self.pictures += 1
        paired = self.nav_by_frame.get(pic.frame_number)
        if paired is None:
            self.stats["unpaired"] += 1
            return
        t_capture, nav = paired
        sightings = [s for s in detect_tags(to_bgr(pic)) if s.value in self.methods["ours"].tags]
        if sightings:
            self.detections += 1
            self.pending.append((t_capture + self.delay_s, sightings, nav, t_capture))

    def _apply(self, _ready: float, sightings: list, nav, t_capture: float) -> None:
        for name, m in self.methods.items():
            t0 = time.perf_counter()
            m.on_sightings(sightings, nav, t_capture, self.t)
            self.cpu[name][1] += time.perf_counter() - t0
        self.fix_calls += 1
        self.last_seen_capture = t_capture
        self.gap_scored = False
        self.fresh_fix = True

    def _score_in_view(self) -> None:
        """Errors at the first navdata after a picture with a tag was applied."""
        truth = self.drone.truth()
        for name, m in self.methods.items():
            if not self._anchored(m):
                continue
            x, y, yaw = self._estimate(m)
            self.errors[name].in_view.append(math.hypot(x - truth.x, y - truth.y))
            self.errors[name].yaw_in_view.append(abs(wrap_deg(yaw - truth.yaw_deg)))

    def _score_gap(self) -> None:
        if self.gap_scored or self.last_seen_capture is None or self.t - self.last_seen_capture < GAP_S:
            return
        self.gap_scored = True
        truth = self.drone.truth()
        for name, m in self.methods.items():
            if self._anchored(m):
                x, y, _ = self._estimate(m)
                self.errors[name].after_gap.append(math.hypot(x - truth.x, y - truth.y))

    @staticmethod
    def _anchored(m) -> bool:
        return bool(m.anchored)

    def _estimate(self, m) -> tuple[float, float, float]:
        if isinstance(m, PositionEstimator):
            cd = m.current(self.t)
            return cd.x, cd.y, cd.yaw_deg
        return m.x, m.y, m.yaw_deg

    def run(self, max_s: float = 150.0, route: list[tuple[float, float, float, float]] | None = None) -> None:
        self.drone.on_datagram(5554, b"\x01\x00\x00\x00", NAV, self.t)
        self.drone.on_datagram(5555, b"\x01\x00\x00\x00", VID, self.t)
        self.step()
        self.send(lambda s: at.config_ids(s, "00000000", "00000000", "00000000"),
                  lambda s: at.config(s, "general:navdata_demo", True),
                  lambda s: at.config(s, "video:video_channel", 1))
        for _ in range(10):
            self.step()
        self.send(lambda s: at.ctrl(s, 5), lambda s: at.ftrim(s))
        while self.t < 8.0 and not (self.drone.firmware.flying and self.drone.truth().z > 900):
            self.step(lambda s: at.ref(s, takeoff=True), lambda s: at.pcmd(s, None))
        follower = Follower(route)
        while not follower.done() and self.t < max_s:
            motion = follower.motion(self.drone.truth(), self.t)
            self.step(lambda s: at.ref(s, takeoff=True), lambda s, m=motion: at.pcmd(s, m))
        for _ in range(int(1.0 / STEP_S)):
            self.step(lambda s: at.ref(s, takeoff=True), lambda s: at.pcmd(s, None))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--flights", type=int, default=3, help="number of flights (seeds)")
    ap.add_argument("--seed", type=int, default=1, help="seed of the first flight")
    ap.add_argument("--delay-ms", type=float, default=100.0, help="picture processing delay")
    ap.add_argument("--table", default=str(ROOT / "tag_tables" / "demo.yaml"))
    ap.add_argument("--navdata-loss", type=float, default=0.0, help="fraction of navdata lost")
    ap.add_argument("--video-loss", type=float, default=0.0, help="fraction of pictures lost")
    ap.add_argument("--latency-ms", type=float, default=0.0, help="one-way network latency")
    ap.add_argument("--wind", type=float, default=0.0, help="wind along +X, mm/s")
    ap.add_argument("--scenario", default=None, metavar="FILE",
                    help="scenario file whose dynamics, camera, floor and odometry keys apply "
                         "(default: the simulator's defaults: published dynamics, realistic camera)")
    ap.add_argument("--tell-latency", action="store_true",
                    help="give our estimator the link latency (EstimatorConfig.navdata_latency_s)")
    args = ap.parse_args(argv)
    config = EstimatorConfig(navdata_latency_s=args.latency_ms / 1000.0) if args.tell_latency else None
    faults = {"navdata_loss": args.navdata_loss, "video_loss": args.video_loss,
              "latency_ms": args.latency_ms, "wind_x": args.wind}
    if args.scenario:
        from ardrone_gcs.sim.scenario import load_scenario

        base = load_scenario(args.scenario)
        faults.update(dynamics=base.dynamics, camera=base.camera, floor=base.floor,
                      hover_drift_mm_s=base.hover_drift_mm_s,
                      odometry_scale_per_m=base.odometry_scale_per_m)
    table = load_tag_table(args.table)
    total = {"ours": Errors(), "seed": Errors()}
    started = time.perf_counter()
    flown = 0.0
    pictures = detections = rejected = 0
    cpu = {"ours": [0.0, 0.0], "seed": [0.0, 0.0]}
    navs = fixes = 0
    for k in range(args.flights):
        f = Flight(args.seed + k, args.delay_ms / 1000.0, table, config, **faults)
        f.run()
        flown += f.t
        pictures += f.pictures
        detections += f.detections
        rejected += f.methods["ours"].rejected
        navs += f.stats["nav"]
        fixes += f.fix_calls
        for name in cpu:
            cpu[name][0] += f.cpu[name][0]
            cpu[name][1] += f.cpu[name][1]
        for name in total:
            for attr in ("in_view", "yaw_in_view", "after_gap"):
                getattr(total[name], attr).extend(getattr(f.errors[name], attr))
    out = {name: e.summary() for name, e in total.items()}
    for name in cpu:
        out[name]["us_per_navdata"] = round(1e6 * cpu[name][0] / max(navs, 1), 1)
        out[name]["us_per_picture"] = round(1e6 * cpu[name][1] / max(fixes, 1), 1)
    out["setup"] = {"flights": args.flights, "first_seed": args.seed, "delay_ms": args.delay_ms,
                    "odometry_scale": 0.87, "yaw_drift_deg_s": 0.3, "simulated_s": round(flown, 1),
                    "pictures": pictures, "pictures_with_tags": detections,
                    "wall_s": round(time.perf_counter() - started, 1),
                    "ours_fixes_rejected": rejected, "told_latency": bool(args.tell_latency),
                    "scenario": args.scenario,
                    **{k: v for k, v in faults.items() if isinstance(v, (int, float, str))}}
    if args.json:
        print(json.dumps(out))
        return 0
    keys = ("rms_in_view_mm", "yaw_rms_in_view_deg", "error_after_3s_gap_mm", "max_in_view_mm",
            "samples_in_view", "gaps", "us_per_navdata", "us_per_picture")
    print(f"localisation over {args.flights} lockstep flight(s), {flown:.0f} s simulated, "
          f"{detections}/{pictures} pictures with a tag, picture delay {args.delay_ms:g} ms")
    print(f"{'figure':28s} {'ours':>10s} {'seed':>10s}")
    for key in keys:
        print(f"{key:28s} {str(out['ours'][key]):>10s} {str(out['seed'][key]):>10s}")
    print(f"wall time {out['setup']['wall_s']} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())

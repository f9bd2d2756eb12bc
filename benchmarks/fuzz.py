"""Fuzzing, measured: every decoder and every file loader on mutated and generated inputs.

Targets and what each input goes through (the path a user's bytes take):

- ``navdata``: ``protocol.navdata.decode_navdata`` (the station's navdata session);
- ``at_sim``: ``sim.commands.CommandInput.on_datagram`` (decode, sequence filter, the
  simulated firmware: AT as the simulator parses it);
- ``uvlc``: ``protocol.uvlc.decode_picture`` on damaged QCIF pictures (the bottom camera the
  station decodes in flight: the SDK vector and pictures the simulator renders and encodes);
- ``plan``, ``tag_table``, ``scenario``, ``config``: the loaders (``load_flight_plan``,
  ``load_tag_table``, ``load_scenario``, ``load_gcs_config``) on files written to disk: byte
  mutations of the shipped files, and generated YAML (huge and non-finite numbers, repeated
  keys, aliases, deep nesting, wrong types, binary bytes);
- ``log``: ``record.analysis.load_flight`` + the report's text on damaged real flight logs and
  on generated logs with valid framing but random records;
- ``image``: what ``inspect image`` does (``cv2.imdecode`` + ``vision.detector.detect_tags``) on
  damaged PNG/JPEG pictures of the simulator's floor and on random pictures.

A *crash* is any exception but the one the target promises (``NavdataError``, ``VideoError``,
``UserFileError``; the AT path may raise nothing); a *hang* is an input still running after
``HANG_S`` seconds (stopped by SIGALRM). ``slowest_ms`` is the wall time of the slowest input.

    python benchmarks/fuzz.py --json          # full: 10^6 navdata and AT, 10^5 pictures,
                                              # 10^4 files per loader (tens of minutes)
    python benchmarks/fuzz.py --quick --json  # the same keys in under 30 s
    python benchmarks/fuzz.py --only uvlc,log --scale 0.1
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")                       # one core

import argparse                                            # noqa: E402
import json                                                # noqa: E402
import random                                              # noqa: E402
import signal                                              # noqa: E402
import struct                                              # noqa: E402
import sys                                                 # noqa: E402
import tempfile                                            # noqa: E402
import time                                                # noqa: E402
import traceback                                           # noqa: E402
from collections.abc import Callable, Iterator             # noqa: E402
from dataclasses import dataclass, field                   # noqa: E402
from pathlib import Path                                   # noqa: E402
from typing import Any                                     # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ardrone_gcs.errors import NavdataError, UserFileError, VideoError  # noqa: E402

FIXTURES = ROOT / "tests" / "fixtures"
HANG_S = 5.0
#: inputs per target, full run
FULL = {"navdata": 1_000_000, "at_sim": 1_000_000, "uvlc": 100_000, "plan": 10_000,
        "tag_table": 10_000, "scenario": 10_000, "config": 10_000, "log": 10_000, "image": 10_000}
#: inputs per target with --quick (the whole run under 30 s on a loaded 2-core machine)
QUICK = {"navdata": 10_000, "at_sim": 5_000, "uvlc": 100, "plan": 200, "tag_table": 200,
         "scenario": 200, "config": 200, "log": 40, "image": 40}


class Hang(BaseException):
    """Raised by the alarm: the input ran past HANG_S."""


def _alarm(signum: int, frame: Any) -> None:
    raise Hang()


@dataclass
class Result:
    """What one target's run found."""

    cases: int = 0
    crashes: int = 0
    hangs: int = 0
    slowest_ms: float = 0.0
    examples: list[str] = field(default_factory=list)
    elapsed_s: float = 0.0
    slowest_input: bytes = b""

    def json(self) -> dict[str, Any]:
        return {"cases": self.cases, "crashes": self.crashes, "hangs": self.hangs,
                "slowest_ms": round(self.slowest_ms, 2), "elapsed_s": round(self.elapsed_s, 1),
                "examples": self.examples[:5], "slowest_input": repr(self.slowest_input[:120])}


# -- mutation --------------------------------------------------------------------------------
def mutate(rng: random.Random, data: bytes, pool: list[bytes], edits: int = 4) -> bytes:
    """One to ``edits`` random byte-level edits of ``data`` (flips, overwrites, cuts,
    insertions, deletions, zeroed runs, splices with another seed, duplicated runs)."""
    b = bytearray(data)
    for _ in range(rng.randint(1, edits)):
        op = rng.randrange(9)
        n = len(b)
        if op == 0 and n:
            b[rng.randrange(n)] ^= 1 << rng.randrange(8)
        elif op == 1 and n:
            b[rng.randrange(n)] = rng.choice((0, 0xFF, 0x0A, 0x0D, 0x22, 0x27, 0x3A, 0x2A, 0x26,
                                              0x7B, 0x5B, 0x2D, rng.randrange(256)))
        elif op == 2:
            del b[rng.randrange(n + 1):]
        elif op == 3:
            i = rng.randrange(n + 1)
            b[i:i] = rng.randbytes(rng.randint(1, 16))
        elif op == 4 and n:
            i = rng.randrange(n)
            del b[i:i + rng.randint(1, 32)]
        elif op == 5 and n:
            i = rng.randrange(n)
            k = rng.randint(1, 64)
            b[i:i + k] = bytes(len(b[i:i + k]))
        elif op == 6 and pool:
            other = rng.choice(pool)
            i = rng.randrange(n + 1)
            j = rng.randrange(len(other) + 1)
            b = b[:i] + bytearray(other[j:])
        elif op == 7 and n:
            i = rng.randrange(n)
            b[i:i] = b[i:i + rng.randint(1, 64)]
        elif op == 8 and n >= 4:
            i = rng.randrange(n - 3)
            b[i:i + 4] = struct.pack("<I", rng.choice((0, 1, 0xFFFF, 0xFFFFFFFF, rng.getrandbits(32))))
    return bytes(b)


# -- the targets -----------------------------------------------------------------------------
Target = tuple[Callable[[random.Random], Any], Callable[[Any], Any], tuple[type[BaseException], ...]]


def navdata_target() -> Target:
    from ardrone_gcs.protocol.navdata import decode_navdata

    seeds = [p.read_bytes() for p in sorted((FIXTURES / "navdata").glob("*.bin"))]
    seeds += [d for _, d, _ in _simulated(("navdata",), 20)]

    def gen(rng: random.Random) -> bytes:
        if rng.random() < 0.1:
            return rng.randbytes(rng.randrange(0, 600))
        return mutate(rng, rng.choice(seeds), seeds)
    return gen, decode_navdata, (NavdataError,)


def at_target() -> Target:
    from ardrone_gcs.messages import Motion
    from ardrone_gcs.protocol import at
    from ardrone_gcs.sim import SimDrone

    seeds = [at.ref(1, takeoff=True), at.pcmd(2, Motion(0.1, -0.2, 0.3, -0.4)), at.ftrim(3),
             at.config(4, "control:altitude_max", 3000), at.config(5, "general:navdata_demo", True),
             at.comwdg(6), at.ctrl(7, 4), at.led(8, 1, 2.0, 3), at.anim(9, 1, 2),
             at.config_ids(10, "00000001", "00000002", "00000003"), at.zap(11, 1),
             b"".join(at.pack([at.ref(12), at.pcmd(13, None), at.config(14, "video:video_channel", 1)]))]
    drone = SimDrone()
    commands = drone.commands
    body = drone.body
    t = [0.0]

    def gen(rng: random.Random) -> bytes:
        if rng.random() < 0.05:
            return rng.randbytes(rng.randrange(0, 1100))
        return mutate(rng, rng.choice(seeds), seeds)

    def run(data: bytes) -> None:
        t[0] += 0.03
        commands.on_datagram(data, ("127.0.0.1", 5556), t[0], body)
    return gen, run, ()


_FLIGHT: list[bytes] = []


def _flight_log() -> bytes:
    """The bytes of a short real lockstep flight's log (recorded once per run); with --quick a
    log written from the fixtures' captured datagrams instead (no flight to wait for)."""
    if not _FLIGHT:
        with tempfile.TemporaryDirectory(prefix="gcs-fuzz-seed-") as tmp:
            path = Path(tmp) / "seed.gcslog"
            if FLIGHT_S[0] > 0:
                _record_flight(path)
            else:
                _fixture_log(path)
            _FLIGHT.append(path.read_bytes())
    return _FLIGHT[0]


def _fixture_log(path: Path) -> None:
    """A log of the captured navdata and the SDK's QCIF picture, with estimates (--quick)."""
    from ardrone_gcs.protocol import at
    from ardrone_gcs.record.log import Kind, LogWriter

    navdata = [p.read_bytes() for p in sorted((FIXTURES / "navdata").glob("*.bin"))]
    picture = (FIXTURES / "video" / "synthetic" / "uvlc_qcif_q31_random.uvlc").read_bytes()
    w = LogWriter(path, {"format": "ardrone-gcs flight log", "plan_yaml": "name: q\n"}, t0=0.0)
    for i in range(60):
        t = 0.03 * i
        w.write_at(Kind.AT_TX, t, at.ref(i + 1))
        w.write_at(Kind.NAVDATA_RX, t, navdata[i % len(navdata)])
        if i % 4 == 0:
            w.write_at(Kind.VIDEO_RX, t, picture)
        estimate = {"x": 10.0 * i, "y": 0.0, "yaw": 1.0, "alt": 500.0, "vx": 1.0, "vy": 0.0,
                    "ox": 9.0 * i, "oy": 0.0, "oyaw": 0.5, "fix": 0.1 if i > 5 else None}
        w.write_at(Kind.ESTIMATE, t, json.dumps(estimate).encode())
        w.write_at(Kind.TRUTH, t, json.dumps({"x": 10.0 * i, "y": 1.0, "yaw": 1.0}).encode())
    w.write_at(Kind.META, 2.0, json.dumps({"type": "end", "records": w.records}).encode())
    w.close()


def _simulated(kinds: tuple[str, ...], n: int) -> list[tuple[str, bytes, float]]:
    """Datagrams a simulated flight sends (navdata with its options, video pictures)."""
    from ardrone_gcs.record.log import Kind, LogReader

    with tempfile.TemporaryDirectory(prefix="gcs-fuzz-seed-") as tmp:
        path = Path(tmp) / "seed.gcslog"
        path.write_bytes(_flight_log())
        wanted = {"navdata": Kind.NAVDATA_RX, "video": Kind.VIDEO_RX}
        out: list[tuple[str, bytes, float]] = []
        for name in kinds:
            records = [r for r in LogReader.open(path) if r.kind is wanted[name]]
            step = max(1, len(records) // n)
            out += [(name, r.payload, r.t) for r in records[::step][:n]]
        return out


def uvlc_target() -> Target:
    from ardrone_gcs.protocol.uvlc import decode_picture

    seeds = [(FIXTURES / "video" / "synthetic" / "uvlc_qcif_q31_random.uvlc").read_bytes()]
    seeds += [d for _, d, _ in _simulated(("video",), 6)]       # what the simulator sends

    def gen(rng: random.Random) -> bytes:
        return mutate(rng, rng.choice(seeds), seeds, edits=6)
    return gen, decode_picture, (VideoError,)


def _floor_pictures(n: int) -> list[Any]:
    """QCIF pictures of the simulated floor (BGR), as the bottom camera sent them in the
    recorded flight (decoded from its video records)."""
    from ardrone_gcs.protocol.uvlc import decode_picture, to_bgr

    return [to_bgr(decode_picture(d)) for _, d, _ in _simulated(("video",), n)]


def _yaml_value(rng: random.Random, depth: int = 0) -> str:
    """A random YAML scalar or small collection, as text."""
    r = rng.random()
    if depth > 2 or r < 0.55:
        return rng.choice(["0", "1", "-1", "1e3", "-2.5E-1", "1.0e+300", "-1e309", ".nan", ".inf",
                           "-.inf", "1e", "0x1F", "0o17", "010", "1_000", "1:20", "true", "null",
                           "~", "''", "x", '"\\u0000"', "yes", "1000", "400", "3000", "99",
                           str(rng.uniform(-1e5, 1e5)), str(rng.randint(-2**40, 2**40)),
                           "*a", "&b 5", "!!binary AAAA", "!!python/object:os.system x",
                           "[1, 2]", "{x: 1}", "'" + "z" * rng.randint(0, 300) + "'"])
    if r < 0.8:
        return "[" + ", ".join(_yaml_value(rng, depth + 1) for _ in range(rng.randint(0, 4))) + "]"
    keys = ["x", "y", "z", "yaw", "hold_s", "name", "tags", "seed"]
    return "{" + ", ".join(f"{rng.choice(keys)}: {_yaml_value(rng, depth + 1)}"
                           for _ in range(rng.randint(0, 4))) + "}"


def _yaml_doc(rng: random.Random, keys: list[str], sub: dict[str, list[str]]) -> str:
    """A random document over a loader's own keys (and some others), with its traps."""
    lines = ["anchor: &a [1, 2, 3]"] if rng.random() < 0.2 else []
    for _ in range(rng.randint(0, 8)):
        key = rng.choice(keys + ["unknown", "<<", "1", "? [a]"])
        if key in sub and rng.random() < 0.6:
            inner = ", ".join(f"{rng.choice(sub[key])}: {_yaml_value(rng, 1)}"
                              for _ in range(rng.randint(0, 5)))
            lines.append(f"{key}: {{{inner}}}")
        elif key == "waypoints" and rng.random() < 0.7:
            lines.append("waypoints:")
            for _ in range(rng.randint(0, 6)):
                inner = ", ".join(f"{rng.choice(['x', 'y', 'z', 'hold_s', 'w'])}: {_yaml_value(rng, 1)}"
                                  for _ in range(rng.randint(0, 5)))
                lines.append(f"  - {{{inner}}}")
        elif key == "tags" and "tags_table" in sub and rng.random() < 0.7:
            lines.append("tags:")
            for _ in range(rng.randint(0, 8)):
                value = rng.choice([str(rng.randint(-2, 70)), "x", "1.5", "true", "0x10"])
                lines.append(f"  {value}: {{x: {_yaml_value(rng, 2)}, y: {_yaml_value(rng, 2)}}}")
        else:
            lines.append(f"{key}: {_yaml_value(rng)}")
    if rng.random() < 0.05:
        lines.append("deep: " + "[" * 200 + "]" * 200)
    return "\n".join(lines) + "\n"


class _FileTarget:
    """A loader fed files on disk: mutations of its seeds, and generated documents."""

    def __init__(self, folder: Path, name: str, seeds: list[bytes], keys: list[str],
                 sub: dict[str, list[str]], load: Callable[[Path], Any]) -> None:
        self.path = folder / f"{name}.yaml"
        self.seeds, self.keys, self.sub, self.load = seeds, keys, sub, load

    def gen(self, rng: random.Random) -> bytes:
        if rng.random() < 0.5:
            return mutate(rng, rng.choice(self.seeds), self.seeds)
        text = _yaml_doc(rng, self.keys, self.sub).encode("utf-8")
        return mutate(rng, text, self.seeds) if rng.random() < 0.2 else text

    def run(self, data: bytes) -> Any:
        self.path.write_bytes(data)
        return self.load(self.path)


def file_targets(folder: Path) -> dict[str, Target]:
    from ardrone_gcs import config
    from ardrone_gcs.plan.flight_plan import load_flight_plan
    from ardrone_gcs.plan.tag_table import load_tag_table
    from ardrone_gcs.sim.scenario import load_scenario

    demo = (ROOT / "tag_tables" / "demo.yaml").read_bytes()
    (folder / "demo.yaml").write_bytes(demo)
    plans = [p.read_bytes().replace(b"../tag_tables/demo.yaml", b"demo.yaml")
             for p in sorted((ROOT / "plans").glob("*.yaml"))]
    scenarios = [b"seed: 7\nstart: {x: 1000, y: 1000, yaw: 0}\nwind: {x: 100, y: -50}\ngusts: 30\n"
                 b"odometry_scale: 0.87\nnavdata_loss: 0.01\nlatency_ms: 20\nbattery: 90\n"
                 b"floor: wood\ntags: demo.yaml\nlighting: 0.15\nimage_noise: 2.0\n"]
    configs = [config.default_text().encode("utf-8"),
               b"link:\n  address: 127.0.0.2\n  navdata_port: 5554\n  command_period_s: 0.03\n"
               b"drone:\n  altitude_max: 3000\n  euler_angle_max: 0.2\n  outdoor: false\n"
               b"autopilot:\n  preset: seed\nfailsafes:\n  battery: {action: land}\n"]
    load_config = config.load_station_config
    out: dict[str, Target] = {}
    specs = {
        "plan": (plans, ["name", "tags", "waypoints", "description"], {}, load_flight_plan),
        "tag_table": ([demo], ["name", "tags", "description"], {"tags_table": []}, load_tag_table),
        "scenario": (scenarios, ["seed", "start", "wind", "gusts", "odometry_scale", "yaw_drift_deg_s",
                                 "navdata_loss", "video_loss", "latency_ms", "battery", "floor",
                                 "tags", "lighting", "image_noise"],
                     {"start": ["x", "y", "yaw", "z"], "wind": ["x", "y"]}, load_scenario),
        "config": (configs, ["drone", "link", "estimator", "autopilot", "failsafes", "camera", "ui"],
                   {"drone": ["altitude_max", "altitude_min", "euler_angle_max", "outdoor",
                              "video_channel", "control_vz_max", "flight_anim", "bitrate"],
                    "link": ["address", "navdata_port", "command_period_s", "navdata_silence_s"],
                    "estimator": ["gate", "pixel_sigma", "history_s", "max_step_s"],
                    "autopilot": ["preset", "max_speed_mm_s", "takeoff_s"],
                    "camera": ["width", "height", "fx", "fy", "cx", "cy", "k1", "views"],
                    "failsafes": ["battery", "link_lost", "geofence"]}, load_config),
    }
    for name, (seeds, keys, sub, load) in specs.items():
        t = _FileTarget(folder, name, seeds, keys, sub, load)
        out[name] = (t.gen, t.run, (UserFileError,))
    return out


def log_target(folder: Path) -> Target:
    from ardrone_gcs.record.analysis import load_flight
    from ardrone_gcs.record.log import MAGIC, Kind, LogWriter
    from ardrone_gcs.record.report import text_lines

    seeds = [_flight_log()]
    crafted = folder / "crafted.gcslog"
    target = folder / "fuzz.gcslog"

    def craft(rng: random.Random) -> bytes:
        w = LogWriter(crafted, {"plan_yaml": _yaml_doc(rng, ["name", "tags", "waypoints"], {}),
                                "tags_yaml": rng.choice(["", "name: t\ntags: {0: {x: 0, y: 0}}\n"])},
                      overwrite=True)
        for i in range(rng.randint(0, 40)):
            kind = rng.choice(list(Kind))
            if kind in (Kind.EVENT, Kind.ESTIMATE, Kind.TRUTH, Kind.META):
                obj = {k: rng.choice([0, 1.5, -1e308, None, "x", [], {}, True])
                       for k in rng.sample(["type", "x", "y", "yaw", "alt", "vx", "vy", "ox", "oy",
                                            "oyaw", "fix", "dx", "dy", "anchor", "tags", "text",
                                            "level", "seq", "tn", "bat", "ctrl"], rng.randint(0, 12))}
                if kind is Kind.EVENT and rng.random() < 0.5:
                    obj["type"] = rng.choice(["event", "fix"])
                payload = json.dumps(obj).encode() if rng.random() < 0.9 else rng.randbytes(20)
            else:
                payload = rng.randbytes(rng.randrange(0, 64))
            w.write_at(kind, rng.choice([i * 0.01, -1.0, 1e300, float("nan")]), payload)
        w.close()
        return crafted.read_bytes()

    def gen(rng: random.Random) -> bytes:
        r = rng.random()
        if r < 0.6:
            return mutate(rng, seeds[0], seeds, edits=8)
        if r < 0.9:
            return craft(rng)
        return MAGIC + rng.randbytes(rng.randrange(0, 400))

    def run(data: bytes) -> Any:
        target.write_bytes(data)
        return text_lines(load_flight(target))
    return gen, run, (UserFileError,)


#: seconds of the recorded seed flight after take-off (0: --quick, a log of the fixtures)
FLIGHT_S = [2.0]


def _record_flight(path: Path) -> None:
    """A short real lockstep flight, recorded: the seed of the log target."""
    from ardrone_gcs.record.recorder import FlightRecorder
    from ardrone_gcs.runtime import Runtime

    rt = Runtime.lockstep(plan=ROOT / "plans" / "hop.yaml", seed=3, record=path,
                          recorder=FlightRecorder.attach)
    try:
        rt.step(1.0)
        rt.start_autopilot()
        rt.step(FLIGHT_S[0])
    finally:
        rt.close()


def image_target(folder: Path) -> Target:
    import cv2
    import numpy as np

    from ardrone_gcs.cli._files import read_input
    from ardrone_gcs.vision.detector import detect_tags

    pictures = _floor_pictures(3)
    seeds = [cv2.imencode(ext, img)[1].tobytes() for img in pictures for ext in (".png", ".jpg")]
    path = folder / "fuzz.img"

    def gen(rng: random.Random) -> bytes:
        r = rng.random()
        if r < 0.7:
            return mutate(rng, rng.choice(seeds), seeds, edits=6)
        h, w = rng.randint(1, 480), rng.randint(1, 640)
        arr = np.random.default_rng(rng.getrandbits(32)).integers(
            0, 256, size=(h, w, rng.choice((1, 3, 4))), dtype=np.uint8)
        return cv2.imencode(".png", arr)[1].tobytes()

    def run(data: bytes) -> Any:
        # what ``inspect image`` does (cli/inspect_image.py): read, decode, detect
        path.write_bytes(data)
        _, raw = read_input(str(path))
        img = cv2.imdecode(np.frombuffer(raw, dtype=np.uint8), cv2.IMREAD_COLOR) if raw else None
        if img is None:
            raise UserFileError.single(str(path), None, "not a picture OpenCV can read")
        return detect_tags(img)
    return gen, run, (UserFileError,)


# -- the runner ------------------------------------------------------------------------------
def run_target(name: str, target: Target, n: int, seed: int) -> Result:
    gen, call, allowed = target
    rng = random.Random(f"{seed}-{name}")
    res = Result()
    start = time.perf_counter()
    signal.signal(signal.SIGALRM, _alarm)
    for _ in range(n):
        data = gen(rng)
        t0 = time.perf_counter()
        signal.setitimer(signal.ITIMER_REAL, HANG_S)
        try:
            call(data)
        except Hang:
            res.hangs += 1
            res.examples.append(f"hang: {data[:80]!r}")
        except allowed:
            pass
        except Exception as exc:
            res.crashes += 1
            if len(res.examples) < 5:
                tb = traceback.extract_tb(exc.__traceback__)[-1]
                res.examples.append(f"{type(exc).__name__}: {str(exc)[:100]} at "
                                    f"{Path(tb.filename).name}:{tb.lineno} on {data[:60]!r}")
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
        dt = (time.perf_counter() - t0) * 1000.0
        if dt > res.slowest_ms:
            res.slowest_ms, res.slowest_input = dt, data
        res.cases += 1
    res.elapsed_s = time.perf_counter() - start
    return res


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--quick", action="store_true", help="a run under 30 s (same keys)")
    ap.add_argument("--only", default=None, help="comma-separated targets (default all)")
    ap.add_argument("--scale", type=float, default=1.0, help="multiply every count")
    ap.add_argument("--seed", type=int, default=15)
    args = ap.parse_args(argv)
    counts = dict(QUICK if args.quick else FULL)
    if args.quick:
        FLIGHT_S[0] = 0.0                       # the fixtures' log: no flight to wait for
    only = args.only.split(",") if args.only else list(counts)
    unknown = set(only) - set(counts)
    if unknown:
        ap.error(f"unknown targets: {', '.join(sorted(unknown))}")
    results: dict[str, Result] = {}
    wall = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="gcs-fuzz-") as tmp:
        folder = Path(tmp)
        makers: dict[str, Callable[[], Target]] = {
            "navdata": navdata_target, "at_sim": at_target, "uvlc": uvlc_target,
            "log": lambda: log_target(folder), "image": lambda: image_target(folder)}
        files: dict[str, Target] | None = None
        for name in only:
            if name in makers:
                target = makers[name]()
            else:
                files = files or file_targets(folder)
                target = files[name]
            n = max(1, int(counts[name] * args.scale))
            results[name] = run_target(name, target, n, args.seed)
            if not args.json:
                r = results[name]
                print(f"{name:10s} {r.cases:8d} cases  {r.crashes:4d} crashes  {r.hangs:3d} hangs  "
                      f"slowest {r.slowest_ms:8.2f} ms  ({r.elapsed_s:.1f} s)", flush=True)
                for e in r.examples:
                    print(f"    {e}")
    total = time.perf_counter() - wall
    out = {name: r.json() for name, r in results.items()}
    summary = {"targets": out, "cases": sum(r.cases for r in results.values()),
               "crashes": sum(r.crashes for r in results.values()),
               "hangs": sum(r.hangs for r in results.values()),
               "slowest_ms": round(max((r.slowest_ms for r in results.values()), default=0.0), 2),
               "elapsed_s": round(total, 1), "quick": args.quick,
               "note": "wall-clock on a shared, loaded 2-core machine"}
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print(f"total: {summary['cases']} cases, {summary['crashes']} crashes, {summary['hangs']} "
              f"hangs, slowest {summary['slowest_ms']} ms, {total:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""What recording costs during a real-time simulated flight, as a percentage of one core.

Flies ``plans/hop.yaml`` in real time against the simulator served in-process on loopback
(``Runtime`` with ``sim=True``: UDP, the link's threads, the pipeline thread), once with the
flight recorder and once without, for ``--seconds`` each. Two figures:

- **inside the recorder**: the CPU time (thread time) spent in the recorder's methods (its subscriptions,
  cycle and estimate records, writes, flushes), divided by the flight's wall time;
- **process CPU difference**: process CPU seconds per wall second with recording minus without
  (this includes the simulator and decoding, so it is noisy on a shared machine).

Runs alternate (with, without) ``--runs`` times; the best (lowest) figures are reported and all
runs listed. ``--json`` prints one JSON object. Usage:
``python benchmarks/recorder_cost.py [--seconds 15] [--runs 2] [--json]``.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from ardrone_gcs.record.log import LogReader  # noqa: E402
from ardrone_gcs.record.recorder import FlightRecorder  # noqa: E402
from ardrone_gcs.runtime import Runtime, RuntimeConfig  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
PLAN = ROOT / "plans" / "hop.yaml"


def _busy(rt: Runtime) -> float:
    """CPU seconds the runtime's flight recorder has spent (0 without one)."""
    return sum(o.busy_s for o in rt.observers if isinstance(o, FlightRecorder))


def flight(seconds: float, record: Path | None) -> dict[str, float]:
    """One real-time flight; process CPU and recorder figures over the flying window."""
    rt = Runtime(RuntimeConfig(mode="realtime", sim=True, sim_address="127.0.0.2", plan=PLAN,
                               record=record, recorder=FlightRecorder.attach))
    try:
        rt.start()
        deadline = time.monotonic() + 10.0
        while not rt.start_autopilot():
            if time.monotonic() > deadline:
                raise RuntimeError("the autopilot would not start (no navdata or tags?)")
            time.sleep(0.1)
        busy0 = _busy(rt)
        cpu0, wall0 = time.process_time(), time.monotonic()
        time.sleep(seconds)
        cpu1, wall1 = time.process_time(), time.monotonic()
        busy1 = _busy(rt)
        snap = rt.snapshot()
    finally:
        rt.close()
    wall = wall1 - wall0
    out = {"wall_s": wall, "process_cpu_pct": 100.0 * (cpu1 - cpu0) / wall,
           "recorder_pct": 100.0 * (busy1 - busy0) / wall,
           "navdata_hz": snap.link.navdata_hz, "video_fps": snap.link.video_fps}
    if record is not None:
        reader = LogReader.open(record)
        n = sum(1 for _ in reader)
        out.update(records=n, log_kib=record.stat().st_size / 1024.0,
                   log_kib_per_s=record.stat().st_size / 1024.0 / max(rt.time_s(), 1e-9))
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=15.0)
    parser.add_argument("--runs", type=int, default=2)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    with_rec, without = [], []
    with tempfile.TemporaryDirectory(prefix="recorder-cost-") as tmp:
        for i in range(args.runs):
            with_rec.append(flight(args.seconds, Path(tmp) / f"run{i}.gcslog"))
            without.append(flight(args.seconds, None))
    best_inside = min(r["recorder_pct"] for r in with_rec)
    diff = min(r["process_cpu_pct"] for r in with_rec) - min(r["process_cpu_pct"] for r in without)
    result = {
        "seconds": args.seconds, "runs": args.runs,
        "recorder_pct_of_one_core": round(best_inside, 3),
        "process_cpu_pct_with": round(min(r["process_cpu_pct"] for r in with_rec), 2),
        "process_cpu_pct_without": round(min(r["process_cpu_pct"] for r in without), 2),
        "process_cpu_difference_pct": round(diff, 2),
        "log_kib_per_s": round(with_rec[0]["log_kib_per_s"], 1),
        "runs_with": with_rec, "runs_without": without,
        "under_5_pct": best_inside < 5.0,
    }
    if args.json:
        print(json.dumps(result))
        return 0
    print(f"real-time simulated flight, {args.seconds:.0f} s per run, {args.runs} runs each "
          "(best reported; the machine is shared)")
    runs = ", ".join(f"{r['recorder_pct']:.2f}" for r in with_rec)
    print(f"  inside the recorder: {best_inside:.2f} % of one core (runs: {runs})")
    print(f"  process CPU: {result['process_cpu_pct_with']:.1f} % with recording, "
          f"{result['process_cpu_pct_without']:.1f} % without: difference {diff:+.1f} % "
          "(includes the simulator; noisy)")
    print(f"  log size: {result['log_kib_per_s']:.0f} KiB per second of flight, "
          f"{with_rec[0]['records']} records in {with_rec[0]['wall_s']:.0f} s "
          f"(navdata {with_rec[0]['navdata_hz']:.0f} Hz, video {with_rec[0]['video_fps']:.0f} fps)")
    print("  under 5 % of one core: " + ("yes" if best_inside < 5.0 else "NO"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

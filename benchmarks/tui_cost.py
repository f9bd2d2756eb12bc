"""What the runtime and the TUI cost: lockstep speed, snapshot() and a full panel redraw.

* ``lockstep``: the shipped square plan flown by the autopilot on the lockstep simulator through
  ``Runtime.step`` (simulator, link, UVLC, tags, estimator, autopilot, no UI): simulated seconds
  per wall second;
* ``snapshot_ms``: ``Runtime.snapshot()`` mid-flight (median of 200);
* ``refresh_ms``: ``GcsApp.refresh_panels()`` (snapshot + every panel's text) mid-flight, headless,
  at 80x24 and 200x50 (median and max of 40, a lockstep step of 50 ms between redraws);
* ``station_cpu_percent``: the whole station (TUI, decoder, simulator) in flight, in tmux at
  120x40 with the camera panel showing, percent of one core (``benchmarks/station_cpu.py``),
  the median of ``--runs`` (3) flights of 15 s, every run in ``station_cpu_runs``;
* ``frame_ms``: what one poll costs the event loop mid-flight, headless at 200x50: ``poll()`` plus
  the screen update it causes (layout and compositor render, Textual's ``_on_timer_update``),
  per 100 ms poll (median and max of 60); ``key_frame_ms``: the same for a manual key press
  (``action_manual`` plus its screen update), the part of a key's visible effect the app owns.

Usage: ``python benchmarks/tui_cost.py [--json] [--runs N] [--frames-only | --station-only]``. Wall-clock figures: the machine is shared,
run it a few times and keep the best.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ardrone_gcs.runtime import Runtime  # noqa: E402
from ardrone_gcs.ui.app import GcsApp  # noqa: E402

PLAN = ROOT / "plans" / "square.yaml"


def lockstep() -> dict[str, float]:
    rt = Runtime.lockstep(plan=PLAN, seed=1)
    rt.step(1.0)
    if not rt.start_autopilot():
        raise SystemExit(f"autopilot not started: {rt.snapshot().failed_checks}")
    t0, s0 = time.perf_counter(), rt.time_s()
    snap = rt.run_until(lambda s: s.plan is not None and s.plan.current is None
                        and s.navdata is not None and s.navdata.control_state == "LANDED",
                        timeout_s=180.0, dt=0.5)
    wall = time.perf_counter() - t0
    rt.close()
    sim = snap.time_s - s0
    return {"mission_sim_s": round(sim, 1), "wall_s": round(wall, 2),
            "speed_x_real_time": round(sim / wall, 2)}


def mid_flight() -> Runtime:
    rt = Runtime.lockstep(plan=PLAN, seed=1)
    rt.step(1.0)
    rt.start_autopilot()
    rt.step(20.0)
    return rt


def snapshot_ms() -> float:
    rt = mid_flight()
    samples = []
    for _ in range(200):
        t = time.perf_counter()
        rt.snapshot()
        samples.append((time.perf_counter() - t) * 1000)
    rt.close()
    return round(statistics.median(samples), 3)


def refresh_ms(size: tuple[int, int]) -> dict[str, float]:
    rt = mid_flight()
    app = GcsApp(rt)
    samples: list[float] = []

    async def run() -> None:
        async with app.run_test(size=size) as pilot:
            await pilot.pause()
            for _ in range(40):
                rt.step(0.05)
                t = time.perf_counter()
                app.refresh_panels()
                samples.append((time.perf_counter() - t) * 1000)
                await pilot.pause()

    asyncio.run(run())
    rt.close()
    return {"median": round(statistics.median(samples), 2), "max": round(max(samples), 2)}


def frame_ms(size: tuple[int, int] = (200, 50), verbose: bool = False) -> dict[str, dict[str, float]]:
    from textual.screen import Screen

    rt = mid_flight()
    app = GcsApp(rt, poll_s=3600.0)          # polls are driven below, not by the timer
    spent: list[float] = []
    original = Screen._on_timer_update

    def timed(self: Screen) -> None:
        t = time.perf_counter()
        original(self)
        spent.append((time.perf_counter() - t) * 1000)

    polls: list[float] = []
    keys: list[float] = []

    async def one(call) -> float:
        spent.clear()
        t = time.perf_counter()
        call()
        ms = (time.perf_counter() - t) * 1000
        for _ in range(3):
            await asyncio.sleep(0.02)        # two screen update periods: the frame is drawn
        return ms + sum(spent)

    async def run() -> None:
        async with app.run_test(size=size) as pilot:
            await pilot.pause()
            for i in range(60):
                rt.step(0.1)
                polls.append(await one(app.poll))
                if i % 2:
                    keys.append(await one(lambda: app.action_manual("gaz", 1 if i % 4 == 1 else -1)))

    Screen._on_timer_update = timed
    try:
        asyncio.run(run())
    finally:
        Screen._on_timer_update = original
        rt.close()
    if verbose:
        print(sorted(round(x, 1) for x in polls), sorted(round(x, 1) for x in keys))
    return {name: {"median": round(statistics.median(v), 2), "max": round(max(v), 2)}
            for name, v in (("frame_ms", polls), ("key_frame_ms", keys))}


def station(runs: int = 3) -> dict[str, object]:
    """``station_cpu_percent``: the CPU of the TUI, decoder and simulator in flight at 120x40
    with the camera panel showing (``station_cpu.measure``, 15 s windows), the median of
    ``runs`` flights (one window varies by a few points), and the median run's details."""
    from station_cpu import measure

    results = sorted((measure("120x40", 15.0) for _ in range(runs)),
                     key=lambda r: float(r["station_cpu_percent"]))   # type: ignore[arg-type]
    runs_pct = [r["station_cpu_percent"] for r in results]
    result = results[len(results) // 2]
    result.pop("screen", None)
    return {"station_cpu_percent": result.pop("station_cpu_percent"),
            "station_cpu_runs": runs_pct, "station": result}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true")
    parser.add_argument("-v", action="store_true", help="print every frame figure")
    parser.add_argument("--frames-only", action="store_true", help="only frame_ms / key_frame_ms")
    parser.add_argument("--runs", type=int, default=3,
                        help="flights for station_cpu_percent (the median is reported)")
    parser.add_argument("--station-only", action="store_true",
                        help="only station_cpu_percent (benchmarks/station_cpu.py: the whole "
                             "station in flight in tmux at 120x40, camera panel shown)")
    args = parser.parse_args()
    if args.runs < 1:
        parser.error("--runs must be at least 1")
    if args.station_only:
        result = station(args.runs)
        print(json.dumps(result) if args.json else result)
        return 0
    if args.frames_only:
        result = frame_ms(verbose=args.v)
        print(json.dumps(result) if args.json else result)
        return 0
    result = {"lockstep": lockstep(), "snapshot_ms": snapshot_ms(),
              "refresh_ms_80x24": refresh_ms((80, 24)), "refresh_ms_200x50": refresh_ms((200, 50))} | frame_ms(verbose=args.v) | station(args.runs)
    if args.json:
        print(json.dumps(result))
    else:
        for key, value in result.items():
            print(f"{key}: {value}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

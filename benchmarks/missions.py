"""Scenario suite: every shipped plan crossed with the disturbances, flown in lockstep.

Usage: ``python3 benchmarks/missions.py [--plans plans/*.yaml] [--only NAME] [--jobs N] [--json]``.
Prints one line per mission and the summary: success rate, final true error, closest pass of
the intermediate destinations, and flight time over the ideal. A mission *meets the bar* when
it succeeds (every destination reached, landed), lands within 100 mm of the last destination,
passes every intermediate one within 500 mm and takes at most 1.5 x the ideal time.
``--json`` prints one object: ``missions``, ``success_rate``, ``final_error_mm_max``,
``time_ratio_max``, ``lockstep_realtime_x`` (simulated seconds per wall second of one mission
flown alone, bottom video included: the sum over the missions, serial runs only; with
``--jobs`` the per-mission walls share the cores and the figure is given as
``lockstep_realtime_x_shared``; ``lockstep_realtime_cpu_x`` divides by the missions' CPU time
instead, steadier on a loaded machine) (and more). ``--jobs N`` flies N missions at once in worker
processes; each mission is deterministic (seeded), so the rows are those of a serial run.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import glob
import json
import random
import sys
import time
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ardrone_gcs.autopilot import AutopilotConfig  # noqa: E402
from ardrone_gcs.cli.fly import run_mission  # noqa: E402
from ardrone_gcs.plan.flight_plan import load_flight_plan  # noqa: E402
from ardrone_gcs.sim.scenario import Scenario  # noqa: E402


def disturbances(plan_path: Path, seed: int, repeat: int = 1) -> list[tuple[str, Scenario]]:
    """The named scenarios for one plan: each disturbance alone, then all of them at once.

    ``repeat`` > 1 adds that many more random starts and all-at-once runs (other seeds).
    """
    plan = load_flight_plan(plan_path)
    first = plan.waypoints[0]
    tags = sorted(plan.table.tags.items())
    rng = random.Random(seed)
    base = Scenario(seed=seed, start_x=first.x, start_y=first.y, tags_path=Path(plan.table.path))

    def anywhere() -> dict[str, float]:
        _, (x, y) = rng.choice(tags)
        return {"start_x": x, "start_y": y, "start_yaw": rng.uniform(-180.0, 180.0)}

    extra = []
    for k in range(1, repeat):
        other = replace(base, seed=seed + k)
        extra += [(f"start-anywhere#{k}", replace(other, **anywhere())),
                  (f"all-at-once#{k}", replace(other, wind_x=rng.uniform(-140, 140),
                                               wind_y=rng.uniform(-140, 140),
                                               odometry_scale=rng.uniform(0.85, 1.15),
                                               yaw_drift_deg_s=rng.uniform(-0.5, 0.5),
                                               navdata_loss=0.05, video_loss=0.20, **anywhere()))]
    return [
        ("calm", base),
        ("wind-200-x", replace(base, wind_x=200.0)),
        ("wind-200-diag", replace(base, wind_x=-141.0, wind_y=141.0)),
        ("odometry-0.85", replace(base, odometry_scale=0.85)),
        ("odometry-1.15", replace(base, odometry_scale=1.15)),
        ("yaw-drift-0.5", replace(base, yaw_drift_deg_s=0.5)),
        ("navdata-loss-5%", replace(base, navdata_loss=0.05)),
        ("video-loss-20%", replace(base, video_loss=0.20)),
        ("start-anywhere", replace(base, **anywhere())),
        ("all-at-once", replace(base, wind_x=140.0, wind_y=-140.0, odometry_scale=0.85,
                                yaw_drift_deg_s=0.5, navdata_loss=0.05, video_loss=0.20,
                                **anywhere())),
    ] + extra


def meets_bar(report: dict) -> bool:
    """Success, landed within 100 mm, intermediates within 500 mm, at most 1.5 x the ideal time."""
    inter = [w["error_mm"] for w in report["waypoints"][:-1]]
    return bool(report["success"] and report["final_error_mm"] is not None
                and report["final_error_mm"] <= 100.0
                and all(e is not None and e <= 500.0 for e in inter)
                and report["time_ratio"] is not None and report["time_ratio"] <= 1.5)


def fly_one(task: tuple[str, str, Scenario, float, AutopilotConfig]
            ) -> tuple[str, str, dict, float, float]:
    """One mission of the suite (in this process or a worker): (plan, name, report, wall s,
    CPU s of this process: the figure that a shared machine inflates least)."""
    plan, name, scenario, timeout, config = task
    t, c = time.perf_counter(), time.process_time()
    r = run_mission(plan, scenario=scenario, timeout_s=timeout, config=config)
    return plan, name, r, time.perf_counter() - t, time.process_time() - c


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plans", nargs="*", default=sorted(glob.glob(str(ROOT / "plans" / "*.yaml"))))
    parser.add_argument("--only", default=None, help="run only the disturbances whose name contains this")
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--repeat", type=int, default=1,
                        help="also fly N-1 more random starts and all-at-once runs per plan")
    parser.add_argument("--timeout", type=float, default=400.0)
    parser.add_argument("--json", action="store_true", help="print one JSON object at the end")
    parser.add_argument("--jobs", type=int, default=1,
                        help="fly this many missions at once in worker processes (rows as serial)")
    parser.add_argument("--seed-numbers", action="store_true",
                        help="fly with the seed's own limiter (figure 5.2 verbatim) and 250 mm E7 range")
    args = parser.parse_args(argv)
    out = sys.stderr if args.json else sys.stdout
    config = AutopilotConfig().seed() if args.seed_numbers else AutopilotConfig()
    rows = []
    t0 = time.perf_counter()
    tasks = [(plan, name, scenario, args.timeout, config)
             for plan in args.plans for name, scenario in disturbances(Path(plan), args.seed, args.repeat)
             if not args.only or args.only in name]
    if args.jobs > 1:
        pool = concurrent.futures.ProcessPoolExecutor(max_workers=args.jobs)
        results = pool.map(fly_one, tasks)
    else:
        pool, results = None, map(fly_one, tasks)
    sim_s = wall_s = cpu_s = 0.0
    try:
        for plan, name, r, wall, cpu in results:        # in the order of the tasks
            inter = [w["error_mm"] or 0.0 for w in r["waypoints"][:-1]]
            ok = meets_bar(r)
            rows.append((Path(plan).stem, name, r, ok))
            sim_s += r.get("sim_time_s") or 0.0
            wall_s += wall
            cpu_s += cpu
            print(f"{Path(plan).stem:8s} {name:16s} {'ok ' if ok else 'BAD'} success={r['success']!s:5s} "
                  f"final={r['final_error_mm']} mm pass_max={max(inter, default=0):.0f} mm "
                  f"ratio={r['time_ratio']} est_rms={r['estimate_rms_error_mm']} "
                  f"yaw_rms={r['heading_rms_error_deg']} ({wall:.1f} s wall, "
                  f"{(r.get('sim_time_s') or 0.0) / max(wall, 1e-9):.1f}x) "
                  f"{'' if r['success'] else r['monitor']}", file=out, flush=True)
    finally:
        if pool is not None:
            pool.shutdown()
    n = len(rows)
    finals = [r["final_error_mm"] for _, _, r, _ in rows if r["final_error_mm"] is not None]
    ratios = [r["time_ratio"] for _, _, r, _ in rows if r["time_ratio"] is not None]
    passes = [w["error_mm"] or 0.0 for _, _, r, _ in rows for w in r["waypoints"][:-1]]
    summary = {
        "missions": n,
        "success_rate": sum(1 for *_, r, _ in rows if r["success"]) / n if n else 0.0,
        "meets_bar_rate": sum(1 for *_, ok in rows if ok) / n if n else 0.0,
        "final_error_mm_max": max(finals, default=None),
        "final_error_mm_mean": round(sum(finals) / len(finals), 1) if finals else None,
        "intermediate_pass_mm_max": max(passes, default=None),
        "time_ratio_max": max(ratios, default=None),
        "time_ratio_mean": round(sum(ratios) / len(ratios), 3) if ratios else None,
        "failed": [f"{p}/{d}" for p, d, _, ok in rows if not ok],
        "wall_s": round(time.perf_counter() - t0, 1),
        ("lockstep_realtime_x" if args.jobs <= 1 else "lockstep_realtime_x_shared"):
            round(sim_s / wall_s, 2) if wall_s > 0 else None,
        "lockstep_realtime_cpu_x": round(sim_s / cpu_s, 2) if cpu_s > 0 else None,
        "suite_realtime_x": round(sim_s / (time.perf_counter() - t0), 2),
        "jobs": args.jobs,
        "config": "seed" if args.seed_numbers else "default",
    }
    if args.json:
        print(json.dumps(summary))
    else:
        for key, value in summary.items():
            print(f"{key}: {value}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

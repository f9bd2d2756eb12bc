"""What identify improves: rehearsal predictions and the autopilot's model, on a "real" drone.

The "real" drone is a simulated one whose dynamics differ from the simulator's defaults (the
values of benchmarks/identify.py's ``TRUE``, an odometry scale 0.8 and a constant flow bias of
30, -20 mm/s: a scenario file standing for the drone in the field). Steps, all in lockstep:

1. the identification flight on it (``fly plans/identify.yaml --excite``), then ``identify``:
   ``model.yaml`` (its dynamics:, odometry_scale, odometry_bias: a scenario as it stands);
2. the mission (``--plan``, default plans/square.yaml) flown on the real drone: its true track;
3. **prediction**: the same mission rehearsed on the default simulator and on the identified
   model (``--sim-config model.yaml``): how far each rehearsal's true track is from the real
   one at the same time since the autopilot started (RMS and max over the shorter flight),
   and the error of the predicted flight time and of each waypoint's reached time; the path's
   shape whatever the timing (each real point to the nearest rehearsed one, RMS);
4. **retuned autopilot**: the mission on the real drone with the autopilot's drone model
   (``autopilot: horizontal_tau_s, speed_per_tilt_mm_s, control_yaw_deg_s, control_vz_mm_s``)
   taken from the identification instead of the published defaults: flight time, final error,
   closest passes.

    python benchmarks/identify_use.py [--json] [--plan plans/square.yaml] [--seed 3]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import tempfile
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from ardrone_gcs.cli.fly import run_mission  # noqa: E402
from ardrone_gcs.config import StationConfig  # noqa: E402
from ardrone_gcs.record.identify import identify, read_log, result_yaml  # noqa: E402

from identify import TRUE  # noqa: E402

def real_scenario(seed: int) -> str:
    lines = [f"seed: {seed}", "odometry_scale: 0.8", "odometry_bias: {forward: 30, right: -20}",
             "dynamics:"] + [f"  {k}: {v}" for k, v in TRUE.items()]
    return "\n".join(lines) + "\n"


def fly(plan: Path, seed: int, sim_config: Path | None, station: StationConfig | None = None
        ) -> dict[str, Any]:
    """The mission in lockstep; the report plus the true track (t since the autopilot, x, y)."""
    track: list[tuple[float, float, float]] = []
    t0: list[float] = []

    def hook(rt: Any) -> None:
        if not t0:
            t0.append(rt.time_s())
        truth = rt.pipe.bundle.truth(rt.clock.now())
        track.append((rt.time_s() - t0[0], truth.x, truth.y))

    report = run_mission(plan, seed=seed, sim_config=sim_config, runtime_hook=hook,
                         station=station)
    report["track"] = track
    return report


def track_error(a: list[tuple[float, float, float]], b: list[tuple[float, float, float]]
                ) -> tuple[float, float]:
    """RMS and max distance (mm) between two tracks at the same times (the shorter's span)."""
    import numpy as np

    ta, tb = np.array(a), np.array(b)
    end = min(ta[-1, 0], tb[-1, 0])
    t = np.arange(0.0, end, 0.1)
    d = np.hypot(np.interp(t, ta[:, 0], ta[:, 1]) - np.interp(t, tb[:, 0], tb[:, 1]),
                 np.interp(t, ta[:, 0], ta[:, 2]) - np.interp(t, tb[:, 0], tb[:, 2]))
    return float(np.sqrt(np.mean(d ** 2))), float(d.max())


def path_error(a: list[tuple[float, float, float]], b: list[tuple[float, float, float]]) -> float:
    """RMS (mm) of the distance from each point of ``b`` to the path of ``a`` (resampled every
    10 ms): the path's shape, whatever the timing."""
    import numpy as np

    ta, pb = np.array(a), np.array(b)[:, 1:]
    t = np.arange(ta[0, 0], ta[-1, 0], 0.01)
    pa = np.column_stack([np.interp(t, ta[:, 0], ta[:, 1]), np.interp(t, ta[:, 0], ta[:, 2])])
    d = np.array([float(np.sqrt(((pa - p) ** 2).sum(axis=1)).min()) for p in pb])
    return float(np.sqrt(np.mean(d ** 2)))


def reached_error(a: dict[str, Any], b: dict[str, Any]) -> float:
    """RMS (s) of the difference of each waypoint's reached time."""
    pairs = [(x["t_s"], y["t_s"]) for x, y in zip(a["waypoints"], b["waypoints"])
             if x["t_s"] is not None and y["t_s"] is not None]
    return math.sqrt(sum((p - q) ** 2 for p, q in pairs) / len(pairs)) if pairs else math.nan


def summary(r: dict[str, Any]) -> dict[str, Any]:
    return {"success": r["success"], "duration_s": r["duration_s"],
            "final_error_mm": r["final_error_mm"],
            "closest_max_mm": max((w["error_mm"] or 0.0) for w in r["waypoints"][:-1])
            if len(r["waypoints"]) > 1 else None}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--plan", default=str(ROOT / "plans" / "square.yaml"))
    ap.add_argument("--seed", type=int, default=3)
    a = ap.parse_args()
    plan = Path(a.plan)
    with tempfile.TemporaryDirectory() as d:
        real = Path(d) / "real.yaml"
        real.write_text(real_scenario(a.seed))
        log = Path(d) / "excite.gcslog"
        run_mission(ROOT / "plans" / "identify.yaml", seed=a.seed, sim_config=real, excite=True,
                    record=log)
        ident = identify(read_log([log]))
        model = Path(d) / "model.yaml"
        model.write_text(result_yaml(ident, [str(log)]))
        flown = fly(plan, a.seed, real)
        default = fly(plan, a.seed, None)
        rehearsed = fly(plan, a.seed, model)
        dyn = ident.dynamics
        constants = ident.autopilot_constants()
        k = constants["speed_per_tilt_mm_s"]
        tuned_ap = dataclasses.replace(StationConfig().autopilot_config(), **constants)
        retuned = run_mission(plan, seed=a.seed, sim_config=real, config=tuned_ap)
    out: dict[str, Any] = {"plan": str(plan), "identified": dyn,
                           "real": summary(flown), "prediction": {}, "autopilot": {}}
    for name, r in (("default", default), ("identified", rehearsed)):
        rms, mx = track_error(r["track"], flown["track"])
        out["prediction"][name] = {
            "track_rms_mm": round(rms, 1), "track_max_mm": round(mx, 1),
            "path_rms_mm": round(path_error(r["track"], flown["track"]), 1),
            "duration_error_s": round(r["duration_s"] - flown["duration_s"], 2),
            "reached_rms_s": round(reached_error(r, flown), 2), **summary(r)}
    out["autopilot"] = {"default_model": summary(flown), "identified_model": summary(retuned),
                        "identified_constants": {"horizontal_tau_s": tuned_ap.horizontal_tau_s,
                                                 "speed_per_tilt_mm_s": round(k, 1),
                                                 "control_yaw_deg_s": tuned_ap.control_yaw_deg_s,
                                                 "control_vz_mm_s": tuned_ap.control_vz_mm_s}}
    if a.json:
        print(json.dumps(out))
        return 0
    print(f"mission {plan.name} on the 'real' drone: {flown['duration_s']:.2f} s, final error "
          f"{flown['final_error_mm']} mm")
    for name, p in out["prediction"].items():
        print(f"rehearsal on the {name:10} model: track off the real one by {p['track_rms_mm']} mm "
              f"RMS (max {p['track_max_mm']}; path shape {p['path_rms_mm']} mm), flight time {p['duration_s']:.2f} s "
              f"({p['duration_error_s']:+.2f} s), waypoint times {p['reached_rms_s']} s RMS")
    for name, s in out["autopilot"].items():
        if name != "identified_constants":
            print(f"autopilot with the {name:16}: {s['duration_s']:.2f} s, final error "
                  f"{s['final_error_mm']} mm, closest passes within {s['closest_max_mm']} mm")
    print(f"identified autopilot constants: {out['autopilot']['identified_constants']}")
    print("(lockstep; figures from one seed, a loaded machine changes only the wall time)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

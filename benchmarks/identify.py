"""Identification benchmark: a simulated drone with known dynamics, its excitation flight, the fit.

The lockstep runtime flies the excitation of ``plan/excite.py`` by hand (real link, estimator,
recorder) over the demo floor, the simulator set to ``--tau-tilt --tau-speed --tau-climb
--tau-yaw --speed-per-deg`` and ``--odometry-scale``; ``record.identify`` fits the log.
Printed: true versus identified per value. ``--full-navdata`` flies with the drone's full
200 Hz navdata (``drone: navdata_demo: false``) instead of the 15 Hz demo navdata: the short
lags (yaw) and the command delay need it. ``--json`` prints one object.

    python benchmarks/identify.py [--json] [--full-navdata] [--seed S]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests" / "record"))

from ardrone_gcs.record.identify import identify, read_log  # noqa: E402
from ardrone_gcs.sim.dynamics import DynamicsParams  # noqa: E402
from identify_flights import fly_excitation  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--full-navdata", action="store_true")
    ap.add_argument("--seed", type=int, default=3)
    ap.add_argument("--tau-tilt", type=float, default=0.2)
    ap.add_argument("--tau-speed", type=float, default=1.2)
    ap.add_argument("--tau-climb", type=float, default=0.8)
    ap.add_argument("--tau-yaw", type=float, default=0.08)
    ap.add_argument("--speed-per-deg", type=float, default=260.0)
    ap.add_argument("--odometry-scale", type=float, default=0.8)
    a = ap.parse_args()
    names = {f.name for f in dataclasses.fields(DynamicsParams)}
    speed_key = "speed_per_deg_mm_s" if "speed_per_deg_mm_s" in names else "speed_per_deg"
    params = DynamicsParams(**{"tau_tilt_s": a.tau_tilt, "tau_speed_s": a.tau_speed,
                               "tau_climb_s": a.tau_climb, "tau_yaw_s": a.tau_yaw,
                               speed_key: a.speed_per_deg})
    true = {"tau_tilt_s": a.tau_tilt, "tau_speed_s": a.tau_speed, "tau_climb_s": a.tau_climb,
            "tau_yaw_s": a.tau_yaw, "speed_per_deg_mm_s": a.speed_per_deg, "climb_gain": 1.0,
            "descent_gain": 1.0, "yaw_rate_gain": 1.0, "odometry_scale": a.odometry_scale}
    with tempfile.TemporaryDirectory() as d:
        scenario = Path(d) / "scenario.yaml"
        scenario.write_text(f"seed: {a.seed}\nodometry_scale: {a.odometry_scale}\n")
        t0 = time.perf_counter()
        log = fly_excitation(Path(d) / "excite.gcslog", params, scenario=scenario, seed=a.seed,
                             full_navdata=a.full_navdata)
        t1 = time.perf_counter()
        ident = identify(read_log([log]))
        t2 = time.perf_counter()
    got = dict(ident.dynamics)
    got["odometry_scale"] = ident.odometry_scale
    rows = {k: {"true": v, "identified": got.get(k),
                "error_pct": None if got.get(k) is None else 100 * (got[k] / v - 1)}
            for k, v in true.items()}
    result = {"navdata": "full 200 Hz" if a.full_navdata else "demo 15 Hz",
              "values": rows, "command_delay_s": got.get("command_delay_s"),
              "fit": {f.name: {"r2": f.r2, "rms": f.rms, "samples": f.samples, "ok": f.ok}
                      for f in ident.fits},
              "flight_s": t1 - t0, "fit_s": t2 - t1}
    if a.json:
        print(json.dumps(result))
        return 0
    print(f"identification from a simulated excitation flight ({result['navdata']} navdata)")
    print(f"{'':20} {'true':>9} {'identified':>11} {'error':>8}")
    for k, r in rows.items():
        idv = "-" if r["identified"] is None else f"{r['identified']:.4g}"
        err = "-" if r["error_pct"] is None else f"{r['error_pct']:+.1f} %"
        print(f"{k:20} {r['true']:9.4g} {idv:>11} {err:>8}")
    print(f"command_delay_s      (the simulator adds none; what it measures is the link and "
          f"its 5 ms tick): {result['command_delay_s']}")
    for f in ident.fits:
        print(f"fit {f.name:9} R^2 {f.r2:.4f}  rms {f.rms:.3g} {f.unit}  samples {f.samples}")
    print(f"(flight {result['flight_s']:.0f} s, fit {result['fit_s']:.1f} s, wall clock on a "
          "loaded machine)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

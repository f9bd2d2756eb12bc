"""Identification benchmark: a simulated drone with known dynamics, its excitation flight, the fit.

The lockstep runtime flies the excitation of ``plan/excite.py`` by hand (real link, estimator,
recorder) over the demo floor; the simulator's dynamics are its defaults (the published
tum_ardrone identification, ``sim/dynamics.py``) with the values of ``TRUE`` (those of
tests/record/test_identify.py: every value the issue names unlike the defaults), any of them
changed by ``--set KEY=VALUE``; the scenario gives ``--odometry-scale`` and a constant
``--odometry-bias F,R`` (mm/s). ``record.identify`` fits the log. Printed: true versus
identified per value (the navdata delay, 40 ms by default, too). ``--full-navdata`` flies with
the drone's full 200 Hz navdata (``drone: navdata_demo: false``) instead of the 15 Hz demo
navdata. ``--json`` prints one object.

    python benchmarks/identify.py [--json] [--full-navdata] [--seed S] [--set tau_yaw_s=0.04]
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


TRUE = {"tau_tilt_s": 0.2, "speed_per_deg_mm_s": 260.0, "tau_speed_s": 1.2, "climb_gain": 0.7,
        "descent_gain": 1.4, "tau_climb_s": 0.8, "yaw_rate_gain": 0.75, "tau_yaw_s": 0.08,
        "command_delay_s": 0.08}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--full-navdata", action="store_true")
    ap.add_argument("--seed", type=int, default=3)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a DynamicsParams value of the simulated drone")
    ap.add_argument("--odometry-scale", type=float, default=0.8)
    ap.add_argument("--odometry-bias", default="30,-20", metavar="F,R")
    a = ap.parse_args()
    values = dict(TRUE)
    for item in a.set:
        key, _, val = item.partition("=")
        values[key] = float(val)
    params = dataclasses.replace(DynamicsParams(), **values)
    bias = tuple(float(x) for x in a.odometry_bias.split(","))
    true = {k: getattr(params, k) for k in list(values) + ["navdata_delay_s"]}
    true.update({"odometry_scale": a.odometry_scale, "odometry_bias_forward": bias[0],
                 "odometry_bias_right": bias[1]})
    with tempfile.TemporaryDirectory() as d:
        scenario = Path(d) / "scenario.yaml"
        scenario.write_text(f"seed: {a.seed}\nodometry_scale: {a.odometry_scale}\n"
                            f"odometry_bias: {{forward: {bias[0]}, right: {bias[1]}}}\n")
        t0 = time.perf_counter()
        log = fly_excitation(Path(d) / "excite.gcslog", params, scenario=scenario, seed=a.seed,
                             full_navdata=a.full_navdata)
        t1 = time.perf_counter()
        ident = identify(read_log([log]))
        t2 = time.perf_counter()
    got: dict[str, float | None] = dict(ident.dynamics)
    got["odometry_scale"] = ident.odometry_scale
    ob = ident.odometry_bias_mm_s
    got["odometry_bias_forward"], got["odometry_bias_right"] = ob if ob else (None, None)
    rows = {}
    for k, v in true.items():
        g = got.get(k)
        rows[k] = {"true": v, "identified": g,
                   "error_pct": None if g is None or not v else 100 * (g / v - 1)}
    result = {"navdata": "full 200 Hz" if a.full_navdata else "demo 15 Hz",
              "values": rows,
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
    for f in ident.fits:
        print(f"fit {f.name:9} R^2 {f.r2:.4f}  rms {f.rms:.3g} {f.unit}  samples {f.samples}")
    print(f"(flight {result['flight_s']:.0f} s, fit {result['fit_s']:.1f} s, wall clock on a "
          "loaded machine)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

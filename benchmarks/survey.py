"""Survey benchmark: a simulated floor surveyed from its origin tag alone, then flown on.

For each seed, in lockstep: ``survey plan`` over the 14-tag test floor (``tests/fixtures/survey``,
irregular places and yaws, only tag 0 at the origin known), the survey flown and recorded,
``survey table`` on its log, the table compared with the truth; then a tour of five waypoints
flown once on the surveyed table and once on the true one (same scenario seed), and a square
over the demo floor with tag 6 moved 300 mm (found moved?), and with the check switched off.

Figures: survey flight time, pictures with tags, tags surveyed / uncertain, RMS and largest
position and yaw errors against the truth, median reported sigma, the solve's wall time; the
tours' final errors and estimate RMS on each table; the moved tag's verdict and the square's
estimate RMS.

    python benchmarks/survey.py [--json] [--seeds 5,6]
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import io
import json
import math
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ardrone_gcs.cli import main as cli_main  # noqa: E402
from ardrone_gcs.cli.fly import run_mission  # noqa: E402
from ardrone_gcs.config import EstimatorConfig, StationConfig  # noqa: E402
from ardrone_gcs.plan.tag_table import load_tag_table  # noqa: E402
from ardrone_gcs.sim.scenario import Scenario  # noqa: E402

FIX = ROOT / "tests" / "fixtures" / "survey"
TOUR = [(583, 348), (1675, 925), (2287, 1625), (882, 1706), (540, 955)]


def _floor(seed: int, **kw) -> Scenario:
    return Scenario(seed=seed, tags=dict(load_tag_table(FIX / "truth.yaml").poses()), tags_path=None, **kw)


def one_survey(seed: int, folder: Path) -> dict:
    plan = folder / f"survey-{seed}.yaml"
    with contextlib.redirect_stderr(io.StringIO()):
        cli_main(["survey", "plan", "--tags", str(FIX / "origin.yaml"), "--width", "3000", "--height", "2400",
                  "--out", str(plan)])
    log = folder / f"survey-{seed}.gcslog"
    flown = run_mission(plan, scenario=_floor(seed), timeout_s=300.0, record=log)
    table = folder / f"surveyed-{seed}.yaml"
    t0 = time.perf_counter()
    with contextlib.redirect_stderr(io.StringIO()):
        cli_main(["survey", "table", str(log), "--out", str(table)])
    solve_s = time.perf_counter() - t0
    text = table.read_text()
    surveyed, truth = load_tag_table(table), load_tag_table(FIX / "truth.yaml")
    found = [v for v in truth.tags if v in surveyed.tags]
    d = [math.hypot(surveyed.tags[v][0] - truth.tags[v][0], surveyed.tags[v][1] - truth.tags[v][1]) for v in found]
    a = [abs(math.remainder(surveyed.yaw(v) - truth.yaw(v), 360.0)) for v in found]
    import yaml

    doc = yaml.safe_load(text)
    sigmas = [float(e["sigma_mm"]) for v, e in doc["tags"].items() if v != 0]
    pictures = int(text.split(" pictures with tags")[0].rsplit(" ", 1)[1])
    tours = {}
    for name, path in (("surveyed", table), ("true", FIX / "truth.yaml")):
        p = folder / f"tour-{name}-{seed}.yaml"
        route = "\n".join(f"  - {{x: {x}, y: {y}, z: 1000}}" for x, y in TOUR)
        p.write_text(f"name: tour\ntags: {path}\nwaypoints:\n{route}\n", encoding="utf-8")
        r = run_mission(p, scenario=_floor(seed + 3, start_x=TOUR[0][0], start_y=TOUR[0][1]), timeout_s=200.0)
        tours[name] = {"success": r["success"], "final_error_mm": r["final_error_mm"],
                       "estimate_rms_error_mm": r["estimate_rms_error_mm"], "duration_s": r["duration_s"]}
    return {"seed": seed, "survey_success": flown["success"], "survey_flight_s": flown["duration_s"],
            "pictures": pictures, "tags_surveyed": len(found), "tags_true": len(truth.tags),
            "uncertain": len(doc.get("uncertain") or {}),
            "rms_mm": round(math.sqrt(sum(e * e for e in d) / len(d)), 2),
            "max_mm": round(max(d), 2), "rms_deg": round(math.sqrt(sum(e * e for e in a) / len(a)), 3),
            "max_deg": round(max(a), 3), "median_sigma_mm": statistics.median(sigmas),
            "solve_wall_s": round(solve_s, 2), "tour": tours}


def moved_square(seed: int) -> dict:
    floor = dict(load_tag_table(ROOT / "tag_tables" / "demo.yaml").tags)
    out = {}
    for name, moved, after in (("untouched", False, 4), ("moved", True, 4), ("moved, check off", True, 10 ** 9)):
        tags = dict(floor)
        if moved:
            tags[6] = (tags[6][0], tags[6][1] + 300.0)
        station = dataclasses.replace(StationConfig(), estimator=EstimatorConfig(moved_after=after))
        r = run_mission(ROOT / "plans" / "square.yaml", timeout_s=200.0, station=station,
                        scenario=Scenario(seed=seed, start_x=1000.0, start_y=1000.0, tags=tags, tags_path=None))
        out[name] = {
            "success": r["success"], "final_error_mm": r["final_error_mm"],
            "estimate_rms_error_mm": r["estimate_rms_error_mm"],
            "untrusted": [(m["value"], m["distance_mm"]) for m in r["untrusted_tags"]]}
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--seeds", default="5,6", help="scenario seeds, comma-separated (default 5,6)")
    args = ap.parse_args()
    seeds = [int(s) for s in args.seeds.split(",") if s]
    with tempfile.TemporaryDirectory() as tmp:
        runs = [one_survey(s, Path(tmp)) for s in seeds]
    square = moved_square(seeds[0])
    result = {"surveys": runs, "moved_tag_square": square,
              "rms_mm_worst": max(r["rms_mm"] for r in runs), "rms_deg_worst": max(r["rms_deg"] for r in runs)}
    if args.json:
        print(json.dumps(result))
        return 0
    for r in runs:
        print(f"seed {r['seed']}: survey {'ok' if r['survey_success'] else 'FAILED'} in {r['survey_flight_s']:.1f} s "
              f"(simulated), {r['pictures']} pictures with tags, {r['tags_surveyed']}/{r['tags_true']} tags "
              f"({r['uncertain']} uncertain); error RMS {r['rms_mm']:.1f} mm (max {r['max_mm']:.1f}), "
              f"{r['rms_deg']:.2f} deg (max {r['max_deg']:.2f}); median sigma {r['median_sigma_mm']:.1f} mm; "
              f"solved in {r['solve_wall_s']:.1f} s")
        for name, t in r["tour"].items():
            print(f"  tour on the {name} table: {'success' if t['success'] else 'FAILED'}, final error "
                  f"{t['final_error_mm']} mm, estimate RMS {t['estimate_rms_error_mm']} mm, {t['duration_s']:.1f} s")
    for name, t in square.items():
        print(f"square, tag 6 {name}: {'success' if t['success'] else 'FAILED'}, final error {t['final_error_mm']} mm, "
              f"estimate RMS {t['estimate_rms_error_mm']} mm, untrusted {t['untrusted']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""``ardrone-gcs survey plan|table``: make a tag table by flying over the floor, no tape measure.

``survey plan --tags ORIGIN_TABLE --width MM --height MM [--spacing MM] [--altitude MM]`` writes
a lawn-mower flight plan over x 0..width, y 0..height (``plan/survey.py``) whose table is
ORIGIN_TABLE (the origin tag, or the few tags already measured). Flown like any plan, it records
every sighting of every tag (the flight log's ``sightings`` records). ``survey table LOG...
[--tags KNOWN_TABLE] [--out FILE]`` estimates every tag of those flights jointly with the tracks
(``position/mapping.py``), anchored on the known tags (default: the flown plan's table), and
writes a tag table with each tag's sigma and sightings; given a full table it says what moved.
Output files are created, never overwritten.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from pathlib import Path

from ardrone_gcs.errors import UserFileError
from ardrone_gcs.plan.tag_table import MIN_SPACING_MM, load_tag_table, parse_tag_table, tag_poses

HELP = "survey the floor: 'survey plan' writes a lawn-mower plan, 'survey table LOG...' the tag table"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="survey_command", metavar="STEP", required=True)
    p = sub.add_parser("plan", help="write a lawn-mower survey plan over [0, width] x [0, height]",
                       description="Write a survey flight plan: passes along X from the origin tag, "
                                   "spaced so that the camera's views overlap.")
    p.add_argument("--tags", dest="survey_tags", metavar="ORIGIN_TABLE", required=True,
                   help="the table of the tags already measured (at least the origin tag at 0, 0)")
    p.add_argument("--width", type=float, required=True, metavar="MM", help="extent along X, mm")
    p.add_argument("--height", type=float, required=True, metavar="MM", help="extent along Y, mm")
    p.add_argument("--spacing", type=float, default=None, metavar="MM",
                   help="distance between passes (default: the widest the altitude allows)")
    p.add_argument("--altitude", type=float, default=None, metavar="MM",
                   help="flight altitude (default: 1400, or what --spacing needs)")
    p.add_argument("--overlap", type=float, default=0.3, metavar="F",
                   help="overlap of neighbouring passes' views, 0..0.9 (default 0.3)")
    p.add_argument("--name", default="survey", help="the plan's name (default survey)")
    p.add_argument("--out", dest="survey_out", metavar="FILE", default=None,
                   help="write the plan here (created, never overwritten; default: standard output)")
    t = sub.add_parser("table", help="estimate the tag table from recorded survey flights",
                       description="Estimate every tag seen in the flight logs jointly with the "
                                   "drone's tracks, anchored on the known tags.")
    t.add_argument("logs", nargs="+", metavar="LOG", help="flight logs (.gcslog) of survey flights")
    t.add_argument("--tags", dest="survey_tags", metavar="KNOWN_TABLE", default=None,
                   help="the tags that anchor the survey (default: the table of the flown plan)")
    t.add_argument("--name", default="surveyed", help="the table's name (default surveyed)")
    t.add_argument("--min-sightings", type=int, default=3, metavar="N",
                   help="tags seen in fewer pictures are listed as uncertain (default 3)")
    t.add_argument("--out", dest="survey_out", metavar="FILE", default=None,
                   help="write the table here (created, never overwritten; default: standard output)")


def write_new(path: str, text: str) -> None:
    """Create ``path`` with ``text`` (``O_EXCL``): a table or plan already there is never replaced."""
    from ardrone_gcs.outputs import exclusive_create, reason

    try:
        fd = exclusive_create(path)
    except FileExistsError:
        raise UserFileError.single(path, None, "exists already: choose another name "
                                               "(the survey never replaces a file)") from None
    except OSError as exc:
        raise UserFileError.single(path, None, f"cannot write: {reason(exc)}") from None
    with os.fdopen(fd, "w", encoding="utf-8") as f:
        f.write(text)


def check_new(path: str | None, inputs: list[str]) -> None:
    """Before any work: ``path`` may be written (outputs.check_output) and does not exist."""
    if path is None:
        return
    from ardrone_gcs.outputs import check_output

    check_output(path, inputs=inputs, what="survey output")
    if Path(path).exists():
        raise UserFileError.single(path, None, "exists already: choose another name "
                                               "(the survey never replaces a file)")


def _plan(args: argparse.Namespace) -> int:
    from ardrone_gcs.plan.survey import lawn_mower, plan_yaml

    check_new(args.survey_out, [args.survey_tags])
    table = load_tag_table(args.survey_tags)
    if not any(math.hypot(x, y) <= 50.0 for x, y in table.tags.values()):
        raise UserFileError.single(args.survey_tags, None, "the survey starts over the origin tag at "
                                   "(0, 0): this table has no tag there")
    try:
        plan = lawn_mower(args.width, args.height, args.spacing, args.altitude, args.overlap)
    except ValueError as exc:
        print(f"ardrone-gcs survey plan: {exc}", file=sys.stderr)
        return 2
    base = Path(args.survey_out).resolve().parent if args.survey_out else Path.cwd()
    ref = os.path.relpath(Path(args.survey_tags).resolve(), base)
    text = plan_yaml(plan, ref, args.name)
    if args.survey_out:
        write_new(args.survey_out, text)
    else:
        sys.stdout.write("# 'tags' is relative to the working directory: save this plan there.\n" + text)
    print(f"survey plan: {plan.passes} passes {plan.spacing_mm:.0f} mm apart at {plan.altitude_mm:.0f} mm, "
          f"{len(plan.waypoints)} waypoints, {plan.length_mm / 1000:.1f} m", file=sys.stderr)
    return 0


def _known(args: argparse.Namespace, flights: list) -> tuple[dict[int, tuple[float, float, float]], str]:
    if args.survey_tags:
        return tag_poses(load_tag_table(args.survey_tags)), args.survey_tags
    for f in flights:
        if f.table_yaml:
            return tag_poses(parse_tag_table(f.table_yaml, f"{f.path} (its plan's table)")), \
                f"the table of {f.path}'s plan"
    raise UserFileError.single(args.logs[0], None, "the log holds no table: give the known tags with --tags")


def _num(v: float, digits: int = 1) -> str:
    text = f"{v:.{digits}f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def table_text(result, name: str, known_from: str, flights: int, pictures: int) -> tuple[str, list[str]]:
    """The surveyed table's YAML and the lines of the summary (what moved, what is uncertain)."""
    good = {v: t for v, t in result.tags.items() if not t.uncertain}
    unsure = {v: t for v, t in result.tags.items() if t.uncertain}
    notes: list[str] = []
    for t in result.tags.values():
        moved, turned = t.moved_mm(), t.turned_deg()
        if moved is not None and (moved > max(20.0, 3 * t.sigma_mm) or abs(turned) > max(1.0, 3 * t.sigma_deg)):
            notes.append(f"tag {t.value} moved {moved:.0f} mm (table {t.known[0]:g}, {t.known[1]:g}; "
                         f"surveyed {t.x:.0f}, {t.y:.0f}) and turned {turned:+.1f} deg")
    for t in unsure.values():
        notes.append(f"tag {t.value} is uncertain ({t.sightings} sightings, sigma {t.sigma_mm:.0f} mm, "
                     f"{t.sigma_deg:.1f} deg): listed under 'uncertain', not used")
    vals = sorted(good)
    for i, a in enumerate(vals):
        for b in vals[i + 1:]:
            d = math.hypot(good[a].x - good[b].x, good[a].y - good[b].y)
            if d < MIN_SPACING_MM:
                notes.append(f"tags {a} and {b} lie {d:.0f} mm apart, closer than {MIN_SPACING_MM:.0f} mm: "
                             "the table will be refused until one of them is moved")
    scales = ", ".join(f"{k:.3f}" for k in result.scales)
    head = [f"# Surveyed by ardrone-gcs from {flights} flight(s), {pictures} pictures with tags "
            f"({result.nodes} poses), anchored on {known_from}.",
            f"# Circle residual {result.circle_rms_mm:.1f} mm RMS; odometry scale {scales}. "
            "sigma_mm / sigma_deg: one sigma from the residuals (statistical only).",
            *[f"# {n}" for n in notes],
            f"name: {name}", "tags:"]

    def entry(t) -> str:
        yaw = f", yaw: {_num(t.yaw_deg, 2)}" if round(t.yaw_deg, 2) != 0 else ""
        return (f"  {t.value}: {{x: {_num(t.x)}, y: {_num(t.y)}{yaw}, sigma_mm: {_num(t.sigma_mm)}, "
                f"sigma_deg: {_num(t.sigma_deg, 2)}, sightings: {t.sightings}}}")

    lines = head + [entry(good[v]) for v in vals]
    if unsure:
        lines += ["uncertain:"] + [entry(unsure[v]) for v in sorted(unsure)]
    return "\n".join(lines) + "\n", notes


def _table(args: argparse.Namespace) -> int:
    from ardrone_gcs.position.mapping import MapConfig, survey
    from ardrone_gcs.record.sightings import read_survey_flight

    check_new(args.survey_out, list(args.logs) + ([args.survey_tags] if args.survey_tags else []))
    flights = [read_survey_flight(p) for p in args.logs]
    for f in flights:
        if f.truncated:
            print(f.truncated, file=sys.stderr)
    known, known_from = _known(args, flights)
    try:
        result = survey([f.pictures for f in flights], known, MapConfig(min_sightings=args.min_sightings))
    except ValueError as exc:
        print(f"ardrone-gcs survey table: {exc}", file=sys.stderr)
        return 1
    pictures = sum(len(f.pictures) for f in flights)
    text, notes = table_text(result, args.name, known_from, len(flights), pictures)
    if not any("closer than" in n for n in notes):
        parse_tag_table(text, "<surveyed table>")        # what is written loads as a table
    if args.survey_out:
        write_new(args.survey_out, text)
    else:
        sys.stdout.write(text)
    usable = sum(1 for t in result.tags.values() if not t.uncertain)
    print(f"survey: {usable} tags surveyed, {len(result.tags) - usable} uncertain, from {pictures} pictures "
          f"of {len(flights)} flight(s)" + (f" -> {args.survey_out}" if args.survey_out else ""), file=sys.stderr)
    for n in notes:
        print(n, file=sys.stderr)
    return 0


def run(args: argparse.Namespace) -> int:
    return _plan(args) if args.survey_command == "plan" else _table(args)

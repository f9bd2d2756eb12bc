"""``ardrone-gcs check FILE...``: validate tag tables, flight plans and configuration files,
every problem as path:line."""

from __future__ import annotations

import argparse
import dataclasses
import sys

from ardrone_gcs.config import StationConfig, station_config_from_doc
from ardrone_gcs.errors import UserFileError
from ardrone_gcs.plan.flight_plan import load_flight_plan
from ardrone_gcs.plan.tag_table import tag_table_from_doc
from ardrone_gcs.yamlfile import load_yaml

HELP = ("validate tag tables, flight plans and configuration files; print each problem as "
        "path:line: message")

#: the top-level keys of a configuration file (a file with one of them is checked as one)
CONFIG_SECTIONS = frozenset(f.name for f in dataclasses.fields(StationConfig) if f.name != "source")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("files", nargs="+", metavar="FILE",
                        help="tag tables (tag_tables/*.yaml), flight plans (plans/*.yaml) or "
                             "configuration files; a file with a 'waypoints' key is a plan, one "
                             "with a configuration section (drone, link, estimator, autopilot, "
                             "failsafes, camera, ui) a configuration, any other a tag table")
    parser.add_argument("--coverage", action="store_true",
                        help="for plans: per leg, the stretches with no tag in the bottom camera's "
                             "view at the leg's altitude, and the dead-reckoning error expected at "
                             "their end (the position filter's own model)")
    parser.add_argument("--coverage-limit", type=float, default=150.0, metavar="MM",
                        help="with --coverage: warn of a leg whose expected error exceeds this (default 150)")


def _check_plan(path: str) -> str:
    plan = load_flight_plan(path)
    return f"{path}: ok (flight plan {plan.name}, {len(plan.waypoints)} waypoints)"


def check_file(path: str) -> str:
    """Check one file; return its 'ok' line or raise UserFileError with every problem."""
    doc = load_yaml(path)
    if isinstance(doc.data, dict) and "waypoints" in doc.data:
        return _check_plan(path)
    if isinstance(doc.data, dict) and CONFIG_SECTIONS & set(doc.data):
        config = station_config_from_doc(doc)
        return f"{path}: ok (configuration, autopilot preset {config.autopilot.preset})"
    table = tag_table_from_doc(doc)
    turned = f", {len(table.yaws)} laid rotated" if table.yaws else ""
    return f"{path}: ok (tag table {table.name}, {len(table.tags)} tags{turned})"


def coverage_report(path: str, limit_mm: float) -> list[str]:
    """``check --coverage`` of one plan: its legs' blind stretches and the warnings."""
    from ardrone_gcs.plan.tag_table import tag_poses
    from ardrone_gcs.position.coverage import camera_footprint, coverage_lines, plan_coverage

    plan = load_flight_plan(path)
    legs = plan_coverage(plan.waypoints, tag_poses(plan.table))
    lines, warnings = coverage_lines(legs, limit_mm)
    across, along = camera_footprint(legs[0].altitude_mm if legs else 1000.0)
    return ([f"{path}: coverage of {len(legs)} legs (camera footprint {across:.0f} x {along:.0f} mm "
             f"at {legs[0].altitude_mm if legs else 1000:.0f} mm)"] + lines
            + [f"{path}: {warnings} coverage warning(s)"])


def run(args: argparse.Namespace) -> int:
    failed = False
    for path in args.files:
        try:
            print(check_file(path))
            if getattr(args, "coverage", False) and isinstance(load_yaml(path).data, dict) \
                    and "waypoints" in load_yaml(path).data:
                for line in coverage_report(path, args.coverage_limit):
                    print(line)
        except UserFileError as exc:
            failed = True
            for line in exc.lines():
                print(line)
    sys.stdout.flush()
    return 1 if failed else 0

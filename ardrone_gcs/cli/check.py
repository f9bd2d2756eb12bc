"""``ardrone-gcs check FILE...``: validate tag tables and flight plans, every problem as path:line."""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import sys

from ardrone_gcs.errors import UserFileError
from ardrone_gcs.plan.tag_table import tag_table_from_doc
from ardrone_gcs.yamlfile import load_yaml

HELP = "validate tag tables and flight plans; print each problem as path:line: message"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("files", nargs="+", metavar="FILE",
                        help="tag tables (tag_tables/*.yaml) or flight plans (plans/*.yaml); a file "
                             "with a 'waypoints' key is a plan, any other a tag table")


def _check_plan(path: str) -> str:
    if importlib.util.find_spec("ardrone_gcs.plan.flight_plan") is None:
        raise UserFileError.single(path, None, "flight plans cannot be checked: plan/flight_plan.py "
                                               "is not built yet")
    module = importlib.import_module("ardrone_gcs.plan.flight_plan")
    plan = module.load_flight_plan(path)
    count = len(getattr(plan, "waypoints", ()))
    return f"{path}: ok (flight plan {getattr(plan, 'name', '?')!s}, {count} waypoints)"


def check_file(path: str) -> str:
    """Check one file; return its 'ok' line or raise UserFileError with every problem."""
    doc = load_yaml(path)
    if isinstance(doc.data, dict) and "waypoints" in doc.data:
        return _check_plan(path)
    with open(path, encoding="utf-8") as f:
        text = f.read()
    table = tag_table_from_doc(doc, text)
    turned = f", {len(table.yaws)} laid rotated" if table.yaws else ""
    return f"{path}: ok (tag table {table.name}, {len(table.tags)} tags{turned})"


def run(args: argparse.Namespace) -> int:
    failed = False
    for path in args.files:
        try:
            print(check_file(path))
        except UserFileError as exc:
            failed = True
            for line in exc.lines():
                print(line)
    sys.stdout.flush()
    return 1 if failed else 0

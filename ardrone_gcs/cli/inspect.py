"""``ardrone-gcs inspect KIND FILE``: decode a captured navdata datagram, video picture or image."""

from __future__ import annotations

import argparse
import importlib

HELP = "decode a captured navdata datagram, UVLC picture or camera image and print it as JSON"

#: kind -> module under ardrone_gcs.cli providing HELP, add_arguments(parser), run(args)
KINDS = {"navdata": "inspect_navdata", "video": "inspect_video", "image": "inspect_image"}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="kind", metavar="KIND", required=True)
    for kind, module_name in KINDS.items():
        module = importlib.import_module(f"ardrone_gcs.cli.{module_name}")
        p = sub.add_parser(kind, help=module.HELP, description=module.HELP)
        module.add_arguments(p)
        p.set_defaults(_inspect_run=module.run)


def run(args: argparse.Namespace) -> int:
    return int(args._inspect_run(args) or 0)

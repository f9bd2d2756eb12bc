"""``ardrone-gcs config``: print the default configuration file, or the one a run would use."""

from __future__ import annotations

import argparse

from ardrone_gcs.config import config_file, config_text, default_text, resolve_station_config

HELP = "print the default configuration file (--default) or the effective one (--show)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--default", action="store_true",
                       help="the whole default file, one comment per key (ardrone-gcs config "
                            "--default > my.yaml, then edit it)")
    group.add_argument("--show", action="store_true",
                       help="the configuration a run would use: --config FILE, else "
                            "$ARDRONE_GCS_CONFIG, else the per-user file, else the defaults")
    parser.add_argument("--config", dest="config_file", metavar="FILE", default=None,
                        help="with --show: this file")


def run(args: argparse.Namespace) -> int:
    if args.default:
        print(default_text(), end="")
        return 0
    explicit = args.config_file or getattr(args, "config", None)
    path = config_file(explicit)
    config = resolve_station_config(explicit)
    title = f"the effective configuration (from {path})" if path is not None else \
        "the effective configuration (the built-in defaults)"
    print(config_text(config, title=title), end="")
    return 0

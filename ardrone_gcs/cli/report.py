"""``ardrone-gcs report LOG [--png FILE] [--csv FILE]``: the post-flight report of a flight log.

Printed as text: duration, battery use, tag hits per leg, the size of each correction and the
drift between fixes, link statistics, the estimate's error against the truth when simulated.
``--png`` draws the tracks (estimate, odometry, truth) over the tag table and the plan;
``--csv`` writes the telemetry, one row per navdata, with a header row.
"""

from __future__ import annotations

import argparse

from pathlib import Path

from ardrone_gcs.errors import UserFileError
from ardrone_gcs.record.analysis import load_flight
from ardrone_gcs.record.report import text_lines, write_csv, write_png

HELP = "post-flight report of a flight log: text, the tracks as a PNG (--png), telemetry CSV (--csv)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("log", metavar="LOG", help="the flight log (logs/*.gcslog)")
    parser.add_argument("--png", metavar="FILE", default=None,
                        help="draw the tracks over the tag table and the plan into this PNG")
    parser.add_argument("--csv", metavar="FILE", default=None,
                        help="write the telemetry (one row per navdata, header row) here")
    parser.add_argument("--force", dest="report_force", action="store_true",
                        help="let --png / --csv replace an existing flight log")


def run(args: argparse.Namespace) -> int:
    from ardrone_gcs.outputs import check_output

    outputs = [(args.png, "map"), (args.csv, "telemetry CSV")]
    for path, what in outputs:
        if path:
            check_output(path, inputs=[args.log], force=args.report_force, what=what)
    if args.png and args.csv and Path(args.png).resolve() == Path(args.csv).resolve():
        raise UserFileError.single(args.csv, None, "is given as both --png and --csv")
    flight = load_flight(args.log)
    for line in text_lines(flight):
        print(line)
    if args.png:
        write_png(flight, args.png)
        print(f"map: {args.png}")
    if args.csv:
        rows = write_csv(flight, args.csv)
        print(f"telemetry: {args.csv} ({rows} rows)")
    return 0

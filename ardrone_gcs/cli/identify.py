"""``ardrone-gcs identify``: the drone's response fitted from flight logs (record/identify.py).

    ardrone-gcs fly --excite --record logs/ident.gcslog          (the identification flight)
    ardrone-gcs identify logs/ident.gcslog --out model.yaml --png fit.png

The YAML has a ``dynamics:`` mapping with the keys of a simulator scenario's ``dynamics:``
section (``sim/dynamics.py``), ``odometry_scale`` (a scenario key too) and a ``fit:`` mapping
(R^2, residual RMS and samples per channel). A channel the logs cannot identify is named,
with what to fly; the others are still given. Exit 0 when every channel was identified, 1
otherwise (the file is written all the same).
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from ardrone_gcs.errors import UserFileError

HELP = "fit the drone's response (lags, gains, delay, odometry scale) from flight logs"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("logs", nargs="+", metavar="LOG", help="flight logs (.gcslog)")
    parser.add_argument("--out", metavar="FILE", default=None,
                        help="write the YAML here (default: print it)")
    parser.add_argument("--png", metavar="FILE", default=None,
                        help="also draw measured vs predicted per channel into this PNG")


def run(args: argparse.Namespace) -> int:
    from ardrone_gcs.record.identify import identify, plot_png, read_log, result_yaml, summary

    from ardrone_gcs.outputs import atomic_write, check_output

    out = check_output(args.out, inputs=args.logs, what="model YAML") if args.out else None
    png = check_output(args.png, inputs=args.logs, what="fit PNG") if args.png else None
    for log in args.logs:
        if not Path(log).is_file():
            raise UserFileError.single(log, None, "file not found")
    flights = read_log(args.logs)
    if not any(len(f.nav_t) for f in flights):
        print("ardrone-gcs identify: no navdata in these logs: nothing to fit", file=sys.stderr)
        return 1
    ident = identify(flights)
    for line in summary(ident):
        print(f"ardrone-gcs identify: {line}", file=sys.stderr)
    text = result_yaml(ident, [str(p) for p in args.logs])
    if out is None:
        sys.stdout.write(text)
    else:
        atomic_write(out, text)
        print(f"ardrone-gcs identify: wrote {out}", file=sys.stderr)
    if png is not None:
        tmp = png.with_name(f".{png.stem}.tmp.png")
        try:
            plot_png(ident, tmp)
            os.replace(tmp, png)
        except OSError as exc:
            tmp.unlink(missing_ok=True)
            raise UserFileError.single(str(png), None, f"cannot write: {exc}") from None
        print(f"ardrone-gcs identify: wrote {png}", file=sys.stderr)
    missing = ident.not_identified()
    for f in missing:
        print(f"ardrone-gcs identify: not identified: {f.name}: {f.why}", file=sys.stderr)
    return 1 if missing else 0

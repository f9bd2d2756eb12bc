"""``ardrone-gcs inspect image FILE``: run the tag detector on a picture and print the tags as JSON."""

from __future__ import annotations

import argparse
import json

HELP = "find the floor tags in a picture (PNG, JPEG, ...) and print them as JSON"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", metavar="FILE", help="a picture, e.g. a saved 176x144 bottom-camera frame")
    parser.add_argument("--preview", action="store_true",
                        help="also print a text preview of each tag (after the JSON, on stderr)")


def run(args: argparse.Namespace) -> int:
    import sys

    import cv2

    from ardrone_gcs.errors import UserFileError
    from ardrone_gcs.vision.detector import detect_tags

    import numpy as np

    from ardrone_gcs.cli._files import read_input

    _, data = read_input(args.file)             # a missing file or a directory: said as such
    img = cv2.imdecode(np.frombuffer(data, dtype=np.uint8), cv2.IMREAD_COLOR) if data else None
    if img is None:
        raise UserFileError.single(args.file, None, "not a picture OpenCV can read (PNG, JPEG, "
                                                    "BMP, ...)")
    sightings = detect_tags(img)
    out = {
        "file": args.file,
        "width": int(img.shape[1]),
        "height": int(img.shape[0]),
        "tags": [
            {
                "value": s.value,
                "center": [round(s.center[0], 3), round(s.center[1], 3)],
                "rotation_deg": round(s.rotation_deg, 2),
                "circles": {k: [round(p[0], 3), round(p[1], 3)] for k, p in zip("ABCD", s.circles)},
                "radius_px": round(s.radius_px, 3),
                "confidence": round(s.confidence, 3),
                "colours": {"B": s.colours[0], "C": s.colours[1], "D": s.colours[2]},
            }
            for s in sightings
        ],
    }
    print(json.dumps(out, indent=2))
    if args.preview:
        from ardrone_gcs.vision.preview import preview_text

        for s in sightings:
            print(preview_text(s), file=sys.stderr)
    return 0

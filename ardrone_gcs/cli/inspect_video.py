"""``ardrone-gcs inspect video FILE``: decode one captured UVLC picture, print its header as JSON.

With ``--png PATH`` the picture is written as a colour PNG (the SDK's YCbCr -> RGB of spec
5.12), with ``--yuv PATH`` as planar I420 (Y, Cb, Cr: the layout of the reference
``*.sdk.yuv`` files). A damaged picture is still written (its lost GOBs black) and reported
with ``"complete": false``.
"""

from __future__ import annotations

import argparse
import hashlib
from pathlib import Path

from ardrone_gcs.cli._files import print_json, read_input, write_output
from ardrone_gcs.errors import UserFileError
from ardrone_gcs.protocol.uvlc import decode_picture, to_bgr

HELP = "decode a captured UVLC video picture (UDP 5555 payload), print its header as JSON"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", metavar="FILE", help="one video datagram (e.g. a .uvlc file)")
    parser.add_argument("--png", metavar="PATH", default=None,
                        help="also write the decoded picture as a PNG image")
    parser.add_argument("--yuv", metavar="PATH", default=None,
                        help="also write the decoded picture as planar I420 (Y, Cb, Cr)")
    parser.add_argument("--force", dest="force_output", action="store_true",
                        help="let --png / --yuv replace an existing flight log")


def run(args: argparse.Namespace) -> int:
    from ardrone_gcs.outputs import check_output

    for out, what in ((args.yuv, "I420 picture"), (args.png, "PNG picture")):
        if out:
            check_output(out, inputs=[args.file], force=args.force_output, what=what)
    if args.png and args.yuv and Path(args.png).resolve() == Path(args.yuv).resolve():
        raise UserFileError.single(args.png, None, "is given as both --png and --yuv")
    path, data = read_input(args.file)
    pic = decode_picture(data)                  # VideoError: reported by the CLI's main
    header = {"file": str(path), "bytes": len(data),
              "sha256": hashlib.sha256(data).hexdigest(), **pic.header()}
    if args.yuv:
        write_output(args.yuv, pic.i420())
        header["yuv"] = args.yuv
    if args.png:
        import cv2                              # only the CLI needs OpenCV

        ok, png = cv2.imencode(".png", to_bgr(pic))
        if not ok:                              # pragma: no cover - OpenCV failure
            raise UserFileError.single(args.png, None, "cannot encode the PNG")
        write_output(args.png, png.tobytes())
        header["png"] = args.png
    print_json(header)
    return 0

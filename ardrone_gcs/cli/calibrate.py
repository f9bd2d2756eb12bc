"""``ardrone-gcs calibrate``: the camera model from pictures of a printed chessboard.

    ardrone-gcs tags --board 8x6 --square-mm 25 > board.pdf        (print it at 100 %)
    ardrone-gcs calibrate views/*.png --board 8x6 --square-mm 25 --out camera.yaml
    ardrone-gcs calibrate logs/2026-12-17-drone.gcslog --board 8x6 --square-mm 25
    ardrone-gcs calibrate --drone 192.168.1.1 --board 8x6 --square-mm 25 --out camera.yaml

SOURCE is a picture file (PNG, JPEG, ...) or a flight log (its video pictures of the chosen
camera: 176x144 bottom, 320x240 front; at most one every ``--every`` seconds, and only when the
board has moved since the last one kept). The result is YAML with a top-level ``camera:``
mapping: the ``camera`` section of the station configuration (``--config``). Without ``--out``
it is printed (an --out that is an input or a flight log is refused before any work, and the
file is written atomically: ``outputs.py``). Too few or poor views are refused with what to do.

``--drone ADDR`` takes the views live instead (``runtime.calibration.LiveCalibration``, as the
TUI's ``b`` screen does): the pilot holds the board under the landed drone or carries the drone
over it; at most one view every ``--every`` seconds is kept when the whole board is seen and
has moved since the views kept, each said on stderr with the coverage and what is still
missing, for ``--duration`` seconds or until ``ENOUGH_VIEWS`` views leave nothing missing.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np

from ardrone_gcs.errors import UserFileError

HELP = "measure the camera (intrinsics, lens) from pictures of a printed chessboard"

#: picture size of each camera (width, height): spec 5.14 (QCIF bottom, QVGA front)
CAMERA_SIZES = {"bottom": (176, 144), "front": (320, 240)}
#: a log view is kept only if the board's corners moved this much (px, mean) since the last one
MIN_MOVE_PX = 4.0
#: --drone stops early once this many views leave nothing missing
ENOUGH_VIEWS = 20
LOG_MAGIC = b"ARDRONE-GCS-LOG\n"


def _board(text: str) -> tuple[int, int]:
    cols, sep, rows = text.lower().partition("x")
    try:
        c, r = int(cols), int(rows)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected COLSxROWS inner corners, like 8x6") from None
    if not sep or c < 2 or r < 2:
        raise argparse.ArgumentTypeError(f"{text!r}: expected COLSxROWS inner corners (each at "
                                         "least 2), like 8x6")
    return c, r


def _positive(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not v > 0:
        raise argparse.ArgumentTypeError(f"{text!r} must be positive")
    return v


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("sources", nargs="*", metavar="SOURCE",
                        help="picture files and/or flight logs (.gcslog) showing the board "
                        "(or --drone)")
    parser.add_argument("--board", type=_board, required=True, metavar="COLSxROWS",
                        help="the board's inner corners, as printed by 'tags --board', like 8x6")
    parser.add_argument("--square-mm", type=_positive, required=True, metavar="S",
                        help="the side of one printed square in mm (measure the print)")
    parser.add_argument("--camera", choices=tuple(CAMERA_SIZES), default="bottom",
                        help="which camera's pictures to use from a flight log (default bottom)")
    parser.add_argument("--out", metavar="FILE", default=None,
                        help="write the YAML here (default: print it)")
    parser.add_argument("--every", type=_positive, default=0.5, metavar="SECONDS",
                        help="flight logs and --drone: at most one picture this often "
                        "(default 0.5)")
    parser.add_argument("--drone", dest="calibrate_drone", metavar="ADDR", default=None,
                        help="take the views live from the drone at ADDR instead of SOURCE files: "
                        "hold the board under it or carry it over the board")
    parser.add_argument("--duration", type=_positive, default=90.0, metavar="SECONDS",
                        help="--drone: how long to take views (default 90; stops earlier with "
                        f"{ENOUGH_VIEWS} views and nothing missing)")


def _is_log(path: Path) -> bool:
    try:
        with open(path, "rb") as f:
            return f.read(len(LOG_MAGIC)) == LOG_MAGIC
    except OSError:
        return False


def _read_image(path: Path) -> np.ndarray:
    import cv2

    if not path.is_file():
        raise UserFileError.single(str(path), None, "file not found" if not path.exists()
                                   else "not a file")
    img = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if img is None:
        raise UserFileError.single(str(path), None, "not a picture OpenCV can read (PNG, JPEG, "
                                   "BMP, ...) nor an ardrone-gcs flight log")
    return img


def _log_pictures(path: Path, size: tuple[int, int], every_s: float
                  ) -> Iterator[tuple[str, np.ndarray]]:
    """(label, BGR picture) of the log's video pictures of ``size``, one every ``every_s``."""
    from ardrone_gcs.errors import VideoError
    from ardrone_gcs.protocol.uvlc import decode_picture, to_bgr
    from ardrone_gcs.record.log import Kind, LogReader

    reader = LogReader.open(path)
    last_t: float | None = None
    for rec in reader:
        if rec.kind != Kind.VIDEO_RX:
            continue
        if last_t is not None and rec.t - last_t < every_s:
            continue
        try:
            pic = decode_picture(rec.payload)
        except VideoError:
            continue                        # a damaged datagram: the next one will do
        img = to_bgr(pic)
        if (img.shape[1], img.shape[0]) != size:
            continue
        last_t = rec.t
        yield f"{path}@{rec.t:.2f}s", img
    msg = reader.truncation_message()
    if msg:
        print(f"ardrone-gcs calibrate: {msg}", file=sys.stderr)


def collect_views(sources: list[str], board: object, camera: str, every_s: float
                  ) -> tuple[list[np.ndarray], tuple[int, int] | None, int, list[str]]:
    """The corners of every view showing the whole board; (corners, size, pictures, notes)."""
    from ardrone_gcs.vision.calibration import find_corners

    views: list[np.ndarray] = []
    size: tuple[int, int] | None = None
    pictures = 0
    notes: list[str] = []
    for src in sources:
        path = Path(src)
        if _is_log(path):
            items: Iterator[tuple[str, np.ndarray]] = _log_pictures(path, CAMERA_SIZES[camera], every_s)
            from_log = True
        else:
            items = iter([(str(path), _read_image(path))])
            from_log = False
        last: np.ndarray | None = None
        found_here = 0
        for label, img in items:
            pictures += 1
            this = (img.shape[1], img.shape[0])
            if size is None:
                size = this
            elif this != size:
                raise UserFileError.single(label, None, f"picture is {this[0]}x{this[1]}, the "
                                           f"others {size[0]}x{size[1]}: calibrate one camera "
                                           "at a time")
            corners = find_corners(img, board)            # type: ignore[arg-type]
            if corners is None:
                continue
            if from_log and last is not None and float(np.mean(np.linalg.norm(
                    (corners - last).reshape(-1, 2), axis=1))) < MIN_MOVE_PX:
                continue                     # the same view again: it adds nothing
            last = corners
            views.append(corners)
            found_here += 1
        if from_log:
            notes.append(f"{path}: {found_here} view{'s' if found_here != 1 else ''} of the "
                         "board kept")
    return views, size, pictures, notes


def live_views(rt: Any, cal: Any, duration_s: float, every_s: float, camera: str,
               wait: Callable[[float], None], say: Callable[[str], None]) -> int:
    """Views of the board from ``rt``'s live pictures into ``cal`` (a LiveCalibration): one at
    most every ``every_s`` when the whole board is seen and has moved; for ``duration_s`` or
    until ENOUGH_VIEWS views leave nothing missing. Returns the pictures looked at."""
    start = rt.time_s()
    last = -math.inf
    switched = False
    while rt.time_s() - start < duration_s:
        wait(0.1)
        cam = rt.snapshot().camera
        if cam is None or cam.frame is None:
            continue
        if cam.channel != camera:
            if not switched:
                switched = True
                rt.switch_camera()
            continue
        look = cal.look(cam.frame, cam.stamp)
        if look.corners is None or rt.time_s() - last < every_s:
            continue
        taken, text = cal.capture()
        if not taken:
            continue
        last = rt.time_s()
        cells = cal.cells()
        missing = cal.missing()
        say(f"{rt.time_s() - start:6.1f} s  {text}; corners in {int((cells > 0).sum())}/"
            f"{cells.size} cells, {cal.tilted()} tilted"
            + (f"; still needed: {'; '.join(missing)}" if missing else "; enough views"))
        if not missing and len(cal.views) >= ENOUGH_VIEWS:
            break
    return cal.looked


def _live(args: argparse.Namespace, board: Any) -> tuple[list[np.ndarray], tuple[int, int] | None,
                                                     int]:
    """``--drone``: the views taken live (corners, size, pictures looked at)."""
    import time

    from ardrone_gcs.config import resolve_station_config
    from ardrone_gcs.runtime import Runtime, RuntimeConfig
    from ardrone_gcs.runtime.calibration import LiveCalibration
    from ardrone_gcs.runtime.signals import land_before_leaving

    station = resolve_station_config(getattr(args, "config", None))
    rt = Runtime(RuntimeConfig(mode="realtime", sim=False, drone=args.calibrate_drone,
                               station=station))
    cal = LiveCalibration(board)

    def say(line: str) -> None:
        print(f"ardrone-gcs calibrate: {line}", file=sys.stderr, flush=True)

    why = "calibration done"
    try:
        rt.start()
        say(f"connecting to {args.calibrate_drone}; show the whole board to the {args.camera} "
            f"camera, moved and tilted between views ({args.duration:g} s)")
        looked = live_views(rt, cal, args.duration, args.every, args.camera, time.sleep, say)
        if rt.snapshot().navdata is None:
            say(f"no answer from {args.calibrate_drone}: no picture was taken")
    except KeyboardInterrupt:
        why = "interrupted"
        raise
    finally:
        land_before_leaving(rt, why)
        rt.close()
    return list(cal.views), cal.size, looked


def run(args: argparse.Namespace) -> int:
    from ardrone_gcs.vision.calibration import Board, CalibrationRefused, calibrate, camera_yaml

    from ardrone_gcs.outputs import atomic_write, check_output

    live = getattr(args, "calibrate_drone", None)
    if bool(live) == bool(args.sources):
        print("ardrone-gcs calibrate: give picture files or flight logs (SOURCE...), or --drone "
              "ADDR to take the views live" + (", not both" if live else ""), file=sys.stderr)
        return 2
    out = check_output(args.out, inputs=args.sources, what="camera YAML") if args.out else None
    board = Board(args.board[0], args.board[1], args.square_mm)
    if live:
        corners, size, pictures = _live(args, board)
        views = [c.reshape(-1, 1, 2) for c in corners]
        notes: list[str] = []
    else:
        views, size, pictures, notes = collect_views(args.sources, board, args.camera, args.every)
    for note in notes:
        print(f"ardrone-gcs calibrate: {note}", file=sys.stderr)
    if size is None:
        if live:
            print(f"ardrone-gcs calibrate: no view of the whole board in {pictures} pictures: "
                  "show every inner corner to the camera, sharp and lit", file=sys.stderr)
            return 1
        print("ardrone-gcs calibrate: no picture found in the sources"
              + (f" (a flight log holds no {args.camera}-camera picture?)" if notes else ""),
              file=sys.stderr)
        return 1
    print(f"ardrone-gcs calibrate: {len(views)} views kept of {pictures} pictures looked at "
          if live else f"ardrone-gcs calibrate: the whole board found in {len(views)} of "
          f"{pictures} pictures ", end="", file=sys.stderr)
    print(f"({size[0]}x{size[1]})", file=sys.stderr)
    try:
        cal = calibrate(views, board, size)
    except CalibrationRefused as exc:
        print(f"ardrone-gcs calibrate: refused: {exc}", file=sys.stderr)
        return 1
    text = camera_yaml(cal.camera_section(), args.board, args.square_mm, cal.coverage,
                       cal.tilted_views)
    print(f"ardrone-gcs calibrate: fx {cal.fx:.2f} fy {cal.fy:.2f} cx {cal.cx:.2f} cy {cal.cy:.2f} "
          f"px, k1 {cal.k1:+.4f} k2 {cal.k2:+.4f}, reprojection RMS {cal.rms_px:.3f} px over "
          f"{cal.views} views", file=sys.stderr)
    if out is None:
        sys.stdout.write(text)
    else:
        atomic_write(out, text)
        print(f"ardrone-gcs calibrate: wrote {out}", file=sys.stderr)
    return 0

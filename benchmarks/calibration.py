"""Camera calibration benchmark: a simulated distorted camera, calibrated, and the tag fix it fixes.

1. A camera with known intrinsics and lens (``--fx --fy --cx --cy --k1 --k2 --p1 --p2``, default
   a camera deliberately unlike the nominal model) takes ``--views`` pictures of the 8x6 board of
   ``ardrone-gcs tags --board 8x6 --square-mm 25`` (``sim/chessboard.py``: 4x4 supersampling,
   0.6 px blur, noise sigma 2, UVLC encode/decode with the project's codec); the views go
   through ``vision.calibration`` as ``ardrone-gcs calibrate`` runs it. Printed: true versus
   recovered.
2. The same camera looks at the demo tag floor from ``--poses`` random poses (altitude
   700-1600 mm, tilt up to 10 deg, any yaw; the picture through the lens, noise sigma 2) and
   each picture with a tag goes through the detector and the tag fix twice: with the pixels as
   they are (the station's default pinhole model, what it did before calibrating) and with the
   pixels undistorted by the calibration into the nominal pinhole's pixels
   (``vision.calibration.undistort_to``). Printed: RMS position and yaw error of each.

    python benchmarks/calibration.py [--json] [--views N] [--poses N] [--seed S]
    python benchmarks/calibration.py --write-views DIR     (the pictures only, for the README's
                                                            worked example of 'calibrate')
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from ardrone_gcs.plan.tag_table import load_tag_table  # noqa: E402
from ardrone_gcs.position import camera as nominal  # noqa: E402
from ardrone_gcs.cameramodel import IDEAL, CameraPose  # noqa: E402
from ardrone_gcs.position.tagfix import solve_fix, wrap_deg  # noqa: E402
from ardrone_gcs.sim.chessboard import (BoardCamera, BoardFloor, calibration_views,  # noqa: E402
                                        camera_matrix, floor_view, pixel_rays)
from ardrone_gcs.sim.floor import FloorRenderer  # noqa: E402
from ardrone_gcs.vision.calibration import Board, calibrate, find_corners, undistort_to  # noqa: E402
from ardrone_gcs.vision.detector import detect_tags  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent


class _Sighting:
    def __init__(self, value: int, circles: list[tuple[float, float]]) -> None:
        self.value = value
        self.circles = circles
        self.center = circles[0]


def calibrate_simulated(k: np.ndarray, dist: np.ndarray, views: int, seed: int):
    """The calibration ``ardrone-gcs calibrate`` gives from ``views`` simulated pictures."""
    board = BoardFloor(8, 6, 25.0)
    cam = BoardCamera(board, k, dist, seed=seed)
    found = [c for p in calibration_views(cam, views, seed=seed)
             if (c := find_corners(cam.render(p), Board(8, 6, 25.0))) is not None]
    return calibrate(found, Board(8, 6, 25.0), (176, 144)), len(found)


def fix_errors(k: np.ndarray, dist: np.ndarray, cal, poses: int, seed: int) -> dict[str, float]:
    """RMS position (mm) and yaw (deg) errors of the tag fix, uncalibrated and calibrated."""
    table = load_tag_table(ROOT / "tag_tables" / "demo.yaml")
    floor = FloorRenderer(table, "plain", seed)
    rays = pixel_rays((176, 144), k, dist)
    rng = np.random.default_rng(seed + 5)
    tags = list(table.tags.items())
    errs: dict[str, list[tuple[float, float]]] = {"raw": [], "calibrated": []}
    pictures = 0
    while pictures < poses:
        value, (tx, ty) = tags[int(rng.integers(len(tags)))][:2]
        alt = float(rng.uniform(700.0, 1600.0))
        tilt, az = float(rng.uniform(0, 10)), float(rng.uniform(0, 2 * math.pi))
        pose = CameraPose(tx + float(rng.uniform(-250, 250)), ty + float(rng.uniform(-200, 200)),
                          alt, float(rng.uniform(-180, 180)), tilt * math.cos(az), tilt * math.sin(az))
        img = floor_view(floor, pose, rays, rng=rng)
        sightings = [s for s in detect_tags(img) if s.value in table.tags]
        if not sightings:
            continue
        pictures += 1
        fixed = []
        for s in sightings:
            px = undistort_to(np.array(s.circles, float), cal, nominal.K)
            fixed.append(_Sighting(s.value, [tuple(map(float, p)) for p in px]))
        for name, sights in (("raw", sightings), ("calibrated", fixed)):
            fix = solve_fix(sights, table.tags, pose.altitude, pose.roll_deg, pose.pitch_deg,
                            model=IDEAL)   # pixels taken as a pinhole's
            if fix is None:
                continue
            errs[name].append((math.hypot(fix.x - pose.x, fix.y - pose.y),
                               abs(wrap_deg(fix.yaw_deg - pose.yaw_deg))))
    out: dict[str, float] = {"pictures": float(pictures)}
    for name, e in errs.items():
        a = np.array(e)
        out[f"{name}_pos_rms_mm"] = float(np.sqrt(np.mean(a[:, 0] ** 2)))
        out[f"{name}_pos_max_mm"] = float(a[:, 0].max())
        out[f"{name}_yaw_rms_deg"] = float(np.sqrt(np.mean(a[:, 1] ** 2)))
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--views", type=int, default=20)
    ap.add_argument("--poses", type=int, default=60)
    ap.add_argument("--seed", type=int, default=3)
    ap.add_argument("--fx", type=float, default=190.0)
    ap.add_argument("--fy", type=float, default=186.0)
    ap.add_argument("--cx", type=float, default=89.0)
    ap.add_argument("--cy", type=float, default=70.0)
    ap.add_argument("--k1", type=float, default=-0.12)
    ap.add_argument("--k2", type=float, default=0.03)
    ap.add_argument("--p1", type=float, default=0.001)
    ap.add_argument("--p2", type=float, default=-0.0015)
    ap.add_argument("--write-views", metavar="DIR", default=None,
                    help="only write the simulated pictures of the board into DIR as PNGs")
    a = ap.parse_args()
    k = camera_matrix(a.fx, a.fy, a.cx, a.cy)
    dist = np.array([a.k1, a.k2, a.p1, a.p2, 0.0])
    if a.write_views:
        import cv2

        out = Path(a.write_views)
        out.mkdir(parents=True, exist_ok=True)
        cam = BoardCamera(BoardFloor(8, 6, 25.0), k, dist, seed=a.seed)
        for i, pose in enumerate(calibration_views(cam, a.views, seed=a.seed)):
            cv2.imwrite(str(out / f"view{i:02d}.png"), cam.render(pose))
        print(f"{a.views} pictures of the 8x6 board (25 mm) in {out}/")
        return 0
    t0 = time.perf_counter()
    cal, found = calibrate_simulated(k, dist, a.views, a.seed)
    truth = {"fx": a.fx, "fy": a.fy, "cx": a.cx, "cy": a.cy, "k1": a.k1, "k2": a.k2, "p1": a.p1,
             "p2": a.p2}
    rec = {n: getattr(cal, n) for n in truth}
    figures = fix_errors(k, dist, cal, a.poses, a.seed)
    result = {"views_rendered": a.views, "views_found": found, "views_used": cal.views,
              "rms_px": cal.rms_px, "true": truth, "recovered": rec,
              "error_pct": {n: 100 * (rec[n] / truth[n] - 1) for n in ("fx", "fy", "cx", "cy")},
              "k1_error": rec["k1"] - a.k1, **figures, "seconds": time.perf_counter() - t0}
    if a.json:
        print(json.dumps(result))
        return 0
    print(f"calibration from {found} of {a.views} simulated views ({cal.views} used), "
          f"reprojection RMS {cal.rms_px:.3f} px")
    print(f"{'':4} {'true':>10} {'recovered':>10} {'error':>9}")
    for n in truth:
        err = (f"{100 * (rec[n] / truth[n] - 1):+.2f} %" if n in ("fx", "fy", "cx", "cy")
               else f"{rec[n] - truth[n]:+.4f}")
        print(f"{n:4} {truth[n]:10.4f} {rec[n]:10.4f} {err:>9}")
    print(f"tag fix over {int(figures['pictures'])} pictures of the demo floor through this camera:")
    for name, label in (("raw", "default pinhole model"), ("calibrated", "with the calibration")):
        print(f"  {label:22}: position RMS {figures[f'{name}_pos_rms_mm']:6.1f} mm "
              f"(max {figures[f'{name}_pos_max_mm']:5.1f}), yaw RMS "
              f"{figures[f'{name}_yaw_rms_deg']:5.2f} deg")
    print(f"({result['seconds']:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

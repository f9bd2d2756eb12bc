"""Camera calibration from chessboard pictures: corners, OpenCV's calibrateCamera, quality checks.

``find_corners`` finds the inner corners of a COLS x ROWS chessboard in one picture
(``cv2.findChessboardCorners``, retried on a 2x enlargement: the AR.Drone's 176x144 pictures
give squares of ~10 px, small for OpenCV's quad detector) and refines them
(``cv2.cornerSubPix``, a window smaller than half a square). ``calibrate`` fits the pinhole
intrinsics and the plumb-bob lens (k1, k2, p1, p2; k3 fixed at 0: a 176x144 picture cannot
separate it from k2) with ``cv2.calibrateCamera`` and checks the result before it is offered:
enough views, corners over most of the picture (the lens is measured where corners were seen),
tilted views (without them fx, fy and the distance cannot be told apart) and a small
reprojection error; a failed check is a ``CalibrationRefused`` whose message says what to do.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np

#: fewer views than this are refused (OpenCV needs 3; a lens needs many more)
MIN_VIEWS = 10
#: the picture is cut into COVERAGE_GRID x COVERAGE_GRID cells; corners must reach this share
COVERAGE_GRID = 4
MIN_COVERAGE = 0.75
#: at least MIN_TILTED views with the board at MIN_TILT_DEG or more from facing the camera
MIN_TILT_DEG = 10.0
MIN_TILTED = 3
#: a view whose own reprojection RMS is above OUTLIER_FACTOR x the median (and above
#: OUTLIER_FLOOR_PX) has misplaced corners: it is left out and the fit redone
OUTLIER_FACTOR = 2.5
OUTLIER_FLOOR_PX = 0.25
#: a calibration whose reprojection RMS is above this (px) is refused
MAX_RMS_PX = 1.0


class CalibrationRefused(ValueError):
    """The views cannot give a trustworthy calibration; the message says what to do."""


@dataclass(frozen=True)
class Board:
    """A printed chessboard: inner corners (as OpenCV's pattern size counts them), square side."""

    cols: int
    rows: int
    square_mm: float

    @property
    def pattern(self) -> tuple[int, int]:
        return (self.cols, self.rows)

    def object_points(self) -> np.ndarray:
        """The inner corners in the board's own frame (N x 3 float32, mm, row by row)."""
        xs, ys = np.meshgrid(np.arange(self.cols), np.arange(self.rows))
        pts = np.column_stack([xs.ravel(), ys.ravel(), np.zeros(xs.size)]) * self.square_mm
        return pts.astype(np.float32)


@dataclass(frozen=True)
class Calibration:
    """A camera model measured from chessboard views (the configuration's ``camera:`` fields)."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    k1: float
    k2: float
    p1: float
    p2: float
    k3: float
    rms_px: float
    views: int
    coverage: float          # share of the picture's cells that held a corner
    tilted_views: int        # views with the board tilted MIN_TILT_DEG or more

    def camera_section(self) -> dict[str, float | int]:
        """The ``camera:`` mapping of the station configuration."""
        out: dict[str, float | int] = {"width": self.width, "height": self.height}
        for name in ("fx", "fy", "cx", "cy"):
            out[name] = round(float(getattr(self, name)), 4)
        for name in ("k1", "k2", "p1", "p2", "k3"):
            out[name] = round(float(getattr(self, name)), 6)
        out["rms_px"] = round(float(self.rms_px), 4)
        out["views"] = int(self.views)
        return out

    @property
    def matrix(self) -> np.ndarray:
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    @property
    def dist(self) -> np.ndarray:
        return np.array([self.k1, self.k2, self.p1, self.p2, self.k3])


def _grey(image: np.ndarray) -> np.ndarray:
    return cv2.cvtColor(image, cv2.COLOR_BGR2GRAY) if image.ndim == 3 else image


def find_corners(image: np.ndarray, board: Board, *, fast: bool = False) -> np.ndarray | None:
    """The board's inner corners (N x 1 x 2 float32, row by row) in ``image``, or None.

    ``fast``: OpenCV's quick check first (``CALIB_CB_FAST_CHECK``), so that a picture without
    a board is given up in a millisecond or two (live pictures, several a second)."""
    grey = _grey(image)
    flags = cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE
    if fast:
        flags |= cv2.CALIB_CB_FAST_CHECK
    found, corners = cv2.findChessboardCorners(grey, board.pattern, flags=flags)
    if not found:
        big = cv2.resize(grey, None, fx=2, fy=2, interpolation=cv2.INTER_CUBIC)
        found, corners = cv2.findChessboardCorners(big, board.pattern, flags=flags)
        if not found:
            return None
        corners = (corners + 0.5) / 2.0 - 0.5        # pixel centres: (2u + 0.5) in the big one
    corners = corners.astype(np.float32)
    # the refinement window: under half the smallest square seen (px), at least 2
    spacing = np.linalg.norm(np.diff(corners.reshape(board.rows, board.cols, 2), axis=1), axis=2)
    half = int(max(2, min(5, math.floor(float(spacing.min()) / 2.0) - 1)))
    criteria = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_MAX_ITER, 40, 0.001)
    cv2.cornerSubPix(grey, corners, (half, half), (-1, -1), criteria)
    return corners


def coverage(corners: Sequence[np.ndarray], size: tuple[int, int], grid: int = COVERAGE_GRID) -> float:
    """The share of a grid x grid cut of the picture in which at least one corner was seen."""
    w, h = size
    seen = np.zeros((grid, grid), bool)
    for c in corners:
        p = c.reshape(-1, 2)
        i = np.clip((p[:, 0] / w * grid).astype(int), 0, grid - 1)
        j = np.clip((p[:, 1] / h * grid).astype(int), 0, grid - 1)
        seen[j, i] = True
    return float(seen.mean())


def tilt_deg(rvec: np.ndarray) -> float:
    """Angle between the board's normal and the camera's optical axis (deg)."""
    rot, _ = cv2.Rodrigues(rvec)
    return math.degrees(math.acos(min(1.0, abs(float(rot[2, 2])))))


def calibrate(corners: Sequence[np.ndarray], board: Board, size: tuple[int, int]) -> Calibration:
    """The camera model from the corners of each view (pictures of ``size`` = (width, height)).

    Raises ``CalibrationRefused`` when the views are too few, cover too little of the picture,
    are all taken square-on, or fit badly; the message says what to do.
    """
    n = len(corners)
    w, h = size
    if n < MIN_VIEWS:
        raise CalibrationRefused(
            f"only {n} picture{'s' if n != 1 else ''} with the whole {board.cols}x{board.rows} "
            f"board found; at least {MIN_VIEWS} are needed: take more views, the whole board in "
            "each, from different places of the picture and with the board tilted")
    cov = coverage(corners, size)
    if cov < MIN_COVERAGE:
        raise CalibrationRefused(
            f"the board's corners were seen in only {cov:.0%} of the picture (at least "
            f"{MIN_COVERAGE:.0%} needed): take views with the board nearer the picture's corners "
            "and edges, where the lens bends most")
    img = [np.asarray(c, np.float32).reshape(-1, 1, 2) for c in corners]
    keep = list(range(n))
    while True:
        rms, k, dist, rvecs, per_view = _fit([img[i] for i in keep], board, size)
        worst = int(np.argmax(per_view))
        limit = max(OUTLIER_FLOOR_PX, OUTLIER_FACTOR * float(np.median(per_view)))
        if per_view[worst] <= limit or len(keep) <= MIN_VIEWS:
            break
        del keep[worst]                     # a view with misplaced corners: fit without it
    n_used = len(keep)
    tilted = sum(1 for r in rvecs if tilt_deg(r) >= MIN_TILT_DEG)
    if tilted < MIN_TILTED:
        raise CalibrationRefused(
            f"only {tilted} view{'s' if tilted != 1 else ''} with the board tilted "
            f"{MIN_TILT_DEG:g} deg or more (at least {MIN_TILTED} needed): tilt the board (or "
            "the drone) by 15-30 deg in several directions")
    if not math.isfinite(rms) or rms > MAX_RMS_PX:
        raise CalibrationRefused(
            f"the fit's reprojection error is {rms:.2f} px (at most {MAX_RMS_PX:g} px "
            "accepted): the pictures are blurred or the board is not flat; hold it still, "
            "flat, well lit, and take the views again")
    d = np.asarray(dist, float).reshape(-1)
    d = np.concatenate([d, np.zeros(max(0, 5 - len(d)))])
    return Calibration(width=w, height=h, fx=float(k[0, 0]), fy=float(k[1, 1]), cx=float(k[0, 2]),
                       cy=float(k[1, 2]), k1=float(d[0]), k2=float(d[1]), p1=float(d[2]),
                       p2=float(d[3]), k3=float(d[4]), rms_px=float(rms), views=n_used, coverage=cov,
                       tilted_views=tilted)


def _fit(img: list[np.ndarray], board: Board, size: tuple[int, int]
         ) -> tuple[float, np.ndarray, np.ndarray, list[np.ndarray], np.ndarray]:
    """cv2.calibrateCamera (k3 fixed at 0) and each view's reprojection RMS (px)."""
    obj = [board.object_points()] * len(img)
    criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 100, 1e-9)
    try:
        rms, k, dist, rvecs, tvecs = cv2.calibrateCamera(obj, img, size, None, None,
                                                         flags=cv2.CALIB_FIX_K3, criteria=criteria)
    except cv2.error as exc:
        raise CalibrationRefused(f"OpenCV could not fit a camera to these views ({exc.msg}): "
                                 "take more views with the board tilted") from None
    per_view = []
    for o, c, r, t in zip(obj, img, rvecs, tvecs):
        proj, _ = cv2.projectPoints(o, r, t, k, dist)
        per_view.append(float(np.sqrt(np.mean(np.sum((proj - c) ** 2, axis=2)))))
    return float(rms), k, dist, list(rvecs), np.array(per_view)


def undistort_to(pixels: np.ndarray, calibration: Calibration, target_k: np.ndarray) -> np.ndarray:
    """The pixels (N x 2) of the calibrated, distorted camera as a pinhole ``target_k`` sees them.

    What a tag fix written for the pinhole model needs: the same ray, in that camera's pixels.
    """
    pts = np.asarray(pixels, np.float64).reshape(-1, 1, 2)
    out = cv2.undistortPoints(pts, calibration.matrix, calibration.dist, P=target_k)
    return out.reshape(-1, 2)


def camera_yaml(section: dict[str, float | int], board: tuple[int, int], square_mm: float,
                coverage: float, tilted: int, source: str = "") -> str:
    """The YAML text ``calibrate`` writes: a comment saying how it was measured, then the
    ``camera:`` mapping (``Calibration.camera_section``)."""
    how = f" ({source})" if source else ""
    lines = [f"# ardrone-gcs calibrate: {section['views']} views of a {board[0]}x{board[1]} board "
             f"({square_mm:g} mm squares){how}, reprojection RMS {section['rms_px']} px,",
             f"# corners over {coverage:.0%} of the picture, {tilted} tilted views. Use it as the "
             "camera: section of the station configuration (--config).",
             "camera:"]
    for key, value in section.items():
        lines.append(f"  {key}: {value}")
    return "\n".join(lines) + "\n"

"""Live camera calibration over the link: chessboard views taken from the camera's pictures.

What the TUI's calibration screen (``ui/calibration_screen.py``, key ``b``) runs on: the pilot
holds the printed board under the landed drone, or carries the drone over it, and takes views
one key press at a time. ``LiveCalibration`` looks for the board in each new picture
(``vision.calibration.find_corners``, with OpenCV's fast check so that a picture without the
board costs little), keeps the corners of a view when asked (a view too like one already taken
is refused: it adds nothing), and says how far the views are from what ``calibrate`` needs:
their number, the share of the picture's ``COVERAGE_GRID`` x ``COVERAGE_GRID`` cells their
corners reach, and how many were taken tilted (the board's tilt in each view is estimated
with the station's current camera model: an estimate, the solve measures it again with the
camera it fits). ``solve`` is ``vision.calibration.calibrate`` (the same refusals as
``ardrone-gcs calibrate``), ``camera_yaml`` the same YAML the command writes, ``write`` goes
through ``outputs.check_output`` / ``atomic_write`` (never over a flight log or an input of
this session; an existing file only when ``overwrite``).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from ardrone_gcs.cameramodel import NOMINAL, CameraModel
from ardrone_gcs.outputs import atomic_write, check_output
from ardrone_gcs.vision.calibration import (COVERAGE_GRID, MIN_COVERAGE, MIN_TILT_DEG, MIN_TILTED,
                                            MIN_VIEWS, Board, Calibration, CalibrationRefused,
                                            calibrate, camera_yaml, find_corners, tilt_deg)

#: a view is refused when its corners are on average less than this far (px) from those of a
#: view already taken (the same view again adds nothing: as ``calibrate`` does for a flight log)
MIN_MOVE_PX = 4.0

__all__ = ["COVERAGE_GRID", "MIN_COVERAGE", "MIN_TILTED", "MIN_TILT_DEG", "MIN_VIEWS", "Calibration",
           "CalibrationRefused", "LiveCalibration", "Look", "parse_setup", "Setup"]


@dataclass(frozen=True, slots=True)
class Setup:
    """What the pilot tells before the views: the board printed and where the result goes."""

    board: Board
    out: Path


def parse_setup(text: str) -> Setup:
    """``COLSxROWS SQUARE_MM [FILE]`` (like ``8x6 25 camera.yaml``) as a Setup; ValueError with
    what is wrong otherwise."""
    words = text.split()
    if len(words) not in (2, 3):
        raise ValueError("give the board's inner corners, the square's side in mm and the file "
                         "to write, like: 8x6 25 camera.yaml")
    cols_s, sep, rows_s = words[0].lower().partition("x")
    try:
        cols, rows = int(cols_s), int(rows_s)
    except ValueError:
        cols = rows = 0
    if not sep or cols < 2 or rows < 2:
        raise ValueError(f"{words[0]!r}: expected COLSxROWS inner corners (each at least 2), "
                         "like 8x6")
    try:
        square = float(words[1])
    except ValueError:
        square = 0.0
    if not square > 0 or square != square or square == float("inf"):
        raise ValueError(f"{words[1]!r}: the square's side in mm must be a positive number")
    out = Path(words[2]) if len(words) == 3 else Path("camera.yaml")
    return Setup(Board(cols, rows, square), out)


@dataclass(frozen=True, slots=True)
class Look:
    """The board in the latest picture looked at."""

    stamp: float                    # the picture's runtime time
    corners: np.ndarray | None      # N x 2 float32 pixels (row by row), None: not found
    size: tuple[int, int]           # the picture's (width, height)


class LiveCalibration:
    """The views taken so far and where they stand against what ``calibrate`` needs."""

    def __init__(self, board: Board, *, camera: CameraModel = NOMINAL) -> None:
        self.board = board
        self.camera = camera
        self.views: list[np.ndarray] = []        # N x 2 float32 each
        self.tilts: list[float] = []             # estimated board tilt of each view (deg)
        self.size: tuple[int, int] | None = None
        self.last: Look | None = None
        self.looked = 0                          # pictures searched (tests, CPU budget)

    # -- the current picture -----------------------------------------------------------------
    def look(self, frame: np.ndarray, stamp: float) -> Look:
        """The board in ``frame`` (searched once per picture: the same ``stamp`` is not
        searched again)."""
        if self.last is not None and self.last.stamp == stamp:
            return self.last
        self.looked += 1
        found = find_corners(frame, self.board, fast=True)
        corners = None if found is None else found.reshape(-1, 2).astype(np.float32)
        self.last = Look(stamp, corners, (int(frame.shape[1]), int(frame.shape[0])))
        return self.last

    # -- views -----------------------------------------------------------------------------
    def capture(self) -> tuple[bool, str]:
        """Take the board of the latest picture as a view; (taken, what to tell the pilot)."""
        look = self.last
        if look is None or look.corners is None:
            return False, ("the whole board is not found in this picture: every inner corner "
                           "must be in view, sharp and lit")
        if self.size is not None and look.size != self.size:
            return False, (f"this picture is {look.size[0]}x{look.size[1]}, the views so far "
                           f"{self.size[0]}x{self.size[1]}: calibrate one camera at a time")
        for i, view in enumerate(self.views):
            move = float(np.mean(np.linalg.norm(view - look.corners, axis=1)))
            if move < MIN_MOVE_PX:
                return False, (f"the same view as view {i + 1} (corners {move:.1f} px apart): "
                               "move or tilt the board first")
        self.size = look.size
        self.views.append(look.corners.copy())
        self.tilts.append(self._tilt(look.corners))
        return True, f"view {len(self.views)} taken (board tilted about {self.tilts[-1]:.0f} deg)"

    def drop_last(self) -> bool:
        """Forget the last view taken (False when there is none)."""
        if not self.views:
            return False
        self.views.pop()
        self.tilts.pop()
        if not self.views:
            self.size = None
        return True

    def _tilt(self, corners: np.ndarray) -> float:
        """The board's tilt from facing the camera (deg), estimated with ``self.camera``."""
        c = self.camera
        k = np.array([[c.fx, 0.0, c.cx], [0.0, c.fy, c.cy], [0.0, 0.0, 1.0]])
        dist = np.array([c.k1, c.k2, c.p1, c.p2, c.k3])
        ok, rvec, _ = cv2.solvePnP(self.board.object_points(), corners.reshape(-1, 1, 2), k, dist)
        return tilt_deg(rvec) if ok else 0.0

    # -- where the views stand -------------------------------------------------------------
    def cells(self, grid: int = COVERAGE_GRID) -> np.ndarray:
        """Per cell of a grid x grid cut of the picture (rows, cols), how many views put a
        corner in it."""
        counts = np.zeros((grid, grid), int)
        if self.size is None:
            return counts
        w, h = self.size
        for view in self.views:
            i = np.clip((view[:, 0] / w * grid).astype(int), 0, grid - 1)
            j = np.clip((view[:, 1] / h * grid).astype(int), 0, grid - 1)
            seen = np.zeros((grid, grid), bool)
            seen[j, i] = True
            counts += seen
        return counts

    def coverage(self) -> float:
        """The share of the cells with a corner of some view (``calibrate``'s coverage)."""
        return float((self.cells() > 0).mean())

    def tilted(self) -> int:
        """Views whose board is estimated tilted ``MIN_TILT_DEG`` or more."""
        return sum(1 for t in self.tilts if t >= MIN_TILT_DEG)

    def missing(self) -> list[str]:
        """What the views still lack before ``solve`` can succeed (empty: ready)."""
        out = []
        n = len(self.views)
        if n < MIN_VIEWS:
            out.append(f"{MIN_VIEWS - n} more view{'s' if MIN_VIEWS - n != 1 else ''}")
        cells = COVERAGE_GRID * COVERAGE_GRID
        need = int(np.ceil(MIN_COVERAGE * cells))
        have = int((self.cells() > 0).sum())
        if have < need:
            out.append(f"corners in {need - have} more of the {cells} cells (the picture's "
                       "edges and corners)")
        if self.tilted() < MIN_TILTED:
            more = MIN_TILTED - self.tilted()
            out.append(f"{more} more view{'s' if more != 1 else ''} tilted {MIN_TILT_DEG:g} deg "
                       "or more")
        return out

    # -- the result ------------------------------------------------------------------------
    def solve(self) -> Calibration:
        """``vision.calibration.calibrate`` over the views (CalibrationRefused says what to do)."""
        if self.size is None:
            raise CalibrationRefused("no view taken yet: show the whole board and press enter")
        return calibrate(list(self.views), self.board, self.size)

    def camera_yaml(self, cal: Calibration) -> str:
        """The YAML ``ardrone-gcs calibrate`` writes for the same views."""
        return camera_yaml(cal.camera_section(), self.board.pattern, self.board.square_mm,
                           cal.coverage, cal.tilted_views, source="live views over the link")

    @staticmethod
    def check(out: Path, inputs: Iterable[str | Path | None]) -> Path:
        """``outputs.check_output`` for the camera YAML (UserFileError when it must not be
        written there)."""
        return check_output(out, inputs=inputs, what="camera YAML")

    def write(self, cal: Calibration, out: Path, inputs: Iterable[str | Path | None], *,
              overwrite: bool = False) -> Path:
        """Write the YAML to ``out`` (checked first; an existing file only with ``overwrite``:
        FileExistsError otherwise)."""
        path = self.check(out, inputs)
        if path.exists() and not overwrite:
            raise FileExistsError(str(path))
        atomic_write(path, self.camera_yaml(cal))
        return path

"""A printed chessboard on the floor, seen by a simulated camera with a known lens.

What ``ardrone-gcs calibrate`` is tested and demonstrated on: ``BoardFloor`` is the board
``ardrone-gcs tags --board`` prints (inner corners COLS x ROWS, square side in mm, one white
square of margin), lying on the floor with its first inner corner at the world origin;
``render_view`` takes the picture a camera with intrinsics ``K`` and OpenCV lens coefficients
``dist`` (k1, k2, p1, p2, k3) sees from a ``CameraPose``: every output pixel is undistorted into
its ray (``cv2.undistortPointsIter``, iterated to 1e-12), the ray meets the floor, the board is
sampled there (4 x 4 samples a pixel, averaged), then a Gaussian lens blur, Gaussian sensor
noise and, with ``uvlc``, a round trip through the project's UVLC encoder and decoder (the
picture the station would receive). ``calibration_views`` lays out a set of views a pilot would
take: the board in the middle and near each corner and edge of the picture, at several heights,
the camera tilted up to about 30 degrees and turned.

Sources: the blur (sigma 0.6 px) and noise (sigma 2 grey levels, ``sim.floor``'s default) are
stated plausible values, not published for the AR.Drone 1.0 bottom camera; the issue-17
realistic camera (``sim/optics.py``) was not on main when this was written, so this module
renders its own pictures (same geometry: OpenCV's plumb-bob lens over a pinhole).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from ardrone_gcs.position.camera import CameraPose, world_from_camera

SUPERSAMPLE = 4
BLUR_SIGMA_PX = 0.6          # lens blur: stated plausible value (no published figure)
NOISE_SIGMA = 2.0            # grey levels, as sim.floor.DEFAULT_NOISE_SIGMA
TEXTURE_PX_PER_MM = 4.0


@dataclass(frozen=True)
class BoardFloor:
    """A chessboard of ``cols`` x ``rows`` inner corners and ``square_mm`` squares on the floor.

    World frame: first inner corner at (``x``, ``y``) (default the origin), columns along +X,
    rows along -Y (so that the board reads like its printed page seen from above, top row
    first).
    """

    cols: int
    rows: int
    square_mm: float
    x: float = 0.0
    y: float = 0.0

    def corners_world(self) -> np.ndarray:
        """The inner corners (N x 3, mm, z = 0), row by row, as OpenCV's pattern orders them."""
        xs, ys = np.meshgrid(np.arange(self.cols), np.arange(self.rows))
        pts = np.column_stack([self.x + xs.ravel() * self.square_mm,
                               self.y - ys.ravel() * self.square_mm, np.zeros(xs.size)])
        return pts.astype(float)

    def centre(self) -> tuple[float, float]:
        """The board's centre on the floor (mm)."""
        return (self.x + (self.cols - 1) * self.square_mm / 2,
                self.y - (self.rows - 1) * self.square_mm / 2)

    def extent(self) -> tuple[float, float, float, float]:
        """(x0, y0, x1, y1): the printed sheet's rectangle on the floor (squares and the one
        square of white margin), mm."""
        s = self.square_mm
        return (self.x - 2 * s, self.y - (self.rows + 1) * s, self.x + (self.cols + 1) * s,
                self.y + 2 * s)

    def shade(self, fx: np.ndarray, fy: np.ndarray) -> np.ndarray:
        """1.0 where floor points (fx, fy) are white paper, 0.0 on a black square, NaN off the
        sheet (same layout as ``texture``: the top-left square black)."""
        s = self.square_mm
        a = np.floor((fx - (self.x - s)) / s)
        b = np.floor(((self.y + s) - fy) / s)
        on_squares = (a >= 0) & (a <= self.cols) & (b >= 0) & (b <= self.rows)
        black = on_squares & ((a + b) % 2 == 0)
        x0, y0, x1, y1 = self.extent()
        out = np.where(black, 0.0, 1.0)
        return np.where((fx >= x0) & (fx < x1) & (fy > y0) & (fy <= y1), out, np.nan)

    def texture(self) -> tuple[np.ndarray, float, float]:
        """A grey raster of the board with one square of white margin; (image, x0, y0) where
        (x0, y0) is the world position of the raster's top-left corner (mm)."""
        s = self.square_mm
        n_x, n_y = self.cols + 1, self.rows + 1            # squares
        margin = s
        w_mm, h_mm = n_x * s + 2 * margin, n_y * s + 2 * margin
        px = TEXTURE_PX_PER_MM
        w, h = int(round(w_mm * px)), int(round(h_mm * px))
        img = np.full((h, w), 255, np.uint8)
        for j in range(n_y):
            for i in range(n_x):
                if (i + j) % 2 == 0:                       # top-left square black
                    x0 = int(round((margin + i * s) * px))
                    y0 = int(round((margin + j * s) * px))
                    img[y0:int(round((margin + (j + 1) * s) * px)),
                        x0:int(round((margin + (i + 1) * s) * px))] = 0
        # world of the raster's top-left: the first inner corner is 1 square + margin in
        return img, self.x - (s + margin), self.y + (s + margin)


def camera_matrix(fx: float, fy: float, cx: float, cy: float) -> np.ndarray:
    """The 3x3 intrinsic matrix."""
    return np.array([[fx, 0.0, cx], [0.0, fy, cy], [0.0, 0.0, 1.0]])


def distort_normalised(x: np.ndarray, y: np.ndarray, dist: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """OpenCV's plumb-bob lens: ideal normalised (x/z, y/z) -> distorted normalised."""
    k1, k2, p1, p2, k3 = (list(np.asarray(dist, float).reshape(-1)) + [0.0] * 5)[:5]
    r2 = x * x + y * y
    radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))
    return (x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
            y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y)


def undistort_normalised(xd: np.ndarray, yd: np.ndarray, dist: np.ndarray
                         ) -> tuple[np.ndarray, np.ndarray]:
    """The inverse of ``distort_normalised`` by Newton-free fixed-point iteration to 1e-12."""
    x, y = xd.copy(), yd.copy()
    for _ in range(200):
        ex, ey = distort_normalised(x, y, dist)
        ex, ey = ex - xd, ey - yd
        x, y = x - ex, y - ey
        if float(np.max(np.abs(ex)) + np.max(np.abs(ey))) < 1e-12:
            break
    return x, y


def pixel_rays(size: tuple[int, int], k: np.ndarray, dist: np.ndarray) -> np.ndarray:
    """Camera-frame rays (H*S, W*S, 3) through the supersampled pixel grid of a distorted camera."""
    w, h = size
    s = SUPERSAMPLE
    off = (np.arange(s) + 0.5) / s - 0.5
    us = (np.arange(w)[:, None] + off[None, :]).ravel()
    vs = (np.arange(h)[:, None] + off[None, :]).ravel()
    uu, vv = np.meshgrid(us, vs)
    pts = np.column_stack([uu.ravel(), vv.ravel()]).astype(np.float64).reshape(-1, 1, 2)
    xd = (pts[:, 0, 0] - k[0, 2]) / k[0, 0]
    yd = (pts[:, 0, 1] - k[1, 2]) / k[1, 1]
    x, y = undistort_normalised(xd, yd, dist)
    rays = np.column_stack([x, y, np.ones(len(x))])
    return rays.reshape(h * s, w * s, 3)


class BoardCamera:
    """Renders ``BoardFloor`` pictures through a camera (K, dist) of ``size`` = (width, height)."""

    def __init__(self, board: BoardFloor, k: np.ndarray, dist: np.ndarray,
                 size: tuple[int, int] = (176, 144), seed: int = 0) -> None:
        self.board = board
        self.k = np.asarray(k, float)
        self.dist = np.asarray(dist, float).reshape(-1)
        self.size = size
        self._rays = pixel_rays(size, self.k, self.dist)
        self._tex, self._x0, self._y0 = board.texture()
        self._rng = np.random.default_rng(seed)
        self._frame = 0

    def render(self, pose: CameraPose, *, uvlc: bool = True, blur_sigma: float = BLUR_SIGMA_PX,
               noise_sigma: float = NOISE_SIGMA) -> np.ndarray:
        """The BGR picture (H, W, 3) of the board from ``pose``."""
        w, h = self.size
        rot = world_from_camera(pose.roll_deg, pose.pitch_deg, pose.yaw_deg)
        d = self._rays @ rot.T
        dz = np.minimum(d[..., 2], -1e-6)
        t = -pose.altitude / dz
        fx = pose.x + t * d[..., 0]
        fy = pose.y + t * d[..., 1]
        # texel i covers [i, i + 1) / px mm from the raster's edge; remap's index i is its centre
        mx = ((fx - self._x0) * TEXTURE_PX_PER_MM - 0.5).astype(np.float32)
        my = ((self._y0 - fy) * TEXTURE_PX_PER_MM - 0.5).astype(np.float32)
        fine = cv2.remap(self._tex, mx, my, cv2.INTER_LINEAR,
                         borderMode=cv2.BORDER_CONSTANT, borderValue=200)
        grey = cv2.resize(fine.astype(np.float32), (w, h), interpolation=cv2.INTER_AREA)
        grey = 30.0 + grey * (200.0 / 255.0)              # print contrast under room light
        if blur_sigma > 0:
            grey = cv2.GaussianBlur(grey, (0, 0), blur_sigma)
        if noise_sigma > 0:
            grey = grey + self._rng.standard_normal(grey.shape) * noise_sigma
        img = cv2.cvtColor(np.clip(grey, 0, 255).astype(np.uint8), cv2.COLOR_GRAY2BGR)
        if uvlc:
            from ardrone_gcs.protocol.uvlc import decode_picture, encode_bgr, to_bgr

            self._frame += 1
            img = to_bgr(decode_picture(encode_bgr(img, self._frame)))
        return img

    def pose_for(self, u: float, v: float, altitude: float, roll_deg: float = 0.0,
                 pitch_deg: float = 0.0, yaw_deg: float = 0.0) -> CameraPose:
        """The pose from which the board's centre is seen near pixel (u, v) (ideal pixel)."""
        return pose_over(self.board, self.k, u, v, altitude, roll_deg, pitch_deg, yaw_deg)


def pose_over(board: BoardFloor, k: np.ndarray, u: float, v: float, altitude: float,
              roll_deg: float = 0.0, pitch_deg: float = 0.0, yaw_deg: float = 0.0) -> CameraPose:
    """The camera pose from which a pinhole ``k`` sees the board's centre at pixel (u, v)."""
    ray = np.array([(u - k[0, 2]) / k[0, 0], (v - k[1, 2]) / k[1, 1], 1.0])
    d = world_from_camera(roll_deg, pitch_deg, yaw_deg) @ ray
    t = altitude / -d[2]
    bx, by = board.centre()
    return CameraPose(bx - t * d[0], by - t * d[1], altitude, yaw_deg, roll_deg, pitch_deg)


def calibration_views(camera: BoardCamera, count: int = 18, seed: int = 1) -> list[CameraPose]:
    """Poses a pilot would take: the board over the whole picture, heights, tilts and turns."""
    return calibration_poses(camera.board, camera.k, camera.size, count, seed)


def calibration_poses(board: BoardFloor, k: np.ndarray, size: tuple[int, int] = (176, 144),
                      count: int = 18, seed: int = 1) -> list[CameraPose]:
    """``calibration_views`` for any camera matrix ``k`` (the simulated drone's, held by hand
    over the scenario's ``board:``): the board in the middle and near each corner and edge,
    380-520 mm away for 25 mm squares (in proportion for others)."""
    rng = np.random.default_rng(seed)
    w, h = size
    spots = [(0.5, 0.5), (0.3, 0.3), (0.7, 0.3), (0.3, 0.7), (0.7, 0.7), (0.5, 0.3), (0.5, 0.7),
             (0.3, 0.5), (0.7, 0.5)]
    poses = []
    for i in range(count):
        fu, fv = spots[i % len(spots)]
        alt = float(rng.uniform(380.0, 520.0)) * board.square_mm / 25.0
        tilt = float(rng.uniform(8.0, 28.0)) if i % 3 else float(rng.uniform(0.0, 6.0))
        az = float(rng.uniform(0.0, 2 * math.pi))
        roll, pitch = tilt * math.cos(az), tilt * math.sin(az)
        yaw = float(rng.uniform(-25.0, 25.0))
        poses.append(pose_over(board, k, fu * (w - 1), fv * (h - 1), alt, roll, pitch, yaw))
    return poses


def floor_view(floor: object, pose: CameraPose, rays: np.ndarray, size: tuple[int, int] = (176, 144),
               *, noise_sigma: float = NOISE_SIGMA, rng: np.random.Generator | None = None
               ) -> np.ndarray:
    """The BGR picture of a ``sim.floor.FloorRenderer`` floor through a lens (``pixel_rays``).

    The same geometry as ``BoardCamera.render``, for the tag floor: what a tag fix sees through
    a distorted camera.
    """
    w, h = size
    rot = world_from_camera(pose.roll_deg, pose.pitch_deg, pose.yaw_deg)
    d = rays @ rot.T
    dz = np.minimum(d[..., 2], -1e-6)
    t = -pose.altitude / dz
    fx = pose.x + t * d[..., 0]
    fy = pose.y + t * d[..., 1]
    s = float(floor.mm_per_px)                       # type: ignore[attr-defined]
    x0, y1 = floor.origin                            # type: ignore[attr-defined]
    mx = ((fx - x0) / s).astype(np.float32)          # raster pixel centres at (x0 + i s)
    my = ((y1 - fy) / s).astype(np.float32)
    fine = cv2.remap(floor.raster, mx, my, cv2.INTER_LINEAR,      # type: ignore[attr-defined]
                     borderMode=cv2.BORDER_CONSTANT, borderValue=floor.background)  # type: ignore[attr-defined]
    img = cv2.resize(fine.astype(np.float32), (w, h), interpolation=cv2.INTER_AREA)
    if noise_sigma > 0:
        gen = rng if rng is not None else np.random.default_rng(0)
        img = img + gen.standard_normal(img.shape) * noise_sigma
    return np.clip(img, 0, 255).astype(np.uint8)

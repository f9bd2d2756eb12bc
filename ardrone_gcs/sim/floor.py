"""The simulator's floor and bottom camera: a textured floor raster with tags, seen through a pinhole.

``FloorRenderer(table, texture, seed)`` builds, once, a world-aligned floor raster (textures
"plain", "wood", "carpet", generated from ``seed``; "photo-brick", "photo-grass", "photo-gravel",
tiled from the CC0 photographs of ``sim/textures``) with every tag of ``table`` drawn at its
position and yaw (a table entry's ``yaw``, or the third item of a mapping's value) by
``vision.draw``, and a Gaussian pyramid of it. ``render(pose)`` gives the 176x144 BGR
picture of the bottom camera at ``pose``: the homography of ``cameramodel`` applied with
``cv2.warpPerspective`` to the pyramid level that matches the picture's ground resolution (so
that the picture is not aliased), then a lighting gain and Gaussian sensor noise. Outside the
raster the floor is plain.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import cv2
import numpy as np

from ardrone_gcs.cameramodel import FX, FY, HEIGHT, WIDTH, CameraPose, floor_to_image_homography
from ardrone_gcs.vision import tagcode
from ardrone_gcs.vision.draw import draw_tag

TEXTURES = ("plain", "wood", "carpet", "photo-brick", "photo-grass", "photo-gravel")
#: BGR of each texture's mean colour (also the floor outside the raster)
BASE_COLOUR: dict[str, tuple[int, int, int]] = {
    "plain": (128, 140, 152),
    "wood": (62, 104, 150),
    "carpet": (112, 104, 98),
    "photo-brick": (70, 90, 150),
    "photo-grass": (70, 130, 95),
    "photo-gravel": (120, 125, 130),
}
#: the photographs (sim/textures/README.md: CC0) and the floor size of one of their pixels
PHOTOS: dict[str, tuple[str, float]] = {
    "photo-brick": ("brick.png", 1.4),
    "photo-grass": ("grass.png", 1.0),
    "photo-gravel": ("gravel.png", 1.0),
}


def _photo(kind: str, shape: tuple[int, int], mm_per_px: float, rng: np.random.Generator) -> np.ndarray:
    """A floor tiled (mirrored, from a random offset) with a photograph, tinted by its colour."""
    from pathlib import Path

    name, photo_mm = PHOTOS[kind]
    path = Path(__file__).resolve().parent / "textures" / name
    grey = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
    if grey is None:
        raise ValueError(f"the floor photograph {path} is missing or unreadable")
    scale = photo_mm / mm_per_px
    grey = cv2.resize(grey, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
    tile = np.vstack([np.hstack([grey, grey[:, ::-1]]), np.hstack([grey[::-1], grey[::-1, ::-1]])])
    h, w = shape
    oy, ox = int(rng.integers(tile.shape[0])), int(rng.integers(tile.shape[1]))
    reps = (h + oy) // tile.shape[0] + 1, (w + ox) // tile.shape[1] + 1
    big = np.tile(tile, reps)[oy:oy + h, ox:ox + w].astype(np.float32)
    big *= np.float32(1.0 / max(float(big.mean()), 1.0))
    return _colour(big, np.array(BASE_COLOUR[kind], np.float32))
DEFAULT_NOISE_SIGMA = 2.0
FLOOR_MARGIN_MM = 2000.0        # floor drawn around the tags' bounding box
FINEST_MM_PER_PX = 2.0
MAX_RASTER_SIDE = 4096


def _tags_of(table: Any) -> dict[int, tuple[float, float]]:
    return {v: (p[0], p[1]) for v, p in _poses_of(table).items()}


def _poses_of(table: Any) -> dict[int, tuple[float, float, float]]:
    """value -> (x, y, yaw_deg) of a TagTable (its ``poses()``) or of a mapping of (x, y[, yaw])."""
    if table is None:
        return {}
    if hasattr(table, "poses"):
        return {int(v): (float(p[0]), float(p[1]), float(p[2])) for v, p in table.poses().items()}
    tags = table.tags if hasattr(table, "tags") else table
    if not isinstance(tags, Mapping):
        raise TypeError("table must be a TagTable or a mapping value -> (x, y) or (x, y, yaw)")
    return {int(v): (float(p[0]), float(p[1]), float(p[2]) if len(p) > 2 else 0.0)
            for v, p in tags.items()}


def _smooth_noise(rng: np.random.Generator, shape: tuple[int, int], cell_px: float,
                  channels: int = 1) -> np.ndarray:
    """Zero-mean, unit-ish band-limited noise with features about ``cell_px`` pixels wide."""
    h, w = shape
    sh, sw = max(2, int(h / cell_px) + 2), max(2, int(w / cell_px) + 2)
    small = rng.standard_normal((sh, sw, channels) if channels > 1 else (sh, sw), dtype=np.float32)
    return cv2.resize(small, (w, h), interpolation=cv2.INTER_CUBIC)


def _colour(shade: np.ndarray, base: np.ndarray) -> np.ndarray:
    """BGR uint8 = shade (h, w) times the base colour, saturated."""
    return cv2.merge([cv2.convertScaleAbs(shade, alpha=float(c)) for c in base])


def _texture(kind: str, shape: tuple[int, int], mm_per_px: float, rng: np.random.Generator) -> np.ndarray:
    h, w = shape
    base = np.array(BASE_COLOUR[kind], np.float32)
    if kind == "plain":
        shade = _smooth_noise(rng, shape, 600 / mm_per_px)
        shade *= np.float32(0.03)
        shade += np.float32(1.0)
        return _colour(shade, base)
    if kind == "wood":
        plank_px = 150.0 / mm_per_px
        rows = np.arange(h, dtype=np.float32)
        plank = np.floor(rows / plank_px).astype(np.int64)
        n_planks = int(plank.max()) + 1
        tone = (1.0 + 0.12 * rng.standard_normal(n_planks)).astype(np.float32)
        phase = rng.uniform(0, 2 * np.pi, n_planks).astype(np.float32)
        grain = _smooth_noise(rng, shape, 250 / mm_per_px)
        grain *= np.float32(6.0)
        grain += (rows * np.float32(mm_per_px / 7.0) + phase[plank])[:, None]
        grain += np.arange(w, dtype=np.float32)[None, :] * np.float32(0.002)
        np.sin(grain, out=grain)
        grain *= np.float32(0.10)
        grain += np.float32(1.0)
        grain *= tone[plank][:, None]
        spots = _smooth_noise(rng, shape, 40 / mm_per_px)
        spots *= np.float32(0.04)
        grain += spots
        seam = (rows % plank_px) < max(1.0, 2.0 / mm_per_px)
        grain[seam, :] *= np.float32(0.55)
        return _colour(grain, base)
    if kind == "carpet":
        fine = rng.standard_normal(shape, dtype=np.float32)
        fine = np.asarray(cv2.GaussianBlur(fine, (0, 0), 0.8), np.float32)  # (typed: a no-op)
        fine *= np.float32(0.18)
        blot = _smooth_noise(rng, shape, 60 / mm_per_px)
        blot *= np.float32(0.07)
        fine += blot
        fine += np.float32(1.0)
        tint = _smooth_noise(rng, shape, 300 / mm_per_px, channels=3)
        tint *= np.float32(0.04)
        tint += np.float32(1.0)
        tint *= base
        tint *= fine[..., None]
        return cv2.convertScaleAbs(tint)
    if kind in PHOTOS:
        return _photo(kind, shape, mm_per_px, rng)
    raise ValueError(f"unknown floor texture {kind!r}; choose one of {', '.join(TEXTURES)}")


#: grey levels of the printed board under room light: paper and toner (as sim.chessboard's
#: pictures: 30 + 200/255 of the print; a stated plausible contrast, no published figure)
PAPER_GREY, TONER_GREY = 230.0, 30.0


def _draw_board(raster: np.ndarray, board: Any, x0: float, y1: float, s: float) -> None:
    """Paint ``board`` (a BoardFloor) into the floor raster whose pixel (i, j) has its centre at
    world (x0 + i s, y1 - j s): 4 x 4 samples a pixel, the sheet covering the floor."""
    bx0, by0, bx1, by1 = board.extent()
    i0, i1 = max(0, int(math.floor((bx0 - x0) / s)) - 1), min(raster.shape[1], int(math.ceil((bx1 - x0) / s)) + 2)
    j0, j1 = max(0, int(math.floor((y1 - by1) / s)) - 1), min(raster.shape[0], int(math.ceil((y1 - by0) / s)) + 2)
    if i1 <= i0 or j1 <= j0:
        return
    n = 4
    off = ((np.arange(n) + 0.5) / n - 0.5) * s
    ii = x0 + np.arange(i0, i1) * s
    jj = y1 - np.arange(j0, j1) * s
    fx = (ii[None, :, None, None] + off[None, None, None, :]) + np.zeros((len(jj), 1, n, 1))
    fy = (jj[:, None, None, None] - off[None, None, :, None]) + np.zeros((1, len(ii), 1, n))
    shade = board.shade(fx, fy)                               # (rows, cols, n, n), NaN off it
    on = np.isfinite(shade)
    grey = np.where(on, TONER_GREY + shade * (PAPER_GREY - TONER_GREY), 0.0).sum(axis=(2, 3))
    cover = on.sum(axis=(2, 3)) / float(n * n)
    patch = raster[j0:j1, i0:i1].astype(np.float64)
    mixed = patch * (1.0 - cover[..., None]) + (grey / float(n * n))[..., None]
    raster[j0:j1, i0:i1] = np.clip(np.rint(mixed), 0, 255).astype(np.uint8)


class FloorRenderer:
    """The floor under the simulated drone and the picture its bottom camera takes."""

    def __init__(self, table: Any = None, texture: str = "plain", seed: int = 0, *,
                 margin_mm: float = FLOOR_MARGIN_MM, board: Any = None) -> None:
        """``board``: a ``sim.chessboard.BoardFloor`` lying on the floor too (the scenario's
        ``board:``, for ``calibrate`` over the link), printed black on white paper."""
        if texture not in TEXTURES:
            raise ValueError(f"unknown floor texture {texture!r}; choose one of {', '.join(TEXTURES)}")
        self.texture = texture
        self.seed = int(seed)
        self.poses = _poses_of(table)           # value -> (x, y, yaw_deg): tags may lie rotated
        self.tags = {v: (p[0], p[1]) for v, p in self.poses.items()}
        self.background = BASE_COLOUR[texture]
        self._rng = np.random.default_rng(self.seed + 1)
        xs = [p[0] for p in self.tags.values()] or [0.0]
        ys = [p[1] for p in self.tags.values()] or [0.0]
        self.board = board
        if board is not None:
            bx0, by0, bx1, by1 = board.extent()
            xs += [bx0, bx1]
            ys += [by0, by1]
        x0, x1 = min(xs) - margin_mm, max(xs) + margin_mm
        y0, y1 = min(ys) - margin_mm, max(ys) + margin_mm
        s = max(FINEST_MM_PER_PX, (x1 - x0) / MAX_RASTER_SIDE, (y1 - y0) / MAX_RASTER_SIDE)
        w, h = int(math.ceil((x1 - x0) / s)) + 1, int(math.ceil((y1 - y0) / s)) + 1
        self.mm_per_px = s
        self.origin = (x0, y1)          # world (X, Y) of raster pixel (0, 0), the top-left one
        raster = _texture(texture, (h, w), s, np.random.default_rng(self.seed))
        for value, (x, y, yaw) in self.poses.items():
            draw_tag(raster, value, ((x - x0) / s, (y1 - y) / s), 1.0 / s, yaw_deg=yaw)
        if board is not None:
            _draw_board(raster, board, x0, y1, s)
        self.raster = raster
        self._levels: list[tuple[np.ndarray, np.ndarray]] = []
        self._bgra: list[tuple[np.ndarray, np.ndarray]] | None = None
        self._writeable = True              # False once shared (``freeze``)
        self.background_bgra = (*self.background, 0)
        level, scale = raster, 1
        while True:
            off = s * (scale - 1) / 2
            m = np.array([[s * scale, 0.0, x0 + off], [0.0, -s * scale, y1 - off], [0.0, 0.0, 1.0]])
            self._levels.append((level, m))
            if min(level.shape[:2]) < 64 or len(self._levels) >= 6:
                break
            level = cv2.pyrDown(level)
            scale *= 2

    def level_for(self, pose: CameraPose) -> int:
        """The pyramid level whose resolution best matches the picture's at ``pose``."""
        tilt = math.cos(math.radians(pose.roll_deg)) * math.cos(math.radians(pose.pitch_deg))
        mm_per_px = max(pose.altitude, 1.0) / (min(FX, FY) * max(tilt, 0.2))
        ratio = mm_per_px / self.mm_per_px
        level = int(math.floor(math.log2(max(ratio, 1.0) / 1.2))) if ratio > 1.2 else 0
        return max(0, min(level, len(self._levels) - 1))

    def level_pick(self, pose: CameraPose) -> tuple[np.ndarray, np.ndarray]:
        """The pyramid level for ``pose`` and its matrix: (X, Y, 1) of the world = M @ (i, j, 1)."""
        return self._levels[self.level_for(pose)]

    def level_pick_bgra(self, pose: CameraPose) -> tuple[np.ndarray, np.ndarray]:
        """``level_pick`` with the level as BGRA (alpha 0): the same samples in 4 channels,
        which ``cv2.remap`` interpolates with its vector code (3 channels: per sample; measured
        0.29-0.33 -> 0.13-0.14 ms a 176x144 picture, tight loop, the same bytes). Built at the
        first call (``bgra_levels``: ~1.3x the raster's memory more)."""
        return self.bgra_levels()[self.level_for(pose)]

    def bgra_levels(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """Every pyramid level as BGRA (alpha 0) with its matrix (built once)."""
        if self._bgra is None:
            levels = []
            for level, m in self._levels:
                bgra = cv2.cvtColor(level, cv2.COLOR_BGR2BGRA)
                bgra[..., 3] = 0
                bgra.flags.writeable = self._writeable
                levels.append((bgra, m))
            self._bgra = levels
        return self._bgra

    def freeze(self) -> None:
        """Make the raster and every level read-only (those built later too): for a floor
        shared between simulated drones (``sim.camera.shared_floor``)."""
        self._writeable = False
        for level, m in self._levels + (self._bgra or []):
            level.flags.writeable = False
            m.flags.writeable = False

    def render(self, pose: CameraPose, *, gain: float = 1.0, noise_sigma: float = DEFAULT_NOISE_SIGMA,
               rng: np.random.Generator | None = None) -> np.ndarray:
        """The bottom camera's BGR picture (144, 176, 3) uint8 at ``pose``, lit by ``gain``, noisy."""
        if pose.altitude <= 0:
            raise ValueError("the camera must be above the floor (altitude > 0)")
        src, m = self._levels[self.level_for(pose)]
        h = floor_to_image_homography(pose) @ m
        img = cv2.warpPerspective(src, h, (WIDTH, HEIGHT), flags=cv2.INTER_LINEAR,
                                  borderMode=cv2.BORDER_CONSTANT, borderValue=self.background)
        if gain == 1.0 and noise_sigma <= 0:
            return img
        if noise_sigma <= 0:
            return cv2.convertScaleAbs(img, alpha=float(gain))
        gen = rng if rng is not None else self._rng
        cv2.setRNGSeed(int(gen.integers(1 << 31)))      # OpenCV's RNG is per thread
        noise = np.empty((HEIGHT, WIDTH * 3), np.float32)           # one channel: randn's scalars
        cv2.randn(noise, 0.0, float(noise_sigma))   # type: ignore[call-overload]  # stub: arrays only
        return cv2.addWeighted(img, float(gain), noise.reshape(img.shape), 1.0, 0.0, dtype=cv2.CV_8U)

    def tag_in_view(self, value: int, pose: CameraPose, *, margin_px: float = 0.0) -> bool:
        """Whether the whole 200 mm square of tag ``value`` is in the picture at ``pose``."""
        from ardrone_gcs.cameramodel import floor_to_pixel

        if value not in self.tags:
            return False
        x, y, yaw = self.poses[value]
        half = tagcode.TAG_SIZE_MM / 2
        c, sn = math.cos(math.radians(yaw)), math.sin(math.radians(yaw))
        for dx, dy in ((-half, -half), (half, -half), (half, half), (-half, half)):
            try:
                u, v = floor_to_pixel(x + dx * c + dy * sn, y - dx * sn + dy * c, pose)
            except ValueError:
                return False
            if not (margin_px - 0.5 <= u <= WIDTH - 0.5 - margin_px and margin_px - 0.5 <= v <= HEIGHT - 0.5 - margin_px):
                return False
        return True

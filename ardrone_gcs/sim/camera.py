"""The simulated drone's two cameras: the bottom one over the tag floor, the front one's scene.

Bottom camera (channel 1): ``sim/floor.py``'s floor seen from the TRUE pose, tilt included,
through the scenario's ``camera:`` (``sim/optics.py``: lens, rolling shutter, motion blur over
the exposure, vignetting, auto-gain lag, white balance, washed-out colour), under slowly
changing light (a gain that wanders by ``lighting``) with sensor noise. ``camera: {ideal:
true}`` gives the first builds' pinhole picture (``FloorRenderer.render``). Front camera (channel 0): a cheap QVGA scene, a 360-degree panorama of walls turned by
the heading and moved by the pitch, enough to stream and to be looked at. Channels 2 and 3
(picture in picture) are served as the bottom and the front picture. ``encode`` turns a BGR
picture into a UVLC datagram with the project's encoder.
"""

from __future__ import annotations

import math
import random
import threading

import cv2
import numpy as np

from ardrone_gcs.cameramodel import CameraPose
from ardrone_gcs.sim.chessboard import BoardFloor
from ardrone_gcs.sim.floor import FloorRenderer
from ardrone_gcs.sim.optics import YCBCR, IDEAL_EFFECTS, CameraEffects, Motion, RealCamera

FRONT_WIDTH, FRONT_HEIGHT = 320, 240
FRONT_PX_PER_DEG = 320 / 93.0           # the front camera's 93 deg horizontal aperture
MIN_CAMERA_ALTITUDE_MM = 40.0           # the bottom camera's height over the floor when landed


_YCBCR = YCBCR                          # (sim/optics.py: BT.601, full range)


def ycbcr(bgr: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``bgr_to_ycbcr`` with OpenCV (8x faster; the same formulas, chroma averaged over 2x2 before
    rounding; a sample may differ by 1 where float32 sums round differently)."""
    h, w = bgr.shape[:2]
    if bgr.ndim != 3 or bgr.shape[2] != 3 or h % 2 or w % 2 or bgr.dtype != np.uint8:
        raise ValueError(f"expected an H x W x 3 uint8 BGR image with even sides, got {bgr.shape}")
    y, cb, cr = cv2.split(cv2.transform(bgr.astype(np.float32), _YCBCR))
    half = (w // 2, h // 2)
    return (cv2.convertScaleAbs(y),                      # >= 0 here: the abs is a no-op
            cv2.convertScaleAbs(cv2.resize(cb, half, interpolation=cv2.INTER_AREA)),
            cv2.convertScaleAbs(cv2.resize(cr, half, interpolation=cv2.INTER_AREA)))


def encode(bgr: np.ndarray, frame_number: int, python_ardrone: bool = False) -> bytes:
    """One UVLC picture datagram (the project's encoder, spec 5.14; ``python_ardrone``: AC
    levels capped at +-127 as python-ardrone's decoder needs)."""
    return encode_planes(*ycbcr(bgr), frame_number, python_ardrone)


def encode_planes(y: np.ndarray, cb: np.ndarray, cr: np.ndarray, frame_number: int,
                  python_ardrone: bool = False) -> bytes:
    """``encode`` of a picture already in Y, Cb, Cr planes (``BottomCamera.picture``)."""
    from ardrone_gcs.protocol.uvlc import encode_picture

    if python_ardrone:
        return encode_picture(y, cb, cr, frame_number, max_level=127)
    return encode_picture(y, cb, cr, frame_number)


class Lighting:
    """A slowly wandering light gain around 1, the same for a seed."""

    def __init__(self, amplitude: float, rng: random.Random) -> None:
        self.amplitude = amplitude
        self._phase = (rng.uniform(0, 2 * math.pi), rng.uniform(0, 2 * math.pi))

    def gain(self, now: float) -> float:
        """The light gain at time ``now``."""
        a, (p1, p2) = self.amplitude, self._phase
        return 1.0 + a * (0.7 * math.sin(2 * math.pi * now / 23.0 + p1)
                          + 0.3 * math.sin(2 * math.pi * now / 7.3 + p2))


#: the last floor built (key, renderer): a scenario suite flies mission after mission over the
#: same table, texture and seed in one process (``benchmarks/missions.py``: 10 a plan), and the
#: floor, a pure function of them, took 0.2-0.4 s of CPU each time (the demo table: 3,501 px a
#: side); one kept (~115 MB with its pyramid and BGRA levels), its arrays made read-only
_SHARED: list[tuple[tuple[object, ...], FloorRenderer]] = []
_SHARED_LOCK = threading.Lock()


def shared_floor(tags: dict[int, tuple[float, ...]], texture: str, seed: int,
                 board: BoardFloor | None = None) -> FloorRenderer:
    """``FloorRenderer(tags, texture, seed, board=board)``, the one built last when it was
    built from the same arguments (a camera passes its own noise generator to ``render``, so
    the renderer's own is never drawn from here: sharing it changes no picture)."""
    key = (tuple(sorted((int(v), tuple(float(c) for c in p)) for v, p in tags.items())),
           texture, int(seed), board)
    with _SHARED_LOCK:
        if _SHARED and _SHARED[0][0] == key:
            return _SHARED[0][1]
        floor = FloorRenderer(tags, texture, seed, board=board)
        floor.freeze()
        _SHARED[:] = [(key, floor)]
        return floor


class BottomCamera:
    """The 176x144 bottom camera over the scenario's floor and tags."""

    def __init__(self, tags: dict[int, tuple[float, ...]], texture: str, seed: int,
                 noise_sigma: float, effects: CameraEffects | None = None,
                 board: BoardFloor | None = None) -> None:
        self.tags = dict(tags)
        self.board = board                  # the scenario's chessboard on the floor, if any
        self.effects = effects if effects is not None else CameraEffects()
        self._ideal = self.effects == IDEAL_EFFECTS
        self._real = None if self._ideal else RealCamera(self.effects, seed)
        self.texture = texture
        self.seed = seed
        self.noise_sigma = noise_sigma
        self._renderer: FloorRenderer | None = None
        self._build = threading.Lock()     # the server builds the floor in a helper thread
        self._rng = np.random.default_rng(seed + 7)

    def prepare(self) -> None:
        """Build the floor raster now (about a second for the demo table) and draw the real
        camera's noise banks (~12 ms) rather than at the first picture."""
        self._floor()
        if self._real is not None:
            self._real.noise_banks()

    def _floor(self) -> FloorRenderer:
        with self._build:
            if self._renderer is None:
                self._renderer = shared_floor(self.tags, self.texture, self.seed, self.board)
                if self._real is not None:
                    self._renderer.bgra_levels()       # the real camera's remap source
            return self._renderer

    def render(self, pose: CameraPose, gain: float, motion: Motion | None = None,
               now: float | None = None) -> np.ndarray:
        """The BGR picture (144, 176, 3) seen from ``pose`` moving by ``motion`` (altitude
        floored at 40 mm)."""
        if pose.altitude < MIN_CAMERA_ALTITUDE_MM:
            pose = CameraPose(pose.x, pose.y, MIN_CAMERA_ALTITUDE_MM, pose.yaw_deg,
                              pose.roll_deg, pose.pitch_deg)
        floor = self._floor()
        if self._real is not None:
            return self._real.render(floor, pose, motion or Motion(), light=gain,
                                     noise_sigma=self.noise_sigma, rng=self._rng, now=now)
        return floor.render(pose, gain=gain, noise_sigma=self.noise_sigma, rng=self._rng)

    def picture(self, pose: CameraPose, gain: float, motion: Motion | None = None,
                now: float | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The picture ``render`` takes, as the encoder gets it: Y, Cb, Cr planes. The real
        camera gives them straight from its sensor (``RealCamera.render_ycbcr``: no 8-bit BGR
        picture in between); the ideal camera converts its BGR picture (``ycbcr``)."""
        if self._real is None:
            return ycbcr(self.render(pose, gain, motion, now))
        if pose.altitude < MIN_CAMERA_ALTITUDE_MM:
            pose = CameraPose(pose.x, pose.y, MIN_CAMERA_ALTITUDE_MM, pose.yaw_deg,
                              pose.roll_deg, pose.pitch_deg)
        return self._real.render_ycbcr(self._floor(), pose, motion or Motion(), light=gain,
                                       noise_sigma=self.noise_sigma, rng=self._rng, now=now)


class FrontCamera:
    """The 320x240 front camera: a panorama of coloured walls, turned by the heading."""

    def __init__(self, seed: int, noise_sigma: float) -> None:
        rng = np.random.default_rng(seed + 11)
        width = int(round(360 * FRONT_PX_PER_DEG))
        sky = np.linspace(235, 170, FRONT_HEIGHT // 2, dtype=np.float32)
        ground = np.linspace(120, 60, FRONT_HEIGHT - FRONT_HEIGHT // 2, dtype=np.float32)
        column = np.concatenate([sky, ground])
        pano = np.repeat(column[:, None, None], width, axis=1).repeat(3, axis=2)
        x = 0
        while x < width:               # boxes and posts standing on the horizon
            w = int(rng.integers(20, 90))
            h = int(rng.integers(30, 100))
            colour = rng.integers(30, 230, size=3).astype(np.float32)
            top = FRONT_HEIGHT // 2 - h
            pano[top:FRONT_HEIGHT // 2 + 10, x:min(width, x + w)] = colour
            x += w + int(rng.integers(10, 80))
        self._pano = np.clip(pano, 0, 255).astype(np.uint8)
        self.noise_sigma = noise_sigma
        self._rng = rng

    def render(self, yaw_deg: float, pitch_deg: float, gain: float) -> np.ndarray:
        """The BGR picture (240, 320, 3) for a heading and a pitch (nose down = scene up)."""
        width = self._pano.shape[1]
        start = int(round((yaw_deg % 360.0) * FRONT_PX_PER_DEG))
        cols = (np.arange(FRONT_WIDTH) + start - FRONT_WIDTH // 2) % width
        shift = int(round(-pitch_deg * FRONT_PX_PER_DEG))
        rows = np.clip(np.arange(FRONT_HEIGHT) + shift, 0, FRONT_HEIGHT - 1)
        img = self._pano[rows][:, cols].astype(np.float32)
        img *= np.float32(gain)
        if self.noise_sigma > 0:
            img += self._rng.standard_normal(img.shape, dtype=np.float32) * np.float32(self.noise_sigma)
        return np.clip(img, 0, 255).astype(np.uint8)

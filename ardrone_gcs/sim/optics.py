"""The bottom camera as a real one takes pictures: lens, rolling shutter, exposure, sensor, ISP.

``CameraEffects`` is the scenario's ``camera:`` section; ``RealCamera`` renders a picture of a
``FloorRenderer`` floor from a pose *and its motion* (velocity, yaw rate, tilt rates):

1. geometry, per output pixel: the lens (``cameramodel.CameraModel``, OpenCV's radial-tangential
   model) turns the distorted pixel into a ray; the rolling shutter gives each row its own time
   (rows read top to bottom over ``rolling_shutter_ms``); the exposure (``exposure_ms``) is
   integrated by averaging sub-exposures spread over it (as many as the motion needs for about
   one pixel of blur each), so translation and rotation both blur; each ray meets the floor at
   the pose of its instant (the pose moves linearly over the few ms of one picture);
2. light and sensor: the scene light (``Lighting``), the drone's own shadow edge and a lamp's
   glare spot (``shadow``, ``glare``), vignetting (cos^4 fall-off, ``vignetting`` = fraction
   lost in the corners), the auto-gain that follows the picture's mean with a lag
   (``gain_lag_s``), a white-balance error (per-channel gains, ``white_balance_error``), washed-out
   colour (``saturation``, ``washed_out``: lifted blacks, lost contrast), Gaussian sensor noise.

Sources: none of these constants is published for the AR.Drone 1.0's bottom camera (its
specification gives only 176x144, 64 deg diagonal, 60 fps: seed appendix A). Each default is
a stated plausible value (see docs/simulator-fidelity.md) and a scenario key; the 60 fps rate
bounds exposure and readout to under 16.7 ms, hence the defaults below it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import cv2
import numpy as np

from ardrone_gcs.cameramodel import NOMINAL, CameraModel, CameraPose, floor_to_pixel, world_from_camera

#: frame period of the bottom camera's sensor (60 fps: seed appendix A, Parrot specification)
SENSOR_FRAME_S = 1.0 / 60.0
MAX_SUBFRAMES = 12
#: the floor map's grid step (px): computed exactly every 2nd pixel of every 2nd row, bilinear
#: in between; measured over 40 poses with motion, <= 0.0005 px from the per-pixel map (240
#: noise-free pictures: at most 1 grey level of difference, 0.6 % of the samples, PSNR 70 dB;
#: step 4: 0.018 px, step 8: 0.077 px); a simulator device, not a camera constant
MAP_STEP = 2
#: unit Gaussian samples in each of the two banks drawn once per camera (2 x 2 MB of float32,
#: ~7 pictures' worth each): each picture's sensor noise is the sum of a window of each bank at
#: random offsets, scaled to the scenario's sigma (a simulator device, not a camera constant:
#: see ``RealCamera._noise``)
NOISE_BANK = 1 << 19
AUTO_GAIN_TARGET = 118.0          # grey level the auto-gain aims the mean at (no source)


@dataclass(frozen=True, slots=True)
class CameraEffects:
    """The ``camera:`` section of a scenario (each a stated plausible value, no source)."""

    k1: float = NOMINAL.k1            # lens (cameramodel.NOMINAL: no published 1.0 calibration)
    k2: float = NOMINAL.k2
    p1: float = NOMINAL.p1
    p2: float = NOMINAL.p2
    k3: float = NOMINAL.k3
    exposure_ms: float = 8.0          # < 16.7 ms (60 fps); indoor light: about half the period
    rolling_shutter_ms: float = 10.0  # top-to-bottom readout, < 16.7 ms
    vignetting: float = 0.25          # light lost in the corners (cos^4 alone: 48 %, ISP-corrected)
    gain_lag_s: float = 0.4           # auto-gain time constant
    white_balance_error: float = 0.06  # sigma of the blue and red gains around 1
    saturation: float = 0.75          # colour kept (1 = the floor's own colour)
    washed_out: float = 0.10          # blacks lifted to this fraction of white, contrast lost alike
    shadow: float = 0.0               # depth of the drone's shadow edge across the picture (0 = none)
    shadow_angle_deg: float = 30.0
    shadow_offset_px: float = 0.0     # signed distance of the edge from the picture centre
    glare: float = 0.0                # peak of a lamp's glare spot (fraction of white)
    glare_radius_px: float = 18.0
    glare_u: float = 110.0
    glare_v: float = 60.0
    #: the lamp of the glare spot on the ceiling, in the floor's frame (mm): the spot is its
    #: specular reflection, seen where the ray from the camera to the lamp's mirror image
    #: (x, y, -ceiling_mm) meets the floor (the mirror law), so it moves over the picture as
    #: the drone flies; NaN (the default): the spot stays at (glare_u, glare_v) of the picture
    glare_lamp_x_mm: float = math.nan
    glare_lamp_y_mm: float = math.nan
    ceiling_mm: float = 2700.0        # the lamp's height over the floor (no source: a room's)

    @property
    def lens(self) -> CameraModel:
        """The simulated camera's lens and intrinsics."""
        return replace(NOMINAL, k1=self.k1, k2=self.k2, p1=self.p1, p2=self.p2, k3=self.k3)


#: the first builds' camera: a pinhole, instantaneous, no ISP (``camera: {ideal: true}``)
IDEAL_EFFECTS = CameraEffects(k1=0.0, k2=0.0, p1=0.0, p2=0.0, k3=0.0, exposure_ms=0.0,
                              rolling_shutter_ms=0.0, vignetting=0.0, gain_lag_s=0.0,
                              white_balance_error=0.0, saturation=1.0, washed_out=0.0)


@dataclass(frozen=True, slots=True)
class Motion:
    """How the pose moves during one picture: world mm/s, deg/s (yaw clockwise)."""

    vx: float = 0.0
    vy: float = 0.0
    vz: float = 0.0
    yaw_rate_deg_s: float = 0.0
    roll_rate_deg_s: float = 0.0
    pitch_rate_deg_s: float = 0.0


def lamp_spot(pose: CameraPose, lamp_x: float, lamp_y: float, ceiling_mm: float,
              lens: CameraModel) -> tuple[float, float] | None:
    """The pixel where a ceiling lamp at (lamp_x, lamp_y) of the floor (mm) is seen reflected:
    the floor point on the ray from the camera to the lamp's mirror image (x, y, -ceiling) (the
    mirror law); None when that point is not in front of the camera."""
    t = pose.altitude / (pose.altitude + ceiling_mm)   # camera -> mirror image, at the floor
    try:
        return floor_to_pixel(pose.x + t * (lamp_x - pose.x), pose.y + t * (lamp_y - pose.y), pose, lens)
    except ValueError:
        return None


_HALF_SQRT2 = math.sqrt(0.5)        # the sum of two unit normals scaled to unit variance
_U32 = 0xFFFFFFFF
_WHITE4, _BLACK4 = (255.0,) * 4, (0.0,) * 4      # cv2 scalars: every channel


def bounded_pair(next_uint32: Any, state: Any, lock: Any, high: int) -> tuple[int, int]:
    """Two integers in [0, high) (1 <= high <= 2**32), exactly as ``Generator.integers(0, high,
    size=2)`` draws them: numpy's bounded fill for a range below 2**32 takes each value from
    the bit generator's 32-bit draws by Lemire's method (a draw times ``high``, its high 32
    bits; a draw whose low 32 bits fall under (2**32 - high) mod high is drawn again), and a
    range of one value draws nothing. ``next_uint32`` and ``state`` are the bit generator's
    ctypes interface (``BitGenerator.ctypes``), ``lock`` its lock. The same values and the
    generator left in the same state (tests/sim/test_noise_offsets.py, rejection-heavy ranges
    and other draws in between included). Why: the Generator method costs ~9 us hot and 60-70
    us in a lockstep flight, where its layers of Python and Cython fall out of the caches
    between pictures (measured: a 16 MB pass between calls); this ~2.5 us hot, ~6 us cold."""
    if high == 1:
        return 0, 0
    out = []
    with lock:
        for _ in range(2):
            m = next_uint32(state) * high
            low = m & _U32
            if low < high:
                threshold = (_U32 - (high - 1)) % high
                while low < threshold:
                    m = next_uint32(state) * high
                    low = m & _U32
            out.append(m >> 32)
    return out[0], out[1]

#: BGR -> full-range BT.601 Y, Cb, Cr (the rows of ``protocol.uvlc.color.bgr_to_ycbcr``'s
#: formulas: Y = 0.299 R + 0.587 G + 0.114 B, Cb = (B - Y) / 1.772 + 128, Cr = (R - Y) / 1.402 + 128)
YCBCR = np.array([[0.114, 0.587, 0.299, 0.0],
                  [(1 - 0.114) / 1.772, -0.587 / 1.772, -0.299 / 1.772, 128.0],
                  [-0.114 / 1.402, -0.587 / 1.402, (1 - 0.299) / 1.402, 128.0]], np.float32)
_CB_ROW, _CR_ROW = (np.ascontiguousarray(YCBCR[i:i + 1]) for i in (1, 2))


def _planes(bgr: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Y (h, w) and Cb, Cr (h/2, w/2) uint8 of a float32 BGR picture in 0..255: Y from each
    pixel, the chroma from each 2x2 block's mean colour (the conversion is affine, so this is
    the mean of the four pixels' chroma, as ``camera.ycbcr`` averages it), each rounded once.
    (The 2x2 mean is a bilinear resize to half size, whose samples fall midway between pixels:
    weights 1/4, ~4x faster than INTER_AREA here; one single-row transform per chroma plane,
    faster than one 2- or 3-row transform and a split: measured, tight loop.)"""
    h, w = bgr.shape[:2]
    # (cvtColor's float BGR -> grey is Y's row, 0.114 B + 0.587 G + 0.299 R: the same float32
    # values as cv2.transform with it, measured equal, ~3x faster)
    y = cv2.convertScaleAbs(cv2.cvtColor(bgr, cv2.COLOR_BGR2GRAY))   # >= 0: the abs is a no-op
    half = cv2.resize(bgr, (w // 2, h // 2), interpolation=cv2.INTER_LINEAR)
    return (y, cv2.convertScaleAbs(cv2.transform(half, _CB_ROW)),
            cv2.convertScaleAbs(cv2.transform(half, _CR_ROW)))


def _world_from_camera_rows(roll_deg: float, pitch_deg: float, yaw_deg: float
                            ) -> tuple[tuple[float, float, float], ...]:
    """``cameramodel.world_from_camera`` as three rows of Python floats: W_N Rz Ry Rx B_C, the
    0 / +-1 factors W_N (rows 0, 1 swapped, row 2 negated) and B_C (columns R[:, 1], -R[:, 0],
    R[:, 2]) applied by hand (the same rotation; a float rounding apart from numpy's products)."""
    phi, theta, psi = math.radians(roll_deg), math.radians(pitch_deg), math.radians(yaw_deg)
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    r00, r01, r02 = cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf
    r10, r11, r12 = sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf
    r20, r21, r22 = -st, ct * sf, ct * cf
    return ((r11, -r10, r12), (r01, -r00, r02), (-r21, r20, -r22))


def _pose_at(pose: CameraPose, motion: Motion, dt: float) -> CameraPose:
    return CameraPose(pose.x + motion.vx * dt, pose.y + motion.vy * dt,
                      max(1.0, pose.altitude + motion.vz * dt),
                      pose.yaw_deg + motion.yaw_rate_deg_s * dt,
                      pose.roll_deg + motion.roll_rate_deg_s * dt,
                      pose.pitch_deg + motion.pitch_rate_deg_s * dt)


class RealCamera:
    """Renders a floor through a lens, a rolling shutter, an exposure and a sensor (stateful:
    the auto-gain remembers the previous pictures)."""

    def __init__(self, effects: CameraEffects, seed: int = 0) -> None:
        self.effects = effects
        self.lens = effects.lens
        lens = self.lens
        h, w = lens.height, lens.width
        u, v = np.meshgrid(np.arange(w, dtype=float), np.arange(h, dtype=float))
        rays = lens.pixels_to_rays(np.column_stack([u.ravel(), v.ravel()]))
        # the floor map is computed on a grid of every MAP_STEP-th pixel reaching MAP_STEP
        # beyond the picture (cv2.resize's pixel centres: no edge is extrapolated), then
        # interpolated to every pixel (``_map``)
        gw, gh = (w + 2 * MAP_STEP) // MAP_STEP, (h + 2 * MAP_STEP) // MAP_STEP
        gu, gv = np.meshgrid((np.arange(gw) + 0.5) * MAP_STEP - 0.5 - MAP_STEP,
                             (np.arange(gh) + 0.5) * MAP_STEP - 0.5 - MAP_STEP)
        grid_rays = lens.pixels_to_rays(np.column_stack([gu.ravel(), gv.ravel()]))
        self._grid = (gh, gw)
        self._rays_t = np.ascontiguousarray(grid_rays.T.astype(np.float32))   # (3, gh*gw)
        # row time within the readout: -0.5 .. +0.5 of it, top row first
        row_frac = (gv.ravel() / max(h - 1, 1)) - 0.5
        self._row_t = (row_frac * effects.rolling_shutter_ms / 1000.0).astype(np.float32)
        # (r, t r, t^2 r) of every grid ray r at its row time t: the floor map's numerators and
        # denominator are linear in them (``_map``)
        rays64, t64 = grid_rays.T, row_frac * effects.rolling_shutter_ms / 1000.0
        self._features = np.ascontiguousarray(
            np.vstack([rays64, t64 * rays64, t64 * t64 * rays64]).astype(np.float32))  # (9, n)
        xn, yn = rays[:, 0].reshape(h, w), rays[:, 1].reshape(h, w)
        cos4 = (1.0 / (1.0 + xn * xn + yn * yn)) ** 2
        corner = cos4.min()
        fall = (1.0 - cos4) / max(1.0 - corner, 1e-9)
        self._vignette = (1.0 - effects.vignetting * fall).astype(np.float32)
        rng = np.random.default_rng(seed + 101)
        e = effects.white_balance_error
        wb = np.array([1.0 + e * rng.standard_normal(), 1.0, 1.0 + e * rng.standard_normal()])
        self._wb = np.clip(wb, 0.5, 1.5).astype(np.float32)         # B, G, R
        field = self._shading_map(h, w) * self._vignette
        self._field3 = np.repeat(field[..., None], 3, axis=2).astype(np.float32)
        self._lamp = effects.glare > 0 and not (math.isnan(effects.glare_lamp_x_mm)
                                                or math.isnan(effects.glare_lamp_y_mm))
        self._glare_at: tuple[float, float] | None = None
        glare = None if self._lamp else self._glare(h, w, effects.glare_u, effects.glare_v)
        self._glare_map = None if glare is None else np.repeat(glare[..., None], 3, axis=2)
        self._gain = 1.0
        self._last_t: float | None = None
        self._noise_rng = np.random.default_rng(seed + 103)   # when render() is given no rng
        self._noise_seed = seed + 107
        self._banks: np.ndarray | None = None       # (2, NOISE_BANK) unit normals, drawn at first use
        sat, wash = effects.saturation, effects.washed_out
        mix = sat * np.eye(3) + (1.0 - sat) / 3.0 * np.ones((3, 3))
        self._mix = (1.0 - wash) * mix              # the colour map but for the gains
        self._lift = np.full(3, 255.0 * wash)
        self._affine = np.empty((3, 4), np.float32)  # the colour map, its last column the lift
        self._affine[:, 3] = self._lift
        self._inverse: tuple[object, list[list[float]]] | None = None   # (level matrix, inverse)
        #: the sensor's float32 BGR (``_colour`` writes it in place, picture after picture: the
        #: same floats, ~600 kB a picture fewer fresh arrays) and the noise's buffer
        self._sensor = np.empty((h, w, 3), np.float32)
        self._noise_out: np.ndarray | None = None
        self._bits: tuple[object, tuple[Any, Any, Any] | None] | None = None  # (_offsets)
        self.subframes_last = 0

    def _shading_map(self, h: int, w: int) -> np.ndarray:
        """Multiplicative shadow and additive glare, in picture coordinates (attached to the drone)."""
        e = self.effects
        u, v = np.meshgrid(np.arange(w, dtype=np.float32), np.arange(h, dtype=np.float32))
        shade = np.ones((h, w), np.float32)
        if e.shadow > 0:
            a = math.radians(e.shadow_angle_deg)
            d = (u - (w - 1) / 2) * math.cos(a) + (v - (h - 1) / 2) * math.sin(a) - e.shadow_offset_px
            shade *= 1.0 - e.shadow * (1.0 / (1.0 + np.exp(np.clip(-d / 1.5, -50, 50))))  # penumbra
        return shade

    def _glare(self, h: int, w: int, gu: float, gv: float) -> np.ndarray | None:
        e = self.effects
        if e.glare <= 0:
            return None
        u, v = np.meshgrid(np.arange(w, dtype=np.float32), np.arange(h, dtype=np.float32))
        r2 = (u - gu) ** 2 + (v - gv) ** 2
        return (255.0 * e.glare * np.exp(-r2 / (2 * e.glare_radius_px ** 2))).astype(np.float32)

    def glare_spot(self, pose: CameraPose) -> tuple[float, float] | None:
        """Where the ceiling lamp's glare spot is centred in the picture from ``pose`` (px),
        or None when it is not in front of the camera (``glare_lamp_x_mm``)."""
        e = self.effects
        return lamp_spot(pose, e.glare_lamp_x_mm, e.glare_lamp_y_mm, e.ceiling_mm, self.lens)

    def _place_glare(self, pose: CameraPose) -> None:
        """The glare map for this picture's pose (a lamp on the ceiling: the spot moves)."""
        at = self.glare_spot(pose)
        if at == self._glare_at:
            return
        self._glare_at = at
        h, w = self.lens.height, self.lens.width
        far = 4.0 * self.effects.glare_radius_px
        if at is None or not (-far < at[0] < w + far and -far < at[1] < h + far):
            self._glare_map = None
            return
        glare = self._glare(h, w, at[0], at[1])
        self._glare_map = None if glare is None else np.repeat(glare[..., None], 3, axis=2)

    def blur_px(self, pose: CameraPose, motion: Motion) -> float:
        """Longest image motion (px) over the exposure: translation, yaw and tilt rates."""
        lens = self.lens
        f = max(lens.fx, lens.fy)
        t = self.effects.exposure_ms / 1000.0
        speed = math.hypot(motion.vx, motion.vy) / max(pose.altitude, 1.0) * f
        r = math.hypot(lens.width, lens.height) / 2
        rot = math.radians(abs(motion.yaw_rate_deg_s)) * r
        tilt = math.radians(math.hypot(motion.roll_rate_deg_s, motion.pitch_rate_deg_s)) * f
        return (speed + rot + tilt) * t

    def _exposure(self, floor: object, pose: CameraPose, motion: Motion) -> np.ndarray:
        """The floor's light over the exposure, before the sensor: (h, w, 3) BGR, uint8 for
        one sub-exposure, else their float32 mean."""
        lens, e = self.lens, self.effects
        h, w = lens.height, lens.width
        src, m = floor.level_pick_bgra(pose)                # type: ignore[attr-defined]
        if self._inverse is None or self._inverse[0] is not m:     # the level changed
            self._inverse = (m, [[float(c) for c in row] for row in np.linalg.inv(m)])
        inv = self._inverse[1]                              # world (X, Y) -> level pixel
        n = 1
        if e.exposure_ms > 0:
            n = int(min(MAX_SUBFRAMES, max(1, math.ceil(self.blur_px(pose, motion) / 1.0))))
        self.subframes_last = n
        acc: np.ndarray | None = None
        for k in range(n):
            s = ((k + 0.5) / n - 0.5) * e.exposure_ms / 1000.0 if n > 1 else 0.0
            mapx, mapy = self._map(pose, motion, s, inv)
            # (BGRA: remap's vector code, the same B, G, R samples; then back to BGR)
            img = cv2.cvtColor(cv2.remap(src, mapx, mapy, cv2.INTER_LINEAR,
                                         borderMode=cv2.BORDER_CONSTANT,
                                         borderValue=floor.background_bgra),  # type: ignore[attr-defined]
                               cv2.COLOR_BGRA2BGR)
            if n == 1:
                acc = img
            elif acc is None:
                acc = img.astype(np.float32)
            else:
                acc += img
        assert acc is not None
        if n > 1:
            acc *= np.float32(1.0 / n)
        return acc

    def render(self, floor: object, pose: CameraPose, motion: Motion = Motion(), *,
               light: float = 1.0, noise_sigma: float = 2.0, rng: np.random.Generator | None = None,
               now: float | None = None) -> np.ndarray:
        """The BGR picture (h, w, 3) uint8 of ``floor`` (a ``FloorRenderer``) at ``pose``."""
        if self._lamp:
            self._place_glare(pose)
        img = self._colour(self._exposure(floor, pose, motion), light, now)
        if noise_sigma <= 0:
            return cv2.convertScaleAbs(np.maximum(img, 0.0))
        noise = self._noise(rng if rng is not None else self._noise_rng, img.shape)
        return cv2.addWeighted(img, 1.0, noise, float(noise_sigma) * _HALF_SQRT2, 0.0,
                               dtype=cv2.CV_8U)

    def render_ycbcr(self, floor: object, pose: CameraPose, motion: Motion = Motion(), *,
                     light: float = 1.0, noise_sigma: float = 2.0,
                     rng: np.random.Generator | None = None, now: float | None = None
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The picture as the drone's ISP gives it to the encoder: Y (h, w), Cb and Cr
        (h/2, w/2), uint8, full-range BT.601 (``protocol.uvlc.color``'s formulas, chroma the
        mean of each 2x2 block), from the same exposure, colour map and noise as ``render``.

        The one difference from ``ycbcr(render(...))``: no 8-bit BGR picture in between. The
        sensor's samples are clipped to 0..255 as before (saturated whites and colours as in
        the BGR picture) but not rounded to whole grey levels before the conversion, so each
        plane is rounded once (the BGR picture was a simulator artefact: the drone's ISP gives
        YCbCr to its encoder). Measured against ``ycbcr(render())`` on the same noise: see
        docs/simulator-fidelity.md (session 7).
        """
        if self._lamp:
            self._place_glare(pose)
        img = self._colour(self._exposure(floor, pose, motion), light, now)
        if noise_sigma > 0:
            # (each bank's window added straight into the sensor samples: no noise picture in
            # between, one 300 kB buffer fewer a picture; the same draws as ``_noise``, the sum
            # rounded in another order: see ``_noise_windows``)
            a, b = self._noise_windows(rng if rng is not None else self._noise_rng, img.shape)
            k = float(noise_sigma) * _HALF_SQRT2
            cv2.scaleAdd(a, k, img, dst=img)
            cv2.scaleAdd(b, k, img, dst=img)
        # the BGR picture's 0..255, each channel (cv2.min / cv2.max with a 4-value scalar: every
        # channel; the same floats as np.clip, whose Python layers cost more than its pass)
        cv2.min(img, _WHITE4, dst=img)
        cv2.max(img, _BLACK4, dst=img)
        return _planes(img)

    def _map(self, pose: CameraPose, motion: Motion, s: float, inv: list[list[float]]
             ) -> tuple[np.ndarray, np.ndarray]:
        """``_map_reference``'s maps with fewer, larger steps (the same model, the same grid and
        interpolation; measured within 0.0005 px of it, one float32 rounding of a level pixel).

        Along a ray d = d0 + t d1 (t its row's time), with the camera at height pz = z0 + vz t
        over level pixel (c0 + a t, c1 + b t), the floor point's level column is
        c0 + (a t d_z - pz d_x) / d_z, and the row alike: numerators and denominator are linear
        in the ray's features (r, t r, t^2 r), held per grid ray (``_features``). So one 3 x 9
        matrix, built on Python floats from the pose and the motion, meets them in one product,
        then one division and one offset give both grid maps, and one resize of the two grids
        stacked gives both fine maps (a 2x bilinear resize: each kept row blends rows of its own
        grid only, so the stacked resize gives the same floats as two). Where a ray would run
        within 1e-3 of horizontal (only at tilts beyond ~58 deg) ``_map_reference`` runs instead:
        it clamps such rays. Cost: ~10 array calls instead of ~30 (measured: session 8).
        """
        e_rs = self.effects.rolling_shutter_ms
        moving = e_rs > 0 and any((motion.vx, motion.vy, motion.vz, motion.yaw_rate_deg_s,
                                   motion.roll_rate_deg_s, motion.pitch_rate_deg_s))
        roll_rate, pitch_rate, yaw_rate = (motion.roll_rate_deg_s, motion.pitch_rate_deg_s,
                                           motion.yaw_rate_deg_s)
        # (the products written out term by term: the same float operations in the same order
        # as the 3-element comprehensions they replace, ~15 us less Python a picture)
        (r00, r01, r02), (r10, r11, r12), (az0, az1, az2) = _world_from_camera_rows(
            pose.roll_deg + roll_rate * s, pose.pitch_deg + pitch_rate * s,
            pose.yaw_deg + yaw_rate * s)
        (i00, i01, i02), (i10, i11, i12) = inv[0], inv[1]
        ax0, ax1, ax2 = i00 * r00 + i01 * r10, i00 * r01 + i01 * r11, i00 * r02 + i01 * r12
        ay0, ay1, ay2 = i10 * r00 + i11 * r10, i10 * r01 + i11 * r11, i10 * r02 + i11 * r12
        x0, y0 = pose.x + motion.vx * s, pose.y + motion.vy * s
        z0 = max(1.0, pose.altitude + motion.vz * s)
        c0 = i00 * x0 + i01 * y0 + i02                          # the level pixel under the camera
        c1 = i10 * x0 + i11 * y0 + i12
        if moving:
            eps = 1e-3
            (s00, s01, s02), (s10, s11, s12), (s20, s21, s22) = _world_from_camera_rows(
                pose.roll_deg + roll_rate * (s + eps), pose.pitch_deg + pitch_rate * (s + eps),
                pose.yaw_deg + yaw_rate * (s + eps))
            q00, q01, q02 = (s00 - r00) / eps, (s01 - r01) / eps, (s02 - r02) / eps   # the rate
            q10, q11, q12 = (s10 - r10) / eps, (s11 - r11) / eps, (s12 - r12) / eps
            bz0, bz1, bz2 = (s20 - az0) / eps, (s21 - az1) / eps, (s22 - az2) / eps
            bx0, bx1, bx2 = i00 * q00 + i01 * q10, i00 * q01 + i01 * q11, i00 * q02 + i01 * q12
            by0, by1, by2 = i10 * q00 + i11 * q10, i10 * q01 + i11 * q11, i10 * q02 + i11 * q12
            a, b, vz = (i00 * motion.vx + i01 * motion.vy, i10 * motion.vx + i11 * motion.vy,
                        motion.vz)
            w = np.array([[-z0 * ax0, -z0 * ax1, -z0 * ax2,
                           a * az0 - z0 * bx0 - vz * ax0, a * az1 - z0 * bx1 - vz * ax1,
                           a * az2 - z0 * bx2 - vz * ax2,
                           a * bz0 - vz * bx0, a * bz1 - vz * bx1, a * bz2 - vz * bx2],
                          [-z0 * ay0, -z0 * ay1, -z0 * ay2,
                           b * az0 - z0 * by0 - vz * ay0, b * az1 - z0 * by1 - vz * ay1,
                           b * az2 - z0 * by2 - vz * ay2,
                           b * bz0 - vz * by0, b * bz1 - vz * by1, b * bz2 - vz * by2],
                          [az0, az1, az2, bz0, bz1, bz2, 0.0, 0.0, 0.0]], np.float32)
            n = w @ self._features
        else:
            w = np.array([[-z0 * ax0, -z0 * ax1, -z0 * ax2],
                          [-z0 * ay0, -z0 * ay1, -z0 * ay2], [az0, az1, az2]], np.float32)
            n = w @ self._rays_t
        if np.maximum.reduce(n[2]) > -1e-3:        # a ray near the horizon: the clamped route
            return self._map_reference(pose, motion, s, inv)
        grid = n[:2]
        np.divide(grid, n[2], out=grid)
        grid += np.array([[c0], [c1]], np.float32)
        lens, m = self.lens, MAP_STEP
        h, w_ = lens.height, lens.width
        gh, gw = self._grid
        fine = cv2.resize(grid.reshape(2 * gh, gw), (gw * m, 2 * gh * m),
                          interpolation=cv2.INTER_LINEAR)
        top = gh * m + m                           # the second grid's first kept row
        return fine[m:m + h, m:m + w_], fine[top:top + h, m:m + w_]

    def _map_reference(self, pose: CameraPose, motion: Motion, s: float, inv: list[list[float]]
                       ) -> tuple[np.ndarray, np.ndarray]:
        """Source-level pixel of every output pixel at sub-exposure offset ``s`` (seconds).

        A ray d = R r (R the attitude at the row's instant, linear in the row time under the
        rolling shutter: R0 + t R') meets the floor at p + (-p_z / d_z) d, which ``inv`` maps to
        the level's pixel: both maps are affine in d, so the three needed rows (level column,
        level row, height) are folded into one 3 x 3 matrix before it meets the rays.

        The rays are those of a grid of every ``MAP_STEP``-th pixel and row (6,660 instead of
        25,344), and the maps are resized (bilinear, float) to every pixel: the map is smooth
        (the lens, the perspective, the row time), so this is within 0.0005 px of the per-pixel
        map (measured over 40 poses with motion) for about half the time (0.31 -> 0.15 ms a
        moving picture, tight loop, load 2-4).
        """
        lens = self.lens
        h, w = lens.height, lens.width
        eps = 1e-3
        r0 = world_from_camera(pose.roll_deg + motion.roll_rate_deg_s * s,
                               pose.pitch_deg + motion.pitch_rate_deg_s * s,
                               pose.yaw_deg + motion.yaw_rate_deg_s * s)
        pick = np.array([[inv[0][0], inv[0][1], 0.0], [inv[1][0], inv[1][1], 0.0],
                         [0.0, 0.0, 1.0]])                      # (level column, level row, z)
        t_row = self._row_t
        moving = (e_rs := self.effects.rolling_shutter_ms) > 0 and any(
            (motion.vx, motion.vy, motion.vz, motion.yaw_rate_deg_s, motion.roll_rate_deg_s,
             motion.pitch_rate_deg_s))
        x0, y0, z0 = (pose.x + motion.vx * s, pose.y + motion.vy * s,
                      max(1.0, pose.altitude + motion.vz * s))
        c0 = inv[0][0] * x0 + inv[0][1] * y0 + inv[0][2]        # the level pixel under the camera
        c1 = inv[1][0] * x0 + inv[1][1] * y0 + inv[1][2]
        d = (pick @ r0).astype(np.float32) @ self._rays_t           # (3, h*w)
        # (in place where a new array would only hold an intermediate: the same float32
        # operations, a * b = b * a and a + b = b + a exactly; ~60 us less a moving picture)
        if moving and e_rs > 0:
            r1 = world_from_camera(pose.roll_deg + motion.roll_rate_deg_s * (s + eps),
                                   pose.pitch_deg + motion.pitch_rate_deg_s * (s + eps),
                                   pose.yaw_deg + motion.yaw_rate_deg_s * (s + eps))
            rate = (pick @ ((r1 - r0) / eps)).astype(np.float32) @ self._rays_t
            rate *= t_row
            d += rate                                   # d + t_row * (R' rays)
            pz = np.float32(motion.vz) * t_row
            pz += np.float32(z0)
            k0 = np.float32(inv[0][0] * motion.vx + inv[0][1] * motion.vy) * t_row
            k0 += np.float32(c0)
            k1 = np.float32(inv[1][0] * motion.vx + inv[1][1] * motion.vy) * t_row
            k1 += np.float32(c1)
            t = np.minimum(d[2], np.float32(-1e-3))
            np.negative(pz, out=pz)
            np.divide(pz, t, out=t)                     # -pz / min(d_z, -1e-3)
        else:
            k0, k1 = np.float32(c0), np.float32(c1)     # type: ignore[assignment]
            t = np.minimum(d[2], np.float32(-1e-3))
            np.divide(-np.float32(z0), t, out=t)
        mx = t * d[0]
        mx += k0
        my = t * d[1]
        my += k1
        gh, gw = self._grid
        size, m = (gw * MAP_STEP, gh * MAP_STEP), MAP_STEP
        fine_x = cv2.resize(mx.reshape(gh, gw), size, interpolation=cv2.INTER_LINEAR)
        fine_y = cv2.resize(my.reshape(gh, gw), size, interpolation=cv2.INTER_LINEAR)
        return (np.ascontiguousarray(fine_x[m:m + h, m:m + w]),    # (remap needs whole rows)
                np.ascontiguousarray(fine_y[m:m + h, m:m + w]))

    def _colour(self, img: np.ndarray, light: float, now: float | None) -> np.ndarray:
        """Light, shadow, vignetting, auto-gain, white balance, washed-out colour: the sensor's
        float32 BGR before its noise and its 8 bits."""
        e = self.effects
        if img.shape != self._sensor.shape:
            self._sensor = np.empty(img.shape, np.float32)
        img = cv2.multiply(img, self._field3, dst=self._sensor, dtype=cv2.CV_32F)
        glare = self._glare_map
        if glare is not None:
            cv2.add(img, glare, dst=img)
        # auto-gain: aims the picture's mean at mid-grey, with a lag (first picture: at once)
        mean = float(sum(cv2.mean(img)[:3]) / 3.0) * light + 1e-3
        target = min(max(AUTO_GAIN_TARGET / mean, 0.4), 4.0)     # (mean >= 1e-3: finite)
        if e.gain_lag_s <= 0:
            self._gain = 1.0                       # no auto-gain: the scene light passes through
        elif self._last_t is None or now is None:
            self._gain = target                    # the first picture: settled
        else:
            dt = max(0.0, now - self._last_t)
            self._gain = target + (self._gain - target) * math.exp(-dt / e.gain_lag_s)
        if now is not None:
            self._last_t = now
        # one affine colour map: white balance x gain x light, then saturation, then washed out
        # (mix @ diag(g) is mix with its columns scaled by g: the same float64 products, the
        # other terms of the sums being exact zeros; written into the float32 map in place)
        affine = self._affine
        affine[:, :3] = self._mix * (self._wb * (self._gain * light))
        return cv2.transform(img, affine, dst=img)      # (pixel by pixel: in place is exact)

    def noise_banks(self) -> np.ndarray:
        """The camera's two banks of unit normals (read-only), drawn at the first call (~12 ms:
        ``BottomCamera.prepare`` draws them with the floor, before the first picture)."""
        if self._banks is None:
            banks = np.random.default_rng(self._noise_seed).standard_normal(
                (2, NOISE_BANK), dtype=np.float32)
            banks.flags.writeable = False
            self._banks = banks
        return self._banks

    def _offsets(self, gen: np.random.Generator, high: int) -> tuple[int, int]:
        """``gen.integers(0, high, size=2).tolist()``: the same two values, ``gen`` left in the
        same state (``bounded_pair``), the bit generator's interface kept for the next call."""
        got = self._bits
        if got is None or got[0] is not gen:
            bits = gen.bit_generator
            ctypes_ = getattr(bits, "ctypes", None)
            got = self._bits = (gen, None if ctypes_ is None else
                                (ctypes_.next_uint32, ctypes_.state, bits.lock))
        interface = got[1]
        if interface is None or not 1 <= high <= 1 << 32:
            o1, o2 = gen.integers(0, high, size=2).tolist()
            return o1, o2
        next_uint32, state, lock = interface
        return bounded_pair(next_uint32, state, lock, high)

    def _noise_windows(self, gen: np.random.Generator, shape: tuple[int, ...]
                       ) -> tuple[np.ndarray, np.ndarray]:
        """The two bank windows whose sum is ``_noise``'s noise (the same offsets drawn from
        ``gen``), each a read-only view of ``shape``. ``render_ycbcr`` adds them to the sensor
        one after the other, x + k a + k b instead of x + k (a + b): float32 sums in another
        order (a few ulps of a sample in 0..255), the same noise."""
        a, b = self.noise_banks()
        n = math.prod(shape)
        if n > NOISE_BANK:
            raise ValueError(f"a {shape} picture needs more noise than the bank holds")
        o1, o2 = self._offsets(gen, NOISE_BANK - n + 1)
        return a[o1:o1 + n].reshape(shape), b[o2:o2 + n].reshape(shape)

    def _noise(self, gen: np.random.Generator, shape: tuple[int, ...]) -> np.ndarray:
        """Gaussian noise of variance 2 per sample: the sum of a window of each of the camera's
        two banks of unit normals, at offsets drawn from ``gen`` (the same rng, the same noise).

        Every sample is a sum of two independent unit normals (one from each bank, so no two
        samples of one picture share one), so the picture's noise is independent Gaussian, pixel
        by pixel and channel by channel, as a fresh draw; two pictures share a half of their
        noise only shifted across the picture (an offset pair repeats with probability ~1e-10).
        Cost: two slices and one add instead of 76,032 fresh normals (cv2.randn: ~0.25 ms a
        picture idle, up to ~0.6 ms loaded: the largest single item of the simulator's picture
        before session 6).
        """
        a, b = self._noise_windows(gen, shape)
        n = a.size
        out = self._noise_out
        if out is None or out.shape[0] != n:
            out = self._noise_out = np.empty((n, 1), np.float32)
        return cv2.add(a.reshape(n, 1), b.reshape(n, 1), dst=out).reshape(shape)

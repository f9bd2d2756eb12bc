"""The bottom camera model shared by the simulator and the station: intrinsics, lens, frames.

One ``CameraModel`` (plain data: width, height, fx, fy, cx, cy and the OpenCV "plumb bob" lens
coefficients k1, k2, p1, p2, k3) says how a camera-frame direction becomes a pixel. The
simulator renders its pictures through one (``sim/camera.py``, the lens of the scenario's
``camera:`` section); the tag fix undistorts the circle centres with another (the station's
``camera:`` configuration section, ``CameraModel.from_config``). Both default to ``NOMINAL``.

Sources of the nominal AR.Drone 1.0 bottom camera:

- 176 x 144 pixels (QCIF), 64 deg diagonal aperture: the Parrot specification quoted in the
  seed's appendix A ("Vertical Camera: 64 deg diagonal lens ... 60 fps") and section 4.3, whose
  51.62 x 43.18 deg horizontal x vertical apertures give fx, fy below.
- Lens distortion: no published calibration of the AR.Drone **1.0** bottom camera was found.
  The nearest published one, ardrone_autonomy's ``data/camera_info/ardrone_bottom.yaml`` (the
  AR.Drone 2.0 bottom camera, 640 x 360), has k1 = 0.018, k2 = 0.052, p1 = 0.0065,
  p2 = 0.0002: a mild lens. We take a stated plausible value for the 1.0's 64 deg lens,
  k1 = -0.10 (barrel, 3.8 % = ~4 px at the picture corners), k2 = 0.02, p1 = p2 = 0.001, so that
  the undistortion path is exercised; it is a scenario key (``camera: {k1: ...}``) and a
  configuration key of the station.

Frames (docs/architecture.md): world X right, Y up the page, Z up, in mm. Heading psi: 0 = nose
along +Y, positive clockwise seen from above. The drone's Euler angles are the aerospace ZYX
angles of the body frame (x forward, y right, z down) relative to the local "north-east-down"
frame whose north is world +Y and east is world +X: pitch theta < 0 = nose down, roll phi > 0 =
right side down. The camera looks along body +z; image right = body right, image up = body
forward. Pixel coordinates follow OpenCV: pixel (i, j) has its centre at (u, v) = (i, j), so
the optical centre of the 176x144 picture is (87.5, 71.5).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np

WIDTH = 176
HEIGHT = 144
HFOV_DEG = 51.62            # seed 4.3, from the 64 deg diagonal of the Parrot specification
VFOV_DEG = 43.18
DIAGONAL_FOV_DEG = 64.0

FX = (WIDTH / 2) / math.tan(math.radians(HFOV_DEG) / 2)
FY = (HEIGHT / 2) / math.tan(math.radians(VFOV_DEG) / 2)
CX = (WIDTH - 1) / 2
CY = (HEIGHT - 1) / 2

#: intrinsic matrix K of the ideal bottom camera
K = np.array([[FX, 0.0, CX], [0.0, FY, CY], [0.0, 0.0, 1.0]])

#: world (X east, Y north, Z up) from local NED (north, east, down)
_WORLD_FROM_NED = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
#: body (forward, right, down) from camera (x right, y down in the image, z along the view)
_BODY_FROM_CAMERA = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])

_LENS = ("k1", "k2", "p1", "p2", "k3")


#: at most this many points are undistorted on Python floats (faster than numpy's calls)
_SCALAR_MAX = 32


@dataclass(frozen=True, slots=True)
class CameraModel:
    """A pinhole camera with OpenCV's radial-tangential lens (plain data, frozen)."""

    width: int = WIDTH
    height: int = HEIGHT
    fx: float = FX
    fy: float = FY
    cx: float = CX
    cy: float = CY
    k1: float = 0.0
    k2: float = 0.0
    p1: float = 0.0
    p2: float = 0.0
    k3: float = 0.0

    @classmethod
    def from_config(cls, config: Any) -> CameraModel:
        """The model a ``CameraConfig`` (or any object or mapping with these fields) describes.

        ``views`` 0 (the configuration's "default, uncalibrated model") gives ``NOMINAL``
        whatever the other fields say; otherwise the fields given replace ``NOMINAL``'s and the
        ones it lacks keep them. ``rms_px`` and ``views`` are not part of the model.
        """
        get = config.get if isinstance(config, dict) else (lambda k, d=None: getattr(config, k, d))
        base = NOMINAL
        views = get("views", None)
        if views is not None and int(views) == 0:
            return NOMINAL
        values: dict[str, Any] = {}     # int or float by field (replace() types each name)
        for f in fields(cls):
            v = get(f.name, None)
            if v is not None:
                values[f.name] = int(v) if f.name in ("width", "height") else float(v)
        model = replace(base, **values)
        model.check()
        return model

    def check(self) -> None:
        """Raise ValueError if the model cannot describe a camera."""
        if self.width <= 0 or self.height <= 0:
            raise ValueError("camera width and height must be positive")
        if not (self.fx > 0 and self.fy > 0):
            raise ValueError("camera fx and fy must be positive")
        for name in ("cx", "cy") + _LENS:
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"camera {name} must be a finite number")

    @property
    def ideal(self) -> bool:
        """No lens distortion."""
        return not any(getattr(self, n) for n in _LENS)

    @property
    def matrix(self) -> np.ndarray:
        """The 3x3 intrinsic matrix K."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    def pinhole(self) -> CameraModel:
        """The same intrinsics without the lens."""
        return replace(self, k1=0.0, k2=0.0, p1=0.0, p2=0.0, k3=0.0)

    def distort(self, xn: np.ndarray, yn: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Ideal normalised coordinates (x/z, y/z) -> distorted normalised coordinates."""
        r2 = xn * xn + yn * yn
        radial = 1.0 + r2 * (self.k1 + r2 * (self.k2 + r2 * self.k3))
        xd = xn * radial + 2.0 * self.p1 * xn * yn + self.p2 * (r2 + 2.0 * xn * xn)
        yd = yn * radial + self.p1 * (r2 + 2.0 * yn * yn) + 2.0 * self.p2 * xn * yn
        return xd, yd

    def undistort_normalised(self, xd: np.ndarray, yd: np.ndarray, iterations: int = 8
                             ) -> tuple[np.ndarray, np.ndarray]:
        """Distorted normalised coordinates -> ideal ones (fixed-point, as OpenCV does)."""
        xd = np.asarray(xd, dtype=float)
        yd = np.asarray(yd, dtype=float)
        if self.ideal:
            return xd, yd
        if xd.size <= _SCALAR_MAX and xd.shape == yd.shape:
            return self._undistort_few(xd, yd, iterations)
        x, y = xd.copy(), yd.copy()
        for _ in range(iterations):
            r2 = x * x + y * y
            radial = 1.0 + r2 * (self.k1 + r2 * (self.k2 + r2 * self.k3))
            dx = 2.0 * self.p1 * x * y + self.p2 * (r2 + 2.0 * x * x)
            dy = self.p1 * (r2 + 2.0 * y * y) + 2.0 * self.p2 * x * y
            x = (xd - dx) / radial
            y = (yd - dy) / radial
        return x, y

    def _undistort_few(self, xd: np.ndarray, yd: np.ndarray, iterations: int
                       ) -> tuple[np.ndarray, np.ndarray]:
        """``undistort_normalised`` for a few points (a tag fix has 4 to 16): the same steps in
        the same order on Python floats (IEEE double, as numpy's: the same results), without
        ~15 numpy calls per iteration (~0.2 ms a fix)."""
        k1, k2, k3, p1, p2 = self.k1, self.k2, self.k3, self.p1, self.p2
        two_p1 = 2.0 * p1
        xs: list[float] = []
        ys: list[float] = []
        for x0, y0 in zip(xd.ravel().tolist(), yd.ravel().tolist()):
            x, y = x0, y0
            for _ in range(iterations):
                r2 = x * x + y * y
                radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))
                dx = two_p1 * x * y + p2 * (r2 + 2.0 * x * x)
                dy = p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y
                x = (x0 - dx) / radial
                y = (y0 - dy) / radial
            xs.append(x)
            ys.append(y)
        return (np.array(xs, dtype=float).reshape(xd.shape),
                np.array(ys, dtype=float).reshape(yd.shape))

    def pixels_to_rays(self, pixels: np.ndarray) -> np.ndarray:
        """Camera-frame directions (N x 3, z = 1) through the (distorted) pixels (N x 2)."""
        pixels = np.asarray(pixels, dtype=float).reshape(-1, 2)
        xd = (pixels[:, 0] - self.cx) / self.fx
        yd = (pixels[:, 1] - self.cy) / self.fy
        x, y = self.undistort_normalised(xd, yd)
        return np.column_stack([x, y, np.ones(len(pixels))])

    def rays_to_pixels(self, rays: np.ndarray) -> np.ndarray:
        """The (distorted) pixels (N x 2) camera-frame directions (N x 3, z > 0) go through."""
        rays = np.asarray(rays, dtype=float).reshape(-1, 3)
        xn, yn = rays[:, 0] / rays[:, 2], rays[:, 1] / rays[:, 2]
        xd, yd = self.distort(xn, yn)
        return np.column_stack([self.cx + self.fx * xd, self.cy + self.fy * yd])

    def undistort_pixels(self, pixels: np.ndarray) -> np.ndarray:
        """Where the (distorted) pixels would be in the ideal pinhole picture of this camera."""
        rays = self.pixels_to_rays(pixels)
        return np.column_stack([self.cx + self.fx * rays[:, 0], self.cy + self.fy * rays[:, 1]])


#: the AR.Drone 1.0 bottom camera as this project models it by default (see the module text)
NOMINAL = CameraModel(k1=-0.10, k2=0.02, p1=0.001, p2=0.001)
#: the same camera without a lens (the model of the first builds)
IDEAL = NOMINAL.pinhole()


@dataclass(frozen=True, slots=True)
class CameraPose:
    """Where the bottom camera is: position over the floor (mm) and the drone's attitude (deg)."""

    x: float
    y: float
    altitude: float
    yaw_deg: float = 0.0
    roll_deg: float = 0.0
    pitch_deg: float = 0.0


def ned_from_body(roll_deg: float, pitch_deg: float, yaw_deg: float) -> np.ndarray:
    """Rotation from the body frame to local NED: Rz(psi) @ Ry(theta) @ Rx(phi), exact."""
    phi, theta, psi = (math.radians(a) for a in (roll_deg, pitch_deg, yaw_deg))
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    rz = np.array([[cp, -sp, 0.0], [sp, cp, 0.0], [0.0, 0.0, 1.0]])
    ry = np.array([[ct, 0.0, st], [0.0, 1.0, 0.0], [-st, 0.0, ct]])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cf, -sf], [0.0, sf, cf]])
    return rz @ ry @ rx


def world_from_camera(roll_deg: float, pitch_deg: float, yaw_deg: float) -> np.ndarray:
    """Rotation taking a camera-frame direction to the world frame."""
    return _WORLD_FROM_NED @ ned_from_body(roll_deg, pitch_deg, yaw_deg) @ _BODY_FROM_CAMERA


def pixel_to_ray(u: float, v: float) -> np.ndarray:
    """The camera-frame direction (x, y, 1) through pixel (u, v) of the ideal camera."""
    return np.array([(u - CX) / FX, (v - CY) / FY, 1.0])


def ray_to_pixel(ray: np.ndarray) -> tuple[float, float]:
    """The pixel of the ideal camera a camera-frame direction goes through (z > 0)."""
    x, y, z = ray
    return (CX + FX * x / z, CY + FY * y / z)


def pixel_to_floor(u: float, v: float, pose: CameraPose) -> tuple[float, float]:
    """The floor point (X, Y) in mm seen at pixel (u, v) of the ideal camera from ``pose``."""
    ray = world_from_camera(pose.roll_deg, pose.pitch_deg, pose.yaw_deg) @ pixel_to_ray(u, v)
    if ray[2] >= 0:
        raise ValueError("that pixel does not look at the floor")
    t = -pose.altitude / ray[2]
    return (pose.x + t * ray[0], pose.y + t * ray[1])


def floor_to_pixel(x: float, y: float, pose: CameraPose, model: CameraModel | None = None
                   ) -> tuple[float, float]:
    """The pixel (u, v) where floor point (x, y) in mm appears from ``pose`` (may be off-picture).

    ``model`` None: the ideal camera; else that camera, its lens included.
    """
    rel = np.array([x - pose.x, y - pose.y, -pose.altitude])
    cam = world_from_camera(pose.roll_deg, pose.pitch_deg, pose.yaw_deg).T @ rel
    if cam[2] <= 0:
        raise ValueError("that floor point is behind the camera")
    if model is None:
        return ray_to_pixel(cam)
    u, v = model.rays_to_pixels(cam)[0]
    return (float(u), float(v))


def floor_to_image_homography(pose: CameraPose, k: np.ndarray | None = None) -> np.ndarray:
    """3x3 H with (u, v, 1) ~ H @ (X, Y, 1) for floor points in mm (for cv2.warpPerspective)."""
    r_cw = world_from_camera(pose.roll_deg, pose.pitch_deg, pose.yaw_deg).T
    t = -r_cw @ np.array([pose.x, pose.y, pose.altitude])
    h = (K if k is None else k) @ np.column_stack([r_cw[:, 0], r_cw[:, 1], t])
    return h / h[2, 2]

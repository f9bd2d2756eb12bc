"""The bottom camera model: pinhole intrinsics, pixel <-> ray, and exact floor projection.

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
from dataclasses import dataclass

import numpy as np

WIDTH = 176
HEIGHT = 144
HFOV_DEG = 51.62
VFOV_DEG = 43.18
DIAGONAL_FOV_DEG = 64.0

FX = (WIDTH / 2) / math.tan(math.radians(HFOV_DEG) / 2)
FY = (HEIGHT / 2) / math.tan(math.radians(VFOV_DEG) / 2)
CX = (WIDTH - 1) / 2
CY = (HEIGHT - 1) / 2

#: intrinsic matrix K of the bottom camera
K = np.array([[FX, 0.0, CX], [0.0, FY, CY], [0.0, 0.0, 1.0]])

#: world (X east, Y north, Z up) from local NED (north, east, down)
_WORLD_FROM_NED = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
#: body (forward, right, down) from camera (x right, y down in the image, z along the view)
_BODY_FROM_CAMERA = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])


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
    """The camera-frame direction (x, y, 1) through pixel (u, v)."""
    return np.array([(u - CX) / FX, (v - CY) / FY, 1.0])


def ray_to_pixel(ray: np.ndarray) -> tuple[float, float]:
    """The pixel a camera-frame direction goes through (the direction must look forward, z > 0)."""
    x, y, z = ray
    return (CX + FX * x / z, CY + FY * y / z)


def pixel_to_floor(u: float, v: float, pose: CameraPose) -> tuple[float, float]:
    """The floor point (X, Y) in mm seen at pixel (u, v) from ``pose``."""
    ray = world_from_camera(pose.roll_deg, pose.pitch_deg, pose.yaw_deg) @ pixel_to_ray(u, v)
    if ray[2] >= 0:
        raise ValueError("that pixel does not look at the floor")
    t = -pose.altitude / ray[2]
    return (pose.x + t * ray[0], pose.y + t * ray[1])


def floor_to_pixel(x: float, y: float, pose: CameraPose) -> tuple[float, float]:
    """The pixel (u, v) where floor point (x, y) in mm appears from ``pose`` (may be off-picture)."""
    rel = np.array([x - pose.x, y - pose.y, -pose.altitude])
    cam = world_from_camera(pose.roll_deg, pose.pitch_deg, pose.yaw_deg).T @ rel
    if cam[2] <= 0:
        raise ValueError("that floor point is behind the camera")
    return ray_to_pixel(cam)


def floor_to_image_homography(pose: CameraPose) -> np.ndarray:
    """3x3 H with (u, v, 1) ~ H @ (X, Y, 1) for floor points in mm (for cv2.warpPerspective)."""
    r_cw = world_from_camera(pose.roll_deg, pose.pitch_deg, pose.yaw_deg).T
    t = -r_cw @ np.array([pose.x, pose.y, pose.altitude])
    h = K @ np.column_stack([r_cw[:, 0], r_cw[:, 1], t])
    return h / h[2, 2]

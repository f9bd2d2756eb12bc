"""The bottom camera model, as ``position`` code has always imported it (``ardrone_gcs.cameramodel``).

The model moved to the base module ``ardrone_gcs.cameramodel`` so that the simulator and the
station share it (issue 17); this module re-exports it for the callers that import it here.
"""

from __future__ import annotations

from ardrone_gcs.cameramodel import (  # noqa: F401
    CX, CY, DIAGONAL_FOV_DEG, FX, FY, HEIGHT, HFOV_DEG, IDEAL, NOMINAL, VFOV_DEG, WIDTH, K,
    CameraModel, CameraPose, floor_to_image_homography, floor_to_pixel, ned_from_body,
    pixel_to_floor, pixel_to_ray, ray_to_pixel, world_from_camera,
)

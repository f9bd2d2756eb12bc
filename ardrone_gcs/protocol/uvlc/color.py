"""Colour conversion: the SDK's exact YCbCr -> RGB/BGR (spec 5.12) and BGR -> YCbCr for encoding."""

from __future__ import annotations

import numpy as np

from ardrone_gcs.protocol.uvlc.picture import Picture


def _limit(t: np.ndarray) -> np.ndarray:
    """L(t) of spec 5.12: 0 if t <= 0, else min(t >> 8, 255)."""
    return np.clip(t >> 8, 0, 255).astype(np.uint8)


def _channels(y: np.ndarray, cb: np.ndarray, cr: np.ndarray) -> tuple[np.ndarray, ...]:
    h, w = y.shape
    u = cb.astype(np.int32) - 128
    v = cr.astype(np.int32) - 128
    u = np.repeat(np.repeat(u, 2, axis=0), 2, axis=1)[:h, :w]
    v = np.repeat(np.repeat(v, 2, axis=0), 2, axis=1)[:h, :w]
    yy = y.astype(np.int32) << 8
    r = _limit(yy + 359 * v)
    g = _limit(yy - 88 * u - 183 * v)
    b = _limit(yy + 454 * u)
    return r, g, b


def ycbcr_to_bgr(y: np.ndarray, cb: np.ndarray, cr: np.ndarray) -> np.ndarray:
    """Planes to an H x W x 3 uint8 BGR image, exactly as the SDK's RGB24/ARGB32 paths."""
    r, g, b = _channels(y, cb, cr)
    return np.stack((b, g, r), axis=-1)


def to_bgr(picture: Picture) -> np.ndarray:
    """The picture as an H x W x 3 uint8 BGR image (OpenCV order), spec 5.12 exact."""
    return ycbcr_to_bgr(picture.y, picture.cb, picture.cr)


def to_rgb(picture: Picture) -> np.ndarray:
    """The picture as an H x W x 3 uint8 RGB image, spec 5.12 exact."""
    r, g, b = _channels(picture.y, picture.cb, picture.cr)
    return np.stack((r, g, b), axis=-1)


def bgr_to_ycbcr(bgr: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A BGR image (H x W x 3, uint8) to full-range BT.601 planes, chroma averaged over 2x2.

    The inverse of spec 5.12 (the drone's camera delivers the same full-range YCbCr).
    """
    img = np.asarray(bgr)
    if img.ndim != 3 or img.shape[2] != 3 or img.shape[0] % 2 or img.shape[1] % 2:
        raise ValueError(f"expected an H x W x 3 BGR image with even sides, got {img.shape}")
    f = img.astype(np.float32)
    b, g, r = f[..., 0], f[..., 1], f[..., 2]
    y = 0.299 * r + 0.587 * g + 0.114 * b
    cb = (b - y) * (1.0 / 1.772) + 128.0
    cr = (r - y) * (1.0 / 1.402) + 128.0
    h, w = y.shape

    def sub(p: np.ndarray) -> np.ndarray:
        return p.reshape(h // 2, 2, w // 2, 2).mean(axis=(1, 3))

    def u8(p: np.ndarray) -> np.ndarray:
        return np.clip(np.rint(p), 0, 255).astype(np.uint8)

    return u8(y), u8(sub(cb)), u8(sub(cr))

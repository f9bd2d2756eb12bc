"""Natural-looking test images for the UVLC codec tests (numpy/cv2), and PSNR."""

from __future__ import annotations

import cv2
import numpy as np


def gradient(w: int, h: int) -> np.ndarray:
    """A smooth colour gradient (BGR)."""
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    b = 40 + 170 * xx / w
    g = 60 + 150 * yy / h
    r = 128 + 90 * np.sin(xx / 23.0) * np.cos(yy / 17.0)
    return np.clip(np.stack((b, g, r), -1), 0, 255).astype(np.uint8)


def texture(w: int, h: int, seed: int = 1) -> np.ndarray:
    """A carpet/wood-like texture: blurred noise at two scales plus grain (BGR)."""
    rng = np.random.default_rng(seed)
    coarse = cv2.resize(rng.normal(0, 1, (h // 8, w // 8)).astype(np.float32), (w, h),
                        interpolation=cv2.INTER_CUBIC)
    fine = cv2.GaussianBlur(rng.normal(0, 1, (h, w)).astype(np.float32), (0, 0), 1.2)
    lum = 120 + 25 * coarse + 18 * fine
    img = np.stack((lum * 0.8, lum * 0.95, lum * 1.1), -1)
    return np.clip(img, 0, 255).astype(np.uint8)


def floor_with_tags(w: int, h: int, seed: int = 2) -> np.ndarray:
    """A textured floor with a tag-like white square carrying four coloured discs (BGR)."""
    img = texture(w, h, seed)
    cx, cy, half = w // 2, h // 2, int(min(w, h) * 0.3)
    cv2.rectangle(img, (cx - half, cy - half), (cx + half, cy + half), (245, 245, 245), -1)
    r = int(half * 0.3)
    off = int(half * 0.5)
    colours = [(0, 0, 0), (40, 40, 220), (40, 200, 40), (220, 120, 30)]
    for (dx, dy), col in zip([(-off, -off), (off, -off), (-off, off), (off, off)], colours):
        cv2.circle(img, (cx + dx, cy + dy), r, col, -1, lineType=cv2.LINE_AA)
    return cv2.GaussianBlur(img, (0, 0), 0.7)


def psnr(a: np.ndarray, b: np.ndarray) -> float:
    """Peak signal-to-noise ratio in dB of two uint8 planes."""
    mse = float(np.mean((a.astype(np.float64) - b.astype(np.float64)) ** 2))
    return float("inf") if mse == 0 else 10.0 * np.log10(255.0 ** 2 / mse)


def busy_scene(w: int, h: int, seed: int = 3) -> np.ndarray:
    """A photo-like scene: many overlapping shapes and lines over textured ground, with grain."""
    rng = np.random.default_rng(seed)
    img = texture(w, h, seed)
    for _ in range(w * h // 900):
        col = tuple(int(c) for c in rng.integers(0, 256, 3))
        x, y = int(rng.integers(0, w)), int(rng.integers(0, h))
        kind = rng.integers(0, 3)
        if kind == 0:
            cv2.circle(img, (x, y), int(rng.integers(3, w // 8)), col, -1, cv2.LINE_AA)
        elif kind == 1:
            cv2.rectangle(img, (x, y), (x + int(rng.integers(4, w // 5)),
                                        y + int(rng.integers(4, h // 5))), col, -1)
        else:
            cv2.line(img, (x, y), (int(rng.integers(0, w)), int(rng.integers(0, h))), col,
                     int(rng.integers(1, 4)), cv2.LINE_AA)
    grain = rng.normal(0, 6, img.shape)
    img = cv2.GaussianBlur(np.clip(img + grain, 0, 255).astype(np.uint8), (0, 0), 0.6)
    return img


def to_bits(data: bytes) -> str:
    """A datagram as its bit string in reading order (LE 32-bit words, MSB first)."""
    padded = data + bytes(-len(data) % 4)
    return "".join(f"{int.from_bytes(padded[i:i + 4], 'little'):032b}"
                   for i in range(0, len(padded), 4))


def from_bits(bits: str) -> bytes:
    """A bit string in reading order back to a datagram, zero-padded to a 4-byte multiple."""
    bits += "0" * (-len(bits) % 32)
    return b"".join(int(bits[i:i + 32], 2).to_bytes(4, "little") for i in range(0, len(bits), 32))


def gob_segments(data: bytes, gobs: int) -> tuple[str, list[str], str]:
    """Split an encoder datagram into (header + GOB 0, [GOB 1 .. GOB n-1], end code + padding).

    Each GOB segment starts at its byte-aligned start code; found by searching for the exact
    22-bit code of GOB 1, 2, ... in order (the test images do not contain them by chance:
    the decode of the reassembled stream is checked by the callers).
    """
    bits = to_bits(data)
    starts = []
    at = 0
    for g in list(range(1, gobs)) + [31]:
        code = "0" * 16 + "1" + f"{g:05b}"
        at = bits.index(code, at + 1)
        while at % 8:
            at = bits.index(code, at + 1)
        starts.append(at)
    head = bits[:starts[0]]
    segs = [bits[starts[i]:starts[i + 1]] for i in range(gobs - 1)]
    return head, segs, bits[starts[-1]:starts[-1] + 22]

"""Circle candidates of the tag detector: dark disk-like blobs on a lighter local background.

A pixel is "dark" when it is clearly darker than its local background (a grey-level closing:
near a tag, the paper; unlike a dilation it follows a straight shadow edge, so that shaded
paper next to lit paper is not "dark"); dark pixels are opened (to cut one-pixel bridges between a circle and
a dark floor beyond the paper's thin margin) and grouped into connected components, which are
kept when their size, aspect and fill ratio are those of a disk that does not touch the
picture's edge. ``find_core`` looks again, in a small window, where a square's fourth circle
should be, with a stronger opening sized to the circle; ``refine`` gives the sub-pixel centre
and an area-true radius.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import cv2
import numpy as np

#: half-size of the local-background window (px): more than a circle's diameter at 0.5 m
BACKGROUND_HALF = 12
DARK_RATIO = 0.74               # darker than this fraction of the local background ...
DARK_MIN = 24                   # ... and by at least this many grey levels
#: where a square lacks its fourth circle, a light one is looked for too: a gray circle under a
#: glare spot, or beside paper the auto-gain clipped (the paper's true level is higher than 255,
#: so the circle looks lighter against it) is only this dark
LIGHT_RATIO, LIGHT_MIN = 0.9, 10
CORE_RATIO = 0.45               # the cores of the dark circles (black, blue, red)
BLACK_RATIO = 0.3               # the core of the black circle
MIN_AREA, MAX_AREA = 4, 900     # circle areas in px after the opening (2.5 m .. 0.4 m)

#: refine's ring keeps the pixels at least 0.15 dark: THRESH_TOZERO keeps those above this float32
_BELOW_RING_MIN = float(np.nextafter(np.float32(0.15), np.float32(0.0)))
_CROSS = cv2.getStructuringElement(cv2.MORPH_CROSS, (3, 3))
_KERNEL = cv2.getStructuringElement(cv2.MORPH_RECT, (2 * BACKGROUND_HALF + 1, 2 * BACKGROUND_HALF + 1))


@dataclass(frozen=True, slots=True)
class Blob:
    """A circle candidate: centre and radius (px), pixel area, and where its label lives."""

    x: float
    y: float
    r: float
    area: float
    label: int
    box: tuple[int, int, int, int]          # x, y, w, h in picture pixels
    labels: np.ndarray                      # label image holding ``label`` ...
    origin: tuple[int, int] = (0, 0)        # ... whose pixel (0, 0) is this picture pixel
    ring: bool = True                       # refine over a one-pixel ring around the blob too


def background(gray: np.ndarray) -> np.ndarray:
    """The local background of a grey picture: a grey-level closing (dilation, then erosion).

    The dilation alone takes the lit paper across a shadow edge for the background of the
    shaded paper (which then counts as dark and swallows its circles: the harsh set's shadow
    edge read 30-35 %); the erosion brings a straight edge back where it is.
    """
    return cv2.morphologyEx(gray, cv2.MORPH_CLOSE, _KERNEL)     # one call: the same bytes


def colour_background(bgr: np.ndarray) -> np.ndarray:
    """The local background of a colour picture: ``background``'s closing, channel by channel.

    Printed circles are darker than the paper in every channel (ink absorbs), so the closing
    takes them out and leaves the paper's own colour beside each one, with the light's tint
    there (a glare spot's white, a shadow's): what its circle is to be judged against.
    """
    return cv2.morphologyEx(bgr, cv2.MORPH_CLOSE, _KERNEL)


@functools.lru_cache(maxsize=8)
def _limit_table(ratio: float, least: int = DARK_MIN) -> np.ndarray:
    """background level -> the level a pixel must be below to count as dark (a cv2.LUT)."""
    levels = np.arange(256, dtype=np.float64)
    return np.clip(np.minimum(np.round(levels * ratio), levels - least), 0, 255).astype(np.uint8)


def _dark(gray: np.ndarray, bg: np.ndarray, ratio: float, least: int = DARK_MIN) -> np.ndarray:
    return cv2.compare(gray, cv2.LUT(bg, _limit_table(ratio, least)), cv2.CMP_LT)


def find_circles(gray: np.ndarray, bg: np.ndarray, ratio: float = DARK_RATIO) -> list[Blob]:
    """Disk-like blobs of ``gray`` (uint8) darker than ``ratio`` of the local background."""
    return _blobs(cv2.morphologyEx(_dark(gray, bg, ratio), cv2.MORPH_OPEN, _CROSS))


def find_circles_deeper(gray: np.ndarray, bg: np.ndarray, ratios: tuple[float, ...]) -> list[Blob]:
    """``find_circles`` at each of ``ratios`` (decreasing), the blobs one list after the other.

    A darker ratio's dark pixels are a subset of a lighter one's (the same ``DARK_MIN``), and so
    are their openings: once a ratio leaves no dark pixel, the darker ones are not looked at
    (most bare floors between tags: the second look of the detector then costs one mask).
    """
    out: list[Blob] = []
    for ratio in ratios:
        dark = _dark(gray, bg, ratio)
        if not cv2.countNonZero(dark):
            break                               # (nor will its opening or a darker ratio have one)
        mask = cv2.morphologyEx(dark, cv2.MORPH_OPEN, _CROSS)
        if not cv2.countNonZero(mask):
            break
        out += _blobs(mask)
    return out


def _blobs(mask: np.ndarray) -> list[Blob]:
    """The disk-like connected components of an opened dark mask, clear of the picture's edge.

    The components are labelled over the dark pixels' bounding box only (and a pixel more, for
    ``refine``'s ring), its corner on even coordinates (the labelling's 2x2 blocks as on the whole
    picture): a floor between tags has a few dark specks, labelling the whole picture cost
    more than everything else on it.
    """
    bx, by, bw, bh = cv2.boundingRect(mask)
    if bw == 0:
        return []
    hgt, wid = mask.shape
    xa, ya = max(bx - 1, 0) & ~1, max(by - 1, 0) & ~1
    xb, yb = min(bx + bw + 1, wid), min(by + bh + 1, hgt)
    n, labels, stats, cent = cv2.connectedComponentsWithStatsWithAlgorithm(
        mask[ya:yb, xa:xb], 8, cv2.CV_16U, cv2.CCL_GRANA)
    if n <= 1:
        return []
    out = []
    for i, (x, y, w, h, area) in enumerate(stats.tolist()):
        if i == 0 or area < MIN_AREA or area > MAX_AREA:
            continue
        x += xa
        y += ya
        if x <= 0 or y <= 0 or x + w >= wid or y + h >= hgt or w > 2 * h + 1 or h > 2 * w + 1:
            continue
        fill = area / (w * h)
        if 0.5 < fill < 0.98:
            out.append(Blob(float(cent[i, 0]) + xa, float(cent[i, 1]) + ya, math.sqrt(area / math.pi),
                            float(area), i, (x, y, w, h), labels, (xa, ya)))
    return out


def find_core(gray: np.ndarray, bg: np.ndarray, guess: tuple[float, float], r: float) -> Blob | None:
    """The circle nearest ``guess`` in a small window, found with an opening sized to radius ``r``.

    Darker thresholds first (a blurred black circle merges with a dark floor at the usual one);
    the blob found keeps the radius ``r`` of the square's other circles (only its core is seen).
    """
    hgt, wid = gray.shape
    half = int(2 * r + 3)
    gx, gy = int(round(guess[0])), int(round(guess[1]))
    xa, ya, xb, yb = max(gx - half, 0), max(gy - half, 0), min(gx + half + 1, wid), min(gy + half + 1, hgt)
    if xb - xa < 3 or yb - ya < 3:
        return None
    g, b = gray[ya:yb, xa:xb], bg[ya:yb, xa:xb]
    k = max(3, int(round(r)) | 1)
    disk = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (k, k))
    for ratio, least in ((BLACK_RATIO, DARK_MIN), (CORE_RATIO, DARK_MIN), (DARK_RATIO, DARK_MIN),
                         (LIGHT_RATIO, LIGHT_MIN)):
        dark = _dark(g, b, ratio, least)
        if not cv2.countNonZero(dark):
            continue                        # nothing this dark (the darker passes, mostly)
        mask = cv2.morphologyEx(dark, cv2.MORPH_OPEN, disk)
        n, labels, stats, cent = cv2.connectedComponentsWithStats(mask, connectivity=8)
        best, best_d = None, r * r
        for i in range(1, n):
            x, y, w, h, area = (int(v) for v in stats[i])
            d = (cent[i, 0] + xa - guess[0]) ** 2 + (cent[i, 1] + ya - guess[1]) ** 2
            if d >= best_d or area < MIN_AREA or area > 4 * math.pi * r * r:
                continue
            if x + xa <= 0 or y + ya <= 0 or x + xa + w >= wid or y + ya + h >= hgt:
                continue
            if w > 2 * h + 1 or h > 2 * w + 1:
                continue
            best, best_d = i, d
        if best is not None:
            x, y, w, h, area = (int(v) for v in stats[best])
            return Blob(float(cent[best, 0] + xa), float(cent[best, 1] + ya), r,
                        float(area), best, (x + xa, y + ya, w, h), labels, (xa, ya), ring=False)
    return None


def refine(gray: np.ndarray, bg: np.ndarray, blob: Blob) -> Blob:
    """Sub-pixel centre and area-true radius: the darkness-weighted moments of the blob.

    Each pixel weighs its darkness between the paper (the local background) and the blob's
    darkest pixel, 0..1, so that every colour gives the same radius; a one-pixel ring around
    the blob counts too (its partly dark edge pixels), except pixels of other blobs.
    """
    hgt, wid = gray.shape
    x0, y0, w, h = blob.box
    ox, oy = blob.origin
    lh, lw = blob.labels.shape
    m = 1 if blob.ring else 0
    xa, ya = max(x0 - m, ox, 0), max(y0 - m, oy, 0)
    xb, yb = min(x0 + w + m, ox + lw, wid), min(y0 + h + m, oy + lh, hgt)
    lab = blob.labels[ya - oy:yb - oy, xa - ox:xb - ox]
    g = gray[ya:yb, xa:xb]
    inside = cv2.compare(lab, blob.label, cv2.CMP_EQ)         # type: ignore[call-overload]  # stub: arrays only
    cx, cy = int(round(blob.x)), int(round(blob.y))
    paper = float(bg[cy, cx])
    dark = cv2.minMaxLoc(g, inside)[0]
    # (paper - g) / (paper - dark) in float32, clipped to 0..1 (OpenCV calls: the same values as
    # numpy's float32 arithmetic, each product exact before its one rounding, in fewer calls)
    diff = cv2.subtract(paper, g)                               # type: ignore[call-overload]  # stub: arrays only
    wgt = cv2.min(cv2.multiply(diff, 1.0, scale=float(np.float32(1.0 / max(paper - dark, 1.0))), dtype=cv2.CV_32F),
                  1.0)
    if blob.ring:
        wgt = cv2.threshold(wgt, _BELOW_RING_MIN, 0.0, cv2.THRESH_TOZERO)[1]   # below 0.15: 0
        if cv2.countNonZero(lab) != cv2.countNonZero(inside):
            wgt[(lab != blob.label) & (lab != 0)] = 0.0                    # another blob's pixels
    else:
        wgt[inside == 0] = 0.0
    mo = cv2.moments(wgt)
    if mo["m00"] <= 0:
        return blob
    r = math.sqrt(mo["m00"] / math.pi) if blob.ring else blob.r
    return Blob(xa + mo["m10"] / mo["m00"], ya + mo["m01"] / mo["m00"], r,
                blob.area, blob.label, blob.box, blob.labels, blob.origin, blob.ring)

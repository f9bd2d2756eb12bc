"""The tag detector: BGR picture in, ``TagSighting`` list out (circles, squares, order, colours).

Steps (the seed's 4.1.3, Appendices B and C; docs/tags.md):

1. circles (``vision/circles.py``): blobs clearly darker than their local background, opened,
   grouped into connected components and kept when disk-like and clear of the picture's edge;
2. squares (``vision/squares.py``): four circles with four about equal sides, two about equal
   diagonals, a mean diagonal longer than the mean side, about equal radii and a side about
   100/30 of the radius (which rejects "phantom" squares made of circles of several tags); where
   three circles make a right angle, the fourth is looked for again where it should be;
3. checks: the centre is white paper (as light as the local background), and so is the paper
   between neighbouring circles;
4. order: A = the darkest circle, D = the farthest from A, B = the one met first going
   clockwise (on the picture) from A to D, C = the last;
5. colours (``vision/colour.py``): each coded circle is judged against the black circle and the
   white centre: its chroma direction (blue, red, green) or the lack of chroma (gray).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from ardrone_gcs.vision.circles import BLACK_RATIO, CORE_RATIO, Blob, background, find_circles, find_core, refine
from ardrone_gcs.vision.colour import bilinear, classify, patch_offsets
from ardrone_gcs.vision.squares import find_squares, is_square, order_circles
from ardrone_gcs.vision.tagcode import value_of

__all__ = ["TagSighting", "detect_tags", "order_circles"]

WHITE_RATIO = 0.85             # the white centre: at least this fraction of the local background
PAPER_RATIO = 0.7              # paper between circles: this far from black to white
_LUMA = np.array([0.114, 0.587, 0.299])
DEEP_RATIOS = (CORE_RATIO, BLACK_RATIO)   # second look, when the first found no tag
#: at most this many circle candidates are searched for squares (the largest first). A floor
#: picture gives up to ~30 (the simulator's: 2-24); a picture of noise gave over a thousand, and
#: the square search, quadratic in them, took 8 s on a 640x480 one (benchmarks/fuzz.py)
MAX_BLOBS = 80
MULTISCALE_ABOVE = 360        # pictures larger than this are also searched at halved scales ...
MULTISCALE_MIN_SIDE = 60       # ... down to this side


@dataclass(frozen=True, slots=True)
class TagSighting:
    """One tag seen in a picture (pixels in the OpenCV convention, angles in degrees)."""

    value: int
    center: tuple[float, float]
    rotation_deg: float
    circles: tuple[tuple[float, float], tuple[float, float], tuple[float, float], tuple[float, float]]
    radius_px: float
    confidence: float
    colours: tuple[str, str, str] = ("", "", "")


def _intersection(p1: tuple[float, float], p2: tuple[float, float], p3: tuple[float, float],
                  p4: tuple[float, float]) -> tuple[float, float]:
    """Where line p1-p2 meets line p3-p4 (the mean of the four when they are parallel)."""
    d1x, d1y = p2[0] - p1[0], p2[1] - p1[1]
    d2x, d2y = p4[0] - p3[0], p4[1] - p3[1]
    den = d1x * d2y - d1y * d2x
    if abs(den) < 1e-9:
        return ((p1[0] + p2[0] + p3[0] + p4[0]) / 4, (p1[1] + p2[1] + p3[1] + p4[1]) / 4)
    t = ((p3[0] - p1[0]) * d2y - (p3[1] - p1[1]) * d2x) / den
    return (p1[0] + t * d1x, p1[1] + t * d1y)


def detect_tags(bgr: np.ndarray) -> list[TagSighting]:
    """Every whole tag in a BGR uint8 picture, as ``TagSighting``s (best confidence first).

    A picture much larger than the camera's 176x144 (a photo, a rendered page) is also searched
    at halved scales, so that big tags are found too; the results are in the picture's pixels.
    """
    if bgr.ndim != 3 or bgr.shape[2] != 3 or bgr.dtype != np.uint8:
        raise ValueError("detect_tags needs a BGR uint8 picture")
    found = _detect_one_scale(bgr)
    level, scale = bgr, 1.0
    big = max(bgr.shape[:2]) > MULTISCALE_ABOVE
    while big and min(level.shape[:2]) >= 2 * MULTISCALE_MIN_SIDE:
        level = cv2.pyrDown(level)
        scale *= 2.0
        for s in _detect_one_scale(level):
            s = _scaled(s, scale)
            if all(math.dist(s.center, k.center) > 2.5 * (s.radius_px + k.radius_px) for k in found):
                found.append(s)
    found.sort(key=lambda s: -s.confidence)
    return found


def _scaled(s: TagSighting, k: float) -> TagSighting:
    """A sighting found on a picture shrunk by ``k``, in the full picture's pixels."""
    def up(p: tuple[float, float]) -> tuple[float, float]:
        return (p[0] * k, p[1] * k)                 # cv2.pyrDown: pixel i <- 2i

    a, b, c, d = s.circles
    return TagSighting(s.value, up(s.center), s.rotation_deg, (up(a), up(b), up(c), up(d)),
                       s.radius_px * k, s.confidence, s.colours)


def _detect_one_scale(bgr: np.ndarray) -> list[TagSighting]:
    gray = cv2.cvtColor(bgr, cv2.COLOR_BGR2GRAY)
    bg = background(gray)
    blobs = find_circles(gray, bg)
    out = _search(bgr, gray, bg, blobs)
    if not out:
        # nothing found: look again for the cores of dark circles that a blur merged with a
        # dark floor (this costs a little more on pictures without tags only)
        extra = _largest([b for ratio in DEEP_RATIOS for b in find_circles(gray, bg, ratio)])
        keep: list[Blob] = []
        for b in extra:
            if all(abs(b.x - o.x) + abs(b.y - o.y) > 2.0 for o in blobs + keep):
                keep.append(b)
        if keep:
            out = _search(bgr, gray, bg, blobs + keep)
    return out


def _largest(blobs: list[Blob]) -> list[Blob]:
    """``blobs``, or the ``MAX_BLOBS`` largest of them (in their order) when there are more."""
    if len(blobs) <= MAX_BLOBS:
        return blobs
    keep = set(sorted(range(len(blobs)), key=lambda i: -blobs[i].area)[:MAX_BLOBS])
    return [b for i, b in enumerate(blobs) if i in keep]


def _search(bgr: np.ndarray, gray: np.ndarray, bg: np.ndarray, blobs: list[Blob]) -> list[TagSighting]:
    """The tags whose circles are among ``blobs`` (or found again where a square lacks one)."""
    blobs = _largest(blobs)
    quads, partial = find_squares(blobs)
    refined: dict[int, Blob] = {}

    def corner(i: int) -> Blob:
        if i not in refined:
            refined[i] = refine(gray, bg, blobs[i])
        return refined[i]

    out = []
    for quad in quads:
        corners = [corner(i) for i in quad]
        if is_square(corners):
            s = _sighting(bgr, bg, corners)
            if s is not None:
                out.append(s)
    for a, b, c, guess, r in partial:
        if any(math.dist(guess, s.center) < 3 * s.radius_px for s in out):
            continue
        core = find_core(gray, bg, guess, r)
        if core is None:
            continue
        corners = [corner(a), corner(b), refine(gray, bg, core), corner(c)]
        if is_square(corners):
            s = _sighting(bgr, bg, corners)
            if s is not None:
                out.append(s)
    out.sort(key=lambda s: -s.confidence)
    return _drop_overlaps(out)


def _drop_overlaps(sightings: list[TagSighting]) -> list[TagSighting]:
    kept: list[TagSighting] = []
    for s in sightings:
        if all(math.dist(s.center, k.center) > 2.5 * (s.radius_px + k.radius_px) for k in kept):
            kept.append(s)
    return kept


def _sighting(bgr: np.ndarray, bg: np.ndarray, quad: list[Blob]) -> TagSighting | None:
    pts = [(b.x, b.y) for b in quad]
    radius = sum(b.r for b in quad) / 4
    cx, cy = _intersection(pts[0], pts[2], pts[1], pts[3])
    cu, cv = int(round(cx)), int(round(cy))
    if not (0 <= cu < bg.shape[1] and 0 <= cv < bg.shape[0]):
        return None
    offs = patch_offsets(max(1.0, radius * 0.9))
    k = len(offs)
    centres = np.array(pts + [(cx, cy)])
    mids = (centres[:4] + centres[[1, 2, 3, 0]]) / 2
    xs = np.concatenate([(centres[:, 0:1] + offs[None, :, 0]).ravel(), mids[:, 0]])
    ys = np.concatenate([(centres[:, 1:2] + offs[None, :, 1]).ravel(), mids[:, 1]])
    got = bilinear(bgr, xs, ys)
    big = got[:5 * k].reshape(5, k, 3).sum(axis=1) * np.float32(1.0 / k)
    lum_all = (big @ _LUMA).tolist()
    lum = lum_all[:4]
    black = lum.index(min(lum))
    lw, lb = lum_all[4], lum[black]
    if lw < WHITE_RATIO * float(bg[cv, cu]):
        return None                             # the centre is not the paper's white
    if float((got[5 * k:] @ _LUMA).min()) < lb + PAPER_RATIO * (lw - lb):
        return None                             # no paper between neighbouring circles
    cols = big.tolist()
    white = cols[4]
    a, b, c, d = order_circles(pts, black)
    result = classify(cols[a], white, [cols[b], cols[c], cols[d]], lum_sorted=sorted(lum))
    if result is None:
        return None
    names, colour_conf = result
    (ax, ay), (bx, by), (qx, qy), (dx, dy) = (pts[i] for i in (a, b, c, d))
    up = (ax - qx + bx - dx, ay - qy + by - dy)          # the tag's +Y axis, twice
    right = (bx - ax + dx - qx, by - ay + dy - qy)       # the tag's +X axis, twice
    ang_up = math.degrees(math.atan2(up[0], -up[1]))
    ang_right = math.degrees(math.atan2(right[0], -right[1])) - 90.0
    diff = (ang_right - ang_up + 180.0) % 360.0 - 180.0
    rot = ang_up + diff / 2
    rot = (rot + 180.0) % 360.0 - 180.0
    if rot <= -180.0:
        rot += 360.0
    sides = [math.dist(pts[i], pts[(i + 1) % 4]) for i in range(4)]
    shape_conf = max(0.0, 1.0 - 2.0 * (max(sides) - min(sides)) / max(sides))
    conf = max(0.0, min(1.0, colour_conf * (0.5 + 0.5 * shape_conf)))
    return TagSighting(
        value=value_of(*names),
        center=(cx, cy),
        rotation_deg=rot,
        circles=(pts[a], pts[b], pts[c], pts[d]),
        radius_px=radius,
        confidence=conf,
        colours=names,
    )

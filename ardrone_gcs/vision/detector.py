"""The tag detector: BGR picture in, ``TagSighting`` list out (circles, squares, order, colours).

Steps (the seed's 4.1.3, Appendices B and C; shared/spec/tags.md):

1. circles: pixels clearly darker than their local background (a grey-level dilation, i.e. the
   paper around them) are grouped into connected components; a component is a circle when its
   size, aspect and fill ratio are those of a disk and it does not touch the picture's edge;
2. squares: four circles of about the same area whose centres have four about equal sides, two
   about equal diagonals and a mean diagonal longer than the mean side, with a side about 100/30
   of the circle radius (which rejects "phantom" squares made of circles of several tags);
3. order: A = the darkest circle, D = the one farthest from A, B = the one met first going
   clockwise (on the picture) from A to D, C = the last;
4. colours: each coded circle is judged against the black circle and the white centre: its
   chroma direction (blue, red, green) or the lack of chroma (gray).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from ardrone_gcs.vision.colour import classify, luma, sample
from ardrone_gcs.vision.tagcode import CIRCLE_RADIUS_MM, SIDE_MM, value_of

#: half-size of the local-background window (px): more than a circle's diameter at 0.5 m
BACKGROUND_HALF = 12
DARK_RATIO = 0.74               # darker than this fraction of the local background ...
DARK_MIN = 24                   # ... and by at least this many grey levels
MIN_AREA, MAX_AREA = 4, 900     # circle areas in px after the opening (2.5 m .. 0.4 m)
WHITE_RATIO = 0.85             # the white centre: at least this fraction of the local background
PAPER_RATIO = 0.7              # paper between circles: this far from black to white
SIDE_PER_RADIUS = SIDE_MM / CIRCLE_RADIUS_MM
CORE_RATIO = 0.45              # second pass: the cores of the dark circles
_CROSS = cv2.getStructuringElement(cv2.MORPH_CROSS, (3, 3))
#: (threshold ratio, opening kernel) of each pass; later passes only add blobs not yet found
_LAYERS = ((DARK_RATIO, _CROSS), (CORE_RATIO, _CROSS))
_KERNEL = cv2.getStructuringElement(cv2.MORPH_RECT, (2 * BACKGROUND_HALF + 1, 2 * BACKGROUND_HALF + 1))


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


@dataclass(frozen=True, slots=True)
class _Blob:
    x: float
    y: float
    r: float
    area: float
    label: int
    box: tuple[int, int, int, int]
    layer: int = 0


@dataclass
class _Frame:
    """One picture's working images: grey, local background, the labels of each dark mask."""

    gray: np.ndarray
    bg: np.ndarray
    labels: list[np.ndarray]


def _components(mask: np.ndarray, layer: int, frame: _Frame, kernel: np.ndarray) -> list[_Blob]:
    mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, kernel)
    n, labels, stats, cent = cv2.connectedComponentsWithStats(mask, connectivity=8)
    frame.labels.append(labels)
    if n <= 1:
        return []
    st = stats[1:]
    x, y, w, h, area = st[:, 0], st[:, 1], st[:, 2], st[:, 3], st[:, 4]
    hgt, wid = mask.shape
    ok = (area >= MIN_AREA) & (area <= MAX_AREA)
    ok &= (x > 0) & (y > 0) & (x + w < wid) & (y + h < hgt)
    ok &= (w <= 2 * h + 1) & (h <= 2 * w + 1)
    fill = area / (w * h).astype(np.float64)
    ok &= (fill > 0.5) & (fill < 0.98)
    idx = np.flatnonzero(ok)
    rad = np.sqrt(area[idx] / math.pi)
    return [_Blob(float(cent[i + 1, 0]), float(cent[i + 1, 1]), float(r), float(area[i]), int(i + 1),
                  (int(x[i]), int(y[i]), int(w[i]), int(h[i])), layer)
            for i, r in zip(idx, rad)]


def find_circles(gray: np.ndarray) -> tuple[list[_Blob], _Frame]:
    """Disk-like dark blobs of ``gray`` (uint8, binary centroids) and the working images.

    Two thresholds: "darker than the paper" finds every circle, and "much darker" finds the
    cores of the dark circles (black, blue, red) when their blurred edge touches the floor.
    """
    bg = cv2.dilate(gray, _KERNEL)
    frame = _Frame(gray, bg, [])
    floor_lim = cv2.subtract(bg, DARK_MIN)
    blobs: list[_Blob] = []
    masks: dict[float, np.ndarray] = {}
    for layer, (ratio, kernel) in enumerate(_LAYERS):
        if ratio not in masks:
            lim = cv2.min(cv2.multiply(bg, ratio, dtype=cv2.CV_8U), floor_lim)
            masks[ratio] = cv2.compare(gray, lim, cv2.CMP_LT)
        found = _components(masks[ratio], layer, frame, kernel)
        if layer == 0:
            blobs = found
        else:
            if blobs and found:
                old = np.array([(o.x, o.y) for o in blobs])
                new = np.array([(b.x, b.y) for b in found])
                far = np.abs(new[:, None, :] - old[None, :, :]).sum(axis=2).min(axis=1) > 2.0
                blobs += [b for b, keep in zip(found, far) if keep]
            else:
                blobs += found
    return blobs, frame


def refine(frame: _Frame, blob: _Blob) -> _Blob:
    """Sub-pixel centre: darkness-weighted centroid over the blob and a one-pixel ring."""
    gray, bg, labels = frame.gray, frame.bg, frame.labels[blob.layer]
    x0, y0, w, h = blob.box
    hgt, wid = gray.shape
    xa, ya, xb, yb = max(x0 - 1, 0), max(y0 - 1, 0), min(x0 + w + 1, wid), min(y0 + h + 1, hgt)
    lab = labels[ya:yb, xa:xb]
    g = gray[ya:yb, xa:xb].astype(np.float32)
    inside = lab == blob.label
    paper = float(bg[ya:yb, xa:xb][inside].mean())
    dark = float(g[inside].min())
    wgt = (paper - g) * np.float32(1.0 / max(paper - dark, 1.0))
    np.clip(wgt, 0.0, 1.0, out=wgt)
    wgt[(wgt < 0.15) | ((lab != blob.label) & (lab != 0))] = 0.0
    m = cv2.moments(wgt)
    if m["m00"] <= 0:
        return blob
    return _Blob(xa + m["m10"] / m["m00"], ya + m["m01"] / m["m00"], math.sqrt(m["m00"] / math.pi),
                 blob.area, blob.label, blob.box)


def _close(a: float, b: float, tol: float) -> bool:
    return max(a, b) <= tol * min(a, b)


def find_squares(blobs: list[_Blob]) -> list[tuple[int, int, int, int]]:
    """Index quadruples (in order around the square) of blobs that form a tag's square."""
    n = len(blobs)
    if n < 4:
        return []
    pts = np.array([(b.x, b.y) for b in blobs])
    rad = np.array([b.r for b in blobs])
    d = np.hypot(pts[:, None, 0] - pts[None, :, 0], pts[:, None, 1] - pts[None, :, 1])
    rm = (rad[:, None] + rad[None, :]) / 2
    rr = np.maximum(rad[:, None], rad[None, :]) / np.minimum(rad[:, None], rad[None, :])
    near = (d > 1.8 * rm) & (d < 7.0 * rm) & (rr < 2.4)
    found: set[frozenset[int]] = set()
    out = []
    for i in range(n):
        nb = np.flatnonzero(near[i])
        for ja in range(len(nb)):
            for ka in range(ja + 1, len(nb)):
                j, k = int(nb[ja]), int(nb[ka])
                vj, vk = pts[j] - pts[i], pts[k] - pts[i]
                if abs(float(vj @ vk)) > 0.35 * d[i, j] * d[i, k] or not _close(d[i, j], d[i, k], 1.35):
                    continue
                guess = pts[j] + vk
                dist = np.hypot(pts[:, 0] - guess[0], pts[:, 1] - guess[1])
                m = int(np.argmin(dist))
                if m in (i, j, k) or dist[m] > 0.3 * (d[i, j] + d[i, k]) / 2:
                    continue
                quad = frozenset((i, j, m, k))
                if quad in found:
                    continue
                found.add(quad)
                out.append((i, j, m, k))
    return out


def is_square(quad: list[_Blob]) -> bool:
    """Appendix B on corners in order around (four sides and two diagonals about equal, mean
    diagonal longer than the mean side), plus about equal radii and the tag's side/radius ratio."""
    pts = [(b.x, b.y) for b in quad]
    sides = [math.dist(pts[i], pts[(i + 1) % 4]) for i in range(4)]
    diags = [math.dist(pts[0], pts[2]), math.dist(pts[1], pts[3])]
    if min(sides) <= 0 or max(sides) > 1.3 * min(sides) or not _close(diags[0], diags[1], 1.25):
        return False
    mean_side, mean_diag = sum(sides) / 4, sum(diags) / 2
    if mean_diag <= 1.2 * mean_side:
        return False
    r = [b.r for b in quad]
    if max(r) > 1.45 * min(r):
        return False
    ratio = mean_side / (sum(r) / 4)
    return 0.8 * SIDE_PER_RADIUS < ratio < 1.3 * SIDE_PER_RADIUS


def _intersection(p1: np.ndarray, p2: np.ndarray, p3: np.ndarray, p4: np.ndarray) -> np.ndarray:
    """Where line p1-p2 meets line p3-p4 (the mean of the four when they are parallel)."""
    d1, d2 = p2 - p1, p4 - p3
    den = d1[0] * d2[1] - d1[1] * d2[0]
    if abs(den) < 1e-9:
        return (p1 + p2 + p3 + p4) / 4
    t = ((p3[0] - p1[0]) * d2[1] - (p3[1] - p1[1]) * d2[0]) / den
    return p1 + t * d1


def order_circles(points: list[tuple[float, float]], black: int) -> tuple[int, int, int, int]:
    """Indices (A, B, C, D) of four square corners given the black one (Appendix C, y down).

    D is the farthest from A; B is met first going clockwise on the picture from A to D.
    """
    ax, ay = points[black]
    others = [i for i in range(4) if i != black]
    dd = max(others, key=lambda i: (points[i][0] - ax) ** 2 + (points[i][1] - ay) ** 2)
    rest = [i for i in others if i != dd]
    vx, vy = points[dd][0] - ax, points[dd][1] - ay

    def cross(i: int) -> float:
        return vx * (points[i][1] - ay) - vy * (points[i][0] - ax)

    b, c = sorted(rest, key=cross)
    return (black, b, c, dd)


def detect_tags(bgr: np.ndarray) -> list[TagSighting]:
    """Every whole tag in a BGR uint8 picture, as ``TagSighting``s (best confidence first)."""
    if bgr.ndim != 3 or bgr.shape[2] != 3 or bgr.dtype != np.uint8:
        raise ValueError("detect_tags needs a BGR uint8 picture")
    gray = cv2.cvtColor(bgr, cv2.COLOR_BGR2GRAY)
    blobs, frame = find_circles(gray)
    out = []
    refined: dict[int, _Blob] = {}
    for quad in find_squares(blobs):
        for i in quad:
            if i not in refined:
                refined[i] = refine(frame, blobs[i])
        corners = [refined[i] for i in quad]
        s = _sighting(bgr, corners, frame) if is_square(corners) else None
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


def _sighting(bgr: np.ndarray, quad: list[_Blob], frame: _Frame) -> TagSighting | None:
    pts = [(b.x, b.y) for b in quad]
    radius = sum(b.r for b in quad) / 4
    patch = max(1.0, radius * 0.9)
    cols = [sample(bgr, p, patch) for p in pts]
    arr = [np.array(p) for p in pts]
    centre = _intersection(arr[0], arr[2], arr[1], arr[3])
    white = sample(bgr, (float(centre[0]), float(centre[1])), patch)
    lum = [luma(c) for c in cols]
    black = int(np.argmin(lum))
    lw, lb = luma(white), lum[black]
    cu, cv = int(round(float(centre[0]))), int(round(float(centre[1])))
    if not (0 <= cu < frame.bg.shape[1] and 0 <= cv < frame.bg.shape[0]) or lw < WHITE_RATIO * frame.bg[cv, cu]:
        return None                             # the centre is not the paper's white
    for i in range(4):                          # paper between neighbouring circles
        mid = (arr[i] + arr[(i + 1) % 4]) / 2
        if luma(sample(bgr, (float(mid[0]), float(mid[1])), 1)) < lb + PAPER_RATIO * (lw - lb):
            return None
    a, b, c, d = order_circles(pts, black)
    result = classify(cols[a], white, [cols[b], cols[c], cols[d]], lum_sorted=sorted(lum))
    if result is None:
        return None
    names, colour_conf = result
    pa, pb, pc, pd = (arr[i] for i in (a, b, c, d))
    up = (pa - pc) + (pb - pd)                  # the tag's +Y axis, twice
    right = (pb - pa) + (pd - pc)               # the tag's +X axis, twice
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
        center=(float(centre[0]), float(centre[1])),
        rotation_deg=rot,
        circles=(pts[a], pts[b], pts[c], pts[d]),
        radius_px=radius,
        confidence=conf,
        colours=names,
    )

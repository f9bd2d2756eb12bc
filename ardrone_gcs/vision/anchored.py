"""A tag's square found from one circle: the other three where the square's geometry puts them.

Under a long exposure (30 ms at 1 m/s and 120 deg/s) and a lamp's glare spot, a coded circle is
smeared over the paper around it and lifted towards the paper's level: it is no longer "clearly
darker" than its background anywhere, or only a fragment of it is, and the square finder gets
none, one or two of the four circles (the harsh set of ``benchmarks/tag_detect.py``: 0-2 of 4
in 36-75 % of its failures, per altitude band). But a found circle of radius r says where the others can be: at the side
``SIDE_PER_RADIUS`` x r and its diagonal, at one unknown angle. ``propose`` tries the angles
(and a few scales, the radius of a blurred circle being uncertain) on a box-smoothed darkness
map (darkness = 1 - level / local background, so a glare spot's level cancels): where all three
other corners are darker than the paper and the centre is not, each corner is placed at the peak
of the smoothed darkness near its prediction. The detector then checks the square and reads it
as one the circle finder gave (white centre, paper between and around the circles, colours),
plus stricter checks (``detector._anchored``): this module only proposes squares.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from ardrone_gcs.vision.squares import SIDE_PER_RADIUS

#: anchors up to this radius (px): a 30 mm circle from 0.5 m up (cameramodel.FX = 182 px:
#: 10.9 px at 0.5 m, 9.1 px at 0.6 m, the benchmark's lowest); a larger blob is no circle of a
#: tag at a height this search is for (on the speed set: an ArUco marker's black body)
MAX_RADIUS = 11.0
#: the angle step (deg) of the search: at the side's distance, half a step moves a corner by
#: 3.33 r x 0.087 = 0.29 r, still on the circle (the peak search then centres it)
ANGLE_STEP_DEG = 10.0
#: the side as a multiple of ``SIDE_PER_RADIUS`` x the anchor's radius (a blurred circle's
#: radius, from its darkness-weighted area, is within about 15 % of the true one)
SCALES = (0.85, 1.0, 1.15)
#: each other corner's box-mean darkness at least this (a first choice, not tuned: at their
#: true places the weakest circle of the harsh set's unread tags read 0.00-0.47, under 0.06 in
#: about half of them, where glare and blur leave a few grey levels) ...
CORNER_DARK = 0.06
#: ... and the centre's at most this (the white centre of those tags: under 0.01 in 19 of 20,
#: up to 0.17 where a blurred circle reaches it)
CENTRE_DARK = 0.04


def darkness_integral(gray: np.ndarray, bg: np.ndarray) -> np.ndarray:
    """Integral image (h+1, w+1) of the darkness 1 - gray / background in 1/255 steps
    (``_box_means`` gives 0..1; the background, a closing, is never below the picture)."""
    d = cv2.divide(cv2.subtract(bg, gray), cv2.max(bg, 1), scale=255.0)     # uint8, 0..255
    return cv2.integral(d)                                                    # int32, exact


def _box_means(ii: np.ndarray, xs: np.ndarray, ys: np.ndarray, half: int | np.ndarray) -> np.ndarray:
    """Mean darkness of the (2 half + 1)^2 boxes centred on the nearest pixels of (xs, ys)
    (``half`` one size for all, or one per point; boxes clamped into the picture)."""
    h, w = ii.shape[0] - 1, ii.shape[1] - 1
    stride = w + 1
    hf = np.asarray(half, dtype=np.intp)
    xi = np.minimum(np.maximum(np.rint(xs).astype(np.intp), hf), w - 1 - hf)
    yi = np.minimum(np.maximum(np.rint(ys).astype(np.intp), hf), h - 1 - hf)
    flat = ii.ravel()
    top = (yi - hf) * stride
    bot = (yi + hf + 1) * stride
    left, right = xi - hf, xi + hf + 1
    s = flat[bot + right] - flat[top + right] - flat[bot + left] + flat[top + left]
    return s / (255.0 * (2 * hf + 1) ** 2)


_ANGLES = np.radians(np.arange(0.0, 360.0, ANGLE_STEP_DEG))
#: corner offsets in units of the side, for the square (A, B, D, C) at angle 0: B at the side
#: along the angle, C a quarter turn on, D the diagonal, and the centre
_UNIT = np.array([[1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.5, 0.5],
                  [0.5, 0.0], [1.0, 0.5], [0.5, 1.0], [0.0, 0.5]])
#: the mid-sides' darkness counts this much against a proposal (paper between the circles; a
#: long blur darkens it a little)
MID_WEIGHT = 0.5


def _unit_offsets() -> np.ndarray:
    """(2 senses x scales x angles, 8, 2): the offsets of ``_UNIT`` per sense, scale and angle,
    in units of ``SIDE_PER_RADIUS`` x the radius."""
    out = []
    for sense in (1.0, -1.0):
        for k in SCALES:
            c, s = np.cos(_ANGLES), sense * np.sin(_ANGLES)
            ox = k * (_UNIT[None, :, 0] * c[:, None] - _UNIT[None, :, 1] * s[:, None])
            oy = k * (_UNIT[None, :, 0] * s[:, None] + _UNIT[None, :, 1] * c[:, None])
            out.append(np.stack([ox, oy], axis=2))
    return np.concatenate(out) * SIDE_PER_RADIUS


_OFFSETS = _unit_offsets()
_KEY_X = np.ascontiguousarray(_OFFSETS[:, :4, 0])
_KEY_Y = np.ascontiguousarray(_OFFSETS[:, :4, 1])
_LO = _OFFSETS[:, :3].min(axis=1)           # the corners' bounding box, per proposal
_HI = _OFFSETS[:, :3].max(axis=1)


def propose(ii: np.ndarray, anchors: list[tuple[float, float, float]]
            ) -> list[tuple[tuple[float, float], tuple[float, float], tuple[float, float]] | None]:
    """For each anchor (x, y, radius): the best proposal (B, D, C) of a square with a corner
    there, or None.

    Corners in order around: A, B, D, C (B and C the neighbours of A, D its opposite); both
    turning senses and every angle and scale are scored together: the darkness of the least
    dark other corner, less the centre's and (``MID_WEIGHT``) the mid-sides' (paper). All the
    anchors of a picture at once (numpy's cost is per call here, not per point).
    """
    h, w = ii.shape[0] - 1, ii.shape[1] - 1
    a = np.array(anchors, dtype=np.float64).reshape(-1, 3)
    ax, ay, r = a[:, 0:1], a[:, 1:2], a[:, 2:3]
    half = np.maximum(1, np.rint(0.5 * a[:, 2])).astype(np.intp)
    inside = ((ax + r * _LO[None, :, 0] >= r) & (ay + r * _LO[None, :, 1] >= r)
              & (ax + r * _HI[None, :, 0] <= w - 1 - r) & (ay + r * _HI[None, :, 1] <= h - 1 - r))
    # the three corners and the centre first, the mid-sides only where those pass
    d = _box_means(ii, (ax[:, :, None] + r[:, :, None] * _KEY_X[None]).ravel(),
                   (ay[:, :, None] + r[:, :, None] * _KEY_Y[None]).ravel(),
                   np.repeat(half, _KEY_X.size)).reshape(len(a), -1, 4)
    corner = d[:, :, :3].min(axis=2)
    ai, pi = np.nonzero(inside & (corner >= CORNER_DARK) & (d[:, :, 3] <= CENTRE_DARK))
    out: list[tuple[tuple[float, float], tuple[float, float], tuple[float, float]] | None] = [None] * len(a)
    if len(ai) == 0:
        return out
    px = a[ai, 0:1] + a[ai, 2:3] * _OFFSETS[pi, :, 0]
    py = a[ai, 1:2] + a[ai, 2:3] * _OFFSETS[pi, :, 1]
    mids = _box_means(ii, px[:, 4:].ravel(), py[:, 4:].ravel(), np.repeat(half[ai], 4)).reshape(len(ai), 4)
    score = corner[ai, pi] - np.maximum(d[ai, pi, 3], MID_WEIGHT * mids.max(axis=1))
    best: dict[int, int] = {}
    for k in np.argsort(-score, kind="stable").tolist():
        best.setdefault(int(ai[k]), k)
    for j, k in best.items():
        out[j] = ((float(px[k, 0]), float(py[k, 0])), (float(px[k, 1]), float(py[k, 1])),
                  (float(px[k, 2]), float(py[k, 2])))
    return out


#: a proposed square's circles are each ringed by paper: the box darkness at the circle over the
#: mean box darkness at 8 points 1.7 radii around it is at least this (true tags of the realistic
#: and harsh sets through this search: 1 % below 2.1; squares that went out from a tag's edge
#: circle onto the floor beside it: half of them below 1.6)
RINGED = 2.1
_RING8 = np.column_stack([np.cos(np.arange(8) * np.pi / 4), np.sin(np.arange(8) * np.pi / 4)])


def ringed_each(ii: np.ndarray, pts: list[tuple[float, float]], rs: list[float]) -> np.ndarray:
    """For each circle at ``pts`` (radii ``rs``), whether it is much darker than the ring around it."""
    c = np.array(pts, dtype=np.float64)
    r = np.array(rs, dtype=np.float64)
    half = np.maximum(1, np.rint(0.5 * r)).astype(np.intp)
    dc = _box_means(ii, c[:, 0], c[:, 1], half)
    rx = (c[:, 0:1] + 1.7 * r[:, None] * _RING8[None, :, 0]).ravel()
    ry = (c[:, 1:2] + 1.7 * r[:, None] * _RING8[None, :, 1]).ravel()
    dr = _box_means(ii, rx, ry, np.repeat(np.maximum(1, half // 2), 8)).reshape(len(c), 8).mean(axis=1)
    return np.asarray(dc >= RINGED * np.maximum(dr, 0.01))


#: ``ringed_quick``'s factor: looser than ``RINGED`` (single pixels, not box means), a cheap
#: first look that spares the darkness map on most pictures without a missed tag
RINGED_QUICK = 1.5
_RING8_LIST = [(math.cos(k * math.pi / 4), math.sin(k * math.pi / 4)) for k in range(8)]


def ringed_quick(gray: np.ndarray, bg: np.ndarray, x: float, y: float, r: float) -> bool:
    """Whether the pixel at (x, y) is much darker than 8 pixels 1.7 ``r`` around it (relative
    to the background; pure Python: a few lookups beat numpy's per-call cost here)."""
    h, w = gray.shape
    g, b = gray.item, bg.item
    u, v = int(round(x)), int(round(y))
    if not (0 <= u < w and 0 <= v < h):
        return False
    centre = 1.0 - g(v, u) / max(b(v, u), 1)
    ring = 0.0
    for cx, cy in _RING8_LIST:
        uu = min(max(int(round(x + 1.7 * r * cx)), 0), w - 1)
        vv = min(max(int(round(y + 1.7 * r * cy)), 0), h - 1)
        ring += max(0.0, 1.0 - g(vv, uu) / max(b(vv, uu), 1))
    return centre >= RINGED_QUICK * max(ring / 8, 0.01)


#: a twin square: at a neighbouring square's new corners, circles ringed by paper (``RINGED``)
#: with at least this fraction of the darkness of the proposal's weakest corner
TWIN_DARK = 0.8


def has_twin(ii: np.ndarray, quad: list[tuple[float, float]], r: float) -> bool:
    """Whether a square beside ``quad`` (corners in order around) across one of its sides, or
    through one of its corners, has dark circles at its new corners too.

    A square proposed out from a tag's edge circle shares one or two circles with the tag, and
    the tag itself is then that neighbour; a tag's own neighbours lie on the floor (200 mm from
    its centre, other tags' circles at least 330 mm away).
    """
    q = np.array(quad, dtype=np.float64)
    half = max(1, int(round(0.5 * r)))
    own = float(_box_means(ii, q[:, 0], q[:, 1], half).min())
    # 2 q_i - q_j for every ordered pair: the mirror of q_j through q_i
    i, j = np.nonzero(~np.eye(4, dtype=bool))
    pts = 2 * q[i] - q[j]
    h, w = ii.shape[0] - 1, ii.shape[1] - 1
    seen = (pts[:, 0] >= 0) & (pts[:, 0] <= w - 1) & (pts[:, 1] >= 0) & (pts[:, 1] <= h - 1)
    dark = (_box_means(ii, pts[:, 0], pts[:, 1], half) >= max(CORNER_DARK, TWIN_DARK * own)) & seen
    if dark.any():
        # and ringed by paper, as circles are (``RINGED``): the floor beyond a tag's paper, 50 mm
        # past its edge there, is darker than the paper, and a proposal's weakest corner under a
        # glare spot may be only CORNER_DARK dark, so without it a dark floor was a twin to
        # ~1 in 20 of the harsh set's true tags (44.5 -> 48.5 % read in 1.0-1.6 m, 0 wrong)
        k = np.nonzero(dark)[0]
        dark[k] = ringed_each(ii, [(float(x), float(y)) for x, y in pts[k]], [r] * len(k))
    d = {(int(a), int(b)): bool(k) for a, b, k in zip(i, j, dark)}
    for a in range(4):
        n1, n2, opp = (a + 1) % 4, (a + 3) % 4, (a + 2) % 4
        if d[(a, n1)] and d[(a, n2)] and d[(a, opp)]:
            return True                         # the square through corner a
        # across side a - n1: the new corners mirror n2 through a and opp through n1
        if d[(a, n2)] and d[(n1, opp)]:
            return True
    return False


def ringed(ii: np.ndarray, pts: list[tuple[float, float]], r: float) -> bool:
    """Whether each circle at ``pts`` (radius ``r``) is much darker than the ring around it."""
    return bool(ringed_each(ii, pts, [r] * len(pts)).all())


def peaks(ii: np.ndarray, guesses: list[tuple[float, float]], r: float) -> list[tuple[float, float]]:
    """For each guess, the centre of the darkest r-sized box near it (within 0.6 radii), sub-pixel
    by a parabola through the box means either side of it."""
    h, w = ii.shape[0] - 1, ii.shape[1] - 1
    half = max(1, int(round(0.5 * r)))
    reach = max(1, int(math.ceil(0.6 * r)))
    n = 2 * reach + 1
    o = np.arange(-reach, reach + 1)
    g = np.rint(np.array(guesses, dtype=np.float64)).astype(np.intp)
    # window centres kept inside the picture, so that every box of a window is
    gx = np.clip(g[:, 0], half + reach, w - 1 - half - reach)
    gy = np.clip(g[:, 1], half + reach, h - 1 - half - reach)
    xs = gx[:, None, None] + o[None, None, :]
    ys = gy[:, None, None] + o[None, :, None]
    xs, ys = np.broadcast_to(xs, (len(g), n, n)), np.broadcast_to(ys, (len(g), n, n))
    d = _box_means(ii, xs.ravel(), ys.ravel(), half).reshape(len(g), n, n)
    out = []
    for k in range(len(g)):
        dk = d[k]
        iy, ix = np.unravel_index(int(np.argmax(dk)), dk.shape)

        def vertex(m: float, c0: float, p: float) -> float:
            den = m - 2 * c0 + p
            return 0.0 if den >= 0 else max(-0.5, min(0.5, 0.5 * (m - p) / den))

        fx = vertex(dk[iy, ix - 1], dk[iy, ix], dk[iy, ix + 1]) if 0 < ix < n - 1 else 0.0
        fy = vertex(dk[iy - 1, ix], dk[iy, ix], dk[iy + 1, ix]) if 0 < iy < n - 1 else 0.0
        out.append((float(gx[k] + o[ix]) + fx, float(gy[k] + o[iy]) + fy))
    return out

"""The square finder (the seed's Appendix B) and the point ordering (Appendix C) of the detector.

Squares are searched from each candidate corner A: two neighbours B, C at about the same
distance and at about a right angle predict the fourth corner B + C - A. A found fourth
corner makes a candidate square (checked by ``is_square``); a missing one makes a "partial"
square whose predicted corner the detector looks at again.
"""

from __future__ import annotations

import math
from typing import Protocol, Sequence

import numpy as np

from ardrone_gcs.vision.tagcode import CIRCLE_RADIUS_MM, SIDE_MM

SIDE_PER_RADIUS = SIDE_MM / CIRCLE_RADIUS_MM      # 100 mm side / 30 mm radius


class Point(Protocol):
    """Anything with a centre (x, y) and a radius r, in pixels (read only: a frozen Blob)."""

    @property
    def x(self) -> float: ...

    @property
    def y(self) -> float: ...

    @property
    def r(self) -> float: ...


def _close(a: float, b: float, tol: float) -> bool:
    return max(a, b) <= tol * min(a, b)


def find_squares(blobs: Sequence[Point]) -> tuple[list[tuple[int, int, int, int]],
                                                  list[tuple[int, int, int, tuple[float, float], float]]]:
    """Candidate squares as index quadruples in order around, and partial squares.

    A partial square is (a, b, c, predicted fourth corner, mean radius) for corners b - a - c
    at a right angle with no blob near the fourth corner.
    """
    n = len(blobs)
    if n < 3:
        return [], []
    xs = [b.x for b in blobs]
    ys = [b.y for b in blobs]
    rs = [b.r for b in blobs]
    near = _neighbours(xs, ys, rs) if n > NUMPY_ABOVE else _neighbours_py(xs, ys, rs)
    quads: list[tuple[int, int, int, int]] = []
    partial: list[tuple[int, int, int, tuple[float, float], float]] = []
    seen: set[frozenset[int]] = set()
    for i in range(n):
        nb = near[i]
        for ja in range(len(nb)):
            j = nb[ja]
            vjx, vjy = xs[j] - xs[i], ys[j] - ys[i]
            dj = math.hypot(vjx, vjy)
            for ka in range(ja + 1, len(nb)):
                k = nb[ka]
                vkx, vky = xs[k] - xs[i], ys[k] - ys[i]
                dk = math.hypot(vkx, vky)
                if abs(vjx * vkx + vjy * vky) > 0.35 * dj * dk or not _close(dj, dk, 1.35):
                    continue
                gx, gy = xs[j] + vkx, ys[j] + vky
                tol2 = (0.3 * (dj + dk) / 2) ** 2
                best, best_d = -1, tol2
                for m in near[j]:
                    if m != i and m != k:
                        d2 = (xs[m] - gx) ** 2 + (ys[m] - gy) ** 2
                        if d2 < best_d:
                            best, best_d = m, d2
                if best < 0:
                    key = frozenset((i, j, k, -1))
                    if key not in seen:
                        seen.add(key)
                        partial.append((i, j, k, (gx, gy), (rs[i] + rs[j] + rs[k]) / 3))
                    continue
                quad = frozenset((i, j, best, k))
                if quad not in seen:
                    seen.add(quad)
                    quads.append((i, j, best, k))
    return quads, partial


#: above this many candidates the pairs are compared in numpy (its cost is per call, Python's
#: per pair: 0.02 vs 0.04 ms on the speed set's 7 candidates, 1.26 vs 0.2 ms on a photographic
#: floor's 55)
NUMPY_ABOVE = 14


def _neighbours_py(xs: list[float], ys: list[float], rs: list[float]) -> list[list[int]]:
    """For each candidate, the others of about its radius a plausible side or diagonal away
    (ascending)."""
    n = len(xs)
    near: list[list[int]] = [[] for _ in range(n)]
    for i in range(n):
        for j in range(i + 1, n):
            rm = (rs[i] + rs[j]) / 2
            if max(rs[i], rs[j]) > 2.4 * min(rs[i], rs[j]):
                continue
            d = math.hypot(xs[i] - xs[j], ys[i] - ys[j])
            if 1.8 * rm < d < 7.0 * rm:
                near[i].append(j)
                near[j].append(i)
    return near


def _neighbours(xs: list[float], ys: list[float], rs: list[float]) -> list[list[int]]:
    """``_neighbours_py`` on all pairs at once (numpy)."""
    x, y, r = np.array(xs), np.array(ys), np.array(rs)
    rm = (r[:, None] + r[None]) * 0.5
    d = np.hypot(x[:, None] - x[None], y[:, None] - y[None])
    ok = (np.maximum(r[:, None], r[None]) <= 2.4 * np.minimum(r[:, None], r[None])) & (1.8 * rm < d) & (d < 7.0 * rm)
    ii, jj = np.nonzero(ok)                 # row by row, each row ascending
    cols = jj.tolist()
    ends = np.cumsum(np.bincount(ii, minlength=len(xs))).tolist()
    return [cols[a:b] for a, b in zip([0] + ends[:-1], ends)]


def is_square(quad: Sequence[Point]) -> bool:
    """Appendix B on corners in order around (four sides and two diagonals about equal, the
    mean diagonal longer than the mean side), plus about equal radii and the tag's side/radius."""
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


def order_circles(points: Sequence[tuple[float, float]], black: int) -> tuple[int, int, int, int]:
    """Indices (A, B, C, D) of four square corners given the black one (Appendix C, y down).

    D is the farthest from A; B is met first going clockwise on the picture from A to D (the
    seed's rule, written with a cross product so that it holds at every angle).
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

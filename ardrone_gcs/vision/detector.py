"""The tag detector: BGR picture in, ``TagSighting`` list out (circles, squares, order, colours).

Steps (the seed's 4.1.3, Appendices B and C; docs/tags.md):

1. circles (``vision/circles.py``): blobs clearly darker than their local background, opened,
   grouped into connected components and kept when disk-like and clear of the picture's edge;
2. squares (``vision/squares.py``): four circles with four about equal sides, two about equal
   diagonals, a mean diagonal longer than the mean side, about equal radii and a side about
   100/30 of the radius (which rejects "phantom" squares made of circles of several tags); where
   three circles make a right angle, the fourth is looked for again where it should be;
   then, from each remaining candidate ringed by paper with another one a side or a diagonal
   away (``vision/anchored.py``), the square its geometry predicts at the best angle, its
   corners placed at the darkness peaks (a long exposure with a glare spot leaves the circle
   finder one or two circles of four); such a proposal passes stricter checks (``_anchored``);
3. checks, each against the paper's level *beside* the sample (the local background, a grey
   closing that follows a shadow edge or a glare spot across the tag): the centre is white
   paper, and so is the paper between neighbouring circles, of the centre's tint;
4. order: A = the darkest colourless circle (relative to the paper beside it: a glare spot can
   lift the black circle above a coloured one, never give it a colour), D = the farthest from
   A, B = the one met first going clockwise (on the picture) from A to D, C = the last;
5. colours (``vision/colour.py``): each coded circle is judged against the black circle and the
   paper beside it (the centre's tint at the local paper level): its chroma direction (blue,
   red, green) or the lack of chroma (gray); a gray must be lighter than a floor's dark spot,
   a weak reading is no reading (a wrong value costs more than a missed picture).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import cv2
import numpy as np

from ardrone_gcs.vision import anchored
from ardrone_gcs.vision.circles import (BLACK_RATIO, CORE_RATIO, Blob, background, colour_background, find_circles,
                                        find_circles_deeper, find_core, refine)
from ardrone_gcs.vision.colour import MIN_CONFIDENCE, PAPER_LIGHT, bilinear, chroma, classify, luma, patch_offsets
from ardrone_gcs.vision.squares import find_squares, is_square, order_circles
from ardrone_gcs.vision.tagcode import value_of

__all__ = ["TagSighting", "detect_tags", "order_circles"]

WHITE_RATIO = 0.85             # the white centre: at least this fraction of the local background
#: the black circle's colour spread (max - min channel) is below this fraction of the paper's
#: level (coded colours: 0.4-0.55 of it through the simulated camera, gray and black < 0.1)
BLACK_SPREAD = 0.2
#: with a gray circle, the black one is at most this fraction of the paper beside it (printed
#: black reads 0.08-0.41 through the simulated camera without glare; a glare spot lifts it: 0.45
#: (session 4) refused 1 in 20 of the harsh set's true tags. The dark spots of a photographic
#: floor that passed for four gray circles in session 4 read 0.46-0.64, but the checks added
#: since (each coded circle ringed by paper, the paper's tint, a proposal's stricter checks)
#: refuse them now: with this rule off, 0 tags on 5,000 photographic bare floors (the benchmark's
#: 2,000 and seed 41's 3,000) and 0 wrong values. Harsh set at 0.45 / 0.6 / 0.75 / off:
#: 52.5 / 51.0 / 46.0, 56.0 / 52.5 / 48.0, 56.0 / 53.0 / 48.0, the same %; 0.6 keeps it a
#: margin below the floor spots' upper reading)
GRAY_BLACK_MAX = 0.6
#: the paper between neighbouring circles has the centre's tint (colour / lightness, per channel,
#: within this): shade and glare change the paper's level, not its colour; a brown floor's
#: lightest streaks between two circles of a tag and two dark knots of the wood do not
PAPER_TINT = 0.15
#: every coded circle is ringed by paper: the mean lightness of 8 points at 1.5 radii from its
#: centre, relative to the paper level there, is at least this (the simulated camera's tags:
#: 0.2 % of them below, the harsh set included; the floor's dark spots that made a square with
#: two circles of a tag cut by the picture's edge: 0.76-0.83)
RING_RADII = 1.5
RING_MIN = 0.85
_RING = np.column_stack([np.cos(np.arange(8) * np.pi / 4), np.sin(np.arange(8) * np.pi / 4)])
#: two neighbouring circles read as one colour, one of them less than this fraction as coloured
#: as the other: the weak one may be the strong one's bleeding (a gray beside a blue at 1.7 m
#: read blue at 0.26 of its neighbour's chroma); not reported
BLEED_RATIO = 0.4
PAPER_RATIO = 0.7              # paper between circles: this far from black to white ...
#: ... on both sides of one pair of opposite sides; the other pair's may read down to this: a
#: motion blur along one side's direction smears its two circles over the gap between them (a
#: 4 px gap at 1.6-2 m under the harsh set's 30 ms exposure, the blur 10-13 px along that side)
#: and spares the sides across it
PAPER_RATIO_BLURRED = 0.5
#: such a blur smears the black circle along those sides too: its darkness (1 - level / paper)
#: SMEAR_RADII radii from its centre along them, less that across them, in units of its own
#: darkness, is at least SMEAR_MIN (the harsh set's squares with a darkened side: true tags read
#: 0.21-0.60, a square of two tag circles and two floor points beside them -0.33-0.09)
SMEAR_RADII = 1.3
SMEAR_MIN = 0.15
_LUMA = np.array([0.114, 0.587, 0.299])
_NEXT = np.array([1, 2, 3, 0], dtype=np.intp)   #: each circle's neighbour around the square
DEEP_RATIOS = (CORE_RATIO, BLACK_RATIO)   # second look, when the first found no tag (decreasing)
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
    #: read only against the paper's own colour beside each circle (``_sighting``'s second
    #: reading): a weaker reading, which never takes out a sighting read plainly (``_drop_overlaps``)
    rescued: bool = field(default=False, compare=False, repr=False)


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


class _PaperColour:
    """The paper's colour beside any point of one picture (``circles.colour_background``),
    worked out the first time a sighting asks for it (most pictures never do)."""

    __slots__ = ("_bgr", "_closed")

    def __init__(self, bgr: np.ndarray) -> None:
        self._bgr = bgr
        self._closed: np.ndarray | None = None

    def at(self, pts: np.ndarray) -> np.ndarray:
        """The paper's BGR colour (float32, n x 3) at the nearest pixels of ``pts`` (n x 2)."""
        if self._closed is None:
            self._closed = colour_background(self._bgr)
        h, w = self._closed.shape[:2]
        ij = np.minimum(np.maximum(np.rint(pts).astype(np.intp), 0), (w - 1, h - 1))
        return self._closed[ij[:, 1], ij[:, 0]].astype(np.float32)


def _detect_one_scale(bgr: np.ndarray) -> list[TagSighting]:
    gray = cv2.cvtColor(bgr, cv2.COLOR_BGR2GRAY)
    bg = background(gray)
    blobs = find_circles(gray, bg)
    memo: dict[object, object] = {}
    paper = _PaperColour(bgr)
    out = _search(bgr, gray, bg, blobs, memo, paper)
    if not out:
        # nothing found: look again for the cores of dark circles that a blur merged with a
        # dark floor (this costs a little more on pictures without tags only)
        extra = _largest(find_circles_deeper(gray, bg, DEEP_RATIOS))
        keep: list[Blob] = []
        for b in extra:
            if all(abs(b.x - o.x) + abs(b.y - o.y) > 2.0 for o in blobs + keep):
                keep.append(b)
        if keep:
            out = _search(bgr, gray, bg, blobs + keep, memo, paper)
    return _drop_overlaps(out + _anchored(bgr, gray, bg, blobs, out, paper))


#: at most this many circle candidates not in a found tag anchor a search from one circle
MAX_ANCHORS = 24
#: two tags' centres are at least MIN_SPACING_MM (400 mm = 13.3 circle radii) apart: a proposal
#: (or an anchor) within this many radii of a found tag's centre is not a tag of its own
SPACING_RADII = 8.0
#: a proposed square's black circle is at most this fraction of the paper beside it (black
#: circles of the true tags it found: 0.09-0.79, 90 % below 0.49; a glare spot lifts the black
#: circle, and a gray or washed-out blue circle under it then passes for black, read 0.5-0.73);
#: and it is the darkest colourless circle in plain lightness too (a glare spot over a shadow
#: edge lifted a black circle to 0.64 of its shaded paper, a gray one in the light read 0.5)
ANCHORED_BLACK_MAX = 0.5
#: ... unless the black circle is the tag's only colourless one (every other circle's colour
#: spread at least ``BLACK_SPREAD``): then no gray can be the circle taken for black. Measured at
#: the true circles of 4,200 tags (the benchmark's realistic, harsh and harsh-parts sets and
#: seed 31's): printed grays' spread at most 0.136 (99 % below 0.096), black's at most 0.107,
#: the coded colours' 95 % above 0.19. Such a black circle may be lifted by a glare spot up to
#: this fraction of its paper (the harsh set's black circles so read, at their true corners, up
#: to 0.74; the tags read are the same at 0.8, 0.9 or 1.0: 0.8 keeps it the darker part)
ANCHORED_LONE_BLACK_MAX = 0.8
#: a proposed tag's paper beyond its circles: at this multiple of centre -> circle (1.7: 1.66
#: radii beyond the circle's centre along the diagonal, half way from the circle's edge to the
#: paper's corner) it has the centre's tint (``PAPER_TINT``); a square proposed out from a
#: tag's edge circle has floor there (the grass photograph: green "circles" on green floor)
OUTER_PAPER = 1.7
#: a square with a placed corner (a faint gray's, ``_search``) has its paper square at least
#: this many circle radii inside the picture ...
PAPER_IN_VIEW_RADII = 1.0
#: ... a square proposed from one circle (``_anchored``) need only have its paper square in the
#: picture, this many radii inside (a tag near the edge is as much a tag: with 0, the proposals
#: whose paper came within 1 radius of the edge read 270 true tags and 1 wrong value on the 14
#: cached sets of session 12, seeds 11 / 31 / 41, the wrong one's paper 0.51 radii inside), ...
ANCHORED_IN_VIEW_RADII = 0.0
#: ... and, when its paper is within ``PAPER_IN_VIEW_RADII`` of the edge, its value is steady
#: (``_steady``): the square moved by STEADY_SHIFT radii along the axes and the diagonals (its
#: corners are placed at darkness peaks, within ~1 px of the true circles) reads the same value
#: in at least STEADY_MIN of the 8 moves. Of those 270 true tags: 8 of 8 in 140, 4-7 in 115, 0-3
#: in 15; the wrong value (seed 31's tag 38 in the picture's corner, its green B circle read
#: gray at chroma 0.07) 2 of 8. Moved by 0.15 radii, no square of the 1,877 true proposed tags
#: on those sets read another value (one did at 0.25 and 0.3): a move loses a value, not swaps it
STEADY_SHIFT = 0.15
STEADY_MIN = 4
_NO_LABELS = np.zeros((1, 1), np.uint16)
#: two sightings whose circles are this close share a circle (``_drop_overlaps``)
SHARED_CIRCLE_PX = 1.5
#: a square's missing fourth corner is tried as a faint gray circle where the picture is at
#: least this much darker than the paper at its predicted centre (``colour.FAINT_GRAY_MAX``)
FAINT_AT_GUESS = 0.97
#: cheap gates before that try (pixel values, not the patch means ``_sighting`` judges): the
#: darkest found corner at most this fraction of its paper, the guess at least this far from
#: it to the paper (looser than FAINT_BLACK_MAX and PAPER_LIGHT: a gate, not the rule)
FAINT_GATE_BLACK = 0.35
FAINT_GATE_LIGHT = 0.8
#: ... where it reads lighter than ``colour.PAPER_LIGHT`` between black and white (anything
#: darker would have been found as a circle) ...
#: ... and a faint gray is read only beside a black circle at most this fraction of its paper
#: (no glare on the tag; the harsh set's blurred black circles at 1.6-2 m read 0.08-0.18)
FAINT_BLACK_MAX = 0.3
#: an anchor's partner: another candidate a side (or a diagonal) of its square away, the side
#: from the anchor's radius within these factors (a blurred fragment's radius is smaller: under
#: the harsh set's 30 ms blur and glare the found part of a circle had 0.5-0.9 of its true
#: radius; an upper factor of 1.25 read 50.0 / 49.5 / 45.5 % of the benchmark's harsh set, 1.7
#: 50.5 / 50.0 / 45.5 %, 0 wrong values either way)
PARTNER_SIDE = (0.7, 1.7)


def _with_partner(free: list[Blob], blobs: list[Blob]) -> list[Blob]:
    """The blobs of ``free`` with another of ``blobs`` a side or a diagonal of their square away
    (the side from the blob's radius, within ``PARTNER_SIDE``); numpy only for many blobs."""
    lo, hi = PARTNER_SIDE
    if len(free) * len(blobs) <= 200:
        out = []
        for a in free:
            s2 = (anchored.SIDE_PER_RADIUS * a.r) ** 2
            bands = (lo * lo * s2, hi * hi * s2, 2 * lo * lo * s2, 2 * hi * hi * s2)
            for o in blobs:
                d2 = (a.x - o.x) ** 2 + (a.y - o.y) ** 2
                if o is not a and (bands[0] < d2 < bands[1] or bands[2] < d2 < bands[3]):
                    out.append(a)
                    break
        return out
    fa = np.array([(b.x, b.y, b.r) for b in free])
    xy = np.array([(b.x, b.y) for b in blobs])
    dist = np.sqrt(((fa[:, None, :2] - xy[None]) ** 2).sum(axis=2)) / (anchored.SIDE_PER_RADIUS * fa[:, 2:3])
    partner = (((dist > lo) & (dist < hi)) | ((dist > lo * math.sqrt(2)) & (dist < hi * math.sqrt(2))))
    return [b for b, k in zip(free, partner.any(axis=1).tolist()) if k]


def _anchored(bgr: np.ndarray, gray: np.ndarray, bg: np.ndarray, blobs: list[Blob],
              found: list[TagSighting], paper: _PaperColour | None = None) -> list[TagSighting]:
    """Tags proposed from one circle each (``vision/anchored.py``), checked as any other.

    Tags are at least ``MIN_SPACING_MM`` apart (the tag table's rule): no anchor near a tag
    already found, no proposal whose centre is near another tag's; and the whole tag (its paper
    square) is in the picture (a tag cut by the picture's edge offers squares that go out onto
    the floor beside it), its value steady when the paper nears the edge (``_steady``).
    """
    out: list[TagSighting] = []

    def clear(x: float, y: float) -> bool:
        return all(math.dist((x, y), s.center) > SPACING_RADII * s.radius_px for s in found + out)

    lim = [(s.center[0], s.center[1], (SPACING_RADII * s.radius_px) ** 2) for s in found]
    free = [b for b in blobs if b.r <= anchored.MAX_RADIUS
            and all((b.x - x) ** 2 + (b.y - y) ** 2 > m for x, y, m in lim)]
    if not free or len(blobs) < 2:
        return []
    # ... with another candidate where a neighbour or the opposite corner of its square could be
    # (the harsh set's tags read this way: 97 % have one; it spares most pictures the search)
    free = _with_partner(free, blobs)
    free = sorted(free, key=lambda b: -b.area)[:MAX_ANCHORS]
    free = [b for b in free if anchored.ringed_quick(gray, bg, b.x, b.y, b.r)]
    if not free:
        return []
    ii = anchored.darkness_integral(gray, bg)
    # an anchor is a circle ringed by paper (as every corner of the square will have to be)
    keep = anchored.ringed_each(ii, [(b.x, b.y) for b in free], [b.r for b in free])
    anchors = [refine(gray, bg, b) for b, k in zip(free, keep) if k]
    if not anchors:
        return []
    proposals = anchored.propose(ii, [(a.x, a.y, a.r) for a in anchors])
    for a, proposal in zip(anchors, proposals):
        if proposal is None or not clear(a.x, a.y):
            continue
        pts = anchored.peaks(ii, list(proposal), a.r)
        quad = [(a.x, a.y)] + pts
        cx, cy = sum(p[0] for p in quad) / 4, sum(p[1] for p in quad) / 4
        if not _paper_in_view(quad, a.r, gray.shape, ANCHORED_IN_VIEW_RADII):
            continue                        # the tag's paper square is not all in view
        if not clear(cx, cy):
            continue
        side = sum(math.dist(quad[i], quad[(i + 1) % 4]) for i in range(4)) / 4
        r = side / anchored.SIDE_PER_RADIUS
        corners = [_point_blob(x, y, r) for x, y in quad]
        if not is_square(corners) or not anchored.ringed(ii, quad, r) or anchored.has_twin(ii, quad, r):
            continue
        s = _sighting(bgr, bg, corners, strict=True, paper_colour=paper)
        if s is None or not clear(*s.center):
            continue
        if not _paper_in_view(quad, a.r, gray.shape, PAPER_IN_VIEW_RADII) and not _steady(bgr, bg, quad, r, s.value, paper):
            continue                        # at the picture's edge, and the value not steady
        out.append(s)
    return out


def _steady(bgr: np.ndarray, bg: np.ndarray, quad: list[tuple[float, float]], r: float, value: int,
            paper: _PaperColour | None = None) -> bool:
    """Whether the square ``quad`` (radius ``r``) still reads ``value`` with its corners all moved
    by ``STEADY_SHIFT`` radii, in at least ``STEADY_MIN`` of the 8 directions (axes, diagonals).

    The moved squares are read plainly (``_sighting(rescue=False)``): a value read only by the
    rescue is not steady at the edge (seed 31's picture 486, tag 38 in the picture's corner,
    its green read as gray: 54, a wrong value, steady in 5 of 8 moves with the rescue)."""
    j = STEADY_SHIFT * r
    same = 0
    for dx, dy in ((j, 0.0), (-j, 0.0), (0.0, j), (0.0, -j), (j, j), (-j, -j), (j, -j), (-j, j)):
        s = _sighting(bgr, bg, [_point_blob(x + dx, y + dy, r) for x, y in quad], strict=True,
                      paper_colour=paper, rescue=False)
        same += s is not None and s.value == value
    return same >= STEADY_MIN


def _rescue(read: Callable[[list[list[float]], float], tuple[tuple[str, str, str], float] | None],
            names: tuple[str, str, str], ring: np.ndarray, centres: np.ndarray, levels: list[float],
            paper: _PaperColour) -> tuple[tuple[str, str, str], float] | None:
    """A tag's colours, ``names``, read too weakly against the centre's paper colour, read again
    against the paper's own colour beside each circle; or None.

    The centre's tint at each circle's level (``whites``) is the paper's colour there only when
    one light falls on the whole tag: a glare spot beside a circle whitens its paper, a shadow
    edge tints it, and the circle then reads off-colour (a gray as green, a washed blue as
    gray). Two local estimates of that paper, each with its own fault: the 8 ring samples
    around the circle (``RING_RADII``; a blur smears the circle's own colour into some of them)
    and the picture's colour closing at the circle (``circles.colour_background``; biased
    towards a lighter, neutral paper near a glare spot). Reported only when the centre's reading
    and both local ones name the same three colours, at the lesser confidence of the two local
    readings, above ``MIN_CONFIDENCE``. Measured on ``benchmarks/tag_detect.py``'s sets (seeds
    11, 31 and 41; 18,700 pictures): either local paper read in place of the centre's gave 4
    (ring) and 8 (closing) wrong values; either one agreeing with the centre's names, 1 each
    (the lamp set's picture 420, a washed green read gray; seed 41's glare-at-tag picture 56);
    both together, none, and the lamp set's 1.6-2 m band 89.0 -> 91.0 %.
    """
    def at_level(colours: np.ndarray) -> list[list[float]]:
        tint = colours / np.maximum(colours @ _LUMA, 1.0)[:, None]
        return [[min(255.0, float(t) * lv) for t in row] for row, lv in zip(tint.tolist(), levels)]

    around = ring.reshape(4, len(_RING), 3).mean(axis=1)
    by_ring = read(at_level(around), 0.0)
    if by_ring is None or by_ring[0] != names:
        return None
    by_closing = read(at_level(paper.at(centres)), 0.0)
    if by_closing is None or by_closing[0] != names:
        return None
    conf = min(by_ring[1], by_closing[1])
    return (names, conf) if conf >= MIN_CONFIDENCE else None


def _smear(bgr: np.ndarray, bg: np.ndarray, at: tuple[float, float], along: tuple[float, float],
           radius: float, rel: float) -> float:
    """How much a circle at ``at`` (lightness ``rel`` of its paper) is smeared in the direction
    ``along``: its darkness ``SMEAR_RADII`` radii from its centre that way, less across it, in
    units of its own darkness (0 for a round circle)."""
    n = max(math.hypot(*along), 1e-6)
    ux, uy = along[0] / n * SMEAR_RADII * radius, along[1] / n * SMEAR_RADII * radius
    x, y = at
    q = np.array([(x + ux, y + uy), (x - ux, y - uy), (x - uy, y + ux), (x + uy, y - ux)])
    level = bilinear(bgr, q[:, 0], q[:, 1]) @ _LUMA
    hb, wb = bg.shape
    qi = np.minimum(np.maximum(np.rint(q).astype(np.intp), 0), (wb - 1, hb - 1))
    paper = bg.ravel().take(qi[:, 1] * wb + qi[:, 0]).astype(np.float32)
    dark = 1.0 - level / np.maximum(paper, 1.0)
    return (float(dark[:2].mean()) - float(dark[2:].mean())) / max(1.0 - rel, 1e-6)


def _point_blob(x: float, y: float, r: float) -> Blob:
    """A corner placed, not found (no pixels of its own): a proposed or predicted circle."""
    return Blob(x, y, r, 0.0, 0, (int(x), int(y), 1, 1), _NO_LABELS, ring=False)


def _paper_in_view(quad: list[tuple[float, float]], r: float, shape: tuple[int, ...],
                   margin_radii: float) -> bool:
    """Whether a square of circles ``quad`` (radius ``r``) has its whole paper square in the
    picture, ``margin_radii`` radii inside its edges (twice each circle's offset from the
    centre is the paper's corner beyond it)."""
    hgt, wid = shape[:2]
    cx, cy = sum(p[0] for p in quad) / 4, sum(p[1] for p in quad) / 4
    m = margin_radii * r
    return all(m <= 2 * x - cx <= wid - 1 - m and m <= 2 * y - cy <= hgt - 1 - m for x, y in quad)


def _largest(blobs: list[Blob]) -> list[Blob]:
    """``blobs``, or the ``MAX_BLOBS`` largest of them (in their order) when there are more."""
    if len(blobs) <= MAX_BLOBS:
        return blobs
    keep = set(sorted(range(len(blobs)), key=lambda i: -blobs[i].area)[:MAX_BLOBS])
    return [b for i, b in enumerate(blobs) if i in keep]


def _search(bgr: np.ndarray, gray: np.ndarray, bg: np.ndarray, blobs: list[Blob],
            memo: dict[object, object] | None = None, paper: _PaperColour | None = None) -> list[TagSighting]:
    """The tags whose circles are among ``blobs`` (or found again where a square lacks one).

    ``memo``: what a search of the same picture already worked out (refined circles, circles
    found again, sightings: each a pure function of its inputs), for the second look, which
    searches the first look's circles again with a few more (on a floor without tags nearly
    all of its squares are the first look's).
    """
    blobs = _largest(blobs)
    quads, partial = find_squares(blobs)
    known: dict[object, object] = {} if memo is None else memo

    def corner(i: int) -> Blob:
        b = blobs[i]
        got = known.get(id(b))              # the blob itself is kept beside: the id stays its own
        if got is None:
            got = known[id(b)] = (b, refine(gray, bg, b))
        return got[1]                       # type: ignore[index,no-any-return]

    def sighting(corners: list[Blob]) -> TagSighting | None:
        key = tuple((b.x, b.y, b.r) for b in corners)
        if key not in known:
            known[key] = _sighting(bgr, bg, corners, paper_colour=paper) if is_square(corners) else None
        return known[key]                   # type: ignore[return-value]

    out = []
    ghosts: list[tuple[int, int, int, tuple[float, float], float]] = []
    for quad in quads:
        s = sighting([corner(i) for i in quad])
        if s is not None:
            out.append(s)
    for a, b, c, guess, r in partial:
        if any(math.dist(guess, s.center) < 3 * s.radius_px for s in out):
            continue
        key = ("core", guess, r)
        if key not in known:
            core = find_core(gray, bg, guess, r)
            known[key] = None if core is None else refine(gray, bg, core)
        found = known[key]
        if found is None:
            ghosts.append((a, b, c, guess, r))
            continue
        s = sighting([corner(a), corner(b), found, corner(c)])   # type: ignore[list-item]
        if s is not None:
            out.append(s)
    for a, b, c, guess, r in _faint_candidates(gray, bg, blobs, ghosts):
        if any(math.dist(guess, s.center) < 3 * s.radius_px for s in out):
            continue
        # no core at a square's fourth corner: a gray blurred into its paper leaves none
        # (``colour.FAINT_GRAY_MAX``); its place is the predicted corner, checked as strictly
        # as a square proposed from one circle (the paper goes on beyond each circle, and the
        # whole paper square is in view)
        quad4 = [corner(a), corner(b), _point_blob(guess[0], guess[1], r), corner(c)]
        if not _paper_in_view([(q.x, q.y) for q in quad4], r, gray.shape, PAPER_IN_VIEW_RADII):
            continue
        s = _sighting(bgr, bg, quad4, strict=True, ghost=2, paper_colour=paper) if is_square(quad4) else None
        if s is not None:
            out.append(s)
    out.sort(key=lambda s: -s.confidence)
    return _drop_overlaps(out)


def _faint_candidates(gray: np.ndarray, bg: np.ndarray, blobs: list[Blob],
                     ghosts: list[tuple[int, int, int, tuple[float, float], float]]
                     ) -> list[tuple[int, int, int, tuple[float, float], float]]:
    """The partial squares whose missing corner may be a faint gray: in the picture, a little
    darker than the paper there (``FAINT_AT_GUESS``), beside a found corner dark enough to be
    the black one (``FAINT_GATE_BLACK``), and light between it and the paper
    (``FAINT_GATE_LIGHT``): pixel values, all the squares at once (a bare floor offers ~20 a
    picture; ``_sighting`` then judges the few left on the patches' means)."""
    if not ghosts:
        return []
    hgt, wid = gray.shape
    g = np.array([q[3] for q in ghosts])
    gx, gy = np.rint(g[:, 0]).astype(np.intp), np.rint(g[:, 1]).astype(np.intp)
    inside = (gx >= 0) & (gx < wid) & (gy >= 0) & (gy < hgt)
    gx, gy = np.minimum(np.maximum(gx, 0), wid - 1), np.minimum(np.maximum(gy, 0), hgt - 1)
    xy = np.array([[(blobs[i].x, blobs[i].y) for i in q[:3]] for q in ghosts]).astype(np.intp)   # (n, 3, 2)
    cg = gray[xy[..., 1], xy[..., 0]].astype(np.float32)
    cp = np.maximum(bg[xy[..., 1], xy[..., 0]].astype(np.float32), 1.0)
    k = np.argmin(cg / cp, axis=1)
    rows = np.arange(len(ghosts))
    dg, dp = cg[rows, k], cp[rows, k]
    vg, vp = gray[gy, gx].astype(np.float32), bg[gy, gx].astype(np.float32)
    keep = (inside & (vg < FAINT_AT_GUESS * vp) & (dg <= FAINT_GATE_BLACK * dp)
            & (vg - dg >= FAINT_GATE_LIGHT * (vp - dg)))
    return [q for q, ok in zip(ghosts, keep.tolist()) if ok]


def _drop_overlaps(sightings: list[TagSighting]) -> list[TagSighting]:
    """The most confident of overlapping sightings (``sightings`` best first); none of them when
    two share a circle but read different values: a circle belongs to one tag (tags are 400 mm
    apart), so one of the two squares is made of floor, and which one is not known. A sighting
    ``rescued`` (read only against the paper's own colour) loses to one read plainly: without
    the rescue the plain one would have been reported alone, so this reports nothing new."""
    kept: list[TagSighting] = []
    doubtful: set[int] = set()
    for s in sightings:
        rival = next((i for i, k in enumerate(kept)
                      if math.dist(s.center, k.center) <= 2.5 * (s.radius_px + k.radius_px)), None)
        if rival is None:
            kept.append(s)
        elif kept[rival].value != s.value and any(math.dist(p, q) < SHARED_CIRCLE_PX
                                                  for p in s.circles for q in kept[rival].circles):
            if kept[rival].rescued and not s.rescued:
                kept[rival] = s                 # a plain reading beats a rescued one ...
            elif not s.rescued or kept[rival].rescued:
                doubtful.add(rival)             # ... else neither is known to be the tag
    return [k for i, k in enumerate(kept) if i not in doubtful]


def _sighting(bgr: np.ndarray, bg: np.ndarray, quad: list[Blob], strict: bool = False,
              ghost: int = -1, paper_colour: _PaperColour | None = None,
              rescue: bool = True) -> TagSighting | None:
    """The tag whose circles are ``quad`` (in order around), or None. ``strict`` (a square
    proposed from one circle, ``_anchored``): the black circle is also the darkest colourless
    one in plain lightness, and at most ``ANCHORED_BLACK_MAX`` of its paper. ``ghost``: the
    index of a corner where no circle was found (a square's predicted fourth corner): it can
    only be a faint gray (``colour.FAINT_GRAY_MAX``), never the black circle, and only beside
    a black circle at most ``FAINT_BLACK_MAX`` of its paper. ``paper_colour``: the picture's
    paper colour (``_PaperColour``; made here when not given). ``rescue``: a weak reading is read
    again against the paper's own colour beside each circle (``_rescue``)."""
    pts = [(b.x, b.y) for b in quad]
    radius = sum(b.r for b in quad) / 4
    cx, cy = _intersection(pts[0], pts[2], pts[1], pts[3])
    cu, cv = int(round(cx)), int(round(cy))
    if not (0 <= cu < bg.shape[1] and 0 <= cv < bg.shape[0]):
        return None
    offs = patch_offsets(max(1.0, radius * 0.9))
    k = len(offs)
    centres = np.array(pts + [(cx, cy)])
    mids = (centres[:4] + centres.take(_NEXT, axis=0)) / 2
    ring = (centres[:4, None, :] + (RING_RADII * radius) * _RING[None]).reshape(-1, 2)
    at = np.concatenate([centres, mids, ring])
    xy = np.concatenate([(centres[:, None, :] + offs[None]).reshape(-1, 2), mids, ring])
    got = bilinear(bgr, xy[:, 0], xy[:, 1])
    big = got[:5 * k].reshape(5, k, 3).sum(axis=1) * np.float32(1.0 / k)
    lum_all = (big @ _LUMA).tolist()
    # the paper's level at each circle, at the centre, between neighbours and around each
    # circle (the local background: a grey closing, so it follows a shadow edge or a glare
    # spot across the tag; smooth, so the nearest pixel will do)
    hb, wb = bg.shape
    ij = np.minimum(np.maximum(np.rint(at).astype(np.intp), 0), (wb - 1, hb - 1))
    paper_all = bg.ravel().take(ij[:, 1] * wb + ij[:, 0]).astype(np.float32)
    paper = paper_all[:9].tolist()
    rel = [lum_all[i] / max(paper[i], 1.0) for i in range(4)]
    cols = big.tolist()
    # the black circle: the darkest of the colourless ones (a glare spot can lift it above a
    # coloured circle's lightness, never give it a colour)
    spread = [(max(c) - min(c)) / max(paper[i], 1.0) for i, c in enumerate(cols[:4])]
    black = min(range(4), key=lambda i: (spread[i] >= BLACK_SPREAD, rel[i]))
    lw, lb = lum_all[4], lum_all[black]
    if lw < WHITE_RATIO * paper[4]:
        return None                             # the centre is not the paper's white
    rb = rel[black]
    if ghost >= 0 and (black == ghost or rb > FAINT_BLACK_MAX):
        return None
    # the black circle is the tag's only colourless one: no gray can be the one taken for black
    lone = min(spread[i] for i in range(4) if i != black) >= BLACK_SPREAD
    if strict:
        plain = min((i for i in range(4) if spread[i] < BLACK_SPREAD), key=lambda i: lum_all[i], default=black)
        if rb > (ANCHORED_LONE_BLACK_MAX if lone else ANCHORED_BLACK_MAX) or plain != black:
            return None                         # the black circle is not clearly the black one
    if spread[black] >= BLACK_SPREAD:
        return None                             # no colourless circle: no black one
    # lightness relative to the paper beside it, between neighbours (4) and around each circle
    lum_rest = got[5 * k:] @ _LUMA
    rel_rest = lum_rest / np.maximum(paper_all[5:], 1.0)
    span = lw / max(paper[4], 1.0) - rb
    paper_between = (rel_rest[:4] - rb) / max(span, 1e-6)       # 0 black .. 1 white, per side
    m0, m1, m2, m3 = paper_between.tolist()
    if max(min(m0, m2), min(m1, m3)) < PAPER_RATIO or min(m0, m1, m2, m3) < PAPER_RATIO_BLURRED:
        return None                             # no paper between neighbouring circles
    if min(m0, m1, m2, m3) < PAPER_RATIO:
        # darkened sides: only by a blur along them, which smears the black circle along them too
        (x0, y0), (x1, y1), (x2, y2), (x3, y3) = pts
        along = (x1 - x0 + x2 - x3, y1 - y0 + y2 - y3) if min(m0, m2) < min(m1, m3) else \
            (x2 - x1 + x3 - x0, y2 - y1 + y3 - y0)
        if _smear(bgr, bg, pts[black], along, radius, rb) < SMEAR_MIN:
            return None
    # each circle's white: the centre's colour (the light's tint) at the paper's level there
    white = cols[4]
    tint = [c / max(lw, 1.0) for c in white]
    mid_cols = got[5 * k:5 * k + 4]
    mid_tint = mid_cols / np.maximum(lum_rest[:4], 1.0)[:, None]
    dev = np.abs(mid_tint - np.array(tint, np.float32)).max(axis=1)
    blurred = paper_between < PAPER_RATIO
    if blurred.any():
        # where the blur smeared two circles over the gap between them, the gap is a blend of
        # the paper and those circles: what is left of its colour beyond that blend is judged
        # (the harsh set (lamp) read 87.0 -> 88.0 % in 1.6-2 m, 0 wrong values, against the
        # plain tint; with no tint judged there, a wrong value)
        pap = np.array(white, np.float32)[None, :] * (paper_all[5:9] / max(paper[4], 1.0))[:, None]
        ends = (big[:4] + big.take(_NEXT, axis=0)) / 2 - pap
        off = mid_cols - pap
        share = np.clip((off * ends).sum(axis=1) / np.maximum((ends * ends).sum(axis=1), 1.0), 0.0, 1.0)
        rest = off - share[:, None] * ends
        dev = np.where(blurred, np.abs(rest).max(axis=1) / np.maximum(lum_rest[:4], 1.0), dev)
    tint_dev = float(dev.max())
    if tint_dev > PAPER_TINT:
        return None                             # "paper" of another colour than the centre's
    if strict:
        # the paper goes on beyond each circle, away from the centre: a square proposed out
        # from a tag's edge circle has floor there
        outer = np.array([cx, cy]) + OUTER_PAPER * (centres[:4] - np.array([cx, cy]))
        oc = bilinear(bgr, outer[:, 0], outer[:, 1])
        o_tint = oc / np.maximum(oc @ _LUMA, 1.0)[:, None]
        if float(np.abs(o_tint - np.array(tint, np.float32)).max()) > PAPER_TINT:
            return None
    whites = [[min(255.0, t * paper[i]) for t in tint] for i in range(4)]
    if ghost >= 0 and (lum_all[ghost] - lb) <= PAPER_LIGHT * (luma(whites[ghost]) - lb):
        return None                             # darker there, yet no circle found: not a faint gray
    a, b, c, d = order_circles(pts, black)
    # the black circle under each coded circle's light: a shadow edge (or the vignetting)
    # multiplies the light, the black's with the paper's (before: the black circle's own level
    # for all, so a circle in the shade read darker than black; the lamp set, 0 wrong values
    # before and after: 91.5 / 94.5 / 88.0 -> 92.5 / 94.5 / 88.5 %)
    kb = big[a]
    blacks = [(kb * np.float32(paper_all[i] / max(paper_all[a], 1.0))).tolist() for i in (b, c, d)]
    # the black circle is the darkest of the colourless circles: a coded colour as dark is no
    # rival (its chroma tells it apart); lamp set with the line above 88.5 -> 89.0 % in 1.6-2 m
    dark_candidates = sorted(r * paper[4] for i, r in enumerate(rel) if spread[i] < BLACK_SPREAD)

    def read(whites: list[list[float]], least: float) -> tuple[tuple[str, str, str], float] | None:
        return classify(cols[a], white, [cols[b], cols[c], cols[d]], lum_sorted=dark_candidates,
                        whites=[whites[b], whites[c], whites[d]], blacks=blacks, min_confidence=least,
                        # the only colourless circle need not be clearly the darkest (a glare spot
                        # lifts it to a blue's or a red's lightness: the benchmark's harsh set read
                        # 50.5 / 50.0 / 45.5 -> 52.5 / 51.0 / 46.0 %, 0 wrong values on every set,
                        # 0 tags on 5,000 photographic bare floors)
                        lone_black=lone,
                        # a gray blurred into its paper: only where nothing lifts the black circle
                        faint_gray=rb <= FAINT_BLACK_MAX)

    result = read(whites, 0.0)
    if result is None:
        return None
    rescued = False
    if result[1] < MIN_CONFIDENCE:
        if not rescue:
            return None
        result = _rescue(read, result[0], got[5 * k + 4:], centres[:4], paper_all[:4].tolist(),
                         paper_colour if paper_colour is not None else _PaperColour(bgr))
        if result is None:
            return None
        rescued = True
    names, colour_conf = result
    # a weak colour beside a strong circle of the same colour may be its bleeding (the 4:2:0
    # chroma and the blur spread a colour over about 2 px): neighbours B-D and C-D
    coded_w = [whites[b], whites[c], whites[d]]
    mags = [chroma(cols[i], kbi, w) for i, kbi, w in zip((b, c, d), blacks, coded_w)]
    for i, j in ((0, 2), (1, 2)):
        if names[i] == names[j] != "gray" and min(mags[i], mags[j]) < BLEED_RATIO * max(mags[i], mags[j]):
            return None
    ring_rel = rel_rest[4:].reshape(4, len(_RING))
    if float(ring_rel[[b, c, d]].mean(axis=1).min()) < RING_MIN:
        return None                             # a coded "circle" without paper around it
    if rb > GRAY_BLACK_MAX and "gray" in names:
        return None                             # a gray circle beside a black one this light: a floor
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
        rescued=rescued,
    )

"""Colour sampling and the classification of a tag's coded circles against its black and white.

A coded circle is judged relative to the tag's own references: each channel is normalised to
0 (the black circle) .. 1 (the white centre), so that the lighting's level and tint cancel; then
the circle's chroma (the normalised colour minus its grey mean) is either small (gray) or points
towards blue, red or green. The prototypes come from the reference palette, but only their
chroma *directions* matter, so faded prints and colour bleeding of the 4:2:0 video still read.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence

import numpy as np

from ardrone_gcs.vision.tagcode import CODED_COLOURS, PALETTE

MIN_CONTRAST = 40.0             # grey levels between the black circle and the white centre
GRAY_CHROMA = 0.095             # chroma below this (in black..white units) is gray
#: a gray's margin: (GRAY_CHROMA - chroma) / GRAY_CHROMA x this. With MIN_CONFIDENCE a gray is
#: reported up to chroma 0.072 (printed grays read 0.007-0.06 through the simulated camera, the
#: harsh set included; a green in shade at 1.9 m with 30 ms blur read 0.075 and was reported as
#: a gray with a gain of 2, up to 0.078)
GRAY_MARGIN_GAIN = 1.5
#: a gray circle is printed half way between black and white: one read darker than this (in
#: black..white units) is a floor's dark spot, not a gray circle (the simulated camera's gray
#: circles read 0.36-0.72 even in the harsh set; four dark spots of a bare photographic floor
#: read "gray" at -0.04-0.34: benchmarks/tag_detect.py)
GRAY_MIN_LIGHTNESS = 0.3
#: a tag whose weakest colour reading has a lower confidence (0.3 + 0.7 x margin) is not
#: reported: a washed-out colour read as another is a wrong value, a missed picture is not
MIN_CONFIDENCE = 0.55
WHITE_CLIP = 250.0              # a paper channel this bright may be clipped ...
WHITE_OVER_CLIP = 1.5           # ... its true level at most this much higher (a plausible bound)
#: a coded circle lighter than this between black and white is as light as the paper: no circle
PAPER_LIGHT = 0.85
#: ... unless it is a gray blurred into its paper (a circle 6 px across at 1.6-2 m under the
#: harsh set's 30 ms blur: its grays read 0.84-0.95 at their true centres while the darker
#: colours keep 0.4-0.7): such a circle is read gray when it reads at most this, and ...
FAINT_GRAY_MAX = 0.95
#: ... its departure from the paper is colourless: the departure's chroma per unit of its mean
#: (blur mixes a circle with its paper, which scales the departure and keeps this ratio).
#: Measured at the true circles of the benchmark's harsh sets (room glare, glare at the tag,
#: no glare; beside a black circle at most 0.3 of its paper): coded colours lighter than 0.7
#: read >= 0.55 (69 circles), grays median 0.09-0.10, 95 % below 0.33-0.67 (190). A faint gray
#: is reported up to 0.64 of this (MIN_CONFIDENCE's margin): 0.35
FAINT_GRAY_TINT = 0.55


def _chroma_dir(name: str) -> np.ndarray:
    r, g, b = PALETTE[name]
    n = np.array([b, g, r], dtype=np.float64) / 255.0
    c = n - n.mean()
    return c / np.linalg.norm(c)


_DIRS = {name: tuple(float(v) for v in _chroma_dir(name)) for name in CODED_COLOURS if name != "gray"}
#: for each chroma direction, how far its nearest rival is (1 - cosine): a perfect reading's margin
_IDEAL_GAP = {a: 1.0 - max(float(np.dot(da, db)) for b, db in _DIRS.items() if b != a) for a, da in _DIRS.items()}


def bilinear(bgr: np.ndarray, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
    """BGR values (m, 3) at sub-pixel points (xs, ys), bilinear, clamped to the picture."""
    h, w = bgr.shape[:2]
    xs = np.minimum(np.maximum(xs, 0.0), w - 1.001)      # np.clip's wrapper costs more
    ys = np.minimum(np.maximum(ys, 0.0), h - 1.001)
    x0 = xs.astype(np.intp)
    y0 = ys.astype(np.intp)
    fx = (xs - x0)[:, None]
    fy = (ys - y0)[:, None]
    i = y0 * w + x0                                     # the four neighbours in one gather
    # (``take`` on axis 0, not an index array: the same rows in a fifth of the time; the four
    # neighbours' indexes in one broadcast add)
    four = np.ascontiguousarray(bgr).reshape(-1, 3).take(
        (i[None, :] + np.array((0, 1, w, w + 1), dtype=np.intp)[:, None]).reshape(-1), axis=0)
    p00, p01, p10, p11 = four.astype(np.float32).reshape(4, -1, 3)
    top = p00 + (p01 - p00) * fx
    bot = p10 + (p11 - p10) * fx
    return top + (bot - top) * fy


def patch_offsets(size: float) -> np.ndarray:
    """Offsets (n*n, 2) of an n x n pixel patch centred on a point, n = round(size) >= 1."""
    return _offsets(max(1, int(round(size))))


@functools.lru_cache(maxsize=64)
def _offsets(n: int) -> np.ndarray:
    o = np.arange(n, dtype=np.float64) - (n - 1) / 2
    gx, gy = np.meshgrid(o, o)
    return np.column_stack([gx.ravel(), gy.ravel()])


def luma(bgr: Sequence[float]) -> float:
    """The luminance (Rec. 601) of a BGR colour."""
    return 0.114 * bgr[0] + 0.587 * bgr[1] + 0.299 * bgr[2]


def _chroma_mag(n: Sequence[float]) -> float:
    mean = (n[0] + n[1] + n[2]) / 3
    return math.sqrt((n[0] - mean) ** 2 + (n[1] - mean) ** 2 + (n[2] - mean) ** 2)


def chroma(colour: Sequence[float], black: Sequence[float], white: Sequence[float]) -> float:
    """How coloured a circle is: its chroma's length in black..white units (``classify_one``)."""
    return _chroma_mag([(colour[i] - black[i]) / max(white[i] - black[i], 8.0) for i in range(3)])


def faint_tint(colour: Sequence[float], black: Sequence[float], white: Sequence[float]) -> float:
    """How coloured a faint circle's departure from its paper is: the chroma of (white - colour)
    in black..white units per unit of its mean (blur-invariant; inf when it does not depart)."""
    d = [(white[i] - colour[i]) / max(white[i] - black[i], 8.0) for i in range(3)]
    mean = (d[0] + d[1] + d[2]) / 3
    return _chroma_mag(d) / mean if mean > 0.02 else math.inf


def classify_one(colour: Sequence[float], black: Sequence[float],
                 white: Sequence[float]) -> tuple[str, float]:
    """The coded colour name of one circle and a margin in 0..1 (0 = on a decision boundary)."""
    n = [(colour[i] - black[i]) / max(white[i] - black[i], 8.0) for i in range(3)]
    mag = _chroma_mag(n)
    clipped = [white[i] >= WHITE_CLIP for i in range(3)]
    if mag < GRAY_CHROMA:
        # where the paper is clipped in a channel its true white is higher: that channel's
        # normalised value is an upper bound (down to 1 / WHITE_OVER_CLIP of it); a gray's margin
        # is judged at the most neutral value the bound allows
        if any(clipped) and not all(clipped):
            free = [n[i] for i in range(3) if not clipped[i]]
            level = sum(free) / len(free)
            n = [max(n[i] / WHITE_OVER_CLIP, min(n[i], level)) if clipped[i] else n[i] for i in range(3)]
            mag = min(mag, _chroma_mag(n))
        return "gray", min(1.0, (GRAY_CHROMA - mag) / GRAY_CHROMA * GRAY_MARGIN_GAIN)
    mean = (n[0] + n[1] + n[2]) / 3
    chroma = [n[0] - mean, n[1] - mean, n[2] - mean]
    sims = sorted(((chroma[0] * d[0] + chroma[1] * d[1] + chroma[2] * d[2]) / mag, name)
                  for name, d in _DIRS.items())
    best, name = sims[-1]
    angle_margin = (best - sims[-2][0]) / _IDEAL_GAP[name]
    # a clipped paper channel's true white is unknown: a glare spot's tint (white light through
    # the white-balance error) shows on a lifted black and gray but not on the clipped paper, so
    # per-channel normalisation can tint a gray. A colour is also read with each clipped
    # channel's range as wide as the widest channel's (the paper taken as neutral) and judged
    # at the less coloured of the two readings
    if any(clipped):
        spans = [white[i] - black[i] for i in range(3)]
        widest = max(max(spans), 8.0)
        mag = min(mag, _chroma_mag([(colour[i] - black[i]) / (widest if clipped[i] else max(spans[i], 8.0))
                                    for i in range(3)]))
    mag_margin = min(1.0, (mag - GRAY_CHROMA) / GRAY_CHROMA)
    return name, max(0.0, min(1.0, angle_margin, mag_margin))


def classify(black: Sequence[float], white: Sequence[float], coded: Sequence[Sequence[float]],
             lum_sorted: Sequence[float],
             whites: Sequence[Sequence[float]] | None = None,
             lone_black: bool = False,
             faint_gray: bool = False,
             blacks: Sequence[Sequence[float]] | None = None,
             min_confidence: float = MIN_CONFIDENCE) -> tuple[tuple[str, str, str], float] | None:
    """Names of the three coded circles (B, C, D) and a confidence, or None if not a tag.

    ``lum_sorted``: the lightness of the circles that could be the black one, sorted (each scaled
    to the centre's paper level when ``whites`` is given): the black circle is clearly the
    darkest of them unless ``lone_black``. ``whites``: the paper's colour beside each coded circle (under
    uneven light: a shadow edge, a glare spot); by default ``white`` (the tag's centre) for all.
    ``lone_black``: the black circle is the tag's only colourless one, so it need not be clearly
    the darkest (a glare spot lifts it to a coloured circle's lightness).
    ``faint_gray``: one coded circle lighter than PAPER_LIGHT may be a gray blurred into its
    paper (``FAINT_GRAY_MAX``, ``FAINT_GRAY_TINT``); the caller allows it only where nothing
    lifts the black circle (no glare on the tag: a lifted, clipped colour loses its hue).
    ``blacks``: the black circle's colour at each coded circle's light (a shadow edge across the
    tag darkens the black with the paper); by default ``black`` for all.
    ``min_confidence``: the weakest reading reported (``MIN_CONFIDENCE``; 0 reads any).
    """
    lb = luma(black)
    contrast = luma(white) - lb
    if contrast < MIN_CONTRAST:
        return None
    if not lone_black and len(lum_sorted) > 1 and lum_sorted[1] - lum_sorted[0] < 0.05 * contrast:
        return None                                  # no clearly darkest circle
    refs = list(whites) if whites is not None else [white] * len(coded)
    darks = list(blacks) if blacks is not None else [black] * len(coded)
    faint = -1
    for i, (c, w) in enumerate(zip(coded, refs)):
        lk = luma(darks[i])
        light = (luma(c) - lk) / max(luma(w) - lk, 1.0)
        if light > PAPER_LIGHT:
            if not faint_gray or faint >= 0 or light > FAINT_GRAY_MAX:
                return None                          # a "circle" as light as the paper
            faint = i
    names = []
    conf = 1.0
    for i, (c, w) in enumerate(zip(coded, refs)):
        k = darks[i]
        if i == faint:
            names.append("gray")
            conf = min(conf, 0.3 + 0.7 * max(0.0, 1.0 - faint_tint(c, k, w) / FAINT_GRAY_TINT))
            continue
        name, margin = classify_one(c, k, w)
        lk = luma(k)
        if name == "gray" and (luma(c) - lk) / max(luma(w) - lk, 1.0) < GRAY_MIN_LIGHTNESS:
            return None                              # darker than a printed gray
        names.append(name)
        conf = min(conf, 0.3 + 0.7 * margin)
    if not math.isfinite(conf) or conf < min_confidence:
        return None
    return (names[0], names[1], names[2]), conf

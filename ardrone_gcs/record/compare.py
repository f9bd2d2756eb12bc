"""Estimate sequences compared: with each other (sample for sample) and against the recorded truth."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Sequence

Sample = tuple[float, dict[str, Any]]
#: the fields of an ESTIMATE that the estimator produces (``wp`` comes from the plan queue)
ESTIMATOR_FIELDS = ("tn", "seq", "x", "y", "yaw", "alt", "vx", "vy", "ox", "oy", "oyaw", "fix",
                    "sxy", "syaw", "k", "acc", "rej", "bat", "ctrl", "fly", "em")


@dataclass(frozen=True)
class ErrorStats:
    """Position and heading error of an estimate sequence against the truth."""

    samples: int
    rms_mm: float | None
    mean_mm: float | None
    max_mm: float | None
    heading_rms_deg: float | None

    def line(self) -> str:
        """``n 210, rms 21.3 mm, mean 18.0 mm, max 55.1 mm, heading rms 0.8 deg``."""
        if not self.samples:
            return "no sample with a fix while flying"
        return (f"n {self.samples}, rms {self.rms_mm:.1f} mm, mean {self.mean_mm:.1f} mm, "
                f"max {self.max_mm:.1f} mm, heading rms {self.heading_rms_deg:.2f} deg")


def wrap_deg(a: float) -> float:
    """An angle in (-180, 180]."""
    return (a + 180.0) % 360.0 - 180.0


def truth_errors(estimates: Sequence[Sample], truth: Sequence[Sample], *,
                 airborne_only: bool = True) -> ErrorStats:
    """Errors of the estimates that have a fix (and fly), against the truth of the same instant.

    The recorder writes a TRUTH record at the time of each ESTIMATE; samples without a truth at
    their time (a real drone) are skipped.
    """
    by_t = {t: d for t, d in truth}
    sq: list[float] = []
    dist: list[float] = []
    yaw_sq: list[float] = []
    for t, e in estimates:
        tr = by_t.get(t)
        if tr is None or e.get("fix") is None or (airborne_only and not e.get("fly")):
            continue
        d = math.hypot(e["x"] - tr["x"], e["y"] - tr["y"])
        dist.append(d)
        sq.append(d * d)
        yaw_sq.append(wrap_deg(e["yaw"] - tr["yaw"]) ** 2)
    if not dist:
        return ErrorStats(0, None, None, None, None)
    n = len(dist)
    return ErrorStats(n, math.sqrt(sum(sq) / n), sum(dist) / n, max(dist),
                      math.sqrt(sum(yaw_sq) / n))


def first_difference(a: Sequence[Sample], b: Sequence[Sample],
                     fields: Sequence[str] = ESTIMATOR_FIELDS) -> str | None:
    """None when both sequences hold the same samples (times and fields, exactly); else where not."""
    for i, ((ta, ea), (tb, eb)) in enumerate(zip(a, b)):
        if ta != tb:
            return f"sample {i}: time {ta!r} != {tb!r}"
        for f in fields:
            if ea.get(f) != eb.get(f):
                return f"sample {i} (t {ta:.3f} s): {f} {ea.get(f)!r} != {eb.get(f)!r}"
    if len(a) != len(b):
        return f"{len(a)} samples != {len(b)} samples"
    return None

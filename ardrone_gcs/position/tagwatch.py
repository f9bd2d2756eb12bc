"""Moved tags: a tag's sightings that disagree with the table, several in a row, while the other
tags and the odometry agree, make it *moved* (not used for the rest of the flight).

``TagWatch`` keeps, per tag, the places where its disagreeing sightings put it (strikes) and
when each tag last agreed with the estimate. A strike counts when the other tags of the same
picture outvoted the tag (the multi-tag fit dropped it) or, for a tag seen alone, when another
tag agreed within ``moved_window_s`` (the odometry carried the estimate since). ``moved_after``
consistent strikes (within ``moved_spread_mm`` of their mean) give a ``MovedTag``. When a later
tag disagrees the same way, the drone had drifted, not the tags: ``revoke`` withdraws those
verdicts. Pure: times are arguments.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ardrone_gcs.config import EstimatorConfig
from ardrone_gcs.position.tagfix import heading_offsets


@dataclass(frozen=True, slots=True)
class MovedTag:
    """A tag seen away from where the table puts it, several times in a row: not used any more
    in this flight. ``dx_mm``, ``dy_mm``: where it was seen minus the table's position (mean)."""

    value: int
    t_s: float
    dx_mm: float
    dy_mm: float
    sightings: int
    evidence: str              # "same picture": other tags in view; "estimate": other tags before

    @property
    def distance_mm(self) -> float:
        """How far from its table position the tag was seen."""
        return math.hypot(self.dx_mm, self.dy_mm)

    def text(self) -> str:
        """One line for the event log and the report."""
        by = ("the other tags in the same pictures" if self.evidence == "same picture"
              else "the tags seen before it and the odometry since")
        return (f"tag {self.value} is {self.distance_mm:.0f} mm from its table position "
                f"(seen at dx {self.dx_mm:+.0f} dy {self.dy_mm:+.0f} mm, {self.sightings} sightings "
                f"in a row; {by} agree): moved? not used for the rest of this flight")


def seen_offset(circles: Sequence[tuple[float, float]], altitude_mm: float, roll_deg: float,
                pitch_deg: float, pose: tuple[float, float, float],
                where: Sequence[float]) -> tuple[float, float] | None:
    """Where a tag whose circles are seen at ``circles`` (px) lies on the floor from ``pose``
    (x, y, heading deg), minus ``where`` (its table position); None if a ray misses the floor."""
    try:
        local = heading_offsets(np.array(circles, dtype=float), altitude_mm, roll_deg, pitch_deg).mean(axis=0)
    except ValueError:
        return None
    h = math.radians(pose[2])
    wx = pose[0] + local[0] * math.cos(h) + local[1] * math.sin(h)
    wy = pose[1] - local[0] * math.sin(h) + local[1] * math.cos(h)
    return (wx - float(where[0]), wy - float(where[1]))


class TagWatch:
    """Strikes, agreements and verdicts of one flight (see the module docstring)."""

    def __init__(self, config: EstimatorConfig) -> None:
        self.config = config
        self.moved: dict[int, MovedTag] = {}
        self.revoked: list[tuple[MovedTag, int, float]] = []   # (verdict, tag that undid it, t)
        self._strikes: dict[int, list[tuple[float, float]]] = {}
        self._agreed: dict[int, float] = {}                     # value -> last time it agreed

    def agreed(self, values: Sequence[int], t: float, innovation_mm: float) -> None:
        """The fix of ``values`` was applied at ``t``; it agrees when it moved the estimate little."""
        for value in values:
            self._strikes.pop(value, None)
            if innovation_mm <= self.config.moved_agree_mm:
                self._agreed[value] = t

    def corroborated(self, value: int, t: float) -> bool:
        """Another tag agreed with the estimate within ``moved_window_s`` (odometry since)."""
        window = self.config.moved_window_s
        return any(u != value and t - window <= tu <= t + 1e-9 for u, tu in self._agreed.items())

    def strike(self, value: int, seen: tuple[float, float], t: float, evidence: str) -> MovedTag | None:
        """One more sighting of ``value`` disagreeing with the table; the verdict when enough."""
        c = self.config
        strikes = self._strikes.setdefault(value, [])
        strikes.append(seen)
        if len(strikes) < c.moved_after or value in self.moved:
            return None
        pts = np.array(strikes[-c.moved_after:])
        mean = pts.mean(axis=0)
        if float(np.sqrt(np.mean(np.sum((pts - mean) ** 2, axis=1)))) > c.moved_spread_mm:
            return None                 # not one consistent place: no verdict yet
        verdict = MovedTag(value, t, float(mean[0]), float(mean[1]), len(strikes), evidence)
        self.moved[value] = verdict
        self._strikes.pop(value, None)
        return verdict

    def revoke(self, value: int, seen: tuple[float, float], t: float) -> list[MovedTag]:
        """Tag ``value`` disagrees as a tag found moved did: the drone, not those tags, was
        wrong. Those verdicts are withdrawn (kept in ``revoked``) and returned."""
        spread = self.config.moved_spread_mm
        undone = [m for m in self.moved.values()
                  if m.value != value and math.hypot(m.dx_mm - seen[0], m.dy_mm - seen[1]) <= spread]
        for m in undone:
            del self.moved[m.value]
            self.revoked.append((m, value, t))
        return undone

"""Flight analysis: a flight log read into tracks, fixes per leg, corrections, battery and link figures.

Pure: everything comes from the log's records (no runtime, no replay). The tracks are the
estimate (ESTIMATE x, y after the first fix), the raw odometry aligned on the world at the first
fix (so that its drift shows), and the simulator's truth when the flight was simulated.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ardrone_gcs.errors import ATError, NavdataError
from ardrone_gcs.protocol import at
from ardrone_gcs.protocol.navdata import decode_navdata
from ardrone_gcs.record.log import Kind, LogReader, decoded

Point = tuple[float, float]


@dataclass(frozen=True)
class Leg:
    """The flight towards one waypoint: its fixes and the corrections they made."""

    index: int                       # 0: towards the first waypoint
    start_t: float
    end_t: float
    fixes: int
    tags: tuple[int, ...]            # distinct tag values fixed on
    mean_correction_mm: float | None
    max_correction_mm: float | None
    longest_gap_s: float | None      # longest time without a fix inside the leg
    refused: int = 0                 # fixes the estimator refused (outside its gate)


@dataclass(frozen=True)
class LinkFigures:
    """What crossed the wire, from the recorded datagrams."""

    navdata: int
    navdata_hz: float
    navdata_lost: int                # gaps in the sequence numbers
    navdata_bad: int                 # undecodable or bad checksum
    video: int
    video_fps: float
    video_kib: float
    at_datagrams: int
    at_commands: int
    at_hz: float
    at_longest_gap_ms: float | None


@dataclass
class Flight:
    """A flight log, analysed."""

    path: Path
    meta: dict[str, Any]
    truncation: str | None
    duration_s: float
    estimates: list[tuple[float, dict[str, Any]]]
    truth: list[tuple[float, dict[str, Any]]]
    events: list[tuple[float, dict[str, Any]]]
    fixes: list[tuple[float, dict[str, Any]]]
    link: LinkFigures
    estimate_track: list[Point] = field(default_factory=list)
    odometry_track: list[Point] = field(default_factory=list)
    truth_track: list[Point] = field(default_factory=list)
    legs: list[Leg] = field(default_factory=list)

    @property
    def simulated(self) -> bool:
        return bool(self.truth)

    def battery(self) -> tuple[int, int] | None:
        """(first, last) battery percentage of the flight."""
        if not self.estimates:
            return None
        return int(self.estimates[0][1]["bat"]), int(self.estimates[-1][1]["bat"])

    def airborne_s(self) -> float:
        """Time with the drone flying (from the estimates' ``fly`` flag)."""
        total, prev = 0.0, None
        for t, e in self.estimates:
            if prev is not None and prev[1]:
                total += t - prev[0]
            prev = (t, bool(e.get("fly")))
        return total

    def corrections(self) -> list[tuple[float, float, float, float | None]]:
        """(t, correction mm, yaw correction deg, time since the previous fix) of each fix but
        the first (the anchor, which moves the estimate from the odometry frame to the world)."""
        out = []
        for t, f in self.fixes:
            if f.get("anchor") or "dx" not in f:
                continue
            out.append((t, math.hypot(f["dx"], f["dy"]), abs(f.get("dyaw", 0.0)), f.get("since_fix_s")))
        return out


def load_flight(path: str | Path) -> Flight:
    """Read and analyse one flight log (UserFileError if it is not one)."""
    reader = LogReader.open(path)
    estimates, truth, events, fixes = [], [], [], []
    nav_t: list[float] = []
    seqs: list[int] = []
    bad = 0
    video_t: list[float] = []
    video_bytes = 0
    at_t: list[float] = []
    at_commands = 0
    end = 0.0
    for r in reader:
        end = max(end, r.t)
        k = r.kind
        if k in (Kind.ESTIMATE, Kind.TRUTH, Kind.EVENT):
            obj = decoded(r)
            if obj is None:                     # not written by the station: left out
                continue
            if k is Kind.ESTIMATE:
                estimates.append((r.t, obj))
            elif k is Kind.TRUTH:
                truth.append((r.t, obj))
            elif obj.get("type") == "fix":
                fixes.append((r.t, obj))
            elif obj.get("type") != "sightings":    # the survey's raw data, not an event
                events.append((r.t, obj))
        elif k is Kind.NAVDATA_RX:
            nav_t.append(r.t)
            try:
                nav = decode_navdata(r.payload)
                if nav.checksum_ok:
                    seqs.append(nav.sequence)
                else:
                    bad += 1
            except NavdataError:
                bad += 1
        elif k is Kind.VIDEO_RX:
            video_t.append(r.t)
            video_bytes += len(r.payload)
        elif k is Kind.AT_TX:
            at_t.append(r.t)
            try:
                at_commands += len(at.decode_datagram(r.payload).commands)
            except ATError:
                pass
    lost = sum(b - a - 1 for a, b in zip(seqs, seqs[1:]) if b > a + 1)
    link = LinkFigures(
        navdata=len(nav_t), navdata_hz=_rate(nav_t), navdata_lost=lost, navdata_bad=bad,
        video=len(video_t), video_fps=_rate(video_t), video_kib=video_bytes / 1024.0,
        at_datagrams=len(at_t), at_commands=at_commands, at_hz=_rate(at_t),
        at_longest_gap_ms=1000.0 * max((b - a for a, b in zip(at_t, at_t[1:])), default=0.0)
        if len(at_t) > 1 else None)
    flight = Flight(reader.path, reader.meta, reader.truncation_message(), end, estimates, truth,
                    events, fixes, link)
    flight.estimate_track = [(e["x"], e["y"]) for _, e in estimates if e.get("fix") is not None]
    flight.truth_track = [(d["x"], d["y"]) for _, d in truth]
    flight.odometry_track = aligned_odometry(estimates, truth)
    flight.legs = legs(estimates, fixes, end)
    return flight


def _rate(times: list[float]) -> float:
    if len(times) < 2 or times[-1] <= times[0]:
        return 0.0
    return (len(times) - 1) / (times[-1] - times[0])


def aligned_odometry(estimates: list[tuple[float, dict[str, Any]]],
                     truth: list[tuple[float, dict[str, Any]]]) -> list[Point]:
    """The raw odometry in the world frame, aligned on the first fix (else on the first truth).

    Heading is clockwise from +Y, so a vector turns by d clockwise as
    (x cos d + y sin d, y cos d - x sin d).
    """
    if not estimates:
        return []
    anchor = next(((e["x"], e["y"], e["yaw"], e) for _, e in estimates if e.get("fix") is not None), None)
    if anchor is None and truth:
        t0 = truth[0][1]
        anchor = (t0["x"], t0["y"], t0["yaw"], estimates[0][1])
    if anchor is None:
        return [(e["ox"], e["oy"]) for _, e in estimates]
    ax, ay, ayaw, e0 = anchor
    d = math.radians(ayaw - e0["oyaw"])
    c, s = math.cos(d), math.sin(d)
    out = []
    for _, e in estimates:
        dx, dy = e["ox"] - e0["ox"], e["oy"] - e0["oy"]
        out.append((ax + dx * c + dy * s, ay + dy * c - dx * s))
    return out


def legs(estimates: list[tuple[float, dict[str, Any]]], fixes: list[tuple[float, dict[str, Any]]],
         end: float) -> list[Leg]:
    """One Leg per waypoint reached (and the unfinished one), from the estimates' ``wp`` count."""
    bounds: list[tuple[int, float]] = [(0, estimates[0][0] if estimates else 0.0)]
    for t, e in estimates:
        if int(e.get("wp", 0)) > bounds[-1][0]:
            bounds.append((int(e["wp"]), t))
    out = []
    for i, (index, start) in enumerate(bounds):
        stop = bounds[i + 1][1] if i + 1 < len(bounds) else end
        inside = [(t, f) for t, f in fixes if start <= t < stop or (i + 1 == len(bounds) and t == stop)]
        sizes = [math.hypot(f["dx"], f["dy"]) for _, f in inside if "dx" in f and not f.get("anchor")]
        times = [start] + [t for t, _ in inside] + [stop]
        gaps = [b - a for a, b in zip(times, times[1:])]
        tags = sorted({int(v) for _, f in inside for v in f.get("tags", ())})
        rej = [int(e.get("rej", 0)) for t, e in estimates if start <= t <= stop]
        out.append(Leg(index, start, stop, len(inside), tuple(tags),
                       sum(sizes) / len(sizes) if sizes else None, max(sizes) if sizes else None,
                       max(gaps) if inside else None, rej[-1] - rej[0] if rej else 0))
    return out

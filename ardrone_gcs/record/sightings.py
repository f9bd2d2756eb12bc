"""The survey's raw data out of flight logs: each picture with tags, its odometry and attitude.

A flight log holds an EVENT ``sightings`` record for every picture in which the detector found a
tag (known to the table or not: circle centres in pixels, altitude, roll, pitch and heading of
the paired navdata) and an ESTIMATE record for every navdata the pipeline took (the raw odometry
``ox``, ``oy`` at ``tn``). ``read_survey_flight`` pairs them: each picture becomes a ``Picture``
with the raw odometry at its capture time (interpolated between the two navdata around it).
The flown plan's table (``tags_yaml`` in the header) is the default set of known tags.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ardrone_gcs.errors import UserFileError
from ardrone_gcs.record.log import Kind, LogReader


@dataclass(frozen=True)
class Picture:
    """One picture with tags: capture time, raw odometry there (mm, drone frame), attitude."""

    t: float
    odo_x: float
    odo_y: float
    psi_deg: float
    altitude_mm: float
    roll_deg: float
    pitch_deg: float
    tags: tuple[tuple[int, tuple[tuple[float, float], ...]], ...]   # (value, circles A B C D px)


@dataclass(frozen=True)
class SurveyFlight:
    """The pictures of one flight log, in time order, and the table it was flown on."""

    path: str
    pictures: tuple[Picture, ...]
    table_yaml: str | None
    skipped: int          # pictures without paired navdata or odometry around them
    truncated: str | None


def read_survey_flight(path: str | Path) -> SurveyFlight:
    """The survey data of one flight log (UserFileError when it holds no sightings record)."""
    reader = LogReader.open(path)
    odo: list[tuple[float, float, float]] = []
    raw: list[dict[str, Any]] = []
    for rec in reader:
        if rec.kind is Kind.ESTIMATE:
            e = rec.json()
            tn = e.get("tn")
            if isinstance(tn, (int, float)) and e.get("ox") is not None:
                odo.append((float(tn), float(e["ox"]), float(e["oy"])))
        elif rec.kind is Kind.EVENT:
            e = rec.json()
            if e.get("type") == "sightings":
                raw.append(e)
    if not raw:
        raise UserFileError.single(str(path), None, "this flight log holds no tag sightings (recorded by "
                                   "an older version, or no tag was ever seen): nothing to survey")
    odo.sort()
    times = [o[0] for o in odo]
    pictures: list[Picture] = []
    skipped = 0
    for e in raw:
        nav = e.get("nav")
        t = float(e.get("t_capture", 0.0))
        at = _odometry_at(times, odo, t)
        tags = tuple((int(s["v"]), tuple((float(u), float(v)) for u, v in s.get("c", ())))
                     for s in e.get("tags", ()) if len(s.get("c", ())) == 4)
        if nav is None or at is None or not tags or float(nav.get("alt", 0.0)) <= 0.0:
            skipped += 1
            continue
        pictures.append(Picture(t, at[0], at[1], float(nav["psi"]), float(nav["alt"]),
                                float(nav["roll"]), float(nav["pitch"]), tags))
    pictures.sort(key=lambda p: p.t)
    return SurveyFlight(str(path), tuple(pictures), reader.meta.get("tags_yaml"), skipped,
                        reader.truncation_message())


def _odometry_at(times: list[float], odo: list[tuple[float, float, float]], t: float
                 ) -> tuple[float, float] | None:
    """The raw odometry at ``t`` (linear between the navdata around it; None outside them)."""
    i = bisect.bisect_left(times, t - 1e-9)
    if i < len(times) and abs(times[i] - t) <= 1e-6:
        return odo[i][1], odo[i][2]
    if i == 0 or i >= len(times):
        return None
    (t0, x0, y0), (t1, x1, y1) = odo[i - 1], odo[i]
    if t1 - t0 > 0.5:
        return None
    f = (t - t0) / (t1 - t0)
    return x0 + f * (x1 - x0), y0 + f * (y1 - y0)

"""The survey's pose graph on exact synthetic flights: tags found from odometry and sightings."""

from __future__ import annotations

import math
import random

import pytest

from ardrone_gcs.cameramodel import NOMINAL
from ardrone_gcs.position import camera
from ardrone_gcs.position.mapping import MapConfig, survey
from ardrone_gcs.position.tagfix import tag_circles_world, wrap_deg
from ardrone_gcs.record.sightings import Picture

#: an irregular floor: value -> (x, y, yaw deg); tag 0 at the origin, on the axes
FLOOR = {0: (0.0, 0.0, 0.0), 3: (620.0, 410.0, 35.0), 9: (1380.0, -90.0, -120.0),
         12: (2050.0, 520.0, 170.0), 20: (350.0, 1150.0, 80.0), 25: (1200.0, 900.0, -15.0),
         31: (1950.0, 1300.0, 60.0), 40: (800.0, 1700.0, -160.0), 44: (1600.0, 1850.0, 100.0)}


def _flight(floor: dict, seed: int = 1, scale: float = 0.87, drift: float = 0.3,
            noise_px: float = 0.3) -> list[Picture]:
    """Lawn-mower over 0..2000 x 0..1800 at 1.2 m, 15 pictures a second; the odometry under-reads
    by ``scale`` with a drifting heading; circle centres with pixel noise."""
    rng = random.Random(seed)
    corners = [(0, 0), (2000, 0), (2000, 600), (0, 600), (0, 1200), (2000, 1200), (2000, 1800),
               (0, 1800), (0, 0)]
    dt, speed, alt = 1 / 15, 400.0, 1200.0
    pictures: list[Picture] = []
    t, ox, oy = 0.0, 0.0, 0.0
    for (x0, y0), (x1, y1) in zip(corners, corners[1:]):
        length = math.hypot(x1 - x0, y1 - y0)
        yaw = math.degrees(math.atan2(x1 - x0, y1 - y0))
        for k in range(int(length / (speed * dt))):
            x, y = x0 + (x1 - x0) * k * speed * dt / length, y0 + (y1 - y0) * k * speed * dt / length
            psi = yaw - 20.0 - drift * t
            pose = camera.CameraPose(x, y, alt, yaw, rng.gauss(0, 1), rng.gauss(0, 1))
            tags = []
            for v, tag in floor.items():
                try:
                    px = [camera.floor_to_pixel(cx, cy, pose, NOMINAL)      # the station's lens
                          for cx, cy in tag_circles_world(tag)]
                except ValueError:
                    continue
                if all(4 <= u <= camera.WIDTH - 5 and 4 <= w <= camera.HEIGHT - 5 for u, w in px):
                    tags.append((v, tuple((u + rng.gauss(0, noise_px), w + rng.gauss(0, noise_px))
                                          for u, w in px)))
            if tags:
                pictures.append(Picture(t, ox, oy, psi, alt + rng.gauss(0, 5), pose.roll_deg,
                                        pose.pitch_deg, tuple(tags)))
            # the odometry: the true step, read short by scale, in the drone's own drifting frame
            h = math.radians(psi - yaw)
            sx, sy = (x1 - x0) / length * speed * dt * scale, (y1 - y0) / length * speed * dt * scale
            ox += sx * math.cos(h) + sy * math.sin(h) + rng.gauss(0, 1.0)
            oy += -sx * math.sin(h) + sy * math.cos(h) + rng.gauss(0, 1.0)
            t += dt
    return pictures


def _errors(result, floor) -> tuple[float, float]:
    d = [math.hypot(result.tags[v].x - p[0], result.tags[v].y - p[1]) for v, p in floor.items()]
    a = [wrap_deg(result.tags[v].yaw_deg - p[2]) for v, p in floor.items()]
    return math.sqrt(sum(e * e for e in d) / len(d)), math.sqrt(sum(e * e for e in a) / len(a))


def test_only_the_origin_known_every_tag_is_found() -> None:
    """From the origin alone, every tag's position and yaw come out within a few mm and a fraction
    of a degree, the odometry's scale error is learnt, and sigmas are small and finite."""
    result = survey([_flight(FLOOR)], {0: FLOOR[0]})
    assert set(result.tags) == set(FLOOR)
    rms_mm, rms_deg = _errors(result, FLOOR)
    assert rms_mm < 15.0 and rms_deg < 0.6          # 0.3 px of noise on every circle (2-12 mm over seeds)
    assert result.scales[0] == pytest.approx(1 / 0.87, abs=0.02)
    assert all(0 < t.sigma_mm < 20 and not t.uncertain for v, t in result.tags.items() if v != 0)
    assert result.tags[0].known == FLOOR[0]


def test_a_misread_picture_does_not_drag_the_map() -> None:
    """A few pictures that read tag 25 where tag 31 lies (a misread value) are outvoted: the robust
    loss keeps both tags where they are."""
    pictures = _flight(FLOOR)
    bad = []
    for p in pictures:
        tags = p.tags
        if any(v == 31 for v, _ in tags) and len(bad) < 4:
            tags = tuple((25 if v == 31 else v, c) for v, c in tags if v != 25)
            bad.append(p.t)
        bad_p = Picture(p.t, p.odo_x, p.odo_y, p.psi_deg, p.altitude_mm, p.roll_deg, p.pitch_deg, tags)
        pictures[pictures.index(p)] = bad_p
    assert len(bad) == 4
    result = survey([pictures], {0: FLOOR[0]})
    for v in (25, 31):                   # 800 mm apart: dragged, either would be hundreds off
        assert math.hypot(result.tags[v].x - FLOOR[v][0], result.tags[v].y - FLOOR[v][1]) < 40.0


def test_refining_a_full_table_says_which_tag_moved() -> None:
    """Given a table of every tag with tag 12 written 300 mm off, the survey puts tag 12 where it
    lies and reports it moved by about 300 mm; the others stay put."""
    table = dict(FLOOR)
    table[12] = (FLOOR[12][0] - 300.0, FLOOR[12][1], FLOOR[12][2])
    result = survey([_flight(FLOOR, seed=2)], table)
    assert result.tags[12].moved_mm() == pytest.approx(300.0, abs=15.0)
    assert all(result.tags[v].moved_mm() < 10.0 for v in FLOOR if v != 12)


def test_a_tag_seen_once_is_uncertain_not_dropped() -> None:
    """A tag in a single picture is listed, flagged uncertain; nothing known seen is an error."""
    pictures = _flight(FLOOR)
    p = pictures[len(pictures) // 2]
    extra = Picture(p.t, p.odo_x, p.odo_y, p.psi_deg, p.altitude_mm, p.roll_deg, p.pitch_deg,
                    p.tags + ((60, ((80.0, 70.0), (90.0, 70.0), (80.0, 80.0), (90.0, 80.0))),))
    pictures[len(pictures) // 2] = extra
    result = survey([pictures], {0: FLOOR[0]}, MapConfig(min_sightings=3))
    assert result.tags[60].uncertain and result.tags[60].sightings == 1
    with pytest.raises(ValueError, match="no known tag"):
        survey([pictures], {63: (0.0, 0.0, 0.0)})

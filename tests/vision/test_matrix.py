"""The in-flight test matrix: rendered floor pictures, UVLC-coded and decoded, read by the detector.

Three textures, altitudes 0.6-2.0 m, any heading, tilt up to 12 deg in any direction, gain
0.6-1.4 and sensor noise; the whole tag in view. Every value is read in >= 99 % of its pictures
up to 1.6 m and >= 90 % at 2.0 m; centre within 1 px of floor_to_pixel of the tag's centre and
rotation within 3 deg of the projected +Y axis; no tag reported with a wrong value (each
sighting lies where its value's table position projects). A sample of the matrix (benchmarks/tag_detect.py
--matrix runs a larger one).
"""

from __future__ import annotations

import math
from collections import defaultdict

import numpy as np
import pytest

from ardrone_gcs.position.camera import floor_to_pixel
from ardrone_gcs.sim.floor import TEXTURES
from ardrone_gcs.vision.detector import detect_tags

from vision_helpers import ALL_TAGS, angle_diff, as_in_flight, random_pose, true_rotation

import ardrone_gcs.protocol.uvlc.encoder  # noqa: E402,F401  (a broken import fails, never skips)


def _run(floors, band: str, per_value: int, seed: int):
    rng = np.random.default_rng(seed)
    hits: dict[int, int] = defaultdict(int)
    tries: dict[int, int] = defaultdict(int)
    worst_centre = worst_rot = 0.0
    misread = 0
    for i in range(64 * per_value):
        v = i % 64
        fr = floors[TEXTURES[(i // 64) % 3]]
        x, y = ALL_TAGS[v]
        while True:
            alt = rng.uniform(600, 1600) if band == "low" else rng.uniform(1950, 2000)
            pose = random_pose(rng, x, y, alt)
            if fr.tag_in_view(v, pose):
                break
        img = fr.render(pose, gain=rng.uniform(0.6, 1.4), noise_sigma=rng.uniform(0.5, 4.0), rng=rng)
        every = detect_tags(as_in_flight(img, i))
        misread += sum(math.dist(s.center, floor_to_pixel(*ALL_TAGS[s.value], pose)) > 2.0 for s in every)
        found = [s for s in every if s.value == v]
        tries[v] += 1
        if found:
            s = found[0]
            hits[v] += 1
            worst_centre = max(worst_centre, math.dist(s.center, floor_to_pixel(x, y, pose)))
            worst_rot = max(worst_rot, angle_diff(s.rotation_deg, true_rotation(x, y, pose)))
    assert misread == 0, f"{misread} sightings with a value whose tag is not there"
    return {v: hits[v] / tries[v] for v in range(64)}, worst_centre, worst_rot


def test_every_value_up_to_1_6_m(floors):
    """Up to 1.6 m each value reads in >= 99 % of 15 in-flight pictures, centre <= 1 px, rotation <= 3 deg."""
    rates, centre, rot = _run(floors, "low", per_value=15, seed=16)
    bad = {v: r for v, r in rates.items() if r < 0.99}
    assert not bad, bad
    assert centre <= 1.0 and rot <= 3.0, (centre, rot)


def test_every_value_at_2_m(floors):
    """At 2.0 m each value reads in >= 90 % of 12 in-flight pictures, centre <= 1 px, rotation <= 3 deg."""
    rates, centre, rot = _run(floors, "high", per_value=12, seed=20)
    bad = {v: r for v, r in rates.items() if r < 0.90}
    assert not bad, bad
    assert sum(rates.values()) / 64 >= 0.95
    assert centre <= 1.0 and rot <= 3.0, (centre, rot)


def test_extra_blur_and_uneven_light(floors):
    """Beyond the renderer: 0.8 px optical blur and light falling from 1.3 to 0.7 across the
    picture, up to 1.6 m, in flight: >= 95 % of 192 pictures read; every tag reported (the
    target and any neighbour) sits where its value's table position projects."""
    import cv2

    rng = np.random.default_rng(33)
    ramp = np.linspace(1.3, 0.7, 176, dtype=np.float32)[None, :, None]
    ok = wrong = 0
    for i in range(192):
        v = i % 64
        fr = floors[TEXTURES[i % 3]]
        x, y = ALL_TAGS[v]
        while True:
            pose = random_pose(rng, x, y, rng.uniform(600, 1600))
            if fr.tag_in_view(v, pose):
                break
        img = cv2.GaussianBlur(fr.render(pose, noise_sigma=2.0, rng=rng), (0, 0), 0.8)
        img = np.clip(img * (ramp if i % 2 else ramp[:, ::-1]), 0, 255).astype(np.uint8)
        found = detect_tags(as_in_flight(img, i))
        ok += any(s.value == v for s in found)
        wrong += any(math.dist(s.center, floor_to_pixel(*ALL_TAGS[s.value], pose)) > 2.0 for s in found)
    assert ok >= 0.95 * 192 and wrong == 0, (ok, wrong)

"""No tag is ever reported on floor pictures without tags (all textures, any pose, light, noise)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ardrone_gcs.position.camera import CameraPose
from ardrone_gcs.sim.floor import TEXTURES, FloorRenderer
from ardrone_gcs.vision.detector import detect_tags

from vision_helpers import as_in_flight

PER_TEXTURE = 3400              # 3 x 3400 = 10,200 pictures


@pytest.fixture(scope="module")
def bare_floors() -> dict[str, FloorRenderer]:
    return {t: FloorRenderer(None, t, seed=100 + i, margin_mm=2200) for i, t in enumerate(TEXTURES)}


def _pose(rng: np.random.Generator) -> CameraPose:
    tilt, az = rng.uniform(0, 12), rng.uniform(0, 2 * math.pi)
    return CameraPose(rng.uniform(-1000, 1000), rng.uniform(-1000, 1000), rng.uniform(400, 2200),
                      rng.uniform(-180, 180), tilt * math.cos(az), tilt * math.sin(az))


@pytest.mark.parametrize("texture", TEXTURES)
def test_no_tag_on_bare_floor(bare_floors, texture):
    """3400 rendered pictures of a bare floor per texture (10,200 in all): no tag reported."""
    fr = bare_floors[texture]
    rng = np.random.default_rng(TEXTURES.index(texture))
    false = []
    for i in range(PER_TEXTURE):
        img = fr.render(_pose(rng), gain=rng.uniform(0.6, 1.4), noise_sigma=rng.uniform(0.5, 6.0), rng=rng)
        found = detect_tags(img)
        if found:
            false.append((i, [s.value for s in found]))
    assert false == []


@pytest.mark.parametrize("texture", TEXTURES)
def test_no_tag_on_bare_floor_in_flight(bare_floors, texture):
    """200 bare-floor pictures per texture through the UVLC codec: no tag reported either."""
    import ardrone_gcs.protocol.uvlc.encoder  # noqa: F401  (a broken import fails, never skips)
    fr = bare_floors[texture]
    rng = np.random.default_rng(50 + TEXTURES.index(texture))
    for i in range(200):
        img = as_in_flight(fr.render(_pose(rng), gain=rng.uniform(0.6, 1.4), rng=rng), i)
        assert detect_tags(img) == [], i

"""Shared pictures for the vision tests: one floor per texture with all 64 tags."""

from __future__ import annotations

import pytest

from ardrone_gcs.sim.floor import TEXTURES, FloorRenderer

from vision_helpers import ALL_TAGS


@pytest.fixture(scope="session")
def floors() -> dict[str, FloorRenderer]:
    """One floor renderer per texture, with all 64 tags, built once per session."""
    return {t: FloorRenderer(ALL_TAGS, t, seed=7, margin_mm=1800) for t in TEXTURES}

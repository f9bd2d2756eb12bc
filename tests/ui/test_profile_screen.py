"""The 'i' screen: the drone's profile read at bring-up, against the lockstep simulator."""

from __future__ import annotations

import pytest

from ardrone_gcs.ui.app import GcsApp
from ardrone_gcs.ui.profile import ProfileScreen

pytestmark = [pytest.mark.ui]


async def test_i_shows_firmware_settings_and_camera(sim_runtime):
    """i opens the profile: firmware and hardware from the dump, each setting configured and
    read back (the envelope ones too), the default camera model named; i closes it. The
    checklist holds "settings applied" and "camera calibrated"."""
    snap = sim_runtime.snapshot()
    names = {c.name: c for c in snap.checklist}
    assert names["settings applied"].ok and names["camera calibrated"].ok
    app = GcsApp(sim_runtime)
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.press("i")
        await pilot.pause()
        assert isinstance(app.screen, ProfileScreen)
        from rich.console import Console

        console = Console(width=116, record=True)
        from ardrone_gcs.ui.profile import profile_view

        console.print(profile_view(sim_runtime.snapshot()))
        out = console.export_text()
        assert "1.7.11" in out and "0x11" in out and "configuration dump read" in out
        assert "control:euler_angle_max" in out and "0.209440" in out and "✓" in out
        assert "default model in use" in out
        await pilot.press("i")
        await pilot.pause()
        assert not isinstance(app.screen, ProfileScreen)

"""The drone's configuration store: spec 4.8 defaults, typed writes, read-only keys, the dump."""

from __future__ import annotations

import pytest

from ardrone_gcs.sim.settings import KEYS, Settings


def test_defaults_are_the_sdk_ones():
    """euler_angle_max 12 deg, control_yaw 100 deg/s, vz 700 mm/s, altitude 3 m, watchdog 2 s."""
    s = Settings()
    assert s.euler_angle_max_deg == pytest.approx(12.0, abs=1e-4)
    assert s.control_yaw_deg_s == pytest.approx(100.0, abs=1e-4)
    assert s.control_vz_max == 700.0
    assert s.get("control:altitude_max") == 3000 and s.get("general:com_watchdog") == 2
    assert s.get("general:navdata_demo") is False and s.get("general:navdata_options") == 65537
    assert s.get("video:video_channel") == 0 and s.get("video:camif_fps") == 15


def test_writes_are_typed_and_bad_ones_change_nothing():
    """Values parse by the key's type; unknown keys, read-only keys and bad values are refused."""
    s = Settings()
    assert s.write("general:navdata_demo", "TRUE") and s.get("general:navdata_demo") is True
    assert s.write("CONTROL:altitude_max", " 1500 ") and s.get("control:altitude_max") == 1500
    for key, value in [("control:altitude_max", "1.5e3"), ("control:euler_angle_max", "nan"),
                       ("general:navdata_demo", "yes"), ("video:camif_fps", "30"),
                       ("general:num_version_soft", "9.9.9"), ("no:such", "1"),
                       ("network:ssid_single_player", "x" * 129)]:
        assert not s.write(key, value), key
    assert s.get("control:altitude_max") == 1500 and s.rejected == 7 and s.writes == 2


def test_outdoor_switches_the_three_limits():
    """control:outdoor TRUE takes the outdoor_* limits (20 deg, 200 deg/s, 1000 mm/s); FALSE back."""
    s = Settings()
    assert s.write("control:outdoor", "TRUE")
    assert s.euler_angle_max_deg == pytest.approx(20.0, abs=1e-4)
    assert s.control_yaw_deg_s == pytest.approx(200.0, abs=1e-4) and s.control_vz_max == 1000.0
    assert s.write("control:outdoor", "FALSE")
    assert s.euler_angle_max_deg == pytest.approx(12.0, abs=1e-4)


def test_dump_lists_every_key_and_ends_with_nul():
    """The dump is one ``key = value`` line per key, floats as %f, booleans TRUE/FALSE, then NUL."""
    text = Settings().dump()
    assert text.endswith("\n\0")
    lines = text[:-2].split("\n")
    assert len(lines) == len(KEYS)
    assert "control:control_vz_max = 700.000000" in lines and "general:video_enable = TRUE" in lines

"""Configuration: drone defaults of spec 4.8 in the drone's text format, and StationConfig from YAML."""

from __future__ import annotations

import dataclasses

import pytest

from ardrone_gcs import config as cfg
from ardrone_gcs.config import DroneConfig, StationConfig, load_station_config, parse_station_config
from ardrone_gcs.errors import ATError, UserFileError
from ardrone_gcs.protocol import at


def test_drone_defaults_are_the_firmware_defaults():
    """DroneConfig() holds the spec 4.8 defaults, under their section:name keys and drone text."""
    items = dict(DroneConfig().items())
    assert items["general:navdata_demo"] == "FALSE"
    assert items["general:navdata_options"] == "65537"
    assert items["general:com_watchdog"] == "2"
    assert items["control:euler_angle_max"] == "0.209440"
    assert items["control:control_vz_max"] == "700.000000"
    assert items["control:control_yaw"] == "1.745329"
    assert items["control:altitude_max"] == "3000" and items["control:altitude_min"] == "50"
    assert items["control:outdoor"] == "FALSE"
    assert items["control:outdoor_euler_angle_max"] == "0.349066"
    assert items["control:outdoor_control_vz_max"] == "1000.000000"
    assert items["control:outdoor_control_yaw"] == "%f" % 3.4906585       # C %f of the double
    assert items["video:video_channel"] == "0" and items["video:video_codec"] == "32"
    assert items["video:camif_fps"] == "15" and items["detect:detect_type"] == "3"
    assert items["custom:session_id"] == "00000000"
    assert DroneConfig.key_of("euler_angle_max") == "control:euler_angle_max"
    assert all(k.count(":") == 1 and k == k.lower() for k in items)


def test_every_drone_setting_is_sendable_as_at_config():
    """Each key/value pair encodes as an AT*CONFIG the decoder reads back unchanged."""
    for seq, (key, value) in enumerate(DroneConfig().items(), start=1):
        (command,) = at.decode_datagram(at.config(seq, key, value)).commands
        assert (command.str_arg(0), command.str_arg(1)) == (key, value)


def test_apply_as_the_simulated_drone():
    """apply() parses the drone's text per type; unknown, read-only or out-of-range keys are ATError."""
    d = DroneConfig().apply("general:navdata_demo", "TRUE").apply("control:euler_angle_max", "0.300000")
    d = d.apply("video:video_channel", "1")
    assert (d.navdata_demo, d.euler_angle_max, d.video_channel) == (True, 0.3, 1)
    assert dict(d.changes()) == {"general:navdata_demo": "TRUE", "control:euler_angle_max": "0.300000",
                                 "video:video_channel": "1"}
    for key, text in [("no:such", "1"), ("video:camif_fps", "30"), ("general:navdata_demo", "yes"),
                      ("control:altitude_max", "3.5"), ("control:euler_angle_max", "nan"),
                      ("video:video_channel", "9")]:
        with pytest.raises(ATError):
            d.apply(key, text)
    assert d.dump().splitlines()[0] == "general:navdata_demo = TRUE"


def test_station_defaults():
    """StationConfig(): drone at 192.168.1.1, ports 5554/5555/5556, 30 ms; start-up sends demo first."""
    g = StationConfig()
    assert g.link.address == "192.168.1.1"
    link = g.link
    assert (link.navdata_port, link.video_port, link.at_port, link.control_port) == (5554, 5555, 5556, 5559)
    assert link.command_period_s == 0.030
    assert link.navdata_silence_s > 0
    settings = g.startup_settings()
    assert settings[0] == ("general:navdata_demo", "TRUE")
    assert ("video:video_channel", "1") in settings
    with pytest.raises(dataclasses.FrozenInstanceError):
        g.link.address = "x"  # type: ignore[misc]


def test_station_yaml_overrides(tmp_path):
    """Values in the YAML replace the defaults; a drone section keeps our other start-up values."""
    p = tmp_path / "gcs.yaml"
    p.write_text("link:\n  address: 127.0.0.2\n  command_period_s: 0.02\n"
                 "drone:\n  euler_angle_max: 0.25\n")
    g = load_station_config(p)
    assert (g.link.address, g.link.command_period_s) == ("127.0.0.2", 0.02)
    assert g.drone.euler_angle_max == 0.25 and g.drone.navdata_demo and g.drone.video_channel == 1
    assert parse_station_config("") == StationConfig()
    silence = parse_station_config("link:\n  navdata_silence_s: 1\n").link.navdata_silence_s
    assert silence == 1.0 and isinstance(silence, float)


def test_station_yaml_errors_name_file_line_and_key():
    """Unknown keys, wrong types, bad ranges and read-only drone keys: all listed as path:line: message."""
    text = ("link:\n"
            "  adress: 1\n"                 # 2 unknown
            "  command_period_s: fast\n"    # 3 type
            "  navdata_port: 0\n"           # 4 range
            "drone:\n"
            "  euler_angle_max: 12\n"      # 6 range (degrees given for radians)
            "  camif_fps: 30\n"            # 7 read-only
            "  video_channel: true\n"      # 8 type
            "  leds_anim: 'a\"b'\n"        # 9 quote
            "  foo: 1\n")                  # 10 unknown
    with pytest.raises(UserFileError) as info:
        parse_station_config(text, "gcs.yaml")
    lines = info.value.lines()
    assert [line.split(":")[1] for line in lines] == ["2", "3", "4", "6", "7", "8", "9", "10"]
    assert "unknown key 'link.adress'" in lines[0]
    assert "'link.command_period_s' must be a number" in lines[1]
    assert "'link.navdata_port' must be 1..65535" in lines[2]
    assert "'drone.euler_angle_max'" in lines[3] and "'drone.camif_fps' is read-only" in lines[4]
    assert "'drone.video_channel' must be an integer" in lines[5]
    assert "unknown key 'drone.foo'" in lines[7]
    assert all(line.startswith("gcs.yaml:") for line in lines)


@pytest.mark.parametrize("text, fragment", [
    ("- a\n- b\n", "must be a mapping"),
    ("drone: 3\n", "drone must be a mapping"),
    ("drone:\n  altitude_min: 4000\n", "altitude_min' must be below"),
    ("link:\n  command_period_s: 0.1\n", "must be 0.02..0.03 s"),
    ("a: [\n", "YAML syntax error"),
])
def test_station_yaml_structure_errors(text, fragment):
    """A file that is not a mapping, a bad drone section, inconsistent limits or bad YAML: UserFileError."""
    with pytest.raises(UserFileError) as info:
        parse_station_config(text, "g.yaml")
    assert fragment in str(info.value) and str(info.value).startswith("g.yaml")


def test_missing_config_file(tmp_path):
    """A missing file is a UserFileError naming it."""
    with pytest.raises(UserFileError, match="file not found"):
        load_station_config(tmp_path / "nope.yaml")


def test_format_value():
    """Drone text: TRUE/FALSE, %d, %f (six decimals), strings as they are."""
    assert [cfg.format_value(v) for v in (True, False, 7, 0.2094395, "0,0")] == \
        ["TRUE", "FALSE", "7", "0.209440", "0,0"]

"""The station's one configuration: the default file, where a run finds its file, the presets,
the failsafes section, and the one link-lost threshold end to end."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import pytest

from ardrone_gcs import config as cfg
from ardrone_gcs.autopilot.config import AutopilotConfig
from ardrone_gcs.cli import main
from ardrone_gcs.config import (LINK_LOST_S, EstimatorConfig, StationConfig, default_text,
                                parse_station_config, resolve_station_config)
from ardrone_gcs.errors import UserFileError
from ardrone_gcs.link.sender import LinkOptions
from ardrone_gcs.runtime import Runtime, RuntimeConfig

ROOT = Path(__file__).resolve().parents[1]
HOP = ROOT / "plans" / "hop.yaml"


def test_the_default_file_reads_back_as_the_defaults():
    """``config --default`` parses to exactly StationConfig(), and so to the same autopilot."""
    loaded = parse_station_config(default_text(), "default.yaml")
    assert loaded == StationConfig()
    assert loaded.autopilot_config() == AutopilotConfig()
    assert loaded.estimator_config() == EstimatorConfig()


def test_every_key_of_the_default_file_has_a_comment():
    """Each ``key: value`` line (live or commented out) ends with a non-empty comment."""
    text = default_text()                        # (~0.25 s each: made once here)
    keys = [line for line in text.splitlines()
            if re.match(r"^\s+(# )?\w+: ", line)]
    assert len(keys) > 100                       # every section is there, not a stub
    bare = [line for line in keys if not re.search(r":.*  # \S", line)]
    assert bare == []
    for section in ("drone", "link", "estimator", "autopilot", "failsafes", "camera", "ui"):
        assert f"\n{section}:" in text


def test_the_preset_is_a_key_that_counts_in_the_default_file():
    """In the default file, changing ``preset`` gives the seed's numbers (the overrides are
    commented out, so they do not pin the default preset's values)."""
    text = default_text().replace('preset: "default"', "preset: seed")
    assert parse_station_config(text).autopilot_config() == AutopilotConfig().seed()
    over = parse_station_config("autopilot:\n  preset: seed\n  final_mm: 80\n")
    assert over.autopilot_config() == dataclasses.replace(AutopilotConfig().seed(), final_mm=80.0)
    assert StationConfig().with_preset("seed").autopilot_config() == AutopilotConfig().seed()


def test_failsafes_section_sets_the_autopilot_thresholds_and_actions():
    """failsafes.<name>: action and thresholds become the autopilot's numbers; a bad action or
    a failsafe number in the autopilot section is refused with its line."""
    c = parse_station_config("failsafes:\n  navdata_lost:\n    action: land\n"
                             "    land_after_s: 3\n  geofence:\n    margin_mm: 250\n")
    ap = c.autopilot_config()
    assert (ap.navdata_lost_action, ap.link_land_s, ap.geofence_margin_mm) == ("land", 3.0, 250.0)
    defaults = AutopilotConfig()                 # what the file does not set stays the default
    assert (ap.no_fix_action, ap.battery_low_action) == (defaults.no_fix_action,
                                                         defaults.battery_low_action)
    with pytest.raises(UserFileError) as info:
        parse_station_config("failsafes:\n  no_fix:\n    action: panic\n"
                             "autopilot:\n  link_land_s: 1\n", "f.yaml")
    assert [line.split(":")[1] for line in info.value.lines()] == ["3", "5"]
    assert "land, hover_land, return" in info.value.lines()[0]
    assert "failsafes: section" in info.value.lines()[1]


def test_a_land_action_lands_at_once():
    """navdata_lost with action land: land on the first lost evaluation (hover_land waits)."""
    from ardrone_gcs.autopilot.components.safety import Failsafes
    from ardrone_gcs.autopilot.datatypes import DroneMode, Fix, Position

    here = Position(0.0, 0.0, 1000.0)
    lost = Fix(True, 0.1, False)
    wait = Failsafes(AutopilotConfig())
    assert not wait.evaluate(1.0, DroneMode.FLYING, lost, here, False, False).land
    now = Failsafes(dataclasses.replace(AutopilotConfig(), navdata_lost_action="land"))
    assert now.evaluate(1.0, DroneMode.FLYING, lost, here, False, False).land


def test_where_a_run_finds_its_configuration(tmp_path, monkeypatch):
    """--config FILE, else $ARDRONE_GCS_CONFIG (empty: the defaults), else the per-user file."""
    user = tmp_path / "xdg" / "ardrone-gcs" / "config.yaml"
    user.parent.mkdir(parents=True)
    user.write_text("ui:\n  deadman_s: 0.5\n")
    env = tmp_path / "env.yaml"
    env.write_text("ui:\n  deadman_s: 0.6\n")
    given = tmp_path / "given.yaml"
    given.write_text("ui:\n  deadman_s: 0.7\n")
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "xdg"))
    monkeypatch.delenv("ARDRONE_GCS_CONFIG", raising=False)
    assert resolve_station_config().ui.deadman_s == 0.5
    monkeypatch.setenv("ARDRONE_GCS_CONFIG", str(env))
    assert resolve_station_config().ui.deadman_s == 0.6
    assert resolve_station_config(given).ui.deadman_s == 0.7
    monkeypatch.setenv("ARDRONE_GCS_CONFIG", "")
    assert resolve_station_config() == StationConfig()
    user.unlink()
    monkeypatch.delenv("ARDRONE_GCS_CONFIG")
    assert resolve_station_config() == StationConfig()


def test_the_link_lost_threshold_is_one_value_end_to_end(tmp_path):
    """The configuration's link.navdata_silence_s is what the sender, the estimator, the
    runtime's status and the replay link use, by default (0.5 s) and when a file changes it."""
    assert LINK_LOST_S == 0.5
    assert StationConfig().link.navdata_silence_s == LINK_LOST_S
    assert LinkOptions().link_timeout_s == LINK_LOST_S
    assert EstimatorConfig().link_timeout_s == LINK_LOST_S
    assert RuntimeConfig().silence_s == LINK_LOST_S
    for station in (StationConfig(), parse_station_config("link:\n  navdata_silence_s: 0.8\n")):
        expected = station.link.navdata_silence_s
        rt = Runtime(RuntimeConfig(mode="lockstep", sim=True, plan=HOP, station=station))
        try:
            assert rt.pipe.bundle.link.options.link_timeout_s == expected
            assert rt.pipe.bundle.link.sender.options.link_timeout_s == expected
            assert rt.pipe.estimator.config.link_timeout_s == expected
            assert rt.config.silence_s == expected
        finally:
            rt.close()


def test_check_validates_a_configuration_file(tmp_path, capsys):
    """``check`` on a configuration: ok, or every problem as path:line: message."""
    good = tmp_path / "good.yaml"
    good.write_text(default_text())
    bad = tmp_path / "bad.yaml"
    bad.write_text("link:\n  navdata_port: 0\nui:\n  deadman: 1\n")
    assert main(["check", str(good)]) == 0
    assert "ok (configuration" in capsys.readouterr().out
    assert main(["check", str(bad)]) == 1
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith(f"{bad}:2: ") and out[1].startswith(f"{bad}:4: ")


def test_config_command_prints_the_default_and_the_effective_file(tmp_path, capsys):
    """``config --default`` is default_text(); ``config --show --config F`` shows F's values."""
    assert main(["config", "--default"]) == 0
    assert capsys.readouterr().out == default_text()
    f = tmp_path / "mine.yaml"
    f.write_text("autopilot:\n  preset: seed\n  max_velocity: 500\nui:\n  deadman_s: 0.5\n")
    assert main(["config", "--show", "--config", str(f)]) == 0
    shown = capsys.readouterr().out
    assert f"from {f}" in shown and '  preset: "seed"' in shown
    assert "\n  max_velocity: 500.0  #" in shown and "\n  # final_mm: 250.0  #" in shown
    assert parse_station_config(shown) == cfg.load_station_config(f)


def test_a_bad_configuration_stops_fly_with_its_lines(tmp_path, capsys):
    """``fly --config BAD``: exit 1, each problem as path:line on stderr, no traceback."""
    bad = tmp_path / "bad.yaml"
    bad.write_text("link:\n  navdata_silence_s: -1\n")
    assert main(["fly", str(HOP), "--sim", "--fast", "--no-record", "--quiet",
                 "--config", str(bad)]) == 1
    err = capsys.readouterr().err
    assert err.startswith(f"{bad}:2: ") and "Traceback" not in err


def test_fly_with_the_default_file_flies_as_without_it_and_the_preset_changes_the_flight(
        tmp_path, capsys):
    """The Done-when of tracker issue 16: ``config --default > c.yaml`` then ``fly --config
    c.yaml`` reports exactly the flight of ``fly`` without a file; ``preset: seed`` in that file
    flies another one (the seed's numbers)."""
    c = tmp_path / "c.yaml"
    assert main(["config", "--default"]) == 0
    c.write_text(capsys.readouterr().out, encoding="utf-8")
    seed = tmp_path / "seed.yaml"
    text = c.read_text(encoding="utf-8")
    assert text.count('preset: "default"') == 1
    seed.write_text(text.replace('preset: "default"', "preset: seed"), encoding="utf-8")
    reports = {}
    for name, extra in (("none", []), ("default", ["--config", str(c)]),
                        ("seed", ["--config", str(seed)])):
        out = tmp_path / f"{name}.json"
        assert main(["fly", str(HOP), "--sim", "--fast", "--no-record", "--quiet",
                     "--report", str(out)] + extra) == 0
        reports[name] = out.read_bytes()
    assert reports["default"] == reports["none"]
    assert reports["seed"] != reports["none"]

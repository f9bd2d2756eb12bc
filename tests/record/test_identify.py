"""``identify``: the simulated drone's own dynamics read back from the logs of its flights.

The flights are flown in the lockstep runtime by hand (the excitation of ``plan/excite.py``),
through the real link, estimator and recorder, over the demo floor; the simulator's dynamics
are set to values unlike its defaults. Demo navdata (15 Hz, the station's default) resolves the
lags of 0.2 s and more; the yaw lag (0.08 s here) and the command delay need the full 200 Hz
navdata (``drone: navdata_demo: false``): benchmarks/identify.py measures them so (a test
would take minutes).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
import yaml

from ardrone_gcs.cli import main
from ardrone_gcs.record.identify import identify, read_log
from ardrone_gcs.sim.dynamics import GUESSED, DynamicsParams

from identify_flights import fly_excitation

pytestmark = pytest.mark.scenario

#: the simulated drone of these tests: every lag and gain unlike the defaults
TRUE = {"tau_tilt_s": 0.2, "tau_speed_s": 1.2, "tau_climb_s": 0.8, "tau_yaw_s": 0.08,
        "speed_per_deg_mm_s": 260.0}
ODOMETRY_SCALE = 0.8


def true_params() -> DynamicsParams:
    names = {f.name for f in dataclasses.fields(DynamicsParams)}
    values = dict(TRUE)
    if "speed_per_deg_mm_s" not in names:          # the first builds' name
        values["speed_per_deg"] = values.pop("speed_per_deg_mm_s")
    # on the first builds' model (gains 1, no delays), as this test assumes; since issue 17 the
    # defaults are the published ones (0.9 yaw gain, 0.86 / 1.71 climb, 50 ms command delay)
    return dataclasses.replace(GUESSED, **values)


@pytest.fixture(scope="module")
def flight_log(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("identify")
    scenario = d / "scenario.yaml"
    scenario.write_text(f"seed: 3\nodometry_scale: {ODOMETRY_SCALE}\n")
    return fly_excitation(d / "excite.gcslog", true_params(), scenario=scenario)


def test_each_value_comes_back_within_ten_percent(flight_log):
    """tau_tilt, tau_speed, speed per degree, tau_climb, the climb, descent and yaw-rate gains
    (1: the simulator scales the command by the configured limits) and the odometry scale,
    each within 10 % of the simulator's; every channel fits with R^2 > 0.95."""
    ident = identify(read_log([flight_log]))
    d = ident.dynamics
    for key in ("tau_tilt_s", "tau_speed_s", "tau_climb_s", "speed_per_deg_mm_s"):
        assert d[key] == pytest.approx(TRUE[key], rel=0.10), (key, d[key])
    for key in ("climb_gain", "descent_gain", "yaw_rate_gain"):
        assert d[key] == pytest.approx(1.0, rel=0.10), (key, d[key])
    assert ident.odometry_scale == pytest.approx(ODOMETRY_SCALE, rel=0.10)
    assert not ident.not_identified()
    assert all(f.r2 > 0.95 for f in ident.fits), [(f.name, f.r2) for f in ident.fits]


def test_cli_writes_dynamics_a_scenario_accepts_and_a_png(flight_log, tmp_path, capsys):
    """`identify LOG --out FILE --png FILE`: the YAML's dynamics: keys are DynamicsParams
    fields (so the file's dynamics can become a scenario's), with odometry_scale and fit: per
    channel; the PNG is written; an --out that is the log is refused."""
    out, png = tmp_path / "model.yaml", tmp_path / "fit.png"
    assert main(["identify", str(flight_log), "--out", str(out), "--png", str(png)]) == 0
    doc = yaml.safe_load(out.read_text())
    fields = {f.name for f in dataclasses.fields(DynamicsParams)}
    aliases = {"speed_per_deg_mm_s": "speed_per_deg", "climb_gain": None, "descent_gain": None,
               "yaw_rate_gain": None, "command_delay_s": None}
    for key in doc["dynamics"]:
        assert key in fields or key in aliases, key
    assert doc["odometry_scale"] == pytest.approx(ODOMETRY_SCALE, rel=0.10)
    assert set(doc["fit"]) == {"tilt", "speed", "climb", "yaw", "odometry"}
    assert all({"r2", "residual_rms", "samples"} <= set(v) for v in doc["fit"].values())
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    before = flight_log.read_bytes()
    assert main(["identify", str(flight_log), "--out", str(flight_log)]) == 1
    assert "is also an input" in capsys.readouterr().err
    assert flight_log.read_bytes() == before


def test_too_little_excitation_names_the_channel(tmp_path, capsys):
    """A flight of tilt steps only (the excitation's first 30 s): tilt, speed and odometry are
    identified; climb and yaw are named as not identified with what to fly; exit 1."""
    log = fly_excitation(tmp_path / "short.gcslog", true_params(), length_s=30.0)
    ident = identify(read_log([log]))
    missing = {f.name: f.why for f in ident.not_identified()}
    assert set(missing) == {"climb", "yaw"}, missing
    assert "altitude steps" in missing["climb"] and "turns" in missing["yaw"]
    assert ident.dynamics["tau_tilt_s"] == pytest.approx(TRUE["tau_tilt_s"], rel=0.10)
    assert main(["identify", str(log)]) == 1
    cap = capsys.readouterr()
    assert "not identified: yaw" in cap.err and "# not identified: climb" in cap.out

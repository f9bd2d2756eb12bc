"""``identify``: the simulated drone's own dynamics read back from the logs of its flights.

The flights are flown in the lockstep runtime by hand (the excitation of ``plan/excite.py``),
through the real link, estimator and recorder, over the demo floor (15 Hz demo navdata, the
station's default); the simulator's dynamics start from its defaults (the published
tum_ardrone identification, ``sim/dynamics.py``) with every value the issue names set unlike
them: attitude lag, speed per degree and its lag, climb and descent gains and the climb lag,
the yaw-rate gain and lag, the command delay, and the odometry's scale and (constant) bias.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import pytest
import yaml

from ardrone_gcs.cli import main
from ardrone_gcs.record.identify import identify, read_log
from ardrone_gcs.sim.dynamics import DynamicsParams

from identify_flights import fly_excitation

pytestmark = pytest.mark.scenario

#: the simulated drone of these tests: every value the issue names unlike the defaults
#: (defaults: tau_tilt 0.143, 305.4 mm/s/deg, tau_speed 1.72, climb 0.857 / descent 1.714,
#: tau_climb 1.25, yaw gain 0.9, tau_yaw 0.04, command delay 0.05, odometry 0.87, no bias)
TRUE = {"tau_tilt_s": 0.2, "speed_per_deg_mm_s": 260.0, "tau_speed_s": 1.2, "climb_gain": 0.7,
        "descent_gain": 1.4, "tau_climb_s": 0.8, "yaw_rate_gain": 0.75, "tau_yaw_s": 0.08,
        "command_delay_s": 0.08}
ODOMETRY_SCALE = 0.8
ODOMETRY_BIAS = (30.0, -20.0)          # forward, right mm/s (scenario odometry_bias)
SCENARIO = (f"seed: 3\nodometry_scale: {ODOMETRY_SCALE}\n"
            f"odometry_bias: {{forward: {ODOMETRY_BIAS[0]}, right: {ODOMETRY_BIAS[1]}}}\n")


def true_params() -> DynamicsParams:
    """The published defaults with the values of TRUE (the other delays kept: the navdata's
    speeds lag its attitude by 40 ms)."""
    defaults = DynamicsParams()
    for key, value in TRUE.items():
        assert getattr(defaults, key) != pytest.approx(value, rel=0.15), key   # non-default
    return dataclasses.replace(defaults, **TRUE)


@pytest.fixture(scope="module")
def flight_log(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("identify")
    scenario = d / "scenario.yaml"
    scenario.write_text(SCENARIO)
    return fly_excitation(d / "excite.gcslog", true_params(), scenario=scenario)


def test_each_value_comes_back_within_ten_percent(flight_log):
    """Every value of TRUE, the odometry scale and both components of its bias, each within
    10 % of the simulator's; every channel fits with R^2 > 0.95."""
    ident = identify(read_log([flight_log]))
    d = ident.dynamics
    for key, value in TRUE.items():
        assert d[key] == pytest.approx(value, rel=0.10), (key, d[key])
    assert ident.odometry_scale == pytest.approx(ODOMETRY_SCALE, rel=0.10)
    assert ident.odometry_bias_mm_s is not None
    for got, true in zip(ident.odometry_bias_mm_s, ODOMETRY_BIAS):
        assert got == pytest.approx(true, rel=0.10), ident.odometry_bias_mm_s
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
    assert set(doc["dynamics"]) <= fields, set(doc["dynamics"]) - fields
    assert set(TRUE) <= set(doc["dynamics"])
    from ardrone_gcs.sim.scenario import load_scenario

    scenario = load_scenario(out)                  # the file is a scenario as it stands
    text = out.read_text()
    line = next(x for x in text.splitlines() if x.startswith("#   autopilot: {"))
    autopilot = yaml.safe_load(line[len("#   autopilot: "):])
    assert autopilot["horizontal_tau_s"] == pytest.approx(TRUE["tau_speed_s"], rel=0.10)
    full_tilt = TRUE["speed_per_deg_mm_s"] * math.sin(math.radians(12)) / math.sin(math.radians(1))
    assert autopilot["speed_per_tilt_mm_s"] == pytest.approx(full_tilt, rel=0.10)
    assert scenario.dynamics.tau_tilt_s == pytest.approx(TRUE["tau_tilt_s"], rel=0.10)
    assert scenario.odometry_scale == pytest.approx(ODOMETRY_SCALE, rel=0.10)
    assert scenario.odometry_bias_forward == pytest.approx(ODOMETRY_BIAS[0], rel=0.10)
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

"""The small contexts: differences, polar form, angle difference, rotation, the join, the wind."""

from __future__ import annotations

import math

import pytest

from ardrone_gcs.autopilot.components.angle_difference import relative, wrap_deg
from ardrone_gcs.autopilot.components.cartesian_difference import differences
from ardrone_gcs.autopilot.components.command import upwind
from ardrone_gcs.autopilot.components.complete_command import CompleteCommand
from ardrone_gcs.autopilot.components.drone import drone_mode
from ardrone_gcs.autopilot.components.rotation_speed import rotation, yaw_rate_deg_s
from ardrone_gcs.autopilot.components.to_polar_coordinates import to_polar
from ardrone_gcs.autopilot.components.wind_estimate import WindObserver
from ardrone_gcs.autopilot.config import AutopilotConfig
from ardrone_gcs.autopilot.datatypes import (
    CommandType, Destination, DroneMode, NavigationCommand, Position, Relative,
    RelativeDifferences, RotationCommand, Target, TranslationCommand, Vector, Velocity,
)
from ardrone_gcs.position.current import unknown_current_data

CFG = AutopilotConfig()


def test_cartesian_difference_and_validity():
    """dest - pos for valid destinations; zero vectors when invalid; dz only with a height."""
    d = differences(Position(100, 200, 900), Destination(1100, 200, 1200, True),
                    Destination(), True, False)
    assert d.to_current == Vector(1000, 0, 300) and d.to_next == Vector() and not d.next_valid
    d = differences(Position(0, 0, 900), Destination(0, 10), Destination(), True, False)
    assert d.to_current.dz == 0.0


def test_bearing_convention():
    """Bearing 0 = +Y, 90 = +X, -90 = -X, 180 = -Y (clockwise from +Y, as psi)."""
    assert to_polar(Vector(0, 1000)).angle == pytest.approx(0.0)
    assert to_polar(Vector(1000, 0)).angle == pytest.approx(90.0)
    assert to_polar(Vector(-1000, 0)).angle == pytest.approx(-90.0)
    assert to_polar(Vector(0, -1000)).angle == pytest.approx(180.0)
    assert to_polar(Vector(300, 400)).module == pytest.approx(500.0)


def test_angle_difference_wraps():
    """bearing - psi in (-180, 180]: + means the destination is to the right."""
    assert wrap_deg(190.0) == pytest.approx(-170.0) and wrap_deg(-180.0) == 180.0
    r = relative(to_polar(Vector(1000, 0)), 170.0)
    assert r.angle == pytest.approx(-80.0)
    assert relative(to_polar(Vector(0, 1000)), -170.0).angle == pytest.approx(170.0)


def test_rotation_sign_and_bound():
    """A destination to the right turns right (positive yaw), bounded by the max yaw rate."""
    assert yaw_rate_deg_s(10.0, CFG) == pytest.approx(10.0 * CFG.yaw_gain)
    assert yaw_rate_deg_s(-170.0, CFG) == -CFG.max_yaw_rate_deg_s
    cmd = NavigationCommand(type=CommandType.ROTATE, target=Target.CURRENT, heading_error=90.0, tick=3)
    r = rotation(cmd, CFG)
    assert r.yaw == pytest.approx(CFG.max_yaw_rate_deg_s / CFG.control_yaw_deg_s) and r.tick == 3
    assert rotation(NavigationCommand(target=Target.NONE, heading_error=90.0), CFG).yaw == 0.0


def test_complete_command_joins_equal_ticks_only():
    """The join publishes once both halves of one tick arrived, never a mix of two ticks."""
    c = CompleteCommand()
    t = TranslationCommand(type=CommandType.TRANSLATE, roll=0.1, pitch=-0.2, gaz=0.05, tick=1)
    assert c.on_translation_speed(t, None) is None
    assert c.on_rotation_speed(RotationCommand(yaw=0.3, tick=2), None) is None
    assert c.on_translation_speed(TranslationCommand(type=CommandType.TRANSLATE, roll=0.4, tick=2),
                                  None).roll == 0.4
    assert c.on_rotation_speed(RotationCommand(yaw=0.5, tick=3), None) is None
    m = c.on_translation_speed(TranslationCommand(type=CommandType.HOVER, tick=3), None)
    assert m.type is CommandType.HOVER


def test_upwind_shift_of_the_last_destination():
    """With wind +X, the destination is moved -X by wind * landing_drift_s (nose along +Y)."""
    rel = RelativeDifferences(current=Relative(0.0, 0.0), current_valid=True)
    moved = upwind(rel, Velocity(200.0, 0.0), 0.0, 0.6)
    assert moved.current.distance == pytest.approx(120.0)
    assert moved.current.angle == pytest.approx(-90.0)          # to the left = -X


def test_wind_observer_learns_a_steady_wind():
    """Holding still against a wind: the command's air velocity is -wind, so the estimate -> wind."""
    obs = WindObserver(CFG)
    hold = TranslationCommand(type=CommandType.TRANSLATE, roll=-200.0 / CFG.speed_per_tilt_mm_s)
    for i in range(400):                      # 12 s at 30 ms, nose along +Y: roll - = left = -X
        obs.update(hold, Velocity(0.0, 0.0), 0.0, i * 0.03)
    assert obs.value().vx == pytest.approx(200.0, abs=5.0) and abs(obs.value().vy) < 1.0
    obs.update(TranslationCommand(type=CommandType.HOVER), Velocity(500.0, 0.0), 0.0, 12.1)
    assert obs.value().vx == pytest.approx(200.0, abs=5.0)    # hover freezes it


def test_drone_mode_from_control_state():
    """Major control states map to the spec's DroneMode; emergency wins."""
    c = unknown_current_data()
    assert drone_mode(c) is DroneMode.UNKNOWN
    from dataclasses import replace
    assert drone_mode(replace(c, control_state=2)) is DroneMode.LANDED
    assert drone_mode(replace(c, control_state=6)) is DroneMode.TAKING_OFF
    assert drone_mode(replace(c, control_state=3)) is DroneMode.FLYING
    assert drone_mode(replace(c, control_state=8)) is DroneMode.LANDING
    assert drone_mode(replace(c, control_state=3, emergency=True)) is DroneMode.EMERGENCY
    assert math.isinf(c.sigma_xy_mm)


def test_wind_observer_reads_no_wind_from_a_lagged_acceleration():
    """In calm air a drone whose velocity answers the command wind_model_lag_s late (first
    order, tau) leaves the estimate near zero; a model without the lag read the acceleration
    as a wind of a x lag."""
    from dataclasses import replace

    def learnt(cfg: AutopilotConfig) -> float:
        obs = WindObserver(cfg)
        k, tau, lag, dt = cfg.speed_per_tilt_mm_s, cfg.horizontal_tau_s, CFG.wind_model_lag_s, 0.03
        cmds: list[float] = []
        v = 0.0
        worst = 0.0
        for i in range(200):                  # 6 s: pitch forward (+Y), then brake
            pitch = -0.05 if i < 100 else 0.05
            cmds.append(pitch)
            late = cmds[max(0, len(cmds) - 1 - round(lag / dt))]
            v += (-late * k - v) / tau * dt
            obs.update(TranslationCommand(type=CommandType.TRANSLATE, pitch=pitch),
                       Velocity(0.0, v), 0.0, i * dt)
            worst = max(worst, abs(obs.value().vy))
        return worst

    assert learnt(CFG) < 3.0
    assert learnt(replace(CFG, wind_model_lag_s=0.0)) > 12.0

"""The acceleration limiter of seed figures 5.2/5.3, the profile limiter, and acceleration -> tilt."""

from __future__ import annotations

import math

import pytest

from ardrone_gcs.autopilot.config import AutopilotConfig
from ardrone_gcs.autopilot.components.translation_speed import (
    body_velocity, bound_acceleration, drag_free_tilt_deg, profile_acceleration, profile_speed,
    seed_acceleration, seed_stop_acceleration, tilt_command, translation,
)
from ardrone_gcs.autopilot.datatypes import CommandType, NavigationCommand, Velocity

CFG = AutopilotConfig()


def test_seed_constants_are_the_seeds():
    """Figure 5.2's constants: nearDistance 500 mm, maxAcceleration 300 mm/s^2, maxVelocity 700 mm/s."""
    assert CFG.near_distance_mm == 500.0
    assert CFG.max_acceleration == 300.0
    assert CFG.max_velocity == 700.0
    assert CFG.heading_threshold_deg == 30.0 and CFG.near_mm == 500.0
    assert CFG.seed().final_mm == 250.0 and CFG.seed().limiter == "seed"


def test_fig52_far_and_still_gives_max_acceleration():
    """Base acceleration is the max value far from the destination; no velocity, no decrement."""
    assert seed_acceleration(2000.0, 0.0, CFG) == pytest.approx(300.0)
    assert seed_acceleration(-2000.0, 0.0, CFG) == pytest.approx(-300.0)


def test_fig52_near_reduces_linearly():
    """Within nearDistance the base is maxAcceleration * distance / nearDistance."""
    assert seed_acceleration(250.0, 0.0, CFG) == pytest.approx(150.0)
    assert seed_acceleration(100.0, 0.0, CFG) == pytest.approx(60.0)
    assert seed_acceleration(-400.0, 0.0, CFG) == pytest.approx(-240.0)
    assert seed_acceleration(0.0, 0.0, CFG) == 0.0


def test_fig52_velocity_decrement():
    """velocityDecrement = maxAcceleration * velocity / maxVelocity, subtracted from the base."""
    assert seed_acceleration(2000.0, 350.0, CFG) == pytest.approx(300.0 - 150.0)
    assert seed_acceleration(250.0, 140.0, CFG) == pytest.approx(150.0 - 60.0)


def test_fig52_text_examples():
    """Seed: rightward at max and already at max velocity rightward -> zero; leftward -> twice max."""
    assert seed_acceleration(5000.0, 700.0, CFG) == pytest.approx(0.0)
    assert seed_acceleration(5000.0, -700.0, CFG) == pytest.approx(600.0)


def test_fig53_always_against_velocity():
    """Figure 5.3: acceleration = (-velocity / maxVelocity) * maxAcceleration."""
    assert seed_stop_acceleration(700.0, CFG) == pytest.approx(-300.0)
    assert seed_stop_acceleration(-350.0, CFG) == pytest.approx(150.0)
    assert seed_stop_acceleration(0.0, CFG) == 0.0


def test_bound_allows_more_than_max_only_to_brake():
    """Above a_max only against the velocity (up to 2 a_max), never to speed up."""
    assert bound_acceleration(900.0, 0.0, CFG) == 300.0
    assert bound_acceleration(900.0, 100.0, CFG) == 300.0
    assert bound_acceleration(-900.0, 100.0, CFG) == -600.0


def test_profile_speed_caps():
    """The profile never exceeds v_max, slows as sqrt(2*brake*a*d), and is linear at the very end."""
    assert profile_speed(10_000.0, CFG) == pytest.approx(700.0)
    assert profile_speed(-10_000.0, CFG) == pytest.approx(-700.0)
    assert profile_speed(500.0, CFG) == pytest.approx(
        min(math.sqrt(2 * CFG.profile_brake * 300 * 500), CFG.profile_gain * 500.0))
    assert profile_speed(50.0, CFG) == pytest.approx(50.0 * CFG.profile_gain)
    assert profile_speed(0.0, CFG) == 0.0


def test_profile_acceleration_bounded():
    """From rest far away the profile asks exactly a_max; at cruise speed nothing."""
    assert profile_acceleration(5000.0, 0.0, CFG) == pytest.approx(300.0)
    assert profile_acceleration(5000.0, 700.0, CFG) == pytest.approx(0.0)
    assert profile_acceleration(10.0, 700.0, CFG) == pytest.approx(-600.0)


def test_tilt_command_realises_the_acceleration_under_the_first_order_model():
    """cmd = (v + tau*a)/K makes dv/dt = (K*cmd - v)/tau equal to a, at any velocity."""
    for v, a in [(0.0, 300.0), (400.0, -200.0), (-300.0, 150.0), (650.0, 0.0)]:
        cmd = tilt_command(a, v, CFG)
        dv_dt = (CFG.speed_per_tilt_mm_s * cmd - v) / CFG.horizontal_tau_s
        assert dv_dt == pytest.approx(a)


def test_tilt_command_integrates_to_the_commanded_speed():
    """Integrating the first-order model under the command for 1 s from rest gives a*1 s."""
    v, dt = 0.0, 0.001
    for _ in range(1000):
        cmd = tilt_command(300.0, v, CFG)
        v += (CFG.speed_per_tilt_mm_s * cmd - v) / CFG.horizontal_tau_s * dt
    assert v == pytest.approx(300.0, rel=1e-3)


def test_tilt_command_clipped():
    """The tilt command never exceeds max_tilt_cmd."""
    assert tilt_command(1e6, 0.0, CFG) == CFG.max_tilt_cmd
    assert tilt_command(-1e6, 0.0, CFG) == -CFG.max_tilt_cmd


def test_drag_free_tilt():
    """A drag-free body accelerates at g*tan(theta): 300 mm/s^2 needs about 1.75 deg."""
    theta = drag_free_tilt_deg(300.0)
    assert 9806.65 * math.tan(math.radians(theta)) == pytest.approx(300.0)
    assert theta == pytest.approx(1.752, abs=0.01)


def test_body_velocity_convention():
    """Nose along +X (psi 90): world +X is forward, world -Y is right."""
    fwd, right = body_velocity(Velocity(100.0, 0.0), 90.0)
    assert fwd == pytest.approx(100.0) and right == pytest.approx(0.0, abs=1e-9)
    fwd, right = body_velocity(Velocity(0.0, -100.0), 90.0)
    assert fwd == pytest.approx(0.0, abs=1e-9) and right == pytest.approx(100.0)


def test_translation_signs():
    """Forward distance -> pitch negative (nose down); right distance -> roll positive."""
    cmd = NavigationCommand(type=CommandType.TRANSLATE, forward=2000.0, right=1000.0)
    t = translation(cmd, Velocity(), 0.0, CFG)
    assert t.pitch < 0 and t.roll > 0
    assert t.forward_acc == pytest.approx(300.0) and t.right_acc == pytest.approx(300.0)


def test_translation_brake_uses_fig53_in_seed_mode():
    """Normal_Rotation (brake) applies figure 5.3 per axis in the seed limiter."""
    cfg = CFG.seed()
    cmd = NavigationCommand(type=CommandType.ROTATE, brake=True, forward=3000.0)
    t = translation(cmd, Velocity(0.0, 350.0), 0.0, cfg)
    assert t.forward_acc == pytest.approx(-150.0)
    assert t.right_acc == pytest.approx(0.0)


def test_translation_seed_mode_uses_fig52():
    """The seed limiter computes figure 5.2 on the drone-frame distances."""
    cfg = CFG.seed()
    cmd = NavigationCommand(type=CommandType.TRANSLATE, forward=250.0, right=-2000.0)
    t = translation(cmd, Velocity(140.0, 0.0), 0.0, cfg)     # psi 0: world +X is right
    assert t.forward_acc == pytest.approx(150.0)
    assert t.right_acc == pytest.approx(-300.0 - 60.0)


def test_hover_translates_nothing():
    """A HOVER command has no tilt."""
    t = translation(NavigationCommand(type=CommandType.HOVER, forward=900.0), Velocity(300, 0), 0.0, CFG)
    assert (t.roll, t.pitch, t.gaz) == (0.0, 0.0, 0.0)


def test_rest_tilt_model_leaves_the_drag():
    """tilt_model 'rest': cmd = tau*a/K, so dv/dt = a - v/tau (the drone's drag on top)."""
    cfg = AutopilotConfig(tilt_model="rest")
    for v, a in [(0.0, 300.0), (400.0, -200.0)]:
        cmd = tilt_command(a, v, cfg)
        dv_dt = (cfg.speed_per_tilt_mm_s * cmd - v) / cfg.horizontal_tau_s
        assert dv_dt == pytest.approx(a - v / cfg.horizontal_tau_s)
    assert AutopilotConfig().seed().tilt_model == "rest"


def test_wind_feedforward_leans_into_the_wind_at_rest():
    """At rest over the ground in a 200 mm/s wind along +X (nose +Y, so +X is right), the
    tilt cancels the wind's drag: roll = -wind / K (leaning left, into it); without the
    estimate (or with the seed's numbers) the command is 0."""
    cmd = NavigationCommand(type=CommandType.TRANSLATE, forward=0.0, right=0.0)
    t = translation(cmd, Velocity(), 0.0, CFG, wind=Velocity(200.0, 0.0))
    assert t.roll == pytest.approx(-200.0 / CFG.speed_per_tilt_mm_s, rel=1e-6)
    assert translation(cmd, Velocity(), 0.0, CFG).roll == 0.0
    seed = CFG.seed()
    assert translation(cmd, Velocity(), 0.0, seed, wind=Velocity(200.0, 0.0)).roll == 0.0


def test_profile_feedforward_brakes_along_the_parabola():
    """On the braking parabola at the profile's own speed the velocity error is 0; the
    feed-forward still asks the parabola's deceleration (brake x a_max), without it nothing."""
    from dataclasses import replace
    from ardrone_gcs.autopilot.components.translation_speed import profile_slope
    d = 600.0
    v = profile_speed(d, CFG)
    assert v == pytest.approx(math.sqrt(2 * CFG.profile_brake * CFG.max_acceleration * d))
    assert profile_slope(d, CFG) == pytest.approx(CFG.profile_brake * CFG.max_acceleration / v)
    assert profile_acceleration(d, v, CFG) == pytest.approx(-CFG.profile_brake * CFG.max_acceleration)
    assert profile_acceleration(d, v, replace(CFG, profile_feedforward=False)) == pytest.approx(0.0)
    assert profile_slope(5000.0, CFG) == 0.0                       # cruising
    assert profile_slope(10.0, CFG) == CFG.profile_gain            # the very end

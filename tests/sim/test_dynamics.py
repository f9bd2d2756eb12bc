"""The pure model: step responses against the published identification, ground, wind, frames.

The published curves are the first-order responses of tum_ardrone's motion model (Engel, Sturm,
Cremers 2012; cfg/StateestimationParams.cfg c1..c8, sim/dynamics.py): each is integrated here
analytically from its constants and the simulator must match it within 10 %."""

from __future__ import annotations

import math

import pytest

from ardrone_gcs.sim.dynamics import Body, DynamicsParams, Setpoint, body_to_world, step, world_to_body

P = DynamicsParams()
DT = 0.005


def time_to_63(values: list[float], final: float) -> float:
    """The time (s, interpolated between samples) a response from 0 reaches 63.2 % of ``final``."""
    level = (1 - math.exp(-1)) * final
    previous = 0.0
    for i, v in enumerate(values):
        if v >= level:
            return (i + (level - previous) / (v - previous)) * DT
        previous = v
    raise AssertionError("never reached 63 %")


def run(body: Body, sp: Setpoint, seconds: float, attr: str, wind=(0.0, 0.0)) -> list[float]:
    out = []
    for _ in range(int(round(seconds / DT))):
        body = step(body, sp, DT, P, wind)
        out.append(getattr(body, attr))
    return out


AIR = Body(z=1000.0, on_ground=False)


@pytest.mark.parametrize("attr, sp, final, tau", [
    ("roll_deg", Setpoint(True, roll_deg=12.0), 12.0, 1 / 7.0),          # tum c3 = 7 1/s
    ("pitch_deg", Setpoint(True, pitch_deg=-12.0), -12.0, 1 / 7.0),
    ("yaw_rate_deg_s", Setpoint(True, yaw_rate_deg_s=100.0), 100.0, 1 / 25.0),   # c5 = 25 1/s
    ("vz", Setpoint(True, vz_mm_s=700.0), 700.0, 1 / 0.8),               # c7 = 0.8 1/s
])
def test_first_order_time_constants(attr, sp, final, tau):
    """Roll/pitch (1/c3 = 0.143 s), yaw rate (1/c5 = 0.04 s) and climb (1/c7 = 1.25 s) reach
    63 % at the published tau, within 10 %."""
    values = run(AIR, sp, 6 * tau, attr)
    sign = 1 if final > 0 else -1
    t63 = time_to_63([sign * v for v in values], abs(final))
    assert abs(t63 - tau) <= 0.1 * tau, (attr, t63)
    assert values[-1] == pytest.approx(final, rel=0.01)


C1, C2 = 0.58, 17500.0          # tum_ardrone c1 (1/s), c2 (mm/s): v' = c1 (c2 sin(tilt) - v)


def test_horizontal_speed_lag_and_gain():
    """At a held tilt the air speed reaches 63 % of c2 sin(tilt) in 1/c1 = 1.72 s (+-10 %);
    12 deg -> 17.5 m/s x sin 12 deg = 3.64 m/s (the first builds' guess: 2.5 m/s)."""
    tilted = Body(z=1000.0, on_ground=False, pitch_deg=-12.0)      # nose down: forward (+Y)
    values = run(tilted, Setpoint(True, pitch_deg=-12.0), 14.0, "vy")
    final = C2 * math.sin(math.radians(12.0))
    assert abs(time_to_63(values, final) - 1 / C1) <= 0.1 / C1
    assert values[-1] == pytest.approx(final, rel=0.01)


@pytest.mark.parametrize("tilt", [2.0, 6.0, 12.0])
def test_speed_per_degree_is_the_published_one(tilt):
    """The steady speed per degree of tilt is c2 sin(1 deg) = 305 mm/s (within 1 %)."""
    assert P.steady_speed(tilt) == pytest.approx(C2 * math.sin(math.radians(tilt)), rel=0.01)
    assert P.speed_per_deg_mm_s == pytest.approx(305.4, abs=0.1)


def test_speed_follows_the_tilt_through_both_lags():
    """From level, a pitch step gives speed later than the tilt: the published cascade of the
    tilt lag (1/c3) and the speed lag (1/c1), within 10 % over the whole response."""
    values = run(AIR, Setpoint(True, pitch_deg=-6.0), 4.0, "vy")
    final = C2 * math.sin(math.radians(6.0))
    a, b = 1 / 7.0, 1 / C1
    for t in (0.5, 1.0, 1.72, 3.0):
        expected = final * (1 - (b * math.exp(-t / b) - a * math.exp(-t / a)) / (b - a))
        assert values[int(round(t / DT)) - 1] == pytest.approx(expected, rel=0.10), t


def test_the_guessed_model_is_kept_for_comparison():
    """GUESSED is the first builds' model: 2500/12 mm/s per degree, no delays."""
    from ardrone_gcs.sim.dynamics import GUESSED

    assert GUESSED.speed_per_deg_mm_s == pytest.approx(208.33, abs=0.01)
    assert GUESSED.command_delay_s == 0.0 and GUESSED.video_delay_s == 0.0


def test_heading_turns_the_body_frame():
    """Heading 90 deg (nose to +X): roll right moves toward -Y; frames round-trip."""
    east = Body(z=1000.0, on_ground=False, yaw_deg=90.0, roll_deg=10.0)
    b = east
    for _ in range(400):
        b = step(b, Setpoint(True, roll_deg=10.0, yaw_rate_deg_s=0.0), DT, P)
    assert b.vy < -1000 and abs(b.vx) < 1
    for yaw in (0.0, 37.0, -120.0):
        f, r = world_to_body(*body_to_world(300.0, -200.0, yaw), yaw)
        assert (f, r) == pytest.approx((300.0, -200.0))


def test_motors_off_falls_and_the_floor_stops_it():
    """With the motors cut the body falls under gravity (1 m in ~0.45 s) and rests on the floor."""
    values = run(AIR, Setpoint(False), 0.6, "z")
    fall_time = next(i for i, z in enumerate(values) if z == 0.0) * DT
    assert fall_time == pytest.approx(math.sqrt(2 * 1.0 / 9.80665), abs=0.02)
    b = AIR
    for _ in range(200):
        b = step(b, Setpoint(False), DT, P)
    assert b.on_ground and b.z == 0.0 and b.vz == 0.0


def test_on_the_ground_nothing_moves_without_lift():
    """A landed body ignores tilt, yaw and wind until the set-point climbs."""
    ground = Body()
    b = step(ground, Setpoint(True, roll_deg=10, yaw_rate_deg_s=50, vz_mm_s=0.0), DT, P, (300.0, 0.0))
    assert (b.x, b.y, b.z, b.yaw_deg) == (0.0, 0.0, 0.0, 0.0)
    b = step(ground, Setpoint(True, vz_mm_s=500.0), DT, P)
    assert b.z > 0 and not b.on_ground


def test_wind_drifts_a_level_drone():
    """Ground velocity = air velocity + wind: a level hovering body drifts with the wind."""
    values = run(AIR, Setpoint(True), 1.0, "x", wind=(200.0, 0.0))
    assert values[-1] == pytest.approx(200.0, rel=0.01)

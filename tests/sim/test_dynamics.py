"""The pure model: step responses against the published identification, ground, wind, frames.

The published curves are the first-order responses of tum_ardrone's motion model (Engel, Sturm,
Cremers 2012; cfg/StateestimationParams.cfg c1..c8, sim/dynamics.py): each is integrated here
analytically from its constants and the simulator must match it within 10 %."""

from __future__ import annotations

import math

import pytest

from ardrone_gcs.sim.dynamics import (GUESSED, Body, DynamicsParams, Setpoint, body_to_world, step,
                                      world_to_body)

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


def _reference_step(body: Body, sp: Setpoint, dt: float, p: DynamicsParams,
                    wind: tuple[float, float]) -> Body:
    """The model as first written: every lag with its own exp(-dt / tau), keyword bodies."""
    from dataclasses import replace

    from ardrone_gcs.sim.dynamics import GRAVITY_MM_S2, wrap_deg

    def lag(value: float, target: float, tau: float) -> float:
        return target + (value - target) * math.exp(-dt / tau)

    if body.on_ground and not (sp.motors and sp.vz_mm_s > 0):
        return replace(body, z=0.0, air_vx=0.0, air_vy=0.0, vx=0.0, vy=0.0, vz=0.0,
                       yaw_rate_deg_s=0.0, roll_deg=0.0, pitch_deg=0.0, on_ground=True)
    if sp.motors:
        roll, pitch = lag(body.roll_deg, sp.roll_deg, p.tau_tilt_s), lag(body.pitch_deg, sp.pitch_deg, p.tau_tilt_s)
        rate = lag(body.yaw_rate_deg_s, sp.yaw_rate_deg_s, p.tau_yaw_s)
        p_mid, r_mid = math.radians(0.5 * (pitch + body.pitch_deg)), math.radians(0.5 * (roll + body.roll_deg))
        k = p.speed_per_deg_mm_s / math.sin(math.radians(1.0))
        tx, ty = body_to_world(-k * math.sin(p_mid), k * math.sin(r_mid) * math.cos(p_mid), body.yaw_deg)
        air_vx, air_vy = lag(body.air_vx, tx, p.tau_speed_s), lag(body.air_vy, ty, p.tau_speed_s)
        vz = lag(body.vz, sp.vz_mm_s, p.tau_climb_s)
    else:
        roll, pitch = lag(body.roll_deg, 0.0, p.tau_tilt_s), lag(body.pitch_deg, 0.0, p.tau_tilt_s)
        rate = lag(body.yaw_rate_deg_s, 0.0, p.tau_yaw_s)
        air_vx, air_vy = lag(body.air_vx, 0.0, p.drag_tau_s), lag(body.air_vy, 0.0, p.drag_tau_s)
        vz = body.vz - GRAVITY_MM_S2 * dt
    vx, vy = air_vx + wind[0], air_vy + wind[1]
    x, y = body.x + 0.5 * (body.vx + vx) * dt, body.y + 0.5 * (body.vy + vy) * dt
    z = body.z + 0.5 * (body.vz + vz) * dt
    yaw = wrap_deg(body.yaw_deg + 0.5 * (body.yaw_rate_deg_s + rate) * dt)
    if z <= 0.0:
        return replace(body, x=x, y=y, z=0.0, air_vx=0.0, air_vy=0.0, vx=0.0, vy=0.0, vz=0.0,
                       yaw_deg=yaw, yaw_rate_deg_s=0.0, roll_deg=0.0, pitch_deg=0.0, on_ground=True)
    return Body(x=x, y=y, z=z, air_vx=air_vx, air_vy=air_vy, vx=vx, vy=vy, vz=vz, yaw_deg=yaw,
                yaw_rate_deg_s=rate, roll_deg=roll, pitch_deg=pitch, on_ground=False)


@pytest.mark.parametrize("params", [DynamicsParams(), GUESSED], ids=["published", "guessed"])
def test_precomputed_decays_give_the_same_bodies_bit_for_bit(params):
    """step() with its decay factors computed once (the simulator's 5 ms tick) and without them
    gives, over 3,000 ticks of random set-points, motor cuts, falls and wind, exactly the bodies
    of the model as first written (each lag with its own exponential)."""
    import random

    from ardrone_gcs.sim.dynamics import decays

    rng = random.Random(7)
    dt = 0.005
    pre = decays(params, dt)
    fast = slow = plain = Body(x=10.0, y=-5.0, yaw_deg=170.0)
    sp = Setpoint()
    for i in range(3000):
        if i % 40 == 0:
            motors = rng.random() < 0.85
            sp = Setpoint(motors, rng.uniform(-12, 12), rng.uniform(-12, 12),
                          rng.uniform(-90, 90), rng.uniform(-600, 700) if i > 80 else 500.0)
        wind = (rng.uniform(-300, 300), rng.uniform(-300, 300))
        slow = _reference_step(slow, sp, dt, params, wind)
        fast = step(fast, sp, dt, params, wind, pre)
        plain = step(plain, sp, dt, params, wind)
        assert fast == slow and plain == slow, i
    assert step(fast, sp, 0.02, params, wind, pre) == _reference_step(fast, sp, 0.02, params, wind)


def test_the_fast_constructors_make_the_dataclasses_own_objects():
    """``_body`` and ``moving_setpoint`` (the control tick's constructors) give the frozen
    Body and Setpoint that ``Body(...)`` and ``Setpoint(True, ...)`` give: every field in its
    place, equal, the same hash, still frozen."""
    import dataclasses

    from ardrone_gcs.sim.dynamics import _body, moving_setpoint

    values = (1.5, -2.5, 3.25, 4.0, -5.0, 6.5, -7.0, 8.0, -9.5, 10.0, -11.0, 12.5, False)
    made, want = _body(*values), Body(*values)
    assert type(made) is Body and made == want and hash(made) == hash(want)
    assert dataclasses.astuple(made) == values
    sp = moving_setpoint(1.0, -2.0, 3.0, -4.0)
    assert type(sp) is Setpoint and sp == Setpoint(True, 1.0, -2.0, 3.0, -4.0)
    assert dataclasses.astuple(sp) == (True, 1.0, -2.0, 3.0, -4.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        made.x = 0.0          # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        sp.vz_mm_s = 0.0      # type: ignore[misc]

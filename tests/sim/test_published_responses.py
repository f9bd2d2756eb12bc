"""The whole simulated drone (firmware + dynamics + delays) against the published responses.

tum_ardrone's model (sim/dynamics.py) predicts, for a PCMD step, the speed, the climb and the
yaw rate, and its EKF assumes the drone answers commands ~50 ms late (base_delayControl) and
reports velocities 40 ms after the attitude (base_delayXYZ). The simulator must follow those
curves within 10 % (the delays within one control tick).
"""

from __future__ import annotations

import math

import pytest

from ardrone_gcs.messages import Motion
from ardrone_gcs.protocol import at
from ardrone_gcs.sim import Scenario, SimDrone

from .client import CoreClient

HOVER = (lambda s: at.ref(s, takeoff=True), lambda s: at.pcmd(s, Motion()))
C1, C2, C3, C5, C6, C7, C8 = 0.58, 17500.0, 7.0, 25.0, 90.0, 0.8, 600.0


def _flying(**fields: object) -> CoreClient:
    c = CoreClient(SimDrone(Scenario(tags={}, hover_drift_mm_s=0.0, **fields)))  # type: ignore[arg-type]
    c.boot()
    c.every = HOVER
    c.wait(6.0)
    return c


def _cascade(t: float, final: float, fast: float, slow: float) -> float:
    return final * (1 - (slow * math.exp(-t / slow) - fast * math.exp(-t / fast)) / (slow - fast))


def test_pitch_command_gives_the_published_speed_curve():
    """PCMD pitch -0.5 (6 deg at the default 12 deg euler_angle_max): the forward speed follows
    c2 sin(6 deg) through the tilt lag 1/c3 and the speed lag 1/c1, 50 ms late, within 10 %."""
    c = _flying()
    y0 = c.drone.truth().vy
    start = c.t
    c.every = (lambda s: at.ref(s, takeoff=True), lambda s: at.pcmd(s, Motion(pitch=-0.5)))
    samples = []
    for _ in range(40):
        c.wait(0.1)
        samples.append((c.drone.truth().time_s, c.drone.truth().vy - y0))
    final = C2 * math.sin(math.radians(6.0))
    delay = c.drone.params.command_delay_s
    for t, v in samples:
        tt = t - start - delay
        if tt < 0.8:
            continue
        assert v == pytest.approx(_cascade(tt, final, 1 / C3, 1 / C1), rel=0.10), tt


def test_yaw_command_gives_the_published_rate():
    """PCMD yaw 1.0 settles at c6 = 90 deg/s (0.9 x control_yaw 100 deg/s) within 10 %."""
    c = _flying()
    c.every = (lambda s: at.ref(s, takeoff=True), lambda s: at.pcmd(s, Motion(yaw=1.0)))
    c.wait(0.5)
    a, t0 = c.drone.truth().yaw_deg, c.drone.truth().time_s
    c.wait(0.5)
    b, t1 = c.drone.truth().yaw_deg, c.drone.truth().time_s
    rate = ((b - a + 180) % 360 - 180) / (t1 - t0)
    assert rate == pytest.approx(C6, rel=0.10)


@pytest.mark.parametrize("gaz, final", [(0.5, 0.5 * C8), (-0.25, -0.25 * 2 * C8)])
def test_gaz_gives_the_published_climb_and_descent(gaz, final):
    """Climb follows c8 = 0.6 m/s per unit of gaz up and twice that down, with the lag 1/c7
    (the fit's asymmetry), within 10 % after 2 s."""
    c = _flying()
    c.every = (lambda s: at.ref(s, takeoff=True), lambda s: at.pcmd(s, Motion(gaz=gaz)))
    start = c.t
    c.wait(2.0)
    t = c.drone.truth().time_s - start - c.drone.params.command_delay_s
    expected = final * (1 - math.exp(-t * C7))
    assert c.drone.truth().vz == pytest.approx(expected, rel=0.10)


def test_the_command_delay_is_the_published_one():
    """A pitch command moves the attitude only after command_delay_s (50 ms, tum_ardrone's
    base_delayControl), give or take one control tick; without it at once."""
    for delay in (0.05, 0.0):
        c = _flying(dynamics=__import__("dataclasses").replace(
            SimDrone().params, command_delay_s=delay))
        c.every = (lambda s: at.ref(s, takeoff=True), lambda s: at.pcmd(s, Motion(pitch=-1.0)))
        sent = c.t
        first = None
        for _ in range(40):
            c.wait(0.005, period=0.005)
            if c.drone.truth().pitch_deg < -0.2:
                first = c.drone.truth().time_s
                break
        assert first is not None
        assert first - sent == pytest.approx(delay + 0.01, abs=0.012), delay

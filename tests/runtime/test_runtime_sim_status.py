"""What the snapshot says of the real autopilot when the pilot takes over (lockstep simulator)."""

from __future__ import annotations

from pathlib import Path

from ardrone_gcs.messages import Motion
from ardrone_gcs.runtime import Runtime

SQUARE = Path(__file__).resolve().parents[2] / "plans" / "square.yaml"


def test_taking_over_by_hand_shows_the_autopilot_off_at_once():
    rt = Runtime.lockstep(plan=SQUARE, seed=1)
    try:
        rt.step(1.0)
        assert rt.start_autopilot()
        snap = rt.run_until(lambda s: s.autopilot.monitor == "flying the plan", timeout_s=30.0)
        assert snap.autopilot.state not in ("Off", "-")
        rt.manual(Motion(gaz=0.1))
        ap = rt.snapshot().autopilot
        assert not ap.engaged and ap.state == "Off" and ap.monitor == "off: the pilot flies"
        rt.step(1.0)                                  # the dead-man releases: still off
        ap = rt.snapshot().autopilot
        assert ap.state == "Off" and ap.monitor.startswith("off")
        assert rt.start_autopilot()                   # p again: the plan goes on
        snap = rt.run_until(lambda s: s.autopilot.monitor == "flying the plan", timeout_s=30.0)
        assert snap.autopilot.state not in ("Off", "-")
    finally:
        rt.close()


def test_the_autopilot_flat_trims_before_its_take_off():
    """Switched on while landed, the autopilot's take-off starts from a fresh flat trim (the
    simulator's attitude offset, up to 1 deg, is then gone from the navdata the tag fix uses);
    switched on again in the air, no trim is sent (spec: FTRIM only when landed)."""
    rt = Runtime.lockstep(plan=SQUARE, seed=1)
    try:
        rt.step(1.0)
        sim = rt.pipe.bundle.link.sim
        assert sim.firmware.flat_trims == 0
        assert rt.start_autopilot()
        rt.run_until(lambda s: s.autopilot.monitor == "flying the plan", timeout_s=30.0)
        assert sim.firmware.flat_trims == 1
        assert sim.sensors.bias_theta == 0.0 and sim.sensors.bias_phi == 0.0
        rt.manual(Motion(gaz=0.1))
        rt.step(0.5)
        assert rt.start_autopilot()                   # in the air: no trim
        rt.step(0.5)
        assert sim.firmware.flat_trims == 1
    finally:
        rt.close()

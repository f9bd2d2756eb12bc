"""The runtime's parts, real and fake, implement the Protocols the runtime sees them through.

mypy checks the same statically (``tests/runtime/fakes.py`` is in [tool.mypy]); this checks at
run time, on the objects a runtime really holds, that no part drifts from its interface (a
missing method or property fails here, by name).
"""

from __future__ import annotations

import pytest

from ardrone_gcs.link.interface import Link
from ardrone_gcs.runtime import Runtime
from ardrone_gcs.runtime.protocols import AutopilotPart, Estimator, Sighting, TruePose
from ardrone_gcs.vision.detector import TagSighting

from tests.runtime.fakes import FakeFactory, FakeSighting

PLAN = "plans/square.yaml"


def _members(protocol: type) -> list[str]:
    return sorted({n for n in vars(protocol) if not n.startswith("_")}
                  | set(vars(protocol).get("__annotations__", {})))


def _holds(obj: object, protocol: type) -> None:
    members = _members(protocol)
    assert members                                      # the check is about something
    missing = [name for name in members if not hasattr(obj, name)]
    assert isinstance(obj, protocol) and not missing, f"{type(obj).__name__} lacks {missing}"


@pytest.mark.parametrize("fake", [False, True])
def test_the_parts_a_runtime_holds_implement_its_protocols(fake):
    factory = FakeFactory() if fake else None
    rt = Runtime.lockstep(PLAN, seed=5, factory=factory)
    try:
        rt.step(1.0)
        pipe = rt.pipe
        _holds(pipe.link, Link)
        _holds(pipe.estimator, Estimator)
        _holds(pipe.autopilot, AutopilotPart)
        assert pipe.bundle.truth is not None
        _holds(pipe.bundle.truth(rt.clock.now()), TruePose)
    finally:
        rt.close()


def test_sightings_real_and_fake_implement_the_sighting_protocol():
    circles = ((80.0, 64.0), (96.0, 64.0), (80.0, 80.0), (96.0, 80.0))
    real = TagSighting(value=5, center=(88.0, 72.0), rotation_deg=0.0, circles=circles,
                       radius_px=4.0, confidence=0.9, colours=("blue", "red", "green"))
    _holds(real, Sighting)
    _holds(FakeSighting(5, (88.0, 72.0), 0.0), Sighting)


def test_the_replay_and_seed_parts_implement_the_protocols(tmp_path):
    from ardrone_gcs.cli.fly import run_mission
    from ardrone_gcs.record.replay import Replay, ReplayOptions

    log = tmp_path / "hop.gcslog"
    run_mission("plans/hop.yaml", fast=True, seed=3, record=log)
    with Replay(log, ReplayOptions(estimator="seed")) as rp:
        rp.step()
        _holds(rp.runtime.pipe.link, Link)
        _holds(rp.runtime.pipe.estimator, Estimator)
        for _ in range(200):
            rp.step()
        truth = rp.runtime.truth_at(rp.now)
        assert truth is not None
        _holds(truth, TruePose)

"""On a short lockstep simulator flight (real codecs, real detector) our estimator meets the
issue's in-view targets and beats the seed's method; the 3 s gap is the benchmark's job."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

from ardrone_gcs.plan.tag_table import load_tag_table

ROOT = Path(__file__).resolve().parents[2]


def _bench():
    spec = importlib.util.spec_from_file_location("bench_localisation", ROOT / "benchmarks" / "localisation.py")
    module = importlib.util.module_from_spec(spec)
    assert spec.loader is not None
    sys.modules[spec.name] = module          # dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


@pytest.mark.scenario
def test_short_flight_in_view_targets() -> None:
    """Take off over tag 5, hop to tag 6 with a quarter turn: ours RMS <= 30 mm and yaw RMS
    <= 1.5 deg while tags are in view, and better than the seed on the same flight."""
    bench = _bench()
    table = load_tag_table(ROOT / "tag_tables" / "demo.yaml")
    flight = bench.Flight(7, 0.1, table)
    flight.run(max_s=25.0, route=[(1000, 1000, 0, 1.0), (2000, 1000, 0, 0.5), (2000, 1000, 90, 1.0)])
    ours, seed = flight.errors["ours"].summary(), flight.errors["seed"].summary()
    assert ours["samples_in_view"] > 50
    assert ours["rms_in_view_mm"] <= 30.0 and ours["yaw_rms_in_view_deg"] <= 1.5
    assert ours["rms_in_view_mm"] < seed["rms_in_view_mm"]
    assert ours["yaw_rms_in_view_deg"] < seed["yaw_rms_in_view_deg"]
    assert flight.methods["ours"].rejected == 0

"""benchmarks/missions.py --jobs: missions flown in worker processes give the serial run's rows."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "benchmarks" / "missions.py"


def _suite(*extra: str) -> tuple[dict, list[str]]:
    done = subprocess.run([sys.executable, str(SCRIPT), "--plans", str(ROOT / "plans" / "hop.yaml"),
                           "--only", "odometry", "--json", *extra],
                          capture_output=True, text=True, timeout=300, check=True)
    rows = [line.split(" (")[0] for line in done.stderr.splitlines() if line.startswith("hop ")]
    return json.loads(done.stdout), rows


def test_parallel_suite_equals_the_serial_one():
    """Two lockstep missions: --jobs 2 prints the same rows, in the same order, and the same
    summary figures as a serial run; both report the lockstep real-time factor."""
    serial, serial_rows = _suite()
    parallel, parallel_rows = _suite("--jobs", "2")
    assert len(serial_rows) == 2 and parallel_rows == serial_rows
    for key in ("missions", "success_rate", "meets_bar_rate", "final_error_mm_max",
                "final_error_mm_mean", "time_ratio_max", "time_ratio_mean", "failed"):
        assert parallel[key] == serial[key], key
    assert serial["lockstep_realtime_x"] > 0 and parallel["lockstep_realtime_x_shared"] > 0
    assert parallel["jobs"] == 2

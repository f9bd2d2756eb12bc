"""``ardrone-gcs fly --drone ADDR`` against a separate drone process, as on a flying day.

Every test here flies the path a real AR.Drone takes (at its own Wi-Fi address); only the address differs
(a loopback one). A flight of plans/hop.yaml takes about 25 s of real time.
"""

from __future__ import annotations

import json
import math
import signal
import subprocess
import sys
import time

import pytest

from field.conftest import HOP, Output, station

pytestmark = [pytest.mark.integration]

LAST = (2000.0, 1000.0)           # the last waypoint of plans/hop.yaml: the drone lands there


def fly(drone, workdir, *extra: str) -> tuple[subprocess.Popen, Output]:
    proc = station("fly", str(HOP), "--drone", drone.address, *extra, cwd=workdir)
    return proc, Output(proc)


@pytest.mark.field("fly")
@pytest.mark.field("replay")
def test_fly_drone_flies_the_hop_lands_and_its_log_replays(field_drone, tmp_path):
    """fly --drone: success, landed, a final error the station estimates and the drone process
    confirms; then the flight log of that field flight replays (nothing sent) to the same
    estimates."""
    report_path = tmp_path / "r.json"
    proc, out = fly(field_drone, tmp_path, "--report", str(report_path), "--timeout", "90")
    assert proc.wait(120) == 0, out.text
    out.wait_closed(5)
    assert "Traceback" not in out.text and "Error" not in out.text, out.text
    assert out.lines[0] == f"connecting to {field_drone.address} ...", out.text
    assert sum("link up" in line for line in out.lines) == 1
    assert not any("no answer" in line or "autopilot not started" in line for line in out.lines), out.text
    report = json.loads(report_path.read_text())
    assert report["success"] and report["landed"] and report["reached"] == 2, report
    assert report["mode"] == "realtime" and report["final_error_mm"] is None   # no truth here
    assert report["final_estimated_error_mm"] < 150, report
    assert "(estimated by the station; no ground truth)" in out.lines[-1], out.text
    where = field_drone.landed_at(timeout_s=5)
    assert where is not None, field_drone.out.text
    assert math.dist(where, LAST) < 200, where          # the drone process's own truth
    log = next((tmp_path / "logs").glob("*-drone.gcslog"))
    assert f"flight log: logs/{log.name}" in out.text

    replay = subprocess.run([sys.executable, "-m", "ardrone_gcs", "replay", str(log), "--headless",
                             "--fast"], capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert replay.returncode == 0, replay.stdout + replay.stderr
    assert "Traceback" not in replay.stdout + replay.stderr
    assert "identical, sample for sample" in replay.stdout, replay.stdout
    assert "shown, not sent" in replay.stdout


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
@pytest.mark.field("fly")
def test_a_signal_in_flight_lands_the_drone_before_the_station_exits(field_drone, tmp_path, signum):
    """SIGINT (Ctrl-C) or SIGTERM to fly --drone in mid-flight: LAND first, one line, then exit
    128 + the signal; the drone process reports the drone landed before the station is gone."""
    proc, out = fly(field_drone, tmp_path, "--timeout", "90", "--no-record")
    assert out.wait_for(r"drone HOVERING -> FLYING", 40), out.text
    time.sleep(1.0)
    mark = len(field_drone.out.lines)
    proc.send_signal(signum)
    code = proc.wait(20)
    out.wait_closed(5)
    assert code == 128 + signum, out.text
    name = signal.Signals(signum).name
    lines = [line for line in out.lines if "landing before leaving" in line]
    assert len(lines) == 1, out.text
    assert lines[0].startswith(f"{name}: the drone is in the air (FLYING)"), lines
    assert "landed before leaving" in lines[0], lines
    assert "Traceback" not in out.text, out.text
    assert field_drone.landed_at(after=mark, timeout_s=2) is not None, field_drone.out.text


@pytest.mark.field("fly")
def test_the_timeout_in_flight_lands_first_and_fails(field_drone, tmp_path):
    """--timeout expiring while airborne: LAND first, then a FAILED summary and exit 1."""
    proc, out = fly(field_drone, tmp_path, "--timeout", "9", "--no-record",
                    "--report", str(tmp_path / "r.json"))
    assert proc.wait(40) == 1, out.text
    out.wait_closed(5)
    lines = [line for line in out.lines if "landing before leaving" in line]
    assert len(lines) == 1 and lines[0].startswith("--timeout 9 s expired: the drone is in the air")
    assert "landed before leaving" in lines[0]
    report = json.loads((tmp_path / "r.json").read_text())
    assert not report["success"] and "landed before leaving" in report["left"]
    assert out.lines[-1].startswith("FAILED"), out.text
    assert field_drone.landed_at(timeout_s=2) is not None


def test_a_silent_address_gives_one_clear_line_and_fails_after_the_timeout(tmp_path):
    """Nothing at the address: one 'no answer from ADDR ...' line, exit 1 once --timeout
    passed, no traceback (loopback: nothing ever leaves this machine)."""
    start = time.monotonic()
    done = subprocess.run([sys.executable, "-m", "ardrone_gcs", "fly", str(HOP), "--drone",
                           "127.0.0.77", "--timeout", "3", "--no-record"], capture_output=True,
                          text=True, timeout=60, cwd=tmp_path)
    took = time.monotonic() - start
    text = done.stdout + done.stderr
    assert done.returncode == 1, text
    assert 3.0 <= took < 20, took
    lines = [line for line in text.splitlines() if "no answer" in line]
    assert len(lines) == 1, text
    assert lines[0].startswith("ardrone-gcs: error: no answer from 127.0.0.77 after 3.")
    assert "nothing was flown" in lines[0]
    assert "Traceback" not in text and "autopilot not started" not in text, text


def test_bring_up_has_its_own_timeout(tmp_path):
    """With a long --timeout, a silent drone is given up after --connect-timeout."""
    done = subprocess.run([sys.executable, "-m", "ardrone_gcs", "fly", str(HOP), "--drone",
                           "127.0.0.78", "--timeout", "300", "--connect-timeout", "2",
                           "--no-record"], capture_output=True, text=True, timeout=60, cwd=tmp_path)
    assert done.returncode == 1
    assert "no answer from 127.0.0.78 after 2." in done.stderr
    assert "(--connect-timeout 2): nothing was flown" in done.stderr

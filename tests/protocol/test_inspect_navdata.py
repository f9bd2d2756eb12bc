"""``ardrone-gcs inspect navdata FILE`` prints the fixture values as JSON, and fails cleanly on bad files."""

from __future__ import annotations

import json

import pytest

from ardrone_gcs.cli import main


def run_json(capsys, *argv):
    rc = main(["inspect", "navdata", *map(str, argv)])
    out = capsys.readouterr().out
    assert rc == 0
    return json.loads(out)


def test_inspect_node_fixture(capsys, fixtures_dir):
    """The 2.0 capture: flags by name, demo with units in the keys, time, options, valid checksum."""
    j = run_json(capsys, fixtures_dir / "navdata/node-ar-drone-navdata.bin")
    assert j["bytes"] == 2120 and j["header"] == "0x55667788" and j["state"] == "0x4F8000D0"
    assert [k for k, v in j["state_flags"].items() if v] == [
        "ALTITUDE", "COMMAND", "FW_FILE", "PIC_VERSION", "ATCODEC_THREAD_ON", "NAVDATA_THREAD_ON",
        "VIDEO_THREAD_ON", "ACQ_THREAD_ON", "COM_WATCHDOG"]
    assert (j["sequence"], j["vision_defined"]) == (300711, 1)
    d = j["demo"]
    assert (d["control_state"], d["fly_state"], d["battery_pct"]) == ("LANDED", 0, 50)
    assert (d["theta_mdeg"], d["phi_mdeg"], d["psi_mdeg"]) == (2974.0, 550.0, 1933.0)
    assert (d["theta_deg"], d["phi_deg"], d["psi_deg"]) == pytest.approx((2.974, 0.55, 1.933))
    assert d["altitude_mm"] == 0
    assert (d["vx_mm_s"], d["vy_mm_s"], d["vz_mm_s"]) == (0.0585307739675045, -0.8817979097366333, 0.0)
    assert d["detection_camera_type"] == 3 and d["drone_camera_trans"][2] == -243.0
    assert j["time"] == {"raw": 760148149, "seconds": 362, "microseconds": 979125,
                         "time_s": pytest.approx(362.979125)}
    opts = {o["tag"]: o for o in j["options"]}
    assert len(opts) == 28 and opts[19]["size"] == 65
    assert opts[17]["fields"] == {"watchdog": 4822}
    assert (opts[19]["fields"]["frame_size"], opts[19]["fields"]["frame_number"]) == (4597, 46105)
    assert opts[10]["fields"]["altitude_vision"] == 243
    assert "raw_hex" in opts[21] and opts[21]["name"] == "pressure_raw"
    assert opts[21]["fields_2_0"] == {"up": 39148, "ut": 32556, "temperature_meas": 435,
                                      "pressure_meas": 101586}
    assert opts[2]["fields_2_0"]["sum_echo"] == 3539193 and "fields_2_0" not in opts[17]
    gps = opts[27]["fields_2_0"]
    assert (gps["latitude"], gps["longitude"], gps["nb_satellites"]) == (34.0905016, -118.2766877, 9)
    assert j["checksum"] == {"stored": 46179, "valid": True, "computed": 46179}


def test_inspect_bootstrap_fixture(capsys, fixtures_dir):
    """The 1.0 bootstrap packet: bits 4, 10, 11, 23-27, 30; sequence 1; no options; checksum 678 valid."""
    j = run_json(capsys, fixtures_dir / "navdata/ardrone1-fw1.7.11-bootstrap.bin")
    assert j["state"] == "0x4F800C10"
    assert j["state_flags"]["NAVDATA_BOOTSTRAP"] and j["state_flags"]["NAVDATA_DEMO"]
    assert sum(j["state_flags"].values()) == 9
    assert (j["sequence"], j["vision_defined"], j["demo"], j["time"], j["options"]) == (1, 0, None, None, [])
    assert j["checksum"] == {"stored": 678, "valid": True, "computed": 678}


def test_inspect_reports_a_bad_checksum(capsys, fixtures_dir, tmp_path):
    """A corrupted byte still decodes; the JSON says the checksum is not valid."""
    data = bytearray((fixtures_dir / "navdata/node-ar-drone-navdata.bin").read_bytes())
    data[23] += 1
    (tmp_path / "bad.bin").write_bytes(bytes(data))
    j = run_json(capsys, tmp_path / "bad.bin", "--no-options")
    assert j["checksum"] == {"stored": 46179, "valid": False, "computed": 46180}
    assert "options" not in j


def test_inspect_broken_or_missing_file_fails_cleanly(capsys, tmp_path):
    """A truncated datagram or a missing file: exit 1 and one clear line on stderr, no traceback."""
    (tmp_path / "x.bin").write_bytes(bytes([1, 2, 3, 4]))
    assert main(["inspect", "navdata", str(tmp_path / "x.bin")]) == 1
    err = capsys.readouterr().err
    assert err.startswith("ardrone-gcs: error:") and "header" in err
    assert main(["inspect", "navdata", str(tmp_path / "missing.bin")]) == 1
    assert capsys.readouterr().err.strip() == f"{tmp_path / 'missing.bin'}: file not found"


def test_inspect_hex_dump(capsys, fixtures_dir, tmp_path):
    """--hex reads a hex dump (as quoted in a forum post) and decodes the same datagram."""
    raw = (fixtures_dir / "navdata/ardrone1-fw1.7.11-bootstrap.bin").read_bytes()
    dump = raw.hex(" ")
    (tmp_path / "boot.txt").write_text(dump[:30] + "\n" + dump[30:] + "\n")
    j = run_json(capsys, tmp_path / "boot.txt", "--hex")
    assert (j["state"], j["sequence"], j["checksum"]["valid"]) == ("0x4F800C10", 1, True)
    (tmp_path / "bad.txt").write_text("88 77 zz")
    assert main(["inspect", "navdata", "--hex", str(tmp_path / "bad.txt")]) == 1
    assert "not a hex dump" in capsys.readouterr().err

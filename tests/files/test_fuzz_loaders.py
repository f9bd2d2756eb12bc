"""Property tests (hypothesis) over every loader: any bytes give a value or the promised error.

Plans, tag tables, scenarios and configuration files raise only ``UserFileError``; flight logs
(and the report built from them) only ``UserFileError``; pictures for ``inspect image`` only
``UserFileError``; navdata only ``NavdataError``; UVLC pictures only ``VideoError``. Budgets
are small and fixed (CI); ``benchmarks/fuzz.py`` runs the large campaign.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ardrone_gcs.config import load_station_config
from ardrone_gcs.errors import NavdataError, UserFileError, VideoError
from ardrone_gcs.plan.flight_plan import load_flight_plan
from ardrone_gcs.plan.tag_table import load_tag_table
from ardrone_gcs.sim.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
FIXTURES = ROOT / "tests" / "fixtures"
BUDGET = settings(max_examples=60, deadline=None, derandomize=True, database=None,
                  suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])

_WORDS = st.sampled_from(["name", "tags", "waypoints", "x", "y", "z", "yaw", "hold_s", "seed",
                          "start", "wind", "battery", "drone", "link", "estimator", "camera",
                          "1e3", "-2.5E-1", "1.0e+300", ".nan", ".inf", "0x1F", "010", "1:20",
                          "&a", "*a", "[", "]", "{", "}", ": ", ", ", "\n", "  - ", "'", '"',
                          "!!binary", "\x00", "\t", "<<: ", "? ", "#", "true", "null"])
#: YAML-ish text built from a loader's words, and raw bytes
DOCS = st.one_of(st.lists(_WORDS, max_size=40).map("".join).map(str.encode),
                 st.binary(max_size=300))


def _mutations(seed: bytes) -> st.SearchStrategy[bytes]:
    """``seed`` with a slice replaced by random bytes (flips, cuts, insertions)."""
    return st.tuples(st.integers(0, len(seed)), st.integers(0, 32), st.binary(max_size=16)).map(
        lambda t: seed[:t[0]] + t[2] + seed[t[0] + t[1]:])


def _check_file(tmp_path: Path, data: bytes, load) -> None:
    path = tmp_path / "f.yaml"
    path.write_bytes(data)
    try:
        load(path)
    except UserFileError as exc:
        assert exc.lines() and all(line.startswith(str(path)) for line in exc.lines())


PLAN = (ROOT / "plans" / "square.yaml").read_bytes().replace(b"../tag_tables/demo.yaml", b"demo.yaml")
TABLE = (ROOT / "tag_tables" / "demo.yaml").read_bytes()
SCENARIO = (b"seed: 7\nstart: {x: 1000, y: 1000, yaw: 0}\nwind: {x: 100, y: -50}\ngusts: 30\n"
            b"navdata_loss: 0.01\nlatency_ms: 20\nbattery: 90\nfloor: wood\ntags: demo.yaml\n")
CONFIG = b"link:\n  command_period_s: 0.03\ndrone:\n  altitude_max: 3000\nautopilot:\n  preset: seed\n"


@pytest.fixture
def folder(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("fuzz")
    (d / "demo.yaml").write_bytes(TABLE)
    return d


@pytest.mark.parametrize("seed, load", [(PLAN, load_flight_plan), (TABLE, load_tag_table),
                                        (SCENARIO, load_scenario), (CONFIG, load_station_config)],
                         ids=["plan", "tag_table", "scenario", "config"])
def test_yaml_loaders_raise_only_user_file_errors(folder, seed, load):
    """Mutated and generated files: loaded, or a UserFileError whose every line names the file."""
    @BUDGET
    @given(st.one_of(_mutations(seed), DOCS))
    def check(data: bytes) -> None:
        _check_file(folder, data, load)
    check()


@pytest.fixture(scope="module")
def small_flight(tmp_path_factory) -> bytes:
    """A one-second recorded lockstep flight's log."""
    from ardrone_gcs.record.recorder import FlightRecorder
    from ardrone_gcs.runtime import Runtime

    path = tmp_path_factory.mktemp("flight") / "f.gcslog"
    rt = Runtime.lockstep(plan=ROOT / "plans" / "hop.yaml", seed=2, record=path,
                          recorder=FlightRecorder.attach)
    rt.step(1.0)
    rt.close()
    return path.read_bytes()


def test_flight_logs_and_their_report_raise_only_user_file_errors(small_flight, tmp_path):
    """A damaged log reads (and reports) what it holds, or is a UserFileError."""
    from ardrone_gcs.record.analysis import load_flight
    from ardrone_gcs.record.report import text_lines

    path = tmp_path / "f.gcslog"

    @BUDGET
    @given(_mutations(small_flight))
    def check(data: bytes) -> None:
        path.write_bytes(data)
        try:
            text_lines(load_flight(path))
        except UserFileError:
            pass
    check()


def test_crafted_log_records_are_left_out_not_crashed_on(tmp_path):
    """Records with a good checksum but contents the station never writes are skipped."""
    from ardrone_gcs.record.analysis import load_flight
    from ardrone_gcs.record.log import Kind, LogWriter
    from ardrone_gcs.record.report import text_lines

    path = tmp_path / "c.gcslog"
    values = st.one_of(st.none(), st.booleans(), st.floats(), st.text(max_size=5),
                       st.lists(st.integers(), max_size=2))
    objs = st.dictionaries(st.sampled_from(["type", "x", "y", "yaw", "alt", "vx", "vy", "ox",
                                            "oy", "oyaw", "fix", "dx", "dy", "anchor", "text"]),
                           values, max_size=10)

    @BUDGET
    @given(st.lists(st.tuples(st.sampled_from(list(Kind)), objs), max_size=12))
    def check(records) -> None:
        w = LogWriter(path, {"plan_yaml": "a: &a [*a]"}, overwrite=True)
        for i, (kind, obj) in enumerate(records):
            w.write_at(kind, 0.01 * i, json.dumps(obj).encode())
        w.close()
        text_lines(load_flight(path))
    check()


def test_pictures_for_inspect_image_raise_only_user_file_errors(capsys, tmp_path):
    """Damaged PNGs through ``inspect image``: JSON, or exit 1 with one line."""
    import cv2
    import numpy as np

    from ardrone_gcs.cli import main

    img = np.full((144, 176, 3), 200, np.uint8)
    cv2.circle(img, (60, 60), 12, (0, 0, 0), -1)
    png = cv2.imencode(".png", img)[1].tobytes()
    path = tmp_path / "p.png"

    @BUDGET
    @given(_mutations(png))
    def check(data: bytes) -> None:
        path.write_bytes(data)
        code = main(["inspect", "image", str(path)])
        out, err = capsys.readouterr()
        assert code in (0, 1) and "Traceback" not in err
    check()


def test_navdata_and_uvlc_raise_only_their_protocol_errors():
    """Mutated captures: decoded, or NavdataError / VideoError."""
    from ardrone_gcs.protocol.navdata import decode_navdata
    from ardrone_gcs.protocol.uvlc import decode_picture

    nav = (FIXTURES / "navdata" / "ardrone1-fw1.7.11-bootstrap.bin").read_bytes()
    pic = (FIXTURES / "video" / "synthetic" / "uvlc_qcif_q31_random.uvlc").read_bytes()

    @BUDGET
    @given(_mutations(nav))
    def navdata(data: bytes) -> None:
        try:
            decode_navdata(data)
        except NavdataError:
            pass

    @settings(max_examples=25, deadline=None, derandomize=True, database=None)
    @given(_mutations(pic))
    def video(data: bytes) -> None:
        try:
            decode_picture(data)
        except VideoError:
            pass
    navdata()
    video()


def test_an_estimate_without_battery_or_with_nan_is_left_out(tmp_path):
    """Found by benchmarks/fuzz.py: a checksummed ESTIMATE lacking ``bat`` stopped ``report``
    with a KeyError; one with NaN would stop it with a ValueError. Both are left out."""
    from ardrone_gcs.record.analysis import load_flight
    from ardrone_gcs.record.log import Kind, LogWriter
    from ardrone_gcs.record.report import text_lines

    good = {"x": 1.0, "y": 2.0, "yaw": 0.0, "alt": 500.0, "vx": 0.0, "vy": 0.0, "ox": 1.0,
            "oy": 2.0, "oyaw": 0.0, "bat": 90}
    path = tmp_path / "e.gcslog"
    w = LogWriter(path, {})
    w.write_at(Kind.ESTIMATE, 0.1, json.dumps({k: v for k, v in good.items() if k != "bat"}).encode())
    w.write_at(Kind.ESTIMATE, 0.2, json.dumps(dict(good, bat=float("nan"))).encode())
    w.write_at(Kind.ESTIMATE, 0.3, json.dumps(good).encode())
    w.close()
    flight = load_flight(path)
    assert [t for t, _ in flight.estimates] == [0.3]
    assert any("battery" in line or "90" in line for line in text_lines(flight))

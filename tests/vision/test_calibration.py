"""Camera calibration: the board PDF, recovery of a known camera, refusals, the CLI, the tag fix.

The pictures are rendered by ``sim/chessboard.py`` through a camera of known intrinsics and
lens (OpenCV's plumb-bob model), with blur, noise and a UVLC encode/decode round trip through
the project's codec. (The issue-17 realistic camera was not on main when these were written.)
"""

from __future__ import annotations

import dataclasses
import math
import os
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest
import yaml

from ardrone_gcs.cli import main
from ardrone_gcs.position import camera as nominal
from ardrone_gcs.cameramodel import IDEAL, CameraPose
from ardrone_gcs.sim.chessboard import BoardCamera, BoardFloor, calibration_views, camera_matrix
from ardrone_gcs.vision.calibration import (Board, CalibrationRefused, calibrate, find_corners,
                                            undistort_to)
from ardrone_gcs.vision.printing import board_pdf

ROOT = Path(__file__).resolve().parents[2]
#: a camera deliberately unlike the nominal model (fx 182.7, no lens)
TRUE_K = camera_matrix(190.0, 186.0, 89.0, 70.0)
TRUE_DIST = np.array([-0.12, 0.03, 0.001, -0.0015, 0.0])
BOARD = Board(8, 6, 25.0)


@pytest.fixture(scope="module")
def board_camera() -> BoardCamera:
    return BoardCamera(BoardFloor(8, 6, 25.0), TRUE_K, TRUE_DIST, seed=3)


@pytest.fixture(scope="module")
def views(board_camera) -> list[np.ndarray]:
    """20 BGR pictures of the board, as a pilot would take them."""
    return [board_camera.render(p) for p in calibration_views(board_camera, 20, seed=3)]


@pytest.fixture(scope="module")
def calibration(views):
    corners = [c for img in views if (c := find_corners(img, BOARD)) is not None]
    return calibrate(corners, BOARD, (176, 144))


def test_known_camera_is_recovered(calibration):
    """fx, fy, cx, cy come back within 2 % and k1 within 0.02 from 20 noisy, blurred, UVLC
    pictures; the reprojection error is small and most views are used."""
    c = calibration
    for name, true in (("fx", 190.0), ("fy", 186.0), ("cx", 89.0), ("cy", 70.0)):
        assert abs(getattr(c, name) / true - 1) < 0.02, (name, getattr(c, name))
    assert abs(c.k1 - TRUE_DIST[0]) < 0.02, c.k1
    assert c.rms_px < 0.3 and c.views >= 15 and c.coverage >= 0.75
    section = c.camera_section()
    assert list(section) == ["width", "height", "fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2",
                             "k3", "rms_px", "views"]
    assert section["width"] == 176 and section["height"] == 144 and section["k3"] == 0.0


def test_tag_fix_improves_with_the_calibration(calibration):
    """Through the distorted camera, the tag fix with the calibration applied (circle centres
    undistorted into the nominal pinhole's pixels) is at least twice as accurate as with the
    pixels taken as they are (benchmarks/calibration.py measures it: ~16 mm -> ~3 mm RMS)."""
    from ardrone_gcs.plan.tag_table import load_tag_table
    from ardrone_gcs.position.tagfix import solve_fix
    from ardrone_gcs.sim.chessboard import floor_view, pixel_rays
    from ardrone_gcs.sim.floor import FloorRenderer
    from ardrone_gcs.vision.detector import detect_tags

    table = load_tag_table(ROOT / "tag_tables" / "demo.yaml")
    floor = FloorRenderer(table, "plain", 1)
    rays = pixel_rays((176, 144), TRUE_K, TRUE_DIST)
    rng = np.random.default_rng(11)
    raw, cal = [], []
    values = list(table.tags)
    while len(raw) < 15:
        tx, ty = table.tags[values[int(rng.integers(len(values)))]][:2]
        pose = CameraPose(tx + float(rng.uniform(-200, 200)), ty + float(rng.uniform(-150, 150)),
                          float(rng.uniform(800, 1500)), float(rng.uniform(-180, 180)),
                          float(rng.uniform(-6, 6)), float(rng.uniform(-6, 6)))
        sightings = [s for s in detect_tags(floor_view(floor, pose, rays, rng=rng))
                     if s.value in table.tags]
        if not sightings:
            continue
        fix = solve_fix(sightings, table.tags, pose.altitude, pose.roll_deg, pose.pitch_deg,
                        model=IDEAL)
        sightings = [dataclasses.replace(s, circles=tuple(
            tuple(map(float, p)) for p in undistort_to(np.array(s.circles, float), calibration,
                                                       nominal.K))) for s in sightings]
        fixed = solve_fix(sightings, table.tags, pose.altitude, pose.roll_deg, pose.pitch_deg,
                          model=IDEAL)
        raw.append(math.hypot(fix.x - pose.x, fix.y - pose.y))
        cal.append(math.hypot(fixed.x - pose.x, fixed.y - pose.y))
    rms_raw = float(np.sqrt(np.mean(np.square(raw))))
    rms_cal = float(np.sqrt(np.mean(np.square(cal))))
    assert rms_cal < 0.5 * rms_raw, (rms_raw, rms_cal)


def _corners(board_camera, poses):
    return [c for p in poses if (c := find_corners(board_camera.render(p), BOARD)) is not None]


def test_too_few_views_are_refused(views):
    """Fewer than 10 views: refused, saying how many were found and to take more."""
    corners = [c for img in views[:6] if (c := find_corners(img, BOARD)) is not None]
    with pytest.raises(CalibrationRefused, match=r"only \d+ pictures.*at least 10.*more views"):
        calibrate(corners, BOARD, (176, 144))


def test_board_only_in_the_middle_is_refused(board_camera):
    """Views that all keep the board in the middle of the picture: refused, asking for views
    nearer the corners."""
    poses = [board_camera.pose_for(87.5 + dx, 71.5 + dy, 560.0, r, p, y)
             for dx, dy, r, p, y in [(0, 0, 0, 0, 0), (3, 2, 15, 0, 10), (-3, 2, 0, 15, -10),
                                     (2, -3, -15, 0, 20), (-2, -2, 0, -15, -20), (0, 3, 10, 10, 5),
                                     (3, 0, -10, 10, 0), (-3, 0, 10, -10, 15), (0, -3, -10, -10, 0),
                                     (1, 1, 5, 5, -5), (-1, 1, 12, -3, 30)]]
    corners = _corners(board_camera, poses)
    assert len(corners) >= 10
    with pytest.raises(CalibrationRefused, match="nearer the picture's corners"):
        calibrate(corners, BOARD, (176, 144))


def test_square_on_views_are_refused(board_camera):
    """Views all taken with the board facing the camera: refused, asking to tilt it."""
    w, h = 176, 144
    spots = [(0.3, 0.3), (0.7, 0.3), (0.3, 0.7), (0.7, 0.7), (0.5, 0.5), (0.5, 0.3), (0.5, 0.7),
             (0.3, 0.5), (0.7, 0.5), (0.35, 0.35), (0.65, 0.65), (0.4, 0.6)]
    poses = [board_camera.pose_for(fu * (w - 1), fv * (h - 1), 420.0 + 10 * i, 0.0, 0.0, 7.0 * i)
             for i, (fu, fv) in enumerate(spots)]
    corners = _corners(board_camera, poses)
    assert len(corners) >= 10
    with pytest.raises(CalibrationRefused, match="tilt the board"):
        calibrate(corners, BOARD, (176, 144))


def test_cli_from_pictures_writes_the_camera_section(views, tmp_path, capsys):
    """`calibrate *.png --board 8x6 --square-mm 25 --out FILE` writes YAML whose `camera:`
    mapping holds exactly the configuration's fields; an --out that is an input is refused and
    the input is left as it was."""
    paths = []
    for i, img in enumerate(views):
        p = tmp_path / f"view{i:02d}.png"
        cv2.imwrite(str(p), img)
        paths.append(str(p))
    out = tmp_path / "camera.yaml"
    assert main(["calibrate", *paths, "--board", "8x6", "--square-mm", "25", "--out", str(out)]) == 0
    cam = yaml.safe_load(out.read_text())["camera"]
    assert set(cam) == {"width", "height", "fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3",
                        "rms_px", "views"}
    assert abs(cam["fx"] / 190.0 - 1) < 0.02 and cam["views"] >= 15
    from ardrone_gcs.config import load_station_config

    station = load_station_config(out)           # the file is a valid station configuration
    assert station.camera.fx == cam["fx"] and station.camera.views == cam["views"]
    before = Path(paths[0]).read_bytes()
    assert main(["calibrate", *paths, "--board", "8x6", "--square-mm", "25", "--out", paths[0]]) == 1
    assert "is also an input" in capsys.readouterr().err
    assert Path(paths[0]).read_bytes() == before


def test_cli_refusal_is_one_clear_line(views, tmp_path, capsys):
    """Too few pictures: exit 1, a 'refused:' line saying what to do, nothing on stdout."""
    paths = []
    for i, img in enumerate(views[:4]):
        p = tmp_path / f"v{i}.png"
        cv2.imwrite(str(p), img)
        paths.append(str(p))
    assert main(["calibrate", *paths, "--board", "8x6", "--square-mm", "25"]) == 1
    cap = capsys.readouterr()
    assert cap.out == "" and "refused: only" in cap.err and "take more views" in cap.err


def test_cli_from_a_flight_log(views, tmp_path, capsys):
    """A flight log's bottom-camera pictures are used (front-camera pictures and a damaged
    datagram are skipped); the printed YAML is the camera section."""
    from ardrone_gcs.protocol.uvlc import encode_bgr
    from ardrone_gcs.record.log import Kind, LogWriter

    log = tmp_path / "flight.gcslog"
    w = LogWriter(log, {"sim": True}, t0=0.0)
    t = 0.0
    front = np.full((240, 320, 3), 90, np.uint8)
    for i, img in enumerate(views):
        w.write_at(Kind.VIDEO_RX, t, encode_bgr(img, i))
        w.write_at(Kind.VIDEO_RX, t + 0.1, encode_bgr(front, 1000 + i))
        t += 1.0
    w.write_at(Kind.VIDEO_RX, t, b"\x00\x01garbage")
    w.close()
    assert main(["calibrate", str(log), "--board", "8x6", "--square-mm", "25"]) == 0
    cap = capsys.readouterr()
    cam = yaml.safe_load(cap.out)["camera"]
    assert cam["width"] == 176 and abs(cam["fy"] / 186.0 - 1) < 0.02
    assert "views of the board kept" in cap.err


def test_board_pdf_is_true_scale(tmp_path):
    """`tags --board 8x6 --square-mm 25` is a one-page PDF whose board, rasterised, OpenCV finds
    with 25 mm between corners (within 0.5 %); to a terminal it refuses; a board too big for
    the paper is refused with the largest square that fits."""
    pdfium = pytest.importorskip("pypdfium2")
    out = tmp_path / "board.pdf"
    with open(out, "wb") as f:
        r = subprocess.run([sys.executable, "-m", "ardrone_gcs", "tags", "--board", "8x6",
                            "--square-mm", "25"], stdout=f, stderr=subprocess.PIPE, timeout=60)
    assert r.returncode == 0, r.stderr
    doc = pdfium.PdfDocument(out.read_bytes())
    assert len(doc) == 1
    px_per_mm = 4.0
    img = np.array(doc[0].render(scale=px_per_mm * 25.4 / 72).to_pil().convert("L"))
    found, corners = cv2.findChessboardCorners(img, (8, 6))
    assert found
    c = corners.reshape(-1, 2)
    d = np.linalg.norm(c[:, None, :] - c[None, :, :], axis=2)
    np.fill_diagonal(d, np.inf)
    step = float(d.min(axis=1).mean()) / px_per_mm              # nearest neighbour: one square
    assert abs(step - 25.0) < 0.125, step
    import pty

    master, slave = pty.openpty()
    try:
        r = subprocess.run([sys.executable, "-m", "ardrone_gcs", "tags", "--board", "8x6"],
                           stdout=slave, stderr=subprocess.PIPE, timeout=60)
    finally:
        os.close(slave)
        os.close(master)
    assert r.returncode == 2 and b"refusing" in r.stderr and b"> board.pdf" in r.stderr
    with pytest.raises(ValueError, match="does not fit on a4 paper; use --square-mm 2"):
        board_pdf(8, 6, 60.0)


def test_live_views_from_the_link(tmp_path):
    """``calibrate --drone``'s loop against the lockstep simulator: the landed drone carried
    over the scenario's board (SimDrone.hold) through 18 poses; a view is kept at most every
    0.5 s when the board is seen and has moved; the views give the simulator's lens back.
    The command without a source and without --drone, or with both, says what to give."""
    from ardrone_gcs.cameramodel import K, NOMINAL
    from ardrone_gcs.cli.calibrate import live_views
    from ardrone_gcs.runtime import Runtime
    from ardrone_gcs.runtime.calibration import LiveCalibration
    from ardrone_gcs.sim.chessboard import calibration_poses

    scenario = tmp_path / "board.yaml"
    scenario.write_text("seed: 2\nboard: {cols: 8, rows: 6, square_mm: 25, x: -1200, y: -800}\n")
    rt = Runtime.lockstep(plan=ROOT / "plans" / "square.yaml", sim_config=scenario, seed=2)
    try:
        rt.step(1.0)
        sim = rt.pipe.bundle.link.sim
        poses = calibration_poses(sim.scenario.board, K, (176, 144), 18, seed=3)
        clock = {"t": 0.0}

        def wait(dt: float) -> None:          # the pilot moves to the next pose every 0.6 s
            clock["t"] += dt
            sim.hold(poses[min(len(poses) - 1, int(clock["t"] / 0.6))])
            rt.step(dt)

        lines: list[str] = []
        cal = LiveCalibration(Board(8, 6, 25.0))
        looked = live_views(rt, cal, 18 * 0.6, 0.5, "bottom", wait, lines.append)
    finally:
        rt.close()
    assert len(cal.views) >= 14 and len(lines) == len(cal.views) and looked > len(cal.views)
    assert "view 1 taken" in lines[0] and "still needed" in lines[0]
    c = calibrate(cal.views, BOARD, (176, 144))
    for name in ("fx", "fy", "cx", "cy"):
        assert abs(getattr(c, name) / getattr(NOMINAL, name) - 1) < 0.02, (name, getattr(c, name))
    assert abs(c.k1 - NOMINAL.k1) < 0.02
    for argv in (["calibrate", "--board", "8x6", "--square-mm", "25"],
                 ["calibrate", "x.png", "--drone", "127.0.0.9", "--board", "8x6", "--square-mm", "25"]):
        assert main(argv) == 2


def test_calibrate_drone_over_udp_on_loopback(tmp_path, capsys):
    """``calibrate --drone 127.0.0.2`` against the UDP simulator (no board on its floor): the
    link comes up, pictures are looked at, none shows the board: one line saying so, exit 1,
    nothing written; the command's threads are gone."""
    import re
    import threading

    from ardrone_gcs.sim import Scenario
    from ardrone_gcs.sim.server import SimServer

    out = tmp_path / "camera.yaml"
    with SimServer(Scenario(tags={}), bind="127.0.0.2", navdata_port=0, video_port=0,
                   at_port=0) as server:
        p = server.ports
        cfg = tmp_path / "station.yaml"
        cfg.write_text("link:\n  address: 127.0.0.2\n  bind_address: 127.0.0.1\n"
                       "  bind_equal_ports: false\n"
                       f"  navdata_port: {p['navdata']}\n  video_port: {p['video']}\n"
                       f"  at_port: {p['at']}\n  control_port: {p['control']}\n")
        before = {t.name for t in threading.enumerate()}
        code = main(["--config", str(cfg), "calibrate", "--drone", "127.0.0.2", "--board", "8x6",
                     "--square-mm", "25", "--duration", "6", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 1, err
    m = re.search(r"no view of the whole board in (\d+) pictures", err)
    assert m and int(m.group(1)) > 0, err
    assert not out.exists()
    left = {t.name for t in threading.enumerate() if t.is_alive() and not t.daemon} - before
    assert not left, left

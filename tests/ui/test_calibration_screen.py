"""The camera calibration over the link (key b), against the lockstep simulator.

The scenario lays an 8x6 board of 25 mm squares on the floor (``board:``); the test carries the
landed drone over it by hand (``SimDrone.hold``: motors off, the body held at a pose), as a
pilot does, and takes the views with the keys. The pictures are the simulator's bottom camera
(its default lens, ``cameramodel.NOMINAL``: k1 -0.10; rolling shutter, vignetting, white
balance, washed-out colour, noise; UVLC over the lockstep link), so the recovered camera is
checked against the simulator's own.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from ardrone_gcs.cameramodel import K, NOMINAL, CameraPose
from ardrone_gcs.config import parse_station_config
from ardrone_gcs.runtime import Runtime
from ardrone_gcs.sim.chessboard import BoardFloor, calibration_poses
from ardrone_gcs.ui.app import GcsApp
from ardrone_gcs.ui.calibration_screen import CalibrationScreen, CalibrationSetupScreen
from ardrone_gcs.ui.plan_prompt import ConfirmScreen

pytestmark = [pytest.mark.ui]

ROOT = Path(__file__).resolve().parents[2]
BOARD = BoardFloor(8, 6, 25.0, -1200.0, -800.0)
SCENARIO = ("seed: 2\nboard: {cols: 8, rows: 6, square_mm: 25, x: -1200, y: -800}\n")


@pytest.fixture
def board_runtime(tmp_path):
    scenario = tmp_path / "board.yaml"
    scenario.write_text(SCENARIO)
    rt = Runtime.lockstep(plan=ROOT / "plans" / "square.yaml", sim_config=scenario, seed=2)
    rt.step(1.0)
    rt.scenario_file = scenario
    yield rt
    rt.close()


def held(rt: Runtime, pose: CameraPose | None, seconds: float = 0.25) -> None:
    """Hold the drone at ``pose`` (None: set it down) and let a few pictures come."""
    rt.pipe.bundle.link.sim.hold(pose)
    rt.step(seconds)


def status(app) -> str:
    return str(app.screen.query_one("#calib-status").render())


async def open_screen(app, pilot, setup: str) -> CalibrationScreen:
    await pilot.press("b")
    await pilot.pause()
    assert isinstance(app.screen, CalibrationSetupScreen)
    field = app.screen.query_one("#calib-setup-input")
    field.value = "9x6 0 cam.yaml"
    await pilot.press("enter")
    await pilot.pause()
    assert isinstance(app.screen, CalibrationSetupScreen)        # refused, says why
    assert "positive number" in str(app.screen.query_one("#calib-setup-error").render())
    field.value = setup
    await pilot.press("enter")
    await pilot.pause()
    assert isinstance(app.screen, CalibrationScreen)
    return app.screen


async def measure(app, pilot) -> None:
    await pilot.press("m")
    await app.workers.wait_for_complete()
    await pilot.pause()
    await pilot.pause()


async def test_views_over_the_link_give_the_simulated_camera(board_runtime, tmp_path):
    """b opens the screen; the board is not found until the drone is over it; enter takes a
    view (the same view twice is refused); too few views are refused with calibrate's message;
    the coverage cells and tilted views fill as views are taken; m writes the camera: YAML
    (fx, fy, cx, cy within 2 % and k1 within 0.02 of the simulated lens), which loads as the
    station configuration; a second m asks before overwriting, and n keeps the file."""
    rt = board_runtime
    out = tmp_path / "camera.yaml"
    app = GcsApp(rt)
    async with app.run_test(size=(120, 40)) as pilot:
        screen = await open_screen(app, pilot, f"8x6 25 {out}")
        screen.refresh_view()
        assert "board not found" in status(app)            # the drone stands at the plan's start
        await pilot.press("enter")
        await pilot.pause()
        assert "not found in this picture" in status(app)
        assert "views 0" in status(app)

        poses = calibration_poses(BOARD, K, (176, 144), 18, seed=3)
        taken = 0
        for i, pose in enumerate(poses):
            held(rt, pose)
            screen.refresh_view()
            await pilot.pause()
            if "board found" not in status(app):
                continue
            await pilot.press("enter")
            await pilot.pause()
            if "the same view as" in status(app):        # two poses alike: not taken
                continue
            taken += 1
            assert f"view {taken} taken" in status(app), status(app)
            if taken == 1:
                await pilot.press("enter")                   # the same view again
                await pilot.pause()
                assert "the same view as view 1" in status(app)
                assert "still needed: 9 more views" in status(app)
            if taken == 5:
                await measure(app, pilot)
                assert "refused: only 5 pictures" in status(app), status(app)
                assert not out.exists()
        assert taken >= 15, taken
        text = status(app)
        assert f"views {taken}" in text and "enough views: m measures the camera" in text
        assert "16/16 cells" in text or "15/16 cells" in text or "14/16 cells" in text, text
        await measure(app, pilot)
        assert "wrote" in status(app), status(app)
        doc = yaml.safe_load(out.read_text())
        cam = doc["camera"]
        for name in ("fx", "fy", "cx", "cy"):
            assert abs(cam[name] / getattr(NOMINAL, name) - 1) < 0.02, (name, cam[name])
        assert abs(cam["k1"] - NOMINAL.k1) < 0.02, cam["k1"]
        assert cam["views"] >= 12 and cam["rms_px"] < 0.5
        station = parse_station_config(out.read_text(), str(out))
        assert station.camera.views == cam["views"]

        before = out.read_text()
        await measure(app, pilot)
        assert isinstance(app.screen, ConfirmScreen)
        await pilot.press("n")
        await pilot.pause()
        assert "kept as it was" in status(app)
        assert out.read_text() == before

        await pilot.press("u")                               # drop one: still written on yes
        await pilot.pause()
        assert f"{taken - 1} left" in status(app)
        await pilot.press("escape")
        await pilot.pause()
        assert not isinstance(app.screen, CalibrationScreen)
        await pilot.press("b")                               # the views are kept
        await pilot.pause()
        await pilot.press("enter")
        await pilot.pause()
        assert f"views {taken - 1}" in status(app)


async def test_an_input_of_the_session_is_never_written(board_runtime):
    """The file to write is the scenario (an input): m refuses before measuring anything. The
    station's keys work on the screen: space cuts the motors."""
    rt = board_runtime
    before = rt.scenario_file.read_text()
    app = GcsApp(rt)
    async with app.run_test(size=(120, 40)) as pilot:
        await open_screen(app, pilot, f"8x6 25 {rt.scenario_file}")
        await measure(app, pilot)
        assert "not written" in status(app) and "input" in status(app), status(app)
        await pilot.press("space")
        rt.step(0.5)
        assert isinstance(app.screen, CalibrationScreen)
        assert rt.snapshot().navdata.emergency
    assert rt.scenario_file.read_text() == before


def test_calibration_screen_120x40(snap_compare, fake_runtime):
    """The screen after five pictures, four views (the board is not found in the second): the picture with the board's corners and the coverage cells
    tinted, the views, the cells' counts, the tilts, what is still needed, the keys. The
    pictures are ``sim/chessboard.py``'s (no UVLC, fixed noise seed), so that a change to the
    simulator's camera or codec does not change this picture of the screen."""
    import dataclasses

    import numpy as np

    from ardrone_gcs.runtime.calibration import parse_setup
    from ardrone_gcs.runtime.snapshot import CameraView
    from ardrone_gcs.sim.chessboard import BoardCamera

    lens = np.array([NOMINAL.k1, NOMINAL.k2, NOMINAL.p1, NOMINAL.p2, NOMINAL.k3])
    camera = BoardCamera(BOARD, K, lens, seed=5)
    frames = [camera.render(p, uvlc=False) for p in calibration_poses(BOARD, K, (176, 144), 5, seed=3)]
    base = fake_runtime.snapshot()
    shown = {"i": 0}

    def snapshot():
        i = shown["i"]
        return dataclasses.replace(base, camera=CameraView("bottom", frames[i], 0.1, (), float(i)))

    async def run_before(pilot) -> None:
        app = pilot.app
        screen = CalibrationScreen(snapshot, parse_setup("8x6 25 camera.yaml"), every_s=60.0)
        await app.push_screen(screen)
        await pilot.pause()
        for i in range(len(frames)):
            shown["i"] = i
            screen.refresh_view()
            await pilot.press("enter")
            await pilot.pause()
        screen.refresh_view()
        await pilot.pause()
        assert "views 4" in status(app) and "board found (48 corners)" in status(app), status(app)
    assert snap_compare(GcsApp(fake_runtime), terminal_size=(120, 40), run_before=run_before)

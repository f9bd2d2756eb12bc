"""The camera calibration over the link (key ``b``): chessboard views taken from the live picture.

``CalibrationSetupScreen`` asks for the board printed (``8x6 25``: inner corners, square side in
mm, as ``ardrone-gcs tags --board 8x6 --square-mm 25`` prints it) and the file to write; then
``CalibrationScreen`` shows the live camera picture with the board's corners drawn when the
whole board is found, the picture cut into the 4 x 4 cells ``calibrate`` checks (cells some
view reached tinted green), the number of views, the coverage, the tilted views, and what is
still missing. Keys: ``enter`` takes the view shown, ``u`` drops the last one, ``m`` measures
(``runtime.calibration.LiveCalibration.solve``: the refusals of ``ardrone-gcs calibrate``) and
writes the ``camera:`` YAML (an existing file only after a yes; never over a flight log or an
input of the session), ``escape`` or ``b`` closes (the views are kept until the app ends).
The solve runs in a worker thread: the station's keys (space: EMERGENCY, l: land) keep working.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from pathlib import Path

import cv2
import numpy as np
from rich.text import Text
from textual.app import App, ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import ModalScreen, Screen
from textual.strip import Strip
from textual.widgets import Input, Static

from ardrone_gcs.cameramodel import NOMINAL, CameraModel
from ardrone_gcs.errors import UserFileError
from ardrone_gcs.runtime.calibration import (COVERAGE_GRID, MIN_COVERAGE, MIN_TILTED, MIN_VIEWS,
                                             Calibration, CalibrationRefused, LiveCalibration,
                                             Look, Setup, parse_setup)
from ardrone_gcs.runtime import Runtime
from ardrone_gcs.runtime.snapshot import Snapshot
from ardrone_gcs.ui.camera import PictureView
from ardrone_gcs.ui.picture import fit, picture_strips, scaled
from ardrone_gcs.ui.plan_prompt import ConfirmScreen

DEFAULT_SETUP = "8x6 25 camera.yaml"
_GRID_LINE = (200, 200, 200)
_COVERED = np.array([40, 220, 80], np.float32)
_CORNER = (255, 230, 0)


class CalibrationSetupScreen(ModalScreen["Setup | None"]):
    """Asks for ``COLSxROWS SQUARE_MM [FILE]``; returns the Setup, or None when cancelled."""

    DEFAULT_CSS = """
    CalibrationSetupScreen { align: center middle; }
    #calib-setup { width: 72; height: auto; border: thick $accent; background: $surface;
                   padding: 0 1; }
    #calib-setup-error { color: $error; }
    """
    BINDINGS = [Binding("escape", "cancel", "cancel")]

    def __init__(self, initial: str = DEFAULT_SETUP) -> None:
        super().__init__()
        self._initial = initial

    def compose(self) -> ComposeResult:
        with Vertical(id="calib-setup"):
            yield Static("Camera calibration: the printed board and the file to write\n"
                         "COLSxROWS inner corners, the square's side in mm (measure the print), "
                         "FILE (enter: go on, escape: cancel)")
            yield Input(value=self._initial, placeholder=DEFAULT_SETUP, id="calib-setup-input")
            yield Static("", id="calib-setup-error")

    def on_mount(self) -> None:
        self.query_one("#calib-setup-input", Input).focus()

    def on_input_submitted(self, event: Input.Submitted) -> None:
        try:
            setup = parse_setup(event.value)
        except ValueError as exc:
            self.query_one("#calib-setup-error", Static).update(str(exc))
            return
        self.dismiss(setup)

    def action_cancel(self) -> None:
        self.dismiss(None)


def draw_view(frame: np.ndarray, look: Look | None, cells: np.ndarray, cols: int,
              rows: int) -> list[Strip]:
    """The picture at ``cols`` x ``rows`` cells: the coverage grid over it (cells reached by a
    view tinted green) and the corners of the board found in it."""
    h, w = frame.shape[:2]
    rgb = np.ascontiguousarray(scaled(frame, cols, rows)).astype(np.float32)
    sx, sy = cols / w, 2 * rows / h
    grid = cells.shape[0]
    ph, pw = rgb.shape[:2]
    for j in range(grid):
        for i in range(grid):
            if cells[j, i] > 0:
                y0, y1 = j * ph // grid, (j + 1) * ph // grid
                x0, x1 = i * pw // grid, (i + 1) * pw // grid
                rgb[y0:y1, x0:x1] = rgb[y0:y1, x0:x1] * 0.7 + _COVERED * 0.3
    out = np.clip(rgb, 0, 255).astype(np.uint8)
    for k in range(1, grid):
        x = k * pw // grid
        y = k * ph // grid
        out[:, x] = _GRID_LINE
        out[y, :] = _GRID_LINE
    if look is not None and look.corners is not None:
        for u, v in look.corners:
            cv2.circle(out, (int(round(u * sx)), int(round(v * sy))), 0, _CORNER, -1)
    return picture_strips(frame, cols, rows, rgb=out)


def status_text(cal: LiveCalibration, look: Look | None, channel: str, setup: Setup,
                message: Text | None) -> Text:
    """The right-hand column: board, views, coverage cells, tilts, what is missing, the keys."""
    b = cal.board
    t = Text(no_wrap=False)
    t.append(f"board {b.cols}x{b.rows}, {b.square_mm:g} mm squares", "bold")
    t.append(f"  -> {setup.out}\n")
    if look is None:
        t.append(f"{channel} camera: no picture yet\n", "yellow")
    elif look.corners is None:
        t.append(f"{channel} camera {look.size[0]}x{look.size[1]}: ")
        t.append("board not found", "bold yellow")
        t.append(" (the whole board in view)\n", "dim")
    else:
        t.append(f"{channel} camera {look.size[0]}x{look.size[1]}: ")
        t.append(f"board found ({len(look.corners)} corners)\n", "bold green")
    n = len(cal.views)
    t.append("\nviews ")
    t.append(f"{n}", "bold green" if n >= MIN_VIEWS else "bold yellow")
    t.append(f" (at least {MIN_VIEWS})\n")
    cells = cal.cells()
    reached = int((cells > 0).sum())
    t.append("coverage ")
    t.append(f"{reached}/{cells.size} cells",
             "bold green" if cal.coverage() >= MIN_COVERAGE else "bold yellow")
    t.append(f" ({cal.coverage():.0%}, {MIN_COVERAGE:.0%} needed)\n")
    for j in range(COVERAGE_GRID):
        t.append("  ")
        for i in range(COVERAGE_GRID):
            c = int(cells[j, i])
            t.append(f"{min(c, 99):>3}" if c else "  ·", "green" if c else "red")
        t.append("\n")
    t.append("tilted views ")
    t.append(f"{cal.tilted()}", "bold green" if cal.tilted() >= MIN_TILTED else "bold yellow")
    t.append(f" (at least {MIN_TILTED}, 10 deg or more; estimated)\n")
    if cal.tilts:
        t.append("  tilts " + " ".join(f"{x:.0f}" for x in cal.tilts[-12:]) + " deg\n", "dim")
    missing = cal.missing()
    if missing:
        t.append("still needed: " + "; ".join(missing) + "\n", "yellow")
    else:
        t.append("enough views: m measures the camera\n", "bold green")
    if message is not None:
        t.append("\n")
        t.append_text(message)
        t.append("\n")
    t.append("\nenter", "bold")
    t.append(" take this view  ")
    t.append("u", "bold")
    t.append(" drop the last  ")
    t.append("m", "bold")
    t.append(" measure and write  ")
    t.append("esc", "bold")
    t.append(" close\n")
    t.append("space: EMERGENCY and l: land work here too", "dim")
    return t


class CalibrationScreen(Screen[None]):
    """The live picture, the board found in it, the views taken and the solve (see the module)."""

    DEFAULT_CSS = """
    CalibrationScreen { layout: vertical; }
    #calib-title { height: 1; background: $panel; text-style: bold; }
    #calib-body { height: 1fr; }
    #calib-picture { width: 1fr; height: 100%; border: round $primary-darken-1; }
    #calib-status { width: 46; height: 100%; border: round $primary-darken-1; padding: 0 1; }
    """
    BINDINGS = [Binding("enter", "capture", "take view"),
                Binding("u", "drop", "drop last"),
                Binding("m", "measure", "measure"),
                Binding("escape,b", "close", "close")]

    def __init__(self, snapshot: Callable[[], Snapshot], setup: Setup, *,
                 inputs: Iterable[str | Path | None] = (), camera: CameraModel | None = None,
                 calibration: LiveCalibration | None = None, every_s: float = 0.25) -> None:
        super().__init__()
        self._snapshot = snapshot
        self.setup = setup
        self.inputs: Sequence[str | Path | None] = tuple(inputs)
        self.cal = calibration if calibration is not None else (
            LiveCalibration(setup.board) if camera is None
            else LiveCalibration(setup.board, camera=camera))
        self._every_s = every_s
        self.view = PictureView()
        self.message: Text | None = None
        self.result_path: Path | None = None
        self.solving = False
        self._drawn: tuple[float, tuple[int, int], int] | None = None
        self._channel = "bottom"

    def compose(self) -> ComposeResult:
        yield Static("Camera calibration over the link", id="calib-title")
        with Horizontal(id="calib-body"):
            with Vertical(id="calib-picture"):
                yield self.view
            yield Static("", id="calib-status")

    def on_mount(self) -> None:
        self.query_one("#calib-picture", Vertical).border_title = "camera"
        self.query_one("#calib-status", Static).border_title = "views"
        self.refresh_view()
        self.set_interval(self._every_s, self.refresh_view)

    # -- the picture and the figures -------------------------------------------------------
    def refresh_view(self) -> None:
        """Look for the board in the newest picture and redraw (a picture already drawn at
        this size with the same views is not drawn again)."""
        snap = self._snapshot()
        cam = snap.camera
        look = self.cal.last
        if cam is not None:
            self._channel = cam.channel
        if cam is not None and cam.frame is not None:
            look = self.cal.look(cam.frame, cam.stamp)
            size = self.view.size
            cols, rows = fit(cam.frame.shape, size.width, size.height)
            key = (cam.stamp, (cols, rows), len(self.cal.views))
            if cols > 0 and key != self._drawn:
                self._drawn = key
                self.view.set_strips(draw_view(cam.frame, look, self.cal.cells(), cols, rows))
        self.query_one("#calib-status", Static).update(
            status_text(self.cal, look, self._channel, self.setup, self.message))

    def _say(self, text: str, style: str) -> None:
        self.message = Text(text, style)
        self.refresh_view()

    # -- keys ------------------------------------------------------------------------------
    def action_capture(self) -> None:
        self.refresh_view()                     # the picture the pilot sees now
        taken, text = self.cal.capture()
        self._say(text, "green" if taken else "yellow")

    def action_drop(self) -> None:
        if self.cal.drop_last():
            self._say(f"last view dropped: {len(self.cal.views)} left", "")
        else:
            self._say("no view to drop", "yellow")

    def action_measure(self) -> None:
        if self.solving:
            return
        try:
            self.cal.check(self.setup.out, self.inputs)
        except UserFileError as exc:
            self._say(f"not written: {exc}", "bold red")
            return
        self.solving = True
        self._say(f"measuring the camera from {len(self.cal.views)} views...", "")
        self.run_worker(self._solve, thread=True, exclusive=True, group="calibration")

    def _solve(self) -> None:
        result: Calibration | CalibrationRefused
        try:
            result = self.cal.solve()
        except CalibrationRefused as exc:
            result = exc
        self.app.call_from_thread(self._solved, result)

    def _solved(self, result: Calibration | CalibrationRefused) -> None:
        self.solving = False
        if isinstance(result, CalibrationRefused):
            self._say(f"refused: {result}", "bold red")
            return
        out = self.setup.out
        if out.exists():
            self.app.push_screen(ConfirmScreen(f"{out} exists: overwrite it with this camera?"),
                                 lambda yes: self._write(result, bool(yes)))
            return
        self._write(result, False)

    def _write(self, c: Calibration, overwrite: bool) -> None:
        try:
            path = self.cal.write(c, self.setup.out, self.inputs, overwrite=overwrite)
        except FileExistsError:
            self._say(f"not written: {self.setup.out} kept as it was", "yellow")
            return
        except UserFileError as exc:
            self._say(f"not written: {exc}", "bold red")
            return
        self.result_path = path
        self._say(f"fx {c.fx:.1f} fy {c.fy:.1f} cx {c.cx:.1f} cy {c.cy:.1f} k1 {c.k1:+.3f} "
                  f"k2 {c.k2:+.3f}, RMS {c.rms_px:.3f} px over {c.views} views: wrote {path} "
                  "(its camera: section goes in the station configuration, --config)",
                  "bold green")
        self.app.notify(f"camera calibrated: {path}", timeout=4)

    def action_close(self) -> None:
        self.app.pop_screen()


def session_inputs(runtime: Runtime) -> list[str | Path | None]:
    """The files of this session the YAML must never replace: the flight log being written,
    the plan, the tag table, the scenario and the station configuration."""
    cfg = runtime.config
    return [cfg.record, cfg.plan, cfg.tags, cfg.sim_config, cfg.station.source]


def calibration_hook(app: App[int], runtime: Runtime, state: dict[str, object]) -> None:
    """What the app's ``b`` does: ask for the board (the last answer offered again), then open
    the calibration screen; the views taken (kept in ``state``, the app's) stay while the
    board stays the same."""
    if isinstance(app.screen, (CalibrationScreen, CalibrationSetupScreen)):
        return
    last = state.get("setup")
    initial = DEFAULT_SETUP
    if isinstance(last, Setup):
        b = last.board
        initial = f"{b.cols}x{b.rows} {b.square_mm:g} {last.out}"

    def opened(setup: Setup | None) -> None:
        if setup is None:
            return
        kept = state.get("calibration")
        if not (isinstance(kept, LiveCalibration) and kept.board == setup.board):
            try:
                camera = CameraModel.from_config(runtime.config.station.camera)
            except (ValueError, TypeError):
                camera = NOMINAL
            kept = LiveCalibration(setup.board, camera=camera)
        state["setup"], state["calibration"] = setup, kept
        app.push_screen(CalibrationScreen(runtime.snapshot, setup, inputs=session_inputs(runtime),
                                          calibration=kept))

    app.push_screen(CalibrationSetupScreen(initial), opened)

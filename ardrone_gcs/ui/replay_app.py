"""ReplayApp: the ground station's screen over a replayed flight, with the replay's own keys.

The panels are the live ones; the status line carries a REPLAY badge (where, how fast, paused,
finished) instead of the link's state; the operator keys do nothing and say so (nothing is
sent); space pauses, → steps one cycle when paused (else skips 5 s), ← goes back 5 s, ↑ ↓ skip
30 s, + and - change the speed. ``controls`` is the replay's driver (``ReplayControls``).
"""

from __future__ import annotations

from typing import Any, Protocol

from textual.binding import Binding

from ardrone_gcs.ui.app import GcsApp

REFUSED = "replay: operator keys do nothing here (nothing is sent to any drone)"


class ReplayControls(Protocol):
    """What the app asks of a replay's driver."""

    @property
    def paused(self) -> bool: ...

    def toggle_pause(self) -> None: ...

    def step_once(self) -> None: ...

    def seek(self, seconds: float) -> None: ...

    def faster(self) -> None: ...

    def slower(self) -> None: ...


class ReplayApp(GcsApp, inherit_bindings=False):
    """GcsApp whose keys drive the replay; the pilot's commands are refused, visibly."""

    BINDINGS = [
        Binding("space", "pause", "pause", priority=True),
        Binding("right", "forward", "step/+5s"),
        Binding("left", "seek_back", "-5s"),
        Binding("up", "seek(30)", "+30s", show=False),
        Binding("down", "seek(-30)", "-30s", show=False),
        Binding("plus,equals_sign", "faster", "faster"),
        Binding("minus", "slower", "slower"),
        Binding("p,t,l,h,f,r,o,i,colon,c,w,s,a,d", "refused", "operator keys: off", show=False),
        Binding("v", "fold_camera", "picture", show=False),
        Binding("x", "acknowledge", "ack alert", show=False),
        Binding("e", "event_log", "events", show=False),
        Binding("question_mark,f1", "help", "help"),
        Binding("ctrl+p", "command_palette", "palette", show=False),
        Binding("ctrl+q", "quit", "quit", priority=True),
    ]

    def __init__(self, runtime: Any, controls: ReplayControls, **kwargs: Any) -> None:
        super().__init__(runtime, **kwargs)
        self.controls = controls
        self.refused = 0                        # operator keys pressed (tests)

    def action_pause(self) -> None:
        self.controls.toggle_pause()

    def action_forward(self) -> None:
        if self.controls.paused:
            self.controls.step_once()
        else:
            self.controls.seek(5.0)

    def action_seek_back(self) -> None:        # (not App.action_back: screens)
        self.controls.seek(-5.0)

    def action_seek(self, seconds: float) -> None:
        self.controls.seek(float(seconds))

    def action_faster(self) -> None:
        self.controls.faster()

    def action_slower(self) -> None:
        self.controls.slower()

    def action_refused(self) -> None:
        self.refused += 1
        self.notify(REFUSED, severity="warning", timeout=3)

    # the live app's commands, from the palette: refused the same way
    def action_emergency(self) -> None:
        self.action_refused()

    def action_autopilot(self) -> None:
        self.action_refused()

    def action_edit_plan(self, initial: str = "") -> None:
        self.action_refused()

    def action_camera(self) -> None:
        self.action_refused()

    def _plan_command(self, command: str) -> None:
        self.action_refused()

    async def action_quit(self) -> None:
        """Quit at once: nothing flies in a replay."""
        self.exit()

    def get_system_commands(self, screen: Any) -> Any:
        from textual.app import App, SystemCommand

        yield from App.get_system_commands(self, screen)
        yield SystemCommand("Replay: pause / go on", "(key: space)", self.action_pause)
        yield SystemCommand("Replay: faster", "(key: +)", self.action_faster)
        yield SystemCommand("Replay: slower", "(key: -)", self.action_slower)

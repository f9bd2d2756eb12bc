"""The help overlay and the modal screens: the load-another-plan prompt, the event log."""

from __future__ import annotations

from pathlib import Path

from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical, VerticalScroll
from textual.screen import ModalScreen
from textual.widgets import Input, Static

HELP = """\
[b]ardrone-gcs[/b] keys (also in the command palette: ctrl+p)

 [b reverse] space [/]  EMERGENCY: cut the motors (always active)
 [b]r[/]        reset the emergency state (on the ground)
 [b]p[/]        autopilot on / off (on: when the pre-flight checklist holds)
 [b]t[/] take off   [b]l[/] land   [b]h[/] hover   [b]f[/] flat trim (on the ground)
 [b]↑ ↓ ← →[/]  fly by hand: forward, back, left, right
 [b]w s[/]      climb / descend      [b]a d[/]  turn left / right
          holding a key grows the command; release: hover (dead-man)
 [b]:[/]        change the plan in flight: add X,Y / add tag N / insert K X,Y /
          delete K / skip / hold / fly to tag N / return home / save FILE
 [b]c[/]        camera bottom / front         [b]v[/]  show / fold the camera picture
 [b]x[/]        acknowledge the red alert banner
 [b]o[/]        load another flight plan      [b]e[/]  the whole event log
 [b]i[/]        the drone's profile: firmware, settings set vs read back, camera
 [b]b[/]        calibrate the camera: chessboard views from the live picture
 [b]?[/] [b]F1[/]     this help           [b]ctrl+q[/]  quit (twice while flying)

Manual keys, take-off, land and hover switch the autopilot off.
Press escape (q, ?) to close; meanwhile only space and l act."""


class HelpOverlay(Static):
    """The keys and what they do, drawn over the panels on a layer of the main screen.

    Not a screen of its own: pushing a screen re-applies the stylesheet to every widget and
    repaints the whole terminal twice (open and close), measured at 55-135 ms of the event
    loop at 120x40 in flight (a tinted modal: each segment of the panels below blended), so
    the help key took more than 100 ms to show. Shown, it paints its own box; hidden, the rows
    it covered are repainted from the panels' cached lines. It never takes the focus (a focus
    change restyles the whole screen too): while it shows, ``GcsApp.check_action`` refuses
    every key's action but closing it, the emergency (space) and landing (l).
    """

    def __init__(self, *, classes: str | None = None) -> None:
        super().__init__(HELP, id="help-text", classes=classes)
        plain = Text.from_markup(HELP).plain.splitlines()
        self.box = (max(len(line) for line in plain) + 4, len(plain) + 2)   # border, padding

    @property
    def shown(self) -> bool:
        return self.has_class("-shown")

    def show(self, width: int, height: int) -> None:
        """Show the box centred in a terminal of ``width`` x ``height``."""
        w, h = self.box
        self.styles.offset = (max(0, (width - w) // 2), max(0, (height - h) // 2))
        self.add_class("-shown")

    def hide(self) -> None:
        self.remove_class("-shown")


class LoadPlanScreen(ModalScreen[Path | None]):
    """Asks for a plan file; returns its path, or None when cancelled."""

    BINDINGS = [Binding("escape", "cancel", "cancel")]

    def __init__(self, initial: str = "") -> None:
        super().__init__()
        self._initial = initial

    def compose(self) -> ComposeResult:
        with Vertical(id="load-box"):
            yield Static("Flight plan file (enter to load, escape to cancel):")
            yield Input(value=self._initial, placeholder="plans/square.yaml", id="plan-input")

    def on_input_submitted(self, event: Input.Submitted) -> None:
        value = event.value.strip()
        self.dismiss(Path(value) if value else None)

    def action_cancel(self) -> None:
        self.dismiss(None)


class EventLogScreen(ModalScreen[None]):
    """Every event the runtime kept, oldest first, scrollable."""

    BINDINGS = [Binding("escape,q,e", "dismiss", "close")]

    def __init__(self, lines: Text) -> None:
        super().__init__()
        self._lines = lines

    def compose(self) -> ComposeResult:
        with VerticalScroll(id="log-box"):
            yield Static(self._lines, id="log-text")

    def on_mount(self) -> None:
        box = self.query_one("#log-box", VerticalScroll)
        box.border_title = f"Event log: {len(self._lines.plain.splitlines())} events (e closes)"
        box.scroll_end(animate=False)

    def action_dismiss(self) -> None:        # type: ignore[override]
        self.dismiss(None)

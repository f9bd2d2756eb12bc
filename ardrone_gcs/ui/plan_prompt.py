"""Modal screens for changing the plan in flight: the edit prompt and the overwrite question."""

from __future__ import annotations

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.screen import ModalScreen
from textual.widgets import Input, Static



class PlanEditScreen(ModalScreen["str | None"]):
    """Asks for one plan command (``add 1000,2000``, ``delete 3``, ``save plans/x.yaml``...);
    returns the line typed, or None when cancelled."""

    BINDINGS = [Binding("escape", "cancel", "cancel")]

    def __init__(self, initial: str = "", syntax: str = "") -> None:
        super().__init__()
        self._initial = initial
        self._syntax = syntax

    def compose(self) -> ComposeResult:
        with Vertical(id="load-box"):
            yield Static("Change the plan (enter to apply, escape to cancel):")
            yield Static(self._syntax, classes="hint")
            yield Input(value=self._initial, placeholder="add 2000,2000", id="edit-input")

    def on_mount(self) -> None:
        field = self.query_one("#edit-input", Input)
        field.focus()
        field.cursor_position = len(field.value)

    def on_input_submitted(self, event: Input.Submitted) -> None:
        value = event.value.strip()
        self.dismiss(value or None)

    def action_cancel(self) -> None:
        self.dismiss(None)


class ConfirmScreen(ModalScreen[bool]):
    """A yes/no question (``y`` / ``n``, escape = no)."""

    BINDINGS = [Binding("y", "answer(True)", "yes"), Binding("n,escape", "answer(False)", "no")]

    def __init__(self, question: str) -> None:
        super().__init__()
        self._question = question

    def compose(self) -> ComposeResult:
        with Vertical(id="load-box"):
            yield Static(self._question)
            yield Static("[b]y[/] yes    [b]n[/] no")

    def action_answer(self, yes: bool) -> None:
        self.dismiss(yes)

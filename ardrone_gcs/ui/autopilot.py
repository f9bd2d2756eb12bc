"""AutopilotPanel: the operator's switch, state-machine state, monitor, command, failsafes."""

from __future__ import annotations

import re

from rich.text import Text

from ardrone_gcs.runtime.snapshot import Snapshot
from ardrone_gcs.ui.panel import Panel


def compact(command: str) -> str:
    """A command text in few characters: axis initials and no leading zeros."""
    for name in ("pitch", "roll", "gaz", "yaw"):
        command = command.replace(f"{name} ", name[0])
    return re.sub(r"([+-])0\.", r"\1.", command)


class AutopilotPanel(Panel):
    """What the autopilot is doing, and whether the pilot is flying by hand."""

    TITLE = "Autopilot"

    def render_snapshot(self, snap: Snapshot) -> Text:
        t = Text(no_wrap=True, overflow="crop")
        ap = snap.autopilot
        if ap.manual is not None:
            t.append("MANUAL ", "bold black on yellow")
        elif ap.engaged:
            t.append(" ON ", "bold black on green")
        else:
            t.append(" OFF ", "bold white on grey37")
        t.append(f" {ap.state}\n", "bold cyan")
        t.append(f"{ap.monitor}\n", "")
        if ap.target is not None and self.inner_height >= 5:
            dist = "" if ap.distance_mm is None else f" {ap.distance_mm:.0f} mm"
            t.append(f"to ({ap.target[0]:.0f},{ap.target[1]:.0f}){dist}\n", "cyan")
        line = f"cmd {ap.command}"
        if len(line) > self.inner_width:       # narrow: p-.13 r+.02 g+.10 y-.80
            line = compact(ap.command)
        t.append(line + "\n")
        if ap.failsafes:
            t.append("FS " + ", ".join(ap.failsafes), "bold red")
        else:
            t.append("no failsafe", "dim")
        return t

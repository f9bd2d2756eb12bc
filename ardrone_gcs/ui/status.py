"""StatusBar: one line on top: what we talk to, the link, the drone's state, EMERGENCY in red."""

from __future__ import annotations

from rich.text import Text

from ardrone_gcs.runtime.snapshot import Snapshot
from ardrone_gcs.ui.panel import Panel


class StatusBar(Panel):
    """The line a pilot glances at: is the link up, is the drone flying, is it in emergency."""

    def render_snapshot(self, snap: Snapshot) -> Text:
        t = Text(no_wrap=True, overflow="crop")
        nav = snap.navdata
        if nav is not None and nav.emergency:
            t.append(" EMERGENCY: MOTORS CUT ", "bold white on red")
            t.append(" r resets ", "bold red")
        elif nav is not None:
            t.append(f" {nav.control_state} ", "bold black on cyan" if nav.flying
                     else "bold black on grey70")
        t.append(" ")
        if snap.link.connected:
            t.append("LINK OK", "bold green")
            t.append(f"  {snap.target}", "dim")
        else:                                   # the status line names the target itself
            t.append(snap.link.status.upper() if snap.navdata is None else snap.link.status,
                     "bold yellow")
        ap = snap.autopilot
        t.append("  AP ", "bold")
        t.append("ON" if ap.engaged else "off", "bold green" if ap.engaged else "dim")
        t.append(f"  t {snap.time_s:6.1f}s", "dim")
        return t

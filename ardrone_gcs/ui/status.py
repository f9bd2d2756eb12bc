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
        rp = snap.replay
        if rp is not None:                      # a replay: no live link, say where it is
            t.append(" REPLAY ", "bold white on magenta")
            t.append(f" {rp.t_s:6.1f}/{rp.end_s:.1f}s", "magenta")
            if rp.finished:
                t.append("  replay finished", "bold magenta")
            elif rp.paused:
                t.append("  PAUSED", "bold yellow")
            else:
                t.append(f"  x{rp.speed:g}" if rp.speed > 0 else "  fast", "magenta")
            t.append(f"  nav {snap.link.navdata_hz:.0f}Hz" if snap.link.connected
                     else "  navdata lost (as recorded)", "dim" if snap.link.connected else "yellow")
        elif snap.link.connected:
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

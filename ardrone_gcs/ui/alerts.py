"""AlertBanner: the red line under the status bar while an alert waits to be acknowledged."""

from __future__ import annotations

from rich.text import Text

from ardrone_gcs.runtime.snapshot import Snapshot
from ardrone_gcs.ui.panel import Panel


class AlertBanner(Panel):
    """Failsafes, low battery, a lost link: shown (and rung once) until the pilot presses x."""

    def view_key(self, snap: Snapshot) -> object:
        return ("alerts", snap.alerts)

    def render_snapshot(self, snap: Snapshot) -> Text:
        alerts = snap.alerts
        self.set_class(bool(alerts), "-active")
        t = Text(no_wrap=True, overflow="crop")
        if not alerts:
            return t
        t.append(" ALERT ", "bold white on red")
        newest = alerts[-1]
        t.append(f" {newest.text}", "bold red")
        if len(alerts) > 1:
            t.append(f"  (+{len(alerts) - 1} more)", "red")
        t.append("   x: acknowledge", "dim")
        return t

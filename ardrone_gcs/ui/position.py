"""PositionPanel: the corrected estimate (x, y, yaw, uncertainty, fix age) beside raw odometry."""

from __future__ import annotations

from rich.text import Text

from ardrone_gcs.runtime.snapshot import Snapshot
from ardrone_gcs.ui.panel import Panel, fmt


class PositionPanel(Panel):
    """Where the drone is, according to tags + odometry and to odometry alone."""

    TITLE = "Position"

    def render_snapshot(self, snap: Snapshot) -> Text:
        t = Text(no_wrap=True, overflow="crop")
        c = snap.current
        if c is None:
            t.append("no estimate yet", "dim")
            return t
        t.append("       est     odo\n", "bold")
        t.append(f"x  {c.x:7.0f} {c.odometry_x:7.0f}\n")
        t.append(f"y  {c.y:7.0f} {c.odometry_y:7.0f}\n")
        t.append(f"ψ  {c.yaw_deg:7.1f} {c.odometry_yaw_deg:7.1f}\n")
        sigma_style = "green" if c.sigma_xy_mm < 100 else "yellow" if c.sigma_xy_mm < 300 else "red"
        t.append(f"±{fmt(c.sigma_xy_mm)}mm ±{fmt(c.sigma_yaw_deg, '.1f')}° ", sigma_style)
        if c.fix_age_s is None:
            t.append("no fix", "bold yellow")
        else:
            t.append(f"fix {c.fix_age_s:.1f}s", "green" if c.fix_age_s < 2 else "yellow")
        extra = []
        if snap.truth is not None:
            x, y, _z, yaw = snap.truth
            err = ((c.x - x) ** 2 + (c.y - y) ** 2) ** 0.5
            extra.append((f"sim {x:5.0f} {y:5.0f} err {err:.0f}mm", "magenta"))
        extra.append((f"fixes {c.fixes_accepted} ok {c.fixes_rejected} bad", "dim"))
        extra.append((f"odometry scale {c.odometry_scale:.3f}", "dim"))
        for line, style in extra[: max(0, self.inner_height - 5)]:
            t.append("\n" + line, style)
        return t

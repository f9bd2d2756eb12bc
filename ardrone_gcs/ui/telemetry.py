"""TelemetryPanel: battery, drone mode and flags, altitude, attitude, velocity and link health."""

from __future__ import annotations

from rich.text import Text

from ardrone_gcs.runtime.snapshot import Snapshot
from ardrone_gcs.ui.panel import Panel, fmt

#: state flags worth a pilot's eye (abnormal ones in red)
_ALARMS = ("EMERGENCY", "VBAT_LOW", "COM_LOST", "CUTOUT", "ANGLES_OUT_OF_RANGE", "MOTORS")
_WARNINGS = ("ULTRASOUND", "COM_WATCHDOG", "CTRL_WATCHDOG", "ADC_WATCHDOG")
_SHORT = {"ANGLES_OUT_OF_RANGE": "ANGLES", "COM_WATCHDOG": "COM_WDG", "CTRL_WATCHDOG": "CTRL_WDG",
          "ADC_WATCHDOG": "ADC_WDG", "ULTRASOUND": "US_DEAF"}


def battery_style(pct: int, floor: int = 30) -> str:
    """Green above the take-off floor, yellow under it, red under 15 %."""
    if pct < 15:
        return "bold white on red"
    if pct < floor:
        return "bold yellow"
    return "green"


class TelemetryPanel(Panel):
    """What the drone says about itself and how well the link carries it."""

    TITLE = "Telemetry"

    def render_snapshot(self, snap: Snapshot) -> Text:
        t = Text(no_wrap=True, overflow="crop")
        nav = snap.navdata
        link = snap.link
        if nav is None:
            t.append("no navdata\n", "bold yellow")
            t.append(link.status + "\n", "yellow")
        else:
            bar_w = max(4, min(10, self.inner_width - 10))
            full = round(bar_w * nav.battery_pct / 100)
            style = battery_style(nav.battery_pct)
            t.append("Bat ", "bold")
            t.append(f"{nav.battery_pct:3d}% ", style)
            t.append("█" * full + "░" * (bar_w - full) + "\n", style)
            t.append(f"{nav.control_state:<13}", "bold cyan")
            t.append(f"{nav.altitude_mm:5d} mm\n")
            alarms = [_SHORT.get(f, f) for f in nav.flags if f in _ALARMS]
            warnings = [_SHORT.get(f, f) for f in nav.flags if f in _WARNINGS]
            if alarms:
                t.append(" ".join(alarms) + " ", "bold red")
            if warnings:
                t.append(" ".join(warnings), "yellow")
            if not alarms and not warnings:
                t.append("flags ok", "dim")
            t.append("\n")
            t.append(f"θ{nav.theta_deg:+5.1f} φ{nav.phi_deg:+5.1f} ψ{nav.psi_deg:+6.1f}\n")
            t.append(f"v {nav.vx_mm_s:+5.0f} {nav.vy_mm_s:+5.0f} {nav.vz_mm_s:+4.0f}\n")
        ok = "green" if link.connected else "bold red"
        t.append(f"nav {link.navdata_hz:4.0f}Hz ", ok)
        t.append(f"loss {link.navdata_loss_pct:3.0f}%\n",
                 "yellow" if link.navdata_loss_pct >= 5 else "")
        age = link.picture_age_s
        vid_ok = age is not None and age < 1.0
        t.append(f"vid {link.video_fps:4.1f}fps ", "green" if vid_ok else "yellow")
        t.append(f"age {fmt(age, '.1f')}s\n")
        t.append(f"dec {fmt(link.decode_ms, '.1f')}ms lat {fmt(link.latency_ms, '.0f')}ms",
                 "dim")
        if link.errors:
            t.append(f" err {link.errors}", "red")
        return t

"""User Interface device: the operator's on/off switch and stop, and the status display."""

from __future__ import annotations

from ardrone_gcs.autopilot.datatypes import MonitorDecision
from ardrone_gcs.autopilot.diaspec.runtime import Device


class UserInterface(Device):
    """Switches are set at any time and published at the next cycle when they changed."""

    spec_name = "UserInterface"

    def __init__(self) -> None:
        super().__init__()
        self.on = False
        self.stop = False
        self._published: tuple[bool, bool] | None = None
        self.shown: MonitorDecision | None = None
        self.dirty = False

    def set_on(self, on: bool) -> None:
        """Set the switch; published at the next refresh even if unchanged (a new 'on' press)."""
        self.on = on
        self.dirty = True

    def refresh(self) -> None:
        """Publish ``onOff`` and ``pilotStop`` if they changed (both on the first call)."""
        now = (self.on, self.stop)
        if now == self._published and not self.dirty:
            return
        if self._published is None or self._published[1] != self.stop:
            self.publish("pilotStop", self.stop)
        if self._published is None or self._published[0] != self.on or self.dirty:
            self.publish("onOff", self.on)
        self._published = now
        self.dirty = False

    # -- action DisplayStatus -------------------------------------------------------------
    def display(self, status: MonitorDecision) -> None:
        """Keep the monitor's latest status for ``Autopilot.status()``."""
        self.shown = status

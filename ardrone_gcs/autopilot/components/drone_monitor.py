"""Drone Monitor: the seed's autopilot monitor (5.1.1): on/off, take-off, landing, wake-up, status.

With the autopilot on: a landed drone with a plan takes off; once airborne the state machine is
engaged (it starts in Normal); when the route changes (a destination deleted) and is not empty,
the machine is woken up; when it is empty, the drone lands and the machine is turned off. A
failsafe's hover holds the machine; a failsafe's land lands the drone and, once it is down,
turns the autopilot off (the pilot must switch it on again). Orders are sent once and resent
every ``retry_s`` while the drone has not obeyed.
"""

from __future__ import annotations

from ardrone_gcs.autopilot.config import AutopilotConfig
from ardrone_gcs.autopilot.datatypes import DroneMode, FlightOrder, MonitorDecision, SafetyStatus
from ardrone_gcs.autopilot.diaspec.runtime import Context, Discover

AIRBORNE = (DroneMode.FLYING, DroneMode.HOVERING)


class Monitor:
    """The pure monitor; time is an argument."""

    def __init__(self, cfg: AutopilotConfig) -> None:
        self.cfg = cfg
        self.on = False
        self.has_route = False
        self.route_changed = False
        self.failsafe_landing: str | None = None
        self.returning: str | None = None        # a failsafe's return under way: its name
        self.returned = False                    # ... and the drone is back at the point
        self._order = FlightOrder.NONE
        self._order_t = float("-inf")
        self.status = "off"

    def switch(self, on: bool) -> None:
        """The user interface's on/off switch. Switched off, the status says so at once: the
        runtime stops asking for decisions while the pilot flies, and the last one ("flying
        the plan") would stay on the screen."""
        self.on = on
        if on:
            self.failsafe_landing = None
            self.returning = None
        else:
            self.status = self._off_status()

    def _off_status(self) -> str:
        if self.failsafe_landing and self.returning:
            return f"off (returned and landed: {self.failsafe_landing})"
        why = f" (landed by failsafe: {self.failsafe_landing})" if self.failsafe_landing else ""
        return "off" + why

    def route(self, valid_cd: bool) -> None:
        """The flight route changed; ``valid_cd`` says whether it still has a destination."""
        self.has_route = valid_cd
        self.route_changed = True

    def _emit(self, order: FlightOrder, now: float) -> FlightOrder:
        if order is not self._order or now - self._order_t >= self.cfg.retry_s:
            self._order, self._order_t = order, now
            return order
        return FlightOrder.NONE

    def decide(self, now: float, mode: DroneMode, safety: SafetyStatus) -> MonitorDecision:
        fs = list(safety.failsafes)
        d = self._decide(now, mode, safety, fs)
        self.status = d.status
        return d

    def _decide(self, now: float, mode: DroneMode, safety: SafetyStatus, fs: list[str]) -> MonitorDecision:
        if mode is DroneMode.EMERGENCY:
            self.on = False
            return MonitorDecision(status="emergency: autopilot off", failsafes=fs)
        if not self.on:
            self.route_changed = False
            return MonitorDecision(status=self._off_status(), failsafes=fs)
        if mode is DroneMode.UNKNOWN:
            return MonitorDecision(status="waiting for navdata", failsafes=fs)
        if safety.land:
            reason = safety.reason or next((f for f in fs if f != "pilot_stop"), "failsafe")
            if mode is DroneMode.LANDED:
                self.on = False
                if self.failsafe_landing is not None:
                    return MonitorDecision(status=self._off_status(), failsafes=fs)
                return MonitorDecision(status=f"off: {reason}, no take-off", failsafes=fs)
            self.failsafe_landing = reason
            order = self._emit(FlightOrder.LAND, now) if mode is not DroneMode.LANDING else FlightOrder.NONE
            return MonitorDecision(order=order, status=f"landing: {reason}", failsafes=fs)
        if mode is DroneMode.LANDED:
            if self.failsafe_landing is not None:
                self.on = False
                return MonitorDecision(status=self._off_status(), failsafes=fs)
            if self.has_route:
                return MonitorDecision(order=self._emit(FlightOrder.TAKE_OFF, now),
                                       status="taking off", failsafes=fs)
            return MonitorDecision(status="idle: no plan", failsafes=fs)
        if mode is DroneMode.TAKING_OFF:
            return MonitorDecision(status="taking off", failsafes=fs)
        if mode is DroneMode.LANDING:
            return MonitorDecision(status="landing", failsafes=fs)
        if safety.go_back and self.returning is None:
            # the route becomes the point alone (the controller's Return on the Flight Route);
            # its change comes back through validCD and wakes the state machine
            self.returning = safety.reason or "failsafe"
            self.returned = False
            return MonitorDecision(engaged=True, wake_up=False, hold=safety.hover,
                                   status=f"returning: {self.returning}", failsafes=fs,
                                   go_back=True, back=safety.back)
        if not self.has_route:
            self.route_changed = False
            if self.returning is not None:
                self.failsafe_landing = self.returning
                return MonitorDecision(order=self._emit(FlightOrder.LAND, now),
                                       status=f"landing: returned ({self.returning})", failsafes=fs)
            return MonitorDecision(order=self._emit(FlightOrder.LAND, now), status="landing: plan done",
                                   failsafes=fs)
        wake = self.route_changed
        self.route_changed = False
        hold = safety.hover
        if self.returning is not None:
            status = f"returning: {self.returning}" + (" (holding)" if hold else "")
        else:
            status = ("holding: " + ", ".join(fs)) if hold else "flying the plan"
        return MonitorDecision(engaged=True, wake_up=wake, hold=hold, status=status, failsafes=fs)


class DroneMonitor(Context):
    """Stores the switch and route changes; decides once per Safety verdict."""

    spec_name = "DroneMonitor"

    def __init__(self, cfg: AutopilotConfig) -> None:
        self.monitor = Monitor(cfg)

    def on_on_off_from_user_interface(self, on: bool, discover: Discover) -> None:
        self.monitor.switch(on)

    def on_valid_cd_from_flight_route(self, valid: bool, discover: Discover) -> None:
        self.monitor.route(valid)

    def on_safety(self, safety: SafetyStatus, discover: Discover) -> MonitorDecision:
        return self.monitor.decide(discover.now, discover.source("droneMode", "Drone"), safety)

"""The simulated drone's firmware: flight states, state bits, ACK, watchdogs, battery, limits.

It is fed the AT commands one by one (already decoded and sequence-filtered) and, each control
tick, turns the latest command and the body's state into a ``Setpoint`` for the dynamics.
Behaviour (spec 3.8, 4.4-4.8):

- bootstrap until ``general:navdata_demo`` is written; bit 6 (ACK) set on every accepted
  AT*CONFIG (and on AT*CTRL mode 4), cleared by AT*CTRL mode 5;
- AT*REF bit 9: a rising edge takes off (climb to ~1 m, then hover), 0 while flying lands;
  bit 8: each rising edge toggles the emergency state (in flight: motors cut, the drone falls;
  landed in emergency: back to normal);
- AT*PCMD flag bit 0 = 1 flies the four fractions (tilt = fraction x euler_angle_max; yaw rate
  and climb with the identified gains of sim/dynamics.py); flag 0 hovers: it brakes the
  *optical-flow* velocity (``sim/sensors.py``'s estimate, with its bias) to zero, as the drone
  does (Bristeau et al. 2011, section V), so it drifts where the flow is biased;
- bit 30 (COM_WATCHDOG) after more than 50 ms without AT input, cleared only by AT*COMWDG
  (clients that never send it keep flying normally); no input for ``general:com_watchdog`` s:
  hover (HOVERING / LOST_COM, bit 13), ``LOST_COM_LAND_S`` s later land;
- ``control:altitude_max`` / ``altitude_min`` bound the climb; no take-off below
  ``BATTERY_FLOOR_PCT`` (bit 15 set below it); battery drains 100 % in ~12 min of flight and
  the drone lands by itself at ``BATTERY_LAND_PCT``.
"""

from __future__ import annotations

from dataclasses import dataclass

from ardrone_gcs.sim.dynamics import Body, DynamicsParams, Setpoint, moving_setpoint
from ardrone_gcs.sim.settings import Settings

# control states (spec 3.6.1): majors and the minors used here
DEFAULT, INIT, LANDED, FLYING, HOVERING, TEST, TRANS_TAKEOFF, TRANS_GOTOFIX, TRANS_LANDING = range(9)
HOVERING_LOST_COM = 8
# state bits (spec 3.2)
FLY, COMMAND, NAVDATA_DEMO, NAVDATA_BOOTSTRAP = 1 << 0, 1 << 6, 1 << 10, 1 << 11
ALTITUDE, FW_FILE = 1 << 4, 1 << 7
COM_LOST, VBAT_LOW, CUTOUT = 1 << 13, 1 << 15, 1 << 22
COM_WATCHDOG, EMERGENCY = 1 << 30, 1 << 31
#: always on: PIC version OK and the four threads (bits 23-27), as the fw 1.7.11 capture shows
THREADS = 0x0F800000

REF_EMERGENCY = 1 << 8
REF_TAKEOFF = 1 << 9

COM_WATCHDOG_BIT_S = 0.05
LOST_COM_LAND_S = 3.0
TAKEOFF_ALTITUDE_MM = 1000.0
BATTERY_FLOOR_PCT = 20.0
BATTERY_LAND_PCT = 10.0
FLIGHT_DRAIN_PCT_S = 100.0 / 720.0        # 100 % in 12 minutes of flight
IDLE_DRAIN_PCT_S = 100.0 / 7200.0         # electronics only: 2 hours
ALT_KP = 1.25                             # 1/s   } altitude hold and limits: critically damped
ALT_KD = 1.5                              # -     } with the 1.25 s climb lag (omega 1 rad/s)
MOTORS_OFF = Setpoint(motors=False)       # (frozen: one instance serves every tick)
HOVER_GAIN = 3.0                          # braking: tilt = gain x speed / speed_per_deg (no source)


@dataclass(frozen=True, slots=True)
class Pcmd:
    """The last progressive command: flag and the four fractions in -1..+1."""

    flag: int = 0
    roll: float = 0.0
    pitch: float = 0.0
    gaz: float = 0.0
    yaw: float = 0.0


def _hold(target_mm: float, body: Body) -> float:
    """The climb rate that brings the altitude to ``target_mm`` without overshoot."""
    return ALT_KP * (target_mm - body.z) - ALT_KD * body.vz


#: the major states in which the drone counts as flying (``Firmware.flying``)
_FLYING_STATES = frozenset((TRANS_TAKEOFF, HOVERING, FLYING, TRANS_LANDING))


def _clip(x: float, lo: float, hi: float) -> float:
    return lo if x < lo else hi if x > hi else x


class Firmware:
    """The drone's control software, stepped in time; reads and writes ``settings``."""

    def __init__(self, settings: Settings, params: DynamicsParams, battery_pct: float = 100.0,
                 now: float = 0.0) -> None:
        self.settings = settings
        self.params = params
        self.battery_pct = float(battery_pct)
        self.bootstrap = True
        self.ack = False
        self.com_watchdog = True
        self.com_lost = False
        self.emergency = False
        self.major = LANDED
        self.minor = 0
        self.pcmd = Pcmd()
        self.trimmed = False
        self.flat_trims = 0
        self.refused_takeoffs = 0
        self.vision_defined = 0
        self.video_channel = 0
        self.dump_requests = 0
        self.last_input: float | None = None
        self._boot = now
        self._ref_takeoff = False
        self._ref_emergency = False
        self._z_ref = TAKEOFF_ALTITUDE_MM
        self._flow: tuple[float, float] | None = None
        self._limits_at = -1                  # settings.writes when _limit_values was read
        self._limit_values = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)

    def limits(self) -> tuple[float, float, float, float, float, float]:
        """(euler_angle_max deg, control_vz_max mm/s, control_yaw deg/s, altitude_max mm,
        altitude_min mm, com_watchdog s) of the settings: read again only after a write (every
        control tick needs them; ``Settings.writes`` counts the writes)."""
        st = self.settings
        if self._limits_at != st.writes:
            self._limits_at = st.writes
            self._limit_values = (st.euler_angle_max_deg, st.control_vz_max, st.control_yaw_deg_s,
                                  float(st.number("control:altitude_max")),
                                  float(st.number("control:altitude_min")),
                                  float(st.number("general:com_watchdog")))
        return self._limit_values

    # ---- what the client sends -------------------------------------------------------
    def on_input(self, now: float) -> None:
        """Any AT datagram arrived: the link is alive."""
        self.last_input = now
        if self.com_lost:
            self.com_lost = False
            if self.major == HOVERING and self.minor == HOVERING_LOST_COM:
                self.minor = 0

    def on_ref(self, value: int, body: Body) -> None:
        takeoff, emergency = bool(value & REF_TAKEOFF), bool(value & REF_EMERGENCY)
        if emergency and not self._ref_emergency:
            if self.emergency:
                if body.on_ground:
                    self.emergency = False
            else:
                self.emergency = True
                self.major, self.minor = (LANDED if body.on_ground else DEFAULT), 0
        self._ref_emergency = emergency
        if takeoff and not self._ref_takeoff and not self.emergency:
            if self.major in (LANDED, TRANS_LANDING):
                if self.battery_pct < BATTERY_FLOOR_PCT:
                    self.refused_takeoffs += 1
                else:
                    self.major, self.minor = TRANS_TAKEOFF, 0
                    self._z_ref = TAKEOFF_ALTITUDE_MM
        elif not takeoff and self.major in (TRANS_TAKEOFF, HOVERING, FLYING):
            self.major, self.minor = TRANS_LANDING, 0
        self._ref_takeoff = takeoff

    def on_pcmd(self, pcmd: Pcmd) -> None:
        self.pcmd = pcmd

    def on_ftrim(self, body: Body) -> bool:
        """AT*FTRIM: taken only when landed (True then)."""
        if body.on_ground and not self.flying:
            self.trimmed = True
            self.flat_trims += 1
            return True
        return False

    def on_config(self, key: str, value: str) -> bool:
        """AT*CONFIG; True (and bit 6 set) when the key was accepted."""
        if not self.settings.write(key, value):
            return False
        key = key.strip().lower()
        if key == "general:navdata_demo":
            self.bootstrap = False
        elif key == "video:video_channel":
            self.video_channel = int(self.settings.number(key))
        self.ack = True
        return True

    def on_ctrl(self, mode: int) -> None:
        if mode == 5:
            self.ack = False
        elif mode == 4:
            self.dump_requests += 1
            self.ack = True

    def on_comwdg(self) -> None:
        self.com_watchdog = False

    def on_zap(self, channel: int) -> None:
        if 0 <= channel <= 3:
            self.video_channel = channel
        elif channel == 4:
            self.video_channel = (self.video_channel + 1) % 4

    def on_misc(self) -> None:
        self.vision_defined = 1

    # ---- what the drone reports --------------------------------------------------------
    @property
    def flying(self) -> bool:
        """Motors on and in the air (or taking off / landing)."""
        return not self.emergency and self.major in _FLYING_STATES

    @property
    def altitude_ref_mm(self) -> float:
        """The altitude the hold loop aims at (the navdata altitude option's altitude_ref)."""
        return self._z_ref

    @property
    def ctrl_state(self) -> int:
        """The demo option's ctrl_state: major << 16 | minor."""
        return (self.major << 16) | self.minor

    def state_bits(self) -> int:
        """The 32-bit ardrone_state of the next navdata packet."""
        bits = THREADS | ALTITUDE
        if self.flying:
            bits |= FLY
        if self.ack:
            bits |= COMMAND
        if self.bootstrap:
            bits |= NAVDATA_BOOTSTRAP | NAVDATA_DEMO
        elif self.settings.get("general:navdata_demo"):
            bits |= NAVDATA_DEMO
        if self.com_lost:
            bits |= COM_LOST
        if self.battery_pct < BATTERY_FLOOR_PCT:
            bits |= VBAT_LOW
        if self.com_watchdog:
            bits |= COM_WATCHDOG
        if self.emergency:
            bits |= EMERGENCY
        return bits

    # ---- one control tick ----------------------------------------------------------------
    def update(self, body: Body, now: float, dt: float,
               flow: tuple[float, float] | None = None) -> Setpoint:
        """Advance the state machine to ``now`` and return the set-point for the next ``dt``.

        ``flow``: the drone's own velocity estimate (forward, right) mm/s that the hover
        brakes on (None: the true velocity).
        """
        self._flow = flow
        # (``flying`` once a tick: the watchdogs and the battery move ``major`` only between
        # states that are all "flying", so it holds for both)
        flying = not self.emergency and self.major in _FLYING_STATES
        self._watchdogs(now, flying)
        self._battery(dt, flying)
        if self.emergency:
            if body.on_ground:
                self.major, self.minor = LANDED, 0
            return MOTORS_OFF
        if self.major == TRANS_TAKEOFF and body.z >= 0.9 * TAKEOFF_ALTITUDE_MM:
            self.major, self.minor = HOVERING, 0
        if self.major == TRANS_LANDING and body.on_ground:
            self.major, self.minor = LANDED, 0
        if self.major in (HOVERING, FLYING) and not (self.major == HOVERING and self.minor):
            self.major = FLYING if self.pcmd.flag & 1 else HOVERING
        if self.major == LANDED or self.major == DEFAULT:
            return MOTORS_OFF
        return self._setpoint(body)

    def _watchdogs(self, now: float, flying: bool) -> None:
        silent = now - (self.last_input if self.last_input is not None else self._boot)
        if silent > COM_WATCHDOG_BIT_S:
            self.com_watchdog = True
        limit = self.limits()[5]
        if flying and self.last_input is not None and silent > limit:
            self.com_lost = True
            if self.major in (HOVERING, FLYING):
                self.major, self.minor = HOVERING, HOVERING_LOST_COM
            if silent > limit + LOST_COM_LAND_S and self.major != TRANS_LANDING:
                self.major, self.minor = TRANS_LANDING, 0

    def _battery(self, dt: float, flying: bool) -> None:
        rate = FLIGHT_DRAIN_PCT_S if flying else IDLE_DRAIN_PCT_S
        self.battery_pct = max(0.0, self.battery_pct - rate * dt)
        if flying and self.battery_pct <= BATTERY_LAND_PCT and self.major != TRANS_LANDING:
            self.major, self.minor = TRANS_LANDING, 0

    def _setpoint(self, body: Body) -> Setpoint:
        emax, vz_max, yaw_max, alt_max, alt_min, _ = self.limits()
        hover = self.major != FLYING
        if hover:
            fwd, right = self._flow if self._flow is not None else body.body_velocity()
            k = self.params.speed_per_deg_mm_s
            pitch = _clip(HOVER_GAIN * fwd / k, -emax, emax)
            roll = _clip(-HOVER_GAIN * right / k, -emax, emax)
            rate = 0.0
            gaz = 0.0
        else:
            p = self.pcmd
            roll = _clip(p.roll, -1.0, 1.0) * emax
            pitch = _clip(p.pitch, -1.0, 1.0) * emax
            rate = _clip(p.yaw, -1.0, 1.0) * yaw_max * self.params.yaw_rate_gain
            gaz = _clip(p.gaz, -1.0, 1.0)
        if self.major == TRANS_LANDING:
            vz = -_clip(0.8 * body.z, 300.0, vz_max)
            return moving_setpoint(roll, pitch, rate, vz)
        if self.major == TRANS_TAKEOFF:
            vz = min(vz_max, _hold(self._z_ref, body))
            return moving_setpoint(roll, pitch, rate, vz)
        z, d_z = body.z, ALT_KD * body.vz
        if gaz != 0.0:
            vz = gaz * vz_max * (self.params.climb_gain if gaz > 0 else self.params.descent_gain)
            self._z_ref = z
        else:
            vz = _clip(ALT_KP * (self._z_ref - z) - d_z, -vz_max, vz_max)       # _hold, inlined
        ceiling = ALT_KP * (alt_max - z) - d_z          # min(vz, _hold(alt_max, body))
        if ceiling < vz:
            vz = ceiling
        floor = ALT_KP * (alt_min - z) - d_z            # max(vz, _hold(alt_min, body))
        if floor > vz:
            vz = floor
        return moving_setpoint(roll, pitch, rate, vz)

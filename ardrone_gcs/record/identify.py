"""Model identification from flight logs: the drone's response fitted by least squares.

The model is the simulator's (``sim/dynamics.py``, after Engel et al.'s identified AR.Drone
model): first-order lags with a command delay. From a log we read the PCMD sent (AT_TX), the
navdata received (attitude, speeds, altitude, heading, control state), the CONFIG sent (the
limits that scale a command: ``control:euler_angle_max``, ``control_vz_max``, ``control_yaw``;
firmware defaults where none was sent) and the tag fixes (EVENT "fix"). Channels:

- **tilt** (roll and pitch together): command x euler_angle_max -> navdata phi, theta while the
  drone is FLYING (in hover its firmware sets the tilt itself): gain, ``tau_tilt_s`` and the
  delay ``command_delay_s``;
- **speed**: the measured tilt -> the navdata speed in the world frame (rotated by psi), all
  airborne states: gain G = odometry_scale x ``speed_per_deg_mm_s`` (steady speed per degree,
  ``sin(tilt)/sin(1 deg)`` as the simulator has it), ``tau_speed_s``, and how much the speeds
  lag the attitude in the navdata, ``navdata_delay_s`` (unmodelled, 40 ms of it made the gain
  5 % and the lag 8 % too high);
- **climb**: gaz x control_vz_max -> navdata vz while climbing or descending on command:
  ``climb_gain`` (up), ``descent_gain`` (down), ``tau_climb_s``; each step's starting speed is
  fitted too (before it the firmware's altitude hold was braking, and one noisy sample is a
  poor start: taken as measured, tau_climb came out 10-28 % off);
- **yaw**: yaw command x control_yaw -> psi (integrated rate; hover = rate 0), with a constant
  drift: ``yaw_rate_gain``, ``tau_yaw_s`` (from the delay of the whole response, less the tilt
  channel's command delay: tau_yaw is as good as that delay; 15 Hz demo navdata gives both
  within 3 % for a 50-80 ms delay, but a drone with no delay at all, as the first builds'
  simulator, is read 13 ms late at the search's edge, and a 0.08 s tau_yaw 19 % short);
- **odometry**: the navdata displacement between two tag fixes against the fixes' own (the
  speeds integrated over exactly the fixes' interval, as of ``navdata_delay_s`` earlier)
  (``odometry_scale``, and a constant body-frame speed bias, the scenario's ``odometry_bias``,
  ``Identification.odometry_bias_mm_s``); then
  ``speed_per_deg_mm_s`` = G / odometry_scale. Without fixes the scale is not identified and
  the speed gain is given in navdata units only.

Every lag is simulated exactly on a 5 ms grid for a piecewise-constant input, from the measured
state at the start of each usable stretch; the gains come by linear least squares for each
(tau, delay) of a grid that is then refined. A channel whose input hardly moves (too little
excitation) or whose fit explains little (R^2 < ``MIN_R2``) is reported as not identified, with
what to fly. Pure numpy; no I/O but ``read_log``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

GRID_S = 0.005
#: a fit explaining less than this share of the variance is not trusted
MIN_R2 = 0.6
#: the least input spread (std) a channel needs: tilt deg, gaz and yaw commands (unit)
MIN_TILT_STD_DEG = 1.0
MIN_COMMAND_STD = 0.05
MAX_DELAY_S = 0.3
#: the longest lag of the navdata's speeds behind its attitude searched for
MAX_NAVDATA_DELAY_S = 0.2
#: ControlState majors (spec 3.4): FLYING 3, HOVERING 4
FLYING, HOVERING = 3, 4


@dataclass
class FlightData:
    """The arrays a log gives (times in log seconds)."""

    cmd_t: np.ndarray              # PCMD send times
    cmd: np.ndarray                # (N, 5): flag, roll, pitch, gaz, yaw
    nav_t: np.ndarray
    state: np.ndarray              # control-state major
    theta: np.ndarray              # pitch deg
    phi: np.ndarray                # roll deg
    psi: np.ndarray                # heading deg, unwrapped
    alt: np.ndarray                # mm
    vx: np.ndarray                 # forward mm/s (navdata)
    vy: np.ndarray                 # right mm/s
    vz: np.ndarray                 # up mm/s
    fixes: list[tuple[float, float, float, float]]   # (t, x, y, yaw_deg)
    emax_deg: float
    vz_max: float
    yaw_max_deg_s: float
    settings_source: str


@dataclass
class ChannelFit:
    """One channel's fit."""

    name: str
    ok: bool
    values: dict[str, float] = field(default_factory=dict)
    r2: float | None = None
    rms: float | None = None
    unit: str = ""
    samples: int = 0
    why: str = ""
    measured: np.ndarray | None = None
    predicted: np.ndarray | None = None
    times: np.ndarray | None = None


def read_log(paths: list[str | Path]) -> list[FlightData]:
    """Each log's arrays (UserFileError for a file that is not a flight log)."""
    return [_read_one(Path(p)) for p in paths]


def _read_one(path: Path) -> FlightData:
    from ardrone_gcs.config import DroneConfig
    from ardrone_gcs.errors import ATError, NavdataError
    from ardrone_gcs.protocol import at
    from ardrone_gcs.protocol.navdata import decode_navdata
    from ardrone_gcs.record.log import Kind, LogReader

    reader = LogReader.open(path)
    cmd_t: list[float] = []
    cmds: list[tuple[float, ...]] = []
    nav: list[tuple[float, ...]] = []
    fixes: list[tuple[float, float, float, float]] = []
    defaults = DroneConfig()
    limits = {"control:euler_angle_max": defaults.euler_angle_max,
              "control:control_vz_max": defaults.control_vz_max,
              "control:control_yaw": defaults.control_yaw}
    sent: set[str] = set()
    for r in reader:
        if r.kind is Kind.AT_TX:
            try:
                batch = at.decode_datagram(r.payload)
            except ATError:
                continue
            for c in batch.commands:
                if c.name == "PCMD" and len(c.args) >= 5:
                    flag = c.int_arg(0)
                    cmd_t.append(r.t)
                    cmds.append((float(flag), c.float_arg(1), c.float_arg(2), c.float_arg(3),
                                 c.float_arg(4)) if flag & 1 else (0.0, 0.0, 0.0, 0.0, 0.0))
                elif c.name == "CONFIG" and len(c.args) >= 2:
                    key = c.str_arg(0).lower()
                    if key in limits:
                        try:
                            limits[key] = float(c.str_arg(1))
                            sent.add(key)
                        except ValueError:
                            pass
        elif r.kind is Kind.NAVDATA_RX:
            try:
                n = decode_navdata(r.payload)
            except NavdataError:
                continue
            d = n.demo
            if d is None or not n.checksum_ok:
                continue
            nav.append((r.t, float(d.ctrl_state >> 16), d.theta_mdeg / 1000.0, d.phi_mdeg / 1000.0,
                        d.psi_mdeg / 1000.0, float(d.altitude_mm), d.vx_mm_s, d.vy_mm_s, d.vz_mm_s))
        elif r.kind is Kind.EVENT:
            e = r.json()
            if isinstance(e, dict) and e.get("type") == "fix" and all(
                    isinstance(e.get(k), (int, float)) for k in ("x", "y", "yaw")):
                tc = e.get("t_capture")
                fixes.append((float(tc) if isinstance(tc, (int, float)) else r.t, float(e["x"]),
                              float(e["y"]), float(e["yaw"])))
    a = np.array(nav, float).reshape(-1, 9)
    psi = np.degrees(np.unwrap(np.radians(a[:, 4]))) if len(a) else a[:, 4]
    source = ("sent in the log: " + ", ".join(sorted(sent))) if sent else "firmware defaults"
    return FlightData(
        cmd_t=np.array(cmd_t, float), cmd=np.array(cmds, float).reshape(-1, 5), nav_t=a[:, 0],
        state=a[:, 1], theta=a[:, 2], phi=a[:, 3], psi=psi, alt=a[:, 5], vx=a[:, 6],
        vy=a[:, 7], vz=a[:, 8], fixes=fixes,
        emax_deg=math.degrees(limits["control:euler_angle_max"]),
        vz_max=limits["control:control_vz_max"],
        yaw_max_deg_s=math.degrees(limits["control:control_yaw"]), settings_source=source)


# ---- the lag model -------------------------------------------------------------------------

def _lag(u: np.ndarray, tau: float) -> np.ndarray:
    """First-order lag, from rest, of the input ``u`` held over each GRID_S step (exact):
    y[n] = sum_k<n (1 - a) a^(n-1-k) u[k], a = exp(-GRID_S / tau), as one FFT convolution
    (the kernel cut where a^j < 1e-13)."""
    n = len(u)
    if n == 0:
        return u.copy()
    a = math.exp(-GRID_S / tau)
    length = min(n, int(math.ceil(30.0 * tau / GRID_S)) + 1)
    h = (1.0 - a) * a ** np.arange(length)
    size = 1 << int(math.ceil(math.log2(n + length)))
    y = np.fft.irfft(np.fft.rfft(u, size) * np.fft.rfft(h, size), size)[:n]
    return np.concatenate([[0.0], y[:-1]])


@dataclass
class _Stretch:
    """A usable stretch of one flight for one channel.

    ``inputs`` are sampled on ``grid_t`` (from ``grid_t[0]``, where every lag starts from
    rest). With ``follows_command`` the stretch is one command held from ``start`` to ``end``:
    for a delay d the response is compared from start + d (its measured value there the initial
    state) to end + d. Otherwise it is compared from ``start`` to ``end`` whatever the delay.
    """

    grid_t: np.ndarray
    inputs: list[np.ndarray]
    meas_t: np.ndarray
    meas: np.ndarray
    start: float
    end: float
    follows_command: bool
    bias_group: int | None = None      # a constant measurement offset shared by the group


def _stretches(t: np.ndarray, mask: np.ndarray, min_s: float) -> list[tuple[int, int]]:
    """Index ranges [i, j) of consecutive True samples lasting at least ``min_s``."""
    out = []
    i = 0
    n = len(mask)
    while i < n:
        if not mask[i]:
            i += 1
            continue
        j = i
        while j < n and mask[j]:
            j += 1
        if t[j - 1] - t[i] >= min_s:
            out.append((i, j))
        i = j
    return out


def _hold(times: np.ndarray, values: np.ndarray, at: np.ndarray) -> np.ndarray:
    """The last value at or before each of ``at`` (zero-order hold; before the first: first)."""
    idx = np.searchsorted(times, at, side="right") - 1
    return values[np.clip(idx, 0, len(values) - 1)]


def _fit_lag(stretches: list[_Stretch], *, delays: tuple[float, float] | float,
             taus: tuple[float, float], integrate: bool = False, drift: bool = False,
             groups: int = 0, free_start: bool = False
             ) -> tuple[float, float, np.ndarray, np.ndarray, np.ndarray]:
    """Best (tau, delay, gains, predicted, measured) over the stretches, by mean squared error.

    For each tau every input is lagged once on its grid (from rest); a delay shifts the lagged
    input in time (the model is time-invariant). The measured initial state decays as
    y0 exp(-t / tau). With ``integrate`` the output is the integral of the lagged input from
    the stretch's start plus its initial value (the heading); ``drift`` adds a constant rate.
    ``delays`` is a (lowest, highest) range to search, or one fixed value. ``groups`` constant
    offsets of the measurement (an attitude's trim bias) are fitted too, the stretches naming
    theirs (``bias_group``): measured = true + b, so b enters as b (1 - exp(-t / tau)).
    ``free_start``: each stretch's state where its response begins is an unknown too (fitted,
    not read from one noisy sample; before a command the firmware's own hold was acting), one
    more column per stretch after the gains.
    """
    cache: dict[float, list[list[np.ndarray]]] = {}

    def lagged(tau: float) -> list[list[np.ndarray]]:
        if tau not in cache:
            out = []
            for s in stretches:
                lg = [_lag(u, tau) for u in s.inputs]
                out.append([np.cumsum(x) * GRID_S for x in lg] if integrate else lg)
            cache[tau] = out
        return cache[tau]

    def solve(tau: float, d: float) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
        rows, ys, offs = [], [], []
        for s, sigs in zip(stretches, lagged(tau)):
            # the same samples whatever the delay: from the stretch's start to its end; a
            # command's response begins d after it (until then the output stays where it was)
            sel = (s.meas_t >= s.start) & (s.meas_t <= s.end)
            tt = s.meas_t[sel]
            if len(tt) == 0:
                continue
            y0 = float(np.interp(s.start, s.meas_t, s.meas))
            t0 = s.start + d if s.follows_command else s.start
            rel = np.maximum(tt - t0, 0.0)
            if integrate:
                cols = [np.interp(tt - d, s.grid_t, g) - np.interp(s.start - d, s.grid_t, g)
                        for g in sigs]
                base = np.full(len(tt), y0)
            else:
                cols = [np.interp(tt - d, s.grid_t, g, left=0.0) for g in sigs]
                base = y0 * np.exp(-rel / tau)
            if drift:
                cols.append(tt - s.start)
            for g in range(groups):
                cols.append((1.0 - np.exp(-rel / tau)) if s.bias_group == g
                            else np.zeros(len(tt)))
            if free_start and not integrate:
                cols.append(np.exp(-rel / tau))
                base = np.zeros(len(tt))
            rows.append(np.column_stack(cols))
            ys.append(s.meas[sel])
            offs.append(base)
        if free_start:                      # each stretch's own start column, zero elsewhere
            n_shared = rows[0].shape[1] - 1
            total = n_shared + len(rows)
            rows = [np.column_stack([r[:, :n_shared], np.zeros((len(r), i)), r[:, n_shared:],
                                     np.zeros((len(r), total - n_shared - i - 1))])
                    for i, r in enumerate(rows)]
        a, y, off = np.vstack(rows), np.concatenate(ys), np.concatenate(offs)
        k, *_ = np.linalg.lstsq(a, y - off, rcond=None)
        pred = a @ k + off
        return float(np.mean((y - pred) ** 2)), k, pred, y

    lo, hi = taus
    if isinstance(delays, tuple):
        d_lo, d_hi = delays
        d_grid = list(np.arange(d_lo, d_hi + 1e-9, 0.02))
    else:
        d_lo = d_hi = float(delays)
        d_grid = [d_lo]
    best = (math.inf, lo, d_lo)
    for tau in np.geomspace(lo, hi, 16):
        for d in d_grid:
            cost = solve(float(tau), float(d))[0]
            if cost < best[0]:
                best = (cost, float(tau), float(d))
    _, tau, d = best
    step_tau, step_d = (hi / lo) ** (1 / 15), 0.02
    for _ in range(8):                  # coordinate search with shrinking steps
        for cand_tau in (tau / step_tau, tau, tau * step_tau):
            for cand_d in (d - step_d, d, d + step_d):
                if not lo <= cand_tau <= hi or not d_lo <= cand_d <= d_hi:
                    continue
                cost = solve(cand_tau, cand_d)[0]
                if cost < best[0]:
                    best = (cost, cand_tau, cand_d)
        _, tau, d = best
        step_tau, step_d = math.sqrt(step_tau), step_d / 2
    _, k, pred, y = solve(tau, d)
    return tau, d, k, pred, y


def _trapz(y: np.ndarray, x: np.ndarray) -> float:
    """The trapezoidal integral of y over x."""
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(x)))


def _r2(y: np.ndarray, pred: np.ndarray) -> float:
    var = float(np.var(y))
    return 1.0 - float(np.mean((y - pred) ** 2)) / var if var > 0 else 0.0


def _airborne(f: FlightData, t: np.ndarray) -> np.ndarray:
    st = _hold(f.nav_t, f.state, t)
    return (st == FLYING) | (st == HOVERING)


def _command_stretches(f: FlightData, active: np.ndarray, min_s: float,
                       columns: list[np.ndarray], meas: np.ndarray) -> list[_Stretch]:
    """One stretch per run of commands where ``active`` holds (airborne), the inputs held."""
    out = []
    ok = active & _airborne(f, f.cmd_t)
    for i, j in _stretches(f.cmd_t, ok, min_s):
        ts, te = f.cmd_t[i], f.cmd_t[j - 1]
        grid = np.arange(ts, te + GRID_S, GRID_S)
        inputs = [_hold(f.cmd_t[i:j], c[i:j], grid) for c in columns]
        m = (f.nav_t >= ts - 0.2) & (f.nav_t <= te + 0.2)
        if m.sum() >= 5:
            out.append(_Stretch(grid, inputs, f.nav_t[m], meas[m], ts, te, True))
    return out


# ---- channels ------------------------------------------------------------------------------

def fit_tilt(flights: list[FlightData]) -> ChannelFit:
    """Roll and pitch: command x euler_angle_max -> phi, theta, one stretch per held command."""
    stretches: list[_Stretch] = []
    spread = []
    for f in flights:
        if len(f.cmd_t) < 2 or len(f.nav_t) < 2:
            continue
        cmd = f.cmd
        # a change of command starts a new stretch: each is one step held
        change = np.r_[True, np.any(np.diff(cmd[:, 1:3], axis=0) != 0, axis=1)]
        run = np.cumsum(change)
        progressive = cmd[:, 0] != 0
        for r in np.unique(run[progressive]):
            active = (run == r) & progressive
            for group, (col, meas) in enumerate(((1, f.phi), (2, f.theta))):
                new = _command_stretches(f, active, 0.5, [cmd[:, col] * f.emax_deg], meas)
                for st in new:
                    st.bias_group = group
                stretches += new
        spread.append(cmd[progressive, 1:3].ravel() * f.emax_deg)
    if not stretches:
        return ChannelFit("tilt", False, why="no command held 0.5 s or more in flight")
    if float(np.std(np.concatenate(spread))) < MIN_TILT_STD_DEG:
        return ChannelFit("tilt", False, why="the roll and pitch commands hardly change: fly "
                          "steps forward, back, left and right ('ardrone-gcs fly --excite')")
    tau, d, k, pred, y = _fit_lag(stretches, delays=(0.0, MAX_DELAY_S), taus=(0.02, 2.0),
                                  groups=2)
    return _finish("tilt", y, pred, stretches, "deg",
                   {"tau_tilt_s": tau, "command_delay_s": d, "tilt_gain": float(k[0]),
                    "trim_bias_phi_deg": float(k[1]), "trim_bias_theta_deg": float(k[2])})


def fit_speed(flights: list[FlightData]) -> ChannelFit:
    """The measured tilt -> the navdata speed (world frame), every airborne stretch, with the
    tilt's trim bias (the attitude offset a flat trim removes) as two more unknowns."""
    stretches, spread = [], []
    sin1 = math.sin(math.radians(1.0))
    for f in flights:
        air = (f.state == FLYING) | (f.state == HOVERING)
        for i, j in _stretches(f.nav_t, air, 2.0):
            t0, t1 = f.nav_t[i], f.nav_t[j - 1]
            grid = np.arange(t0, t1 + GRID_S, GRID_S)
            ts = f.nav_t[i:j]
            th, ph, ps = (np.interp(grid, ts, a[i:j]) for a in (f.theta, f.phi, f.psi))
            fwd = -np.sin(np.radians(th)) / sin1            # steady forward speed per unit G
            right = np.sin(np.radians(ph)) / sin1
            h = np.radians(ps)
            sh, ch = np.sin(h), np.cos(h)
            hs = np.radians(f.psi[i:j])
            mx = f.vx[i:j] * np.sin(hs) + f.vy[i:j] * np.cos(hs)
            my = f.vx[i:j] * np.cos(hs) - f.vy[i:j] * np.sin(hs)
            # world x: G (fwd sh + right ch) - G b_theta sh + G b_phi ch; world y alike
            stretches.append(_Stretch(grid, [fwd * sh + right * ch, -sh, ch], ts, mx, t0, t1, False))
            stretches.append(_Stretch(grid, [fwd * ch - right * sh, -ch, -sh], ts, my, t0, t1, False))
            spread.append(np.concatenate([th, ph]))
    if not stretches:
        return ChannelFit("speed", False, why="no airborne stretch of 2 s or more in the log")
    if float(np.std(np.concatenate(spread))) < MIN_TILT_STD_DEG:
        return ChannelFit("speed", False, why="the drone hardly tilted: fly steps forward, back, "
                          "left and right ('ardrone-gcs fly --excite')")
    # the navdata's speeds lag its attitude (navdata_delay_s): the tilt leads by that much
    tau, d, k, pred, y = _fit_lag(stretches, delays=(0.0, MAX_NAVDATA_DELAY_S), taus=(0.1, 10.0))
    g = float(k[0])
    return _finish("speed", y, pred, stretches, "mm/s",
                   {"tau_speed_s": tau, "navdata_delay_s": d, "speed_gain_navdata_mm_s": g,
                    "trim_bias_theta_deg": float(k[1]) / g if g else 0.0,
                    "trim_bias_phi_deg": float(k[2]) / g if g else 0.0})


def fit_climb(flights: list[FlightData]) -> ChannelFit:
    """gaz x control_vz_max -> vz, one stretch per climb or descent held on command (in
    between, the firmware holds the altitude by itself)."""
    stretches: list[_Stretch] = []
    spread = []
    up_seen = down_seen = False
    for f in flights:
        if len(f.cmd_t) < 2:
            continue
        gaz = f.cmd[:, 3]
        vz = f.vz if float(np.std(f.vz)) > 1.0 else np.gradient(f.alt, f.nav_t)
        change = np.r_[True, np.diff(gaz) != 0]
        run = np.cumsum(change)
        g = gaz * f.vz_max
        for r in np.unique(run[gaz != 0]):
            active = (run == r) & (gaz != 0)
            stretches += _command_stretches(f, active, 0.8, [np.maximum(g, 0), np.minimum(g, 0)], vz)
        spread.append(gaz)
        up_seen = up_seen or bool(np.any(gaz > 0.05))
        down_seen = down_seen or bool(np.any(gaz < -0.05))
    if not stretches or float(np.std(np.concatenate(spread))) < MIN_COMMAND_STD:
        return ChannelFit("climb", False, why="no climb or descent held 0.8 s or more on "
                          "command: fly altitude steps ('ardrone-gcs fly --excite')")
    tau, d, k, pred, y = _fit_lag(stretches, delays=(0.0, MAX_DELAY_S), taus=(0.05, 10.0),
                                  free_start=True)
    values = {"tau_climb_s": tau, "climb_delay_s": d}
    if up_seen:
        values["climb_gain"] = float(k[0])
    if down_seen:
        values["descent_gain"] = float(k[1])
    return _finish("climb", y, pred, stretches, "mm/s", values)


def fit_yaw(flights: list[FlightData], command_delay_s: float | None) -> ChannelFit:
    """yaw x control_yaw -> psi (the integral of the lagged rate), with a drift; the delay is
    the tilt channel's (psi alone cannot tell a delay from a lag)."""
    stretches, spread = [], []
    for f in flights:
        if len(f.cmd_t) < 2:
            continue
        air = (f.state == FLYING) | (f.state == HOVERING)
        for i, j in _stretches(f.nav_t, air, 2.0):
            t0, t1 = f.nav_t[i], f.nav_t[j - 1]
            grid = np.arange(t0 - MAX_DELAY_S, t1 + GRID_S, GRID_S)
            u = _hold(f.cmd_t, f.cmd[:, 4] * f.yaw_max_deg_s, grid)   # hover: 0 (flag 0)
            stretches.append(_Stretch(grid, [u], f.nav_t[i:j], f.psi[i:j], t0, t1, False))
            spread.append(_hold(f.cmd_t, f.cmd[:, 4], f.nav_t[i:j]))
    if not stretches or float(np.std(np.concatenate(spread))) < MIN_COMMAND_STD:
        return ChannelFit("yaw", False, why="no turn on command in the log: fly turns left and "
                          "right ('ardrone-gcs fly --excite')")
    delay = command_delay_s if command_delay_s is not None else 0.0
    tau, d, k, pred, y = _fit_lag(stretches, delays=delay, taus=(0.005, 1.0), integrate=True,
                                  drift=True)
    values = {"yaw_rate_gain": float(k[0]), "tau_yaw_s": tau, "yaw_drift_deg_s": float(k[1])}
    return _finish("yaw", y, pred, stretches, "deg", values)


def fit_odometry(flights: list[FlightData], min_gap_s: float = 1.0,
                 navdata_delay_s: float = 0.0) -> ChannelFit:
    """The navdata displacement between tag fixes (about ``min_gap_s`` apart) against the
    fixes': odometry = scale x true + the integral of a constant body-frame bias.

    The speeds are integrated over exactly the fixes' interval (interpolated at its ends: the
    navdata's samples do not fall on the pictures' instants), each speed taken as of
    ``navdata_delay_s`` before it was received (the speed channel's delay)."""
    rows, ys = [], []
    samples = 0
    for f in flights:
        if len(f.nav_t) < 3:
            continue
        vt = f.nav_t - navdata_delay_s                   # when each speed was true
        fx = [x for x in f.fixes if vt[0] <= x[0] <= vt[-1]]
        pairs = []
        a = 0
        for b in range(1, len(fx)):
            if fx[b][0] - fx[a][0] >= min_gap_s:
                if fx[b][0] - fx[a][0] <= 3 * min_gap_s:
                    pairs.append((fx[a], fx[b]))
                a = b
        for (ta, xa, ya, yawa), (tb, xb, yb, _) in pairs:
            inside = (vt > ta) & (vt < tb)
            if inside.sum() < 2:
                continue
            t = np.concatenate([[ta], vt[inside], [tb]])
            vx, vy = (np.interp(t, vt, v) for v in (f.vx, f.vy))
            psi = np.interp(t, f.nav_t, f.psi)
            off = yawa - float(np.interp(ta, f.nav_t, f.psi))      # the fix corrects psi
            h = np.radians(psi + off)
            s, c = np.sin(h), np.cos(h)
            wx = vx * s + vy * c
            wy = vx * c - vy * s
            odo = np.array([_trapz(wx, t), _trapz(wy, t)])
            true = np.array([xb - xa, yb - ya])
            ib = np.array([[_trapz(s, t), _trapz(c, t)], [_trapz(c, t), _trapz(-s, t)]])
            rows.append(np.column_stack([true, ib]))
            ys.append(odo)
            samples += 1
    if samples < 5:
        return ChannelFit("odometry", False, why=f"{samples} pairs of tag fixes about "
                          f"{min_gap_s:g} s apart (at least 5 needed): fly over the tags")
    a_m, y = np.vstack(rows), np.concatenate(ys)
    if float(np.sqrt(np.mean(a_m[:, 0] ** 2))) < 50.0:
        return ChannelFit("odometry", False, why="the drone hardly moved between tag fixes")
    k, *_ = np.linalg.lstsq(a_m, y, rcond=None)
    pred = a_m @ k
    fit = ChannelFit("odometry", True, {"odometry_scale": float(k[0]),
                                        "odometry_bias_forward_mm_s": float(k[1]),
                                        "odometry_bias_right_mm_s": float(k[2])},
                     _r2(y, pred), float(np.sqrt(np.mean((y - pred) ** 2))), "mm", samples)
    fit.measured, fit.predicted, fit.times = y, pred, np.arange(len(y), dtype=float)
    if fit.r2 is not None and fit.r2 < MIN_R2:
        fit.ok, fit.why = False, f"the fit explains only {fit.r2:.0%} of the displacements"
    return fit


def _finish(name: str, y: np.ndarray, pred: np.ndarray, stretches: list[_Stretch], unit: str,
            values: dict[str, float]) -> ChannelFit:
    r2 = _r2(y, pred)
    fit = ChannelFit(name, r2 >= MIN_R2, values, r2, float(np.sqrt(np.mean((y - pred) ** 2))),
                     unit, int(len(y)))
    fit.measured, fit.predicted = y, pred
    fit.times = np.arange(len(y), dtype=float)
    if not fit.ok:
        fit.why = f"the fit explains only {r2:.0%} of the variance (noisy or too little motion)"
    return fit


# ---- all together --------------------------------------------------------------------------

@dataclass
class Identification:
    """The identified model: the scenario's ``dynamics:`` keys, the odometry, per-channel fits."""

    dynamics: dict[str, float]
    odometry_scale: float | None
    odometry_bias_mm_s: tuple[float, float] | None
    fits: list[ChannelFit]
    notes: list[str]
    #: the command scaling the log was flown with: euler_angle_max (deg), control_vz_max
    #: (mm/s), control_yaw (deg/s)
    limits: tuple[float, float, float] = (12.0, 700.0, 100.0)

    def not_identified(self) -> list[ChannelFit]:
        return [f for f in self.fits if not f.ok]

    def autopilot_constants(self) -> dict[str, float]:
        """The autopilot's drone model (``autopilot:`` keys of the station configuration) the
        identified dynamics give, for a drone flown with the same limits as the log: the
        velocity lag, the steady speed at full tilt command, the yaw rate and the climb rate
        per unit command."""
        d = self.dynamics
        emax, vz_max, yaw_max = self.limits
        out: dict[str, float] = {}
        if "tau_speed_s" in d:
            out["horizontal_tau_s"] = d["tau_speed_s"]
        if "speed_per_deg_mm_s" in d:
            out["speed_per_tilt_mm_s"] = (d["speed_per_deg_mm_s"] * math.sin(math.radians(emax))
                                          / math.sin(math.radians(1.0)))
        if "yaw_rate_gain" in d:
            out["control_yaw_deg_s"] = yaw_max * d["yaw_rate_gain"]
        if "climb_gain" in d:
            out["control_vz_mm_s"] = vz_max * d["climb_gain"]
        return out


def identify(flights: list[FlightData]) -> Identification:
    """Every channel fitted; what could not be identified is said, with what to fly."""
    notes: list[str] = []
    tilt = fit_tilt(flights)
    speed = fit_speed(flights)
    climb = fit_climb(flights)
    yaw = fit_yaw(flights, tilt.values.get("command_delay_s") if tilt.ok else None)
    odo = fit_odometry(flights, navdata_delay_s=speed.values.get("navdata_delay_s", 0.0)
                       if speed.ok else 0.0)
    dyn: dict[str, float] = {}
    if tilt.ok:
        dyn["tau_tilt_s"] = tilt.values["tau_tilt_s"]
        dyn["command_delay_s"] = tilt.values["command_delay_s"]
        if abs(tilt.values["tilt_gain"] - 1.0) > 0.1:
            notes.append(f"the tilt reached {tilt.values['tilt_gain']:.2f} x the commanded one: "
                         "is control:euler_angle_max what the log says?")
    if speed.ok:
        dyn["tau_speed_s"] = speed.values["tau_speed_s"]
        dyn["navdata_delay_s"] = speed.values["navdata_delay_s"]
        if odo.ok:
            dyn["speed_per_deg_mm_s"] = (speed.values["speed_gain_navdata_mm_s"]
                                         / odo.values["odometry_scale"])
        else:
            notes.append("speed_per_deg_mm_s needs the odometry scale (tag fixes): the navdata "
                         f"reads {speed.values['speed_gain_navdata_mm_s']:.1f} mm/s per degree")
    if climb.ok:
        dyn["tau_climb_s"] = climb.values["tau_climb_s"]
        for k in ("climb_gain", "descent_gain"):
            if k in climb.values:
                dyn[k] = climb.values[k]
    if yaw.ok:
        dyn["tau_yaw_s"] = yaw.values["tau_yaw_s"]
        dyn["yaw_rate_gain"] = yaw.values["yaw_rate_gain"]
    scale = odo.values["odometry_scale"] if odo.ok else None
    bias = ((odo.values["odometry_bias_forward_mm_s"], odo.values["odometry_bias_right_mm_s"])
            if odo.ok else None)
    notes.append(f"command scaling: euler_angle_max {flights[0].emax_deg:.2f} deg, "
                 f"control_vz_max {flights[0].vz_max:g} mm/s, control_yaw "
                 f"{flights[0].yaw_max_deg_s:.1f} deg/s ({flights[0].settings_source})")
    f0 = flights[0]
    return Identification(dyn, scale, bias, [tilt, speed, climb, yaw, odo], notes,
                          (f0.emax_deg, f0.vz_max, f0.yaw_max_deg_s))


def result_yaml(ident: Identification, sources: list[str]) -> str:
    """The YAML: ``dynamics:`` (scenario keys), ``odometry_scale`` and ``odometry_bias`` (scenario
    keys too), ``fit:`` per channel (a scenario file reads and ignores it): the file is a
    simulator scenario as it stands (``--sim-config``)."""
    lines = [f"# ardrone-gcs identify: {', '.join(sources)}"]
    lines += [f"# {n}" for n in ident.notes]
    for f in ident.not_identified():
        lines.append(f"# not identified: {f.name}: {f.why}")
    lines.append("dynamics:")
    for k, v in ident.dynamics.items():
        lines.append(f"  {k}: {v:.4g}")
    if not ident.dynamics:
        lines[-1] = "dynamics: {}"
    if ident.odometry_scale is not None:
        lines.append(f"odometry_scale: {ident.odometry_scale:.4g}")
        assert ident.odometry_bias_mm_s is not None
        lines.append(f"odometry_bias: {{forward: {ident.odometry_bias_mm_s[0]:.3g}, "
                     f"right: {ident.odometry_bias_mm_s[1]:.3g}}}        # mm/s, body frame")
    ap = ident.autopilot_constants()
    if ap:
        lines.append("# the autopilot's drone model from these dynamics (the station configuration's")
        lines.append("# autopilot: section; not a scenario key):")
        lines.append("#   autopilot: {" + ", ".join(f"{k}: {v:.4g}" for k, v in ap.items()) + "}")
    lines.append("fit:")
    for f in ident.fits:
        lines.append(f"  {f.name}:")
        lines.append(f"    identified: {'true' if f.ok else 'false'}")
        if f.r2 is not None:
            lines.append(f"    r2: {f.r2:.4f}")
            lines.append(f"    residual_rms: {f.rms:.4g}        # {f.unit}")
        lines.append(f"    samples: {f.samples}")
        if not f.ok:
            lines.append(f"    why: {_quote(f.why)}")
    return "\n".join(lines) + "\n"


def _quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def plot_png(ident: Identification, path: Path) -> None:
    """Measured vs predicted per channel, one strip each (OpenCV drawing, no matplotlib)."""
    import cv2

    fits = [f for f in ident.fits if f.measured is not None and len(f.measured)]
    w, strip = 1000, 200
    img = np.full((max(1, len(fits)) * strip, w, 3), 255, np.uint8)
    for n, f in enumerate(fits):
        y0 = n * strip
        m, p = f.measured, f.predicted
        assert m is not None and p is not None
        k = min(len(m), 4000)
        idx = np.linspace(0, len(m) - 1, k).astype(int)
        lo, hi = float(min(m.min(), p.min())), float(max(m.max(), p.max()))
        span = hi - lo or 1.0

        def pts(v: np.ndarray) -> np.ndarray:
            xs = 60 + (np.arange(k) / max(1, k - 1) * (w - 80))
            ys = y0 + strip - 25 - (v[idx] - lo) / span * (strip - 50)
            return np.column_stack([xs, ys]).astype(np.int32)

        cv2.polylines(img, [pts(m)], False, (60, 60, 60), 1, cv2.LINE_AA)
        cv2.polylines(img, [pts(p)], False, (30, 30, 220), 1, cv2.LINE_AA)
        label = (f"{f.name}: measured (grey) vs predicted (red), {f.unit}; "
                 + (f"R2 {f.r2:.3f}, rms {f.rms:.3g}" if f.r2 is not None else "")
                 + ("" if f.ok else "  NOT IDENTIFIED"))
        cv2.putText(img, label, (10, y0 + 18), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 1,
                    cv2.LINE_AA)
        cv2.line(img, (0, y0 + strip - 1), (w, y0 + strip - 1), (200, 200, 200), 1)
    if not cv2.imwrite(str(path), img):
        raise OSError(f"cannot write {path}")


def summary(ident: Identification) -> list[str]:
    """Lines for the terminal: each channel's values and fit."""
    out = []
    for f in ident.fits:
        vals = ", ".join(f"{k} {v:.4g}" for k, v in f.values.items())
        fit = f"R^2 {f.r2:.3f}, rms {f.rms:.3g} {f.unit}, {f.samples} samples" if f.r2 is not None \
            else f"{f.samples} samples"
        out.append(f"{f.name:9}: {'ok ' if f.ok else 'NOT'} {vals} ({fit})"
                   + ("" if f.ok else f": {f.why}"))
    return out


__all__ = ["identify", "read_log", "result_yaml", "plot_png", "summary", "Identification",
           "ChannelFit", "FlightData"]

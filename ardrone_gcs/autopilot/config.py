"""The autopilot's constants: the seed's thresholds and limits, the failsafe timers, the drone model."""

from __future__ import annotations

from dataclasses import dataclass, replace

#: what a failsafe may do: land at once; hover, then land after its ``land_after_s``; fly back
#: slowly by dead reckoning to the last good fix (else home, the plan's first waypoint) and land
#: there (``return``; navdata_lost cannot return: without navdata there is no position, so it
#: acts as ``hover_land``)
FAILSAFE_ACTIONS = ("land", "hover_land", "return")
#: the failsafes whose action the configuration chooses
FAILSAFE_NAMES = ("battery_low", "navdata_lost", "no_fix", "fix_stale", "geofence")


@dataclass(frozen=True)
class AutopilotConfig:
    """Every number the autopilot uses (mm, mm/s, mm/s^2, degrees, seconds).

    The defaults are the seed's values where the seed gives one (chapter 5): 30 deg heading
    threshold (E1), 0.5 m near distance (E3 and the limiter's ``nearDistance``), 300 mm/s^2 and
    700 mm/s (figure 5.2). Two thresholds are tighter than the seed's so that the issue's
    100 mm landing criterion holds: ``final_mm`` (the seed's E7 range is 250 mm, see ``seed()``)
    and the profile limiter (``limiter="profile"``; ``"seed"`` runs figure 5.2 verbatim).
    """

    # state machine (seed 5.1.1)
    heading_threshold_deg: float = 30.0      # E1: |angleDifference| > 30 deg
    aligned_deg: float = 6.0                 # E2/E4: "angleDifference == 0" within this
    near_mm: float = 500.0                   # isNearDestination (E1, E3)
    final_mm: float = 60.0                   # isInDestinationRange (E7); the seed says 250
    low_velocity_mm_s: float = 60.0          # lowVelocity (E7); the seed gives no number
    # the last destination: land only once settled over it (ours; the seed lands at once)
    settle_mm: float = 25.0                  # within this of the (upwind) point ...
    settle_mm_s: float = 40.0                # ... at a smoothed speed below this ...
    settle_tau_s: float = 0.3                # (the speed's low-pass)
    settle_max_s: float = 3.0                # ... or this long after the hold at the latest
    # acceleration limiter (seed 5.1.2, figures 5.2 and 5.3)
    max_acceleration: float = 300.0          # mm/s^2
    max_velocity: float = 700.0              # mm/s
    near_distance_mm: float = 500.0          # limiter's nearDistance
    limiter: str = "profile"                 # "seed" (figure 5.2 verbatim) or "profile"
    profile_gain: float = 1.5                # 1/s: profile's velocity-to-distance slope at the end
                                             # (was 1.0: with the feed-forward's damping 1.5 holds
                                             # as still and the last 250 mm take 0.5 s less)
    profile_brake: float = 1.0               # the profile's braking parabola: this x a_max (was
                                             # 0.8: the feed-forward tracks the parabola itself)
    velocity_tau_s: float = 0.45             # s: profile's velocity error -> acceleration
    profile_feedforward: bool = True         # + the profile's rate of change (no braking lag)
    integral_gain: float = 0.0               # 1/s^2: profile's integral of the position error
                                             # (0: off since the tilt cancels the estimated
                                             # wind's drag; at 0.2 it made the hold swing
                                             # +-50 mm with a 5 s period)
    integral_max_mm_s: float = 300.0         # bound of the integral's velocity (a wind)
    integral_near_mm: float = 150.0          # integrate only this close (not while braking in)
    # wind: estimated while slow, used to hold the last destination upwind before landing
    wind_tau_s: float = 2.0                  # s: low-pass of the wind estimate
    wind_learn_mm_s: float = 250.0           # learn only below this ground speed
    wind_feedforward: bool = True            # the tilt cancels the estimated wind's drag
    wind_model_lag_s: float = 0.23           # s: command -> measured velocity, beyond tau: command
                                             # 50 ms + tilt 1/c3 = 143 ms + navdata 40 ms
                                             # (tum_ardrone's identification, sim/dynamics.py)
    landing_drift_s: float = 0.72            # s: drift during the landing = wind x this
                                             # (identified on the simulator's published dynamics:
                                             # 0.69-0.8 s in four landings at 200 mm/s; was 0.6)
    landing_brake_s: float = 0.43            # s: ... + the velocity at the land order x this
                                             # (the hover's braking: tau / (1 + its gain 3))
    hover_drift_s: float = 3.0               # s: ... + the hover's own drift (flow bias) x this:
                                             # it lasts the whole landing (landing_s)
                                             # (identified on the simulator: 124 mm at 200 mm/s)
    hover_drift_min_mm_s: float = 10.0       # only the drift beyond this (the estimator reads
                                             # 4-11 mm/s of flow bias where there is none)
    # conversion from an acceleration to a tilt command (first-order horizontal model)
    horizontal_tau_s: float = 1.72           # s: velocity lag behind the tilt (1/c1, tum_ardrone)
    speed_per_tilt_mm_s: float = 3638.0      # mm/s at full tilt (cmd 1.0 = 12 deg): 17.5 m/s x sin 12 deg,
                                             # tum_ardrone c2 (sim/dynamics.py; was 2500, a guess)
    max_tilt_cmd: float = 0.6                # |roll|, |pitch| command bound
    tilt_model: str = "lag"                  # "lag": cmd = (v + tau a) / K (cancels the drag);
                                             # "rest": cmd = tau a / K (the drag stays)
    # rotation
    yaw_gain: float = 5.0                    # 1/s: yaw rate = gain * heading error (was 2.5: the
                                             # turn's tail below 32 deg took 0.7 s)
    max_yaw_rate_deg_s: float = 80.0         # deg/s
    control_yaw_deg_s: float = 90.0          # deg/s at yaw command 1.0: the firmware's default
                                             # 100 deg/s x 0.9, the drone's identified yaw-rate
                                             # gain (tum_ardrone c6 = 90 deg/s per unit command,
                                             # sim/dynamics.py; `ardrone-gcs identify` measures it)
    # vertical
    vertical_gain: float = 1.0               # 1/s: climb rate = gain * height error
    control_vz_mm_s: float = 700.0           # mm/s at gaz 1.0 (firmware default)
    max_gaz: float = 0.5                     # |gaz| command bound
    # the drone's own manoeuvres, for the ideal flight time (measured on the simulator,
    # lockstep: TRANS_TAKEOFF lasted 4.07 s, TRANS_LANDING 3.0 s)
    takeoff_s: float = 4.1                   # s: the drone's own take-off
    landing_s: float = 3.0                   # s: the drone's own landing
    # monitor
    battery_low_pct: int = 20                # Status Verifier: below this, land / no take-off
    retry_s: float = 2.0                     # resend take-off / land when not confirmed
    # failsafes (the station's configuration sets them in its failsafes: section)
    battery_low_action: str = "return"       # battery_low: land | hover_land | return (only
                                             # to a fix within return_near_mm, else land)
    battery_land_s: float = 0.0              # s: battery_low with hover_land: hover this long
    navdata_lost_action: str = "hover_land"  # navdata_lost: land | hover_land (return = hover_land)
    no_fix_action: str = "hover_land"        # no_fix: land | hover_land | return (home)
    fix_stale_action: str = "return"         # fix_stale: land | hover_land | return
    geofence_action: str = "return"          # geofence: land | hover_land | return
    no_fix_land_s: float = 8.0               # no tag fix yet after take-off: land after this
    fix_stale_s: float = 4.0                 # fix older than this: hover until a tag is seen
    fix_fresh_s: float = 0.5                 # ...and resume once a fix is this recent
    stale_land_s: float = 30.0               # still stale after hovering this long: land
    link_land_s: float = 2.0                 # navdata lost this long: land
    geofence_margin_mm: float = 500.0        # outside the tag table's area by more: hover, land
    geofence_land_s: float = 1.0             # hover this long outside the fence, then land
    # a failsafe's return (our choices, no published source: slow, because dead reckoning's
    # error grows with speed and distance)
    return_speed_mm_s: float = 250.0         # our choice: slow, dead reckoning drifts with speed
    return_near_mm: float = 1500.0           # battery_low returns only to a fix this close
    return_timeout_s: float = 30.0           # still not back after this long: land where it is

    def action(self, failsafe: str) -> str:
        """The configured action of a failsafe ("land", "hover_land" or "return")."""
        if failsafe in FAILSAFE_NAMES:
            action = str(getattr(self, f"{failsafe}_action"))
            return "hover_land" if failsafe == "navdata_lost" and action == "return" else action
        return "land"

    def seed(self) -> "AutopilotConfig":
        """The seed's own numbers: E7 at 250 mm, figure 5.2's limiter verbatim, and the tilt
        giving the asked acceleration at rest (the drone's drag adds its own braking, as on
        the seed's drone: figure 5.3's gentle braking relies on it)."""
        return replace(self, final_mm=250.0, limiter="seed", low_velocity_mm_s=100.0,
                       tilt_model="rest", wind_feedforward=False,
                       settle_max_s=0.0)

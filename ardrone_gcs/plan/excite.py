"""The identification flight's excitation: steps of tilt, climb and turn, hover in between.

``EXCITATION`` is a list of (seconds, Motion or None = hover), flown by hand after take-off
(``ardrone-gcs fly --excite``, the identification tests): each step is short enough to stay in a
small area (a 0.5 tilt step of 1.2 s moves the drone about 0.7 m, the hover after it brakes),
and the directions alternate so that the drone comes back. Every channel ``identify`` fits gets
its own steps: pitch, roll, climb and descent, turns both ways, then combinations.
"""

from __future__ import annotations

from ardrone_gcs.messages import Motion

_H = None          # hover


def _steps() -> list[tuple[float, Motion | None]]:
    out: list[tuple[float, Motion | None]] = [(3.0, _H)]
    for sign in (1, -1, 1, -1):
        out += [(1.2, Motion(pitch=-0.5 * sign)), (1.8, _H), (1.2, Motion(pitch=0.5 * sign)), (1.8, _H)]
        out += [(1.2, Motion(roll=0.5 * sign)), (1.8, _H), (1.2, Motion(roll=-0.5 * sign)), (1.8, _H)]
    # the firmware descends twice as fast per unit of gaz as it climbs (tum_ardrone's factor 2,
    # sim/dynamics.py) and brakes a descent well above control:altitude_min: half the command
    # down keeps each descent as deep as the climb before it, well clear of the floor
    for gaz in (0.6, -0.3, 0.4, -0.2):
        out += [(2.0, Motion(gaz=gaz)), (1.5, _H)]
    for yaw in (0.6, -0.6, 0.3, -0.3, 1.0, -1.0):
        out += [(1.5, Motion(yaw=yaw)), (1.0, _H)]
    out += [(1.0, Motion(pitch=-0.3, yaw=0.5)), (1.5, _H), (1.0, Motion(pitch=0.3, yaw=-0.5)),
            (1.5, _H), (1.0, Motion(roll=0.3, gaz=0.3)), (1.5, _H),
            (1.0, Motion(roll=-0.3, gaz=-0.3)), (2.0, _H)]
    return out


EXCITATION: tuple[tuple[float, Motion | None], ...] = tuple(_steps())
DURATION_S = sum(d for d, _ in EXCITATION)


def motion_at(t: float) -> Motion | None:
    """The excitation's command ``t`` seconds after it started (None: hover, or past its end)."""
    for d, m in EXCITATION:
        if t < d:
            return m
        t -= d
    return None

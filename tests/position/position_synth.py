"""Synthetic inputs for the position tests: exact sightings from a known pose, navdata values."""

from __future__ import annotations

from dataclasses import dataclass

from ardrone_gcs.position import camera
from ardrone_gcs.position.tagfix import CIRCLE_OFFSETS_MM
from ardrone_gcs.protocol.navdata import ControlState, Demo, Navdata

FLYING = int(ControlState.FLYING) << 16


@dataclass(frozen=True)
class Sighting:
    """The fields of vision.detector.TagSighting the position layer reads."""

    value: int
    center: tuple[float, float]
    rotation_deg: float
    circles: tuple[tuple[float, float], ...]
    radius_px: float = 5.5
    confidence: float = 1.0


def sighting(value: int, tag_xy: tuple[float, float], pose: camera.CameraPose,
             model: camera.CameraModel = camera.NOMINAL) -> Sighting:
    """The exact sighting of tag ``value`` lying at ``tag_xy`` seen from ``pose`` through the
    camera ``model`` (by default the station's default model, lens included)."""
    circles = tuple(camera.floor_to_pixel(tag_xy[0] + ox, tag_xy[1] + oy, pose, model)
                    for ox, oy in CIRCLE_OFFSETS_MM)
    center = camera.floor_to_pixel(tag_xy[0], tag_xy[1], pose, model)
    return Sighting(value, center, -pose.yaw_deg, circles)


def in_picture(s: Sighting, margin: float = 4.0) -> bool:
    """True when every circle of ``s`` lies inside the 176x144 picture (with a margin in px)."""
    return all(margin <= u <= camera.WIDTH - 1 - margin and margin <= v <= camera.HEIGHT - 1 - margin
               for u, v in s.circles)


def visible(tags: dict[int, tuple[float, float]], pose: camera.CameraPose) -> list[Sighting]:
    """Exact sightings of every tag of ``tags`` wholly inside the picture seen from ``pose``."""
    out = []
    for value, xy in tags.items():
        try:
            s = sighting(value, xy, pose)
        except ValueError:
            continue
        if in_picture(s):
            out.append(s)
    return out


def navdata(psi: float = 0.0, theta: float = 0.0, phi: float = 0.0, altitude: float = 1000.0,
            vx: float = 0.0, vy: float = 0.0, vz: float = 0.0, ctrl_state: int = FLYING,
            battery: int = 80, state: int = 0, checksum_ok: bool = True, demo: bool = True) -> Navdata:
    """A decoded navdata with a demo option holding these values (angles in degrees)."""
    d = Demo(ctrl_state=ctrl_state, battery_pct=battery, theta_mdeg=theta * 1000.0, phi_mdeg=phi * 1000.0,
             psi_mdeg=psi * 1000.0, altitude_mm=int(round(altitude)), vx_mm_s=vx, vy_mm_s=vy, vz_mm_s=vz)
    return Navdata(state=state, sequence=0, vision_defined=0, demo=d if demo else None, time_us=None,
                   options={}, checksum=0, checksum_ok=checksum_ok)


class Flight:
    """A scripted flight with exact truth: the navdata under-reads speed by ``scale`` and its
    heading drifts by ``drift_deg_s`` from ``psi_offset``; pictures are exact."""

    def __init__(self, x: float, y: float, yaw: float, altitude: float = 1000.0, scale: float = 1.0,
                 drift_deg_s: float = 0.0, psi_offset: float = 0.0, t: float = 0.0) -> None:
        self.x, self.y, self.yaw, self.altitude = x, y, yaw, altitude
        self.scale, self.drift, self.psi_offset = scale, drift_deg_s, psi_offset
        self.t = t
        self.vx_world = self.vy_world = 0.0
        self.yaw_rate = 0.0
        self.roll = self.pitch = 0.0

    @property
    def psi_nav(self) -> float:
        """The heading the drone reports: true heading minus offset and drift."""
        return self.yaw - self.psi_offset - self.drift * self.t

    def pose(self) -> camera.CameraPose:
        """The true camera pose now."""
        return camera.CameraPose(self.x, self.y, self.altitude, self.yaw, self.roll, self.pitch)

    def nav(self) -> Navdata:
        """The navdata the drone sends now (body velocities scaled, heading drifted)."""
        import math
        h = math.radians(self.yaw)
        forward = self.vx_world * math.sin(h) + self.vy_world * math.cos(h)
        right = self.vx_world * math.cos(h) - self.vy_world * math.sin(h)
        return navdata(psi=self.psi_nav, theta=self.pitch, phi=self.roll, altitude=self.altitude,
                       vx=forward * self.scale, vy=right * self.scale)

    def step(self, dt: float) -> Navdata:
        """Move the truth by ``dt`` at the set velocities and return the navdata of the new instant."""
        self.t += dt
        self.x += self.vx_world * dt
        self.y += self.vy_world * dt
        self.yaw += self.yaw_rate * dt
        return self.nav()

    def error(self, cd) -> float:
        """Distance in mm between a CurrentData's position and the truth."""
        import math
        return math.hypot(cd.x - self.x, cd.y - self.y)

"""The position calculator: odometry and tag fixes blended by an extended Kalman filter.

State: world position x, y (mm), the heading offset b = true heading - navdata psi (rad, the
seed's "AxisDifference"), the odometry scale k (true distance / reported distance) and the
bias u = (uf, ur) of the reported body-frame velocity (the drone's optical flow wanders: its
hover drifts; issue 17). Each navdata moves the state by k * R(psi + b) * (v - u) * dt; each
tag fix (seed 4.2.1, from
``tagfix.solve_fix``) measures x, y and b. Pictures are late: a fix is applied at its capture
time on the stored history and the later odometry is replayed up to now. A fix whose innovation
is far outside its uncertainty is refused and counted (several refusals in a row re-anchor the
filter: then the estimate, not the tags, was wrong). A tag whose sightings disagree with the
table several times in a row, while the other tags (in the same picture, or agreeing shortly
before, the odometry carrying the estimate since) agree, is a *moved* tag: listed in ``moved``
and no longer used in this flight; when a later tag then disagrees the same way, the drone had
drifted, not the tags: the verdict is withdrawn (``revoked``) and the filter re-anchors.
Pure: time is an argument everywhere.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from ardrone_gcs.cameramodel import NOMINAL, CameraModel
from ardrone_gcs.config import EstimatorConfig
from ardrone_gcs.plan.tag_table import TagTable, tag_poses
from ardrone_gcs.position.current import CurrentData, control_major, is_flying, unknown_current_data
from ardrone_gcs.position.odometry import NavSample, Odometer, mean_angle_deg, sample_from_navdata
from ardrone_gcs.position.tagfix import (CIRCLE_OFFSETS_MM, SightingLike, TagFix, heading_offsets,
                                         rigid_fit, solve_fix, wrap_deg)
from ardrone_gcs.position.tagwatch import MovedTag, TagWatch, seen_offset
from ardrone_gcs.protocol.navdata import Navdata

__all__ = ["EstimatorConfig", "MovedTag", "PositionEstimator"]


#: the 6x6 identity the propagation's Jacobian starts from (copied, never changed)
#: the rows of the 6 x 6 identity (the state transition's rows that odometry leaves alone)
_EYE6_ROWS = tuple(tuple(1.0 if i == j else 0.0 for j in range(6)) for i in range(6))
#: the flat indices of a 6 x 6 matrix's diagonal
_DIAGONAL = np.arange(6) * 7


@dataclass(slots=True)
class _Entry:
    """The filter at one navdata instant: the sample, the state after odometry, after fixes."""

    sample: NavSample
    prior: np.ndarray
    prior_cov: np.ndarray
    post: np.ndarray
    post_cov: np.ndarray
    fixes: list[tuple[np.ndarray, np.ndarray]] = field(default_factory=list)
    anchor: tuple[np.ndarray, np.ndarray] | None = None     # (state, cov) set by a re-anchoring fix


class PositionEstimator:
    """Our position calculator: ``on_navdata``, ``on_sightings``, ``current``."""

    def __init__(self, table: TagTable | Mapping[int, tuple[float, float]],
                 config: EstimatorConfig | None = None, camera: CameraModel | None = None) -> None:
        self.tags: dict[int, tuple[float, float, float]] = tag_poses(table)   # value -> x, y, yaw
        self.config = config or EstimatorConfig()
        #: the station's model of the bottom camera (the configuration's ``camera:`` section)
        self.camera = camera if camera is not None else NOMINAL
        self.odometer = Odometer(self.config.max_step_s)
        self._history: list[_Entry] = []
        self._anchored = False
        self.last_fix_t: float | None = None
        self.last_fix: TagFix | None = None
        self.accepted = 0
        self.rejected = 0
        self.too_late = 0
        self.unusable = 0
        self._refused_in_row = 0
        self._table = dict(self.tags)                 # the table as given
        c = self.config
        # a survey flight (its plan has an area): unknown tags are mapped in flight
        self.survey = isinstance(table, TagTable) and table.area is not None
        self.provisional: dict[int, float] = {}       # survey: value -> sigma (mm) of a tag mapped in flight
        self.watch = TagWatch(self.config)            # tags found moved in this flight
        c = self.config
        # state: x, y (mm), heading offset b (rad), odometry scale k, flow bias uf, ur (mm/s)
        self._x0 = np.array([0.0, 0.0, 0.0, c.initial_scale, 0.0, 0.0])
        self._p0 = np.diag([1e8, 1e8, math.pi ** 2, c.initial_scale_sigma ** 2]
                           + [c.initial_bias_sigma_mm_s ** 2] * 2)

    # -- odometry ----------------------------------------------------------------------------
    def on_navdata(self, nav: Navdata, now: float) -> None:
        """Integrate one decoded navdata received at ``now`` (packets with a bad checksum are ignored)."""
        if not nav.checksum_ok:
            return
        sample = sample_from_navdata(nav, now - self.config.navdata_latency_s)
        if sample is not None:
            self.on_sample(sample)

    def on_sample(self, sample: NavSample) -> None:
        """Integrate one navdata sample (the unit of ``on_navdata``)."""
        if self._history and sample.t <= self._history[-1].sample.t:
            return                                   # duplicate or out of order: ignored
        self.odometer.update(sample)
        if not self._history:
            x, p = self._x0.copy(), self._p0.copy()
        else:
            last = self._history[-1]
            x, p = self._propagate(last.sample, sample, last.post, last.post_cov)
        # prior and posterior share their arrays until a fix replaces the posterior (no array
        # of an entry is ever changed in place: fixes and replays make new ones)
        self._history.append(_Entry(sample, x, p, x, p))
        horizon = sample.t - self.config.history_s
        while len(self._history) > 2 and self._history[1].sample.t < horizon:
            self._history.pop(0)

    def _propagate(self, prev: NavSample, cur: NavSample, x: np.ndarray, p: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray]:
        c = self.config
        dt = cur.t - prev.t
        if dt <= 0.0:
            return x.copy(), p.copy()
        x0, x1, b, k, uf, ur = x.tolist()                # Python floats: no numpy scalars
        vf = (prev.vx + cur.vx) / 2.0 - uf               # reported velocity less the flow's bias
        vr = (prev.vy + cur.vy) / 2.0 - ur
        h = math.radians(mean_angle_deg(prev.psi_deg, cur.psi_deg)) + b
        ch, sh = math.cos(h), math.sin(h)
        wx, wy = vr * ch + vf * sh, -vr * sh + vf * ch        # reported world velocity
        xn = np.array((x0 + k * wx * dt, x1 + k * wy * dt, b, k, uf, ur))
        f = np.array(((1.0, 0.0, k * dt * (-vr * sh + vf * ch), wx * dt, -k * dt * sh, -k * dt * ch),
                      (0.0, 1.0, k * dt * (-vr * ch - vf * sh), wy * dt, -k * dt * ch, k * dt * sh),
                      _EYE6_ROWS[2], _EYE6_ROWS[3], _EYE6_ROWS[4], _EYE6_ROWS[5]))
        # a navdata gap longer than max_step_s: the speed in between is a guess
        v_sigma = c.velocity_sigma_mm_s if dt <= c.max_step_s else c.gap_velocity_sigma_mm_s
        pn = f @ p @ f.T
        v2 = (v_sigma * dt) ** 2                            # + the process noise (diagonal)
        b2 = c.bias_walk_mm_s_sqrt_s ** 2 * dt
        pn.flat[_DIAGONAL] += (v2, v2, math.radians(c.heading_walk_deg_sqrt_s) ** 2 * dt,
                               c.scale_walk_per_sqrt_s ** 2 * dt, b2, b2)
        return xn, pn

    # -- tag fixes ---------------------------------------------------------------------------
    def on_sightings(self, sightings: Sequence[SightingLike], nav_at_capture: Navdata | None,
                     t_capture: float, now: float) -> TagFix | None:
        """Apply the tags of a picture taken at ``t_capture`` (seen at ``now``); the fix, or None.

        ``nav_at_capture`` is the navdata of the capture instant (its tilt, altitude and
        heading are used); when None, the stored sample nearest ``t_capture`` is used.
        Returns the fix when it was accepted, None when there was nothing usable or it was refused.
        """
        del now                                    # the state is propagated by navdata only
        if not sightings or not self._history:
            return None
        t_capture -= self.config.navdata_latency_s   # the capture time is that of its navdata
        i = self._index_at(t_capture)
        if i is None:
            self.too_late += 1
            return None
        sample = sample_from_navdata(nav_at_capture, t_capture) if nav_at_capture is not None else None
        if sample is None:
            sample = self._history[i].sample
        try:
            fix = solve_fix(sightings, self.tags, sample.altitude_mm, sample.phi_deg, sample.theta_deg,
                            self.config.pixel_sigma, self.camera)
        except ValueError:
            fix = None
        if fix is None:
            self.unusable += 1
            self._map_unknown(sightings, sample, i)
            return None
        for value in fix.dropped:       # disagreed with the other tags of the same picture
            seen = self._seen_at(sightings, value, sample, (fix.x, fix.y, fix.yaw_deg))
            if seen is not None:
                self._strike(value, seen, t_capture, "same picture")
        prior = self._history[i].post.copy()
        status, moved_mm = self._apply_fix(i, fix, sample.psi_deg, t_capture)
        if status == "refused" and len(fix.tags) == 1:
            value = fix.tags[0]
            pose = (float(prior[0]), float(prior[1]), sample.psi_deg + math.degrees(prior[2]))
            seen = self._seen_at(sightings, value, sample, pose)
            if seen is not None and self._revoke(value, seen, t_capture):
                status, moved_mm = self._apply_fix(i, fix, sample.psi_deg, t_capture, anchor=True)
            elif seen is not None and self.watch.corroborated(value, t_capture):
                self._strike(value, seen, t_capture, "estimate")
        elif status != "refused":
            self.watch.agreed(fix.tags, t_capture, moved_mm if status == "accepted" else math.inf)
        self._map_unknown(sightings, sample, i)
        return fix if status != "refused" else None

    # -- survey: tags mapped in flight --------------------------------------------------------
    def _map_unknown(self, sightings: Sequence[SightingLike], sample: NavSample, i: int) -> None:
        """In a survey flight, a tag not in the table seen while the estimate is sure enough is
        placed where the estimate sees it: later sightings of it give (looser) fixes, so the
        drone does not fly the whole survey on odometry. The survey's table is computed from the
        recorded sightings afterwards, never from these provisional places."""
        if not self.survey or not self._anchored:
            return
        c = self.config
        e = self._history[min(i, len(self._history) - 1)]
        x, p = e.post, e.post_cov
        sxy = math.sqrt(max(0.0, (p[0, 0] + p[1, 1]) / 2.0))
        if sxy > c.map_sigma_mm or math.degrees(math.sqrt(max(0.0, p[2, 2]))) > c.map_sigma_deg:
            return
        heading = sample.psi_deg + math.degrees(x[2])
        for s in sightings:
            v = int(s.value)
            if v in self.tags or v in self.moved or len(s.circles) != 4:
                continue
            try:
                local = heading_offsets(np.array(s.circles, dtype=float), sample.altitude_mm,
                                        sample.phi_deg, sample.theta_deg)
            except ValueError:
                continue
            h = math.radians(heading)
            ch, sh = math.cos(h), math.sin(h)
            world = np.column_stack([x[0] + local[:, 0] * ch + local[:, 1] * sh,
                                     x[1] - local[:, 0] * sh + local[:, 1] * ch])
            yaw, t, _ = rigid_fit(np.array(CIRCLE_OFFSETS_MM), world)
            self.tags[v] = (float(t[0]), float(t[1]), wrap_deg(math.degrees(yaw)))
            self.provisional[v] = max(sxy, c.fix_xy_floor_mm)

    # -- moved tags (position/tagwatch.py) -----------------------------------------------------
    @property
    def moved(self) -> dict[int, MovedTag]:
        """The tags found moved in this flight (value -> where they were seen): not used."""
        return self.watch.moved

    @property
    def revoked(self) -> list[tuple[MovedTag, int, float]]:
        """Verdicts withdrawn: (verdict, the tag that disagreed the same way, time)."""
        return self.watch.revoked

    def _seen_at(self, sightings: Sequence[SightingLike], value: int, sample: NavSample,
                 pose: tuple[float, float, float]) -> tuple[float, float] | None:
        """Where tag ``value`` of ``sightings`` lies seen from ``pose``, minus its table place."""
        where = self.tags.get(value)
        s = next((s for s in sightings if int(s.value) == value and len(s.circles) == 4), None)
        if where is None or s is None:
            return None
        return seen_offset(s.circles, sample.altitude_mm, sample.phi_deg, sample.theta_deg, pose, where)

    def _revoke(self, value: int, seen: tuple[float, float], t: float) -> bool:
        """Withdraw the verdicts ``value`` disagrees like (their tags are used again)."""
        undone = self.watch.revoke(value, seen, t)
        for m in undone:
            self.tags[m.value] = self._table[m.value]
        return bool(undone)

    def _strike(self, value: int, seen: tuple[float, float], t: float, evidence: str) -> None:
        """A disagreeing sighting of a table tag; a verdict takes the tag out of use."""
        if value in self.provisional or value not in self.tags:   # mapped in this flight
            return
        if self.watch.strike(value, seen, t, evidence) is not None:
            del self.tags[value]
            self._refused_in_row = 0    # those refusals are explained: no re-anchoring on them

    def _index_at(self, t: float) -> int | None:
        times = [e.sample.t for e in self._history]
        if t < times[0] - 1e-9:
            return None
        return max(0, bisect.bisect_right(times, t + 1e-9) - 1)

    def _apply_fix(self, i: int, fix: TagFix, psi_capture_deg: float, t_capture: float,
                   anchor: bool = False) -> tuple[str, float]:
        """Gate and apply a fix: ("accepted" | "anchored" | "refused", innovation in mm);
        ``anchor``: re-anchor on it whatever the gate says."""
        c = self.config
        z = np.array([fix.x, fix.y, math.radians(wrap_deg(fix.yaw_deg - psi_capture_deg))])
        z[:2] -= self._odometry_since(i, t_capture)
        sxy = math.hypot(fix.sigma_xy_mm, c.fix_xy_floor_mm,
                         min(self.provisional.get(v, 0.0) for v in fix.tags) if fix.tags else 0.0)
        syaw = math.radians(math.hypot(fix.sigma_yaw_deg, c.fix_yaw_floor_deg))
        r = np.diag([sxy ** 2, sxy ** 2, syaw ** 2])
        entry = self._history[i]
        innov_mm = math.inf
        if anchor or not self._anchored or self._refused_in_row + 1 >= c.reanchor_after:
            self._anchor(i, z, r)
            status = "anchored"
        else:
            innov, s = self._innovation(entry.post, entry.post_cov, z, r)
            innov_mm = math.hypot(innov[0], innov[1])
            d2 = float(innov @ np.linalg.solve(s, innov))
            if d2 > c.gate:
                self.rejected += 1
                self._refused_in_row += 1
                return "refused", innov_mm
            entry.fixes.append((z, r))
            self._replay(i)
            status = "accepted"
        self._refused_in_row = 0
        self.accepted += 1
        if self.last_fix_t is None or t_capture >= self.last_fix_t:
            self.last_fix_t = t_capture
            self.last_fix = fix
        return status, innov_mm

    def _odometry_since(self, i: int, t: float) -> np.ndarray:
        """The odometry displacement from entry ``i`` to ``t`` (a capture between two navdata)."""
        if i + 1 >= len(self._history):
            return np.zeros(2)
        a, b = self._history[i], self._history[i + 1]
        span = b.sample.t - a.sample.t
        frac = min(max((t - a.sample.t) / span, 0.0), 1.0) if span > 0 else 0.0
        return (b.prior[:2] - a.post[:2]) * frac

    def _anchor(self, i: int, z: np.ndarray, r: np.ndarray) -> None:
        """Set position and heading offset from a fix, forgetting their correlations."""
        entry = self._history[i]
        x = entry.post.copy()
        x[:3] = z
        p = np.zeros((6, 6))
        p[:3, :3] = r
        p[3:, 3:] = entry.post_cov[3:, 3:]
        entry.anchor, entry.fixes = (x, p), []
        self._anchored = True
        self._replay(i)

    @staticmethod
    def _innovation(x: np.ndarray, p: np.ndarray, z: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        innov = z - x[:3]
        innov[2] = math.atan2(math.sin(innov[2]), math.cos(innov[2]))
        return innov, p[:3, :3] + r

    def _update(self, x: np.ndarray, p: np.ndarray, z: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        innov, s = self._innovation(x, p, z, r)
        gain = p[:, :3] @ np.linalg.inv(s)
        xn = x + gain @ innov
        xn[2] = math.atan2(math.sin(xn[2]), math.cos(xn[2]))
        ikh = np.eye(6)                   # I - K H, where H = [I3 0] reads x, y and b
        ikh[:, :3] -= gain
        pn = ikh @ p @ ikh.T + gain @ r @ gain.T                 # Joseph form: stays symmetric
        return xn, pn

    def _replay(self, i: int) -> None:
        """Recompute entry ``i``'s posterior from its prior and fixes, then every later entry."""
        for j in range(i, len(self._history)):
            e = self._history[j]
            if j > i:
                prev = self._history[j - 1]
                e.prior, e.prior_cov = self._propagate(prev.sample, e.sample, prev.post, prev.post_cov)
            x, p = e.anchor if e.anchor is not None else (e.prior, e.prior_cov)
            for z, r in e.fixes:
                x, p = self._update(x, p, z, r)
            e.post, e.post_cov = x, p

    # -- output ------------------------------------------------------------------------------
    @property
    def anchored(self) -> bool:
        """True once a tag fix tied the estimate to the world frame."""
        return self._anchored

    def current(self, now: float) -> CurrentData:
        """The current data at ``now``: the state of the last navdata, predicted to ``now``
        (at most ``extrapolate_s`` ahead) with its velocity and turn rate."""
        if not self._history:
            return unknown_current_data(now)
        e = self._history[-1]
        s, x, p = e.sample, e.post, e.post_cov
        ahead = min(max(now - s.t, 0.0), self.config.extrapolate_s + self.config.navdata_latency_s)
        rate = 0.0
        if len(self._history) > 1:
            prev = self._history[-2].sample
            if 0.0 < s.t - prev.t <= self.config.max_step_s:
                rate = wrap_deg(s.psi_deg - prev.psi_deg) / (s.t - prev.t)
        x0, x1, b, k, bf, br = x.tolist()                # Python floats: no numpy scalars
        heading = s.psi_deg + math.degrees(b) + rate * ahead
        vx, vy = _world_velocity(s, heading - rate * ahead / 2.0, k, (bf, br))
        h = math.radians(heading)
        uf, ur = -bf * k, -br * k                         # flow held at 0: v = -k u
        drift = (ur * math.cos(h) + uf * math.sin(h), -ur * math.sin(h) + uf * math.cos(h))
        nav_age = now - s.t - self.config.navdata_latency_s
        p00, p11, p22 = p.item(0), p.item(7), p.item(14)        # the first three variances
        return CurrentData(
            battery_pct=s.battery_pct, control_state=control_major(s.ctrl_state),
            flying=is_flying(s.ctrl_state), emergency=s.emergency,
            x=x0 + vx * ahead, y=x1 + vy * ahead, yaw_deg=wrap_deg(heading),
            altitude_mm=s.altitude_mm + s.vz * ahead, vx=vx, vy=vy, vz=s.vz,
            fix_age_s=None if self.last_fix_t is None else max(0.0, now - self.last_fix_t),
            sigma_xy_mm=math.sqrt(max(0.0, (p00 + p11) / 2.0)),
            sigma_yaw_deg=math.degrees(math.sqrt(max(0.0, p22))),
            odometry_x=self.odometer.x, odometry_y=self.odometer.y, odometry_yaw_deg=self.odometer.yaw_deg,
            link_ok=nav_age <= self.config.link_timeout_s, time_s=now, odometry_scale=k,
            fixes_accepted=self.accepted, fixes_rejected=self.rejected, navdata_age_s=nav_age,
            hover_drift_vx=drift[0], hover_drift_vy=drift[1])


def _world_velocity(s: NavSample, heading_deg: float, scale: float,
                    bias: tuple[float, float] = (0.0, 0.0)) -> tuple[float, float]:
    h = math.radians(heading_deg)
    c, sn = math.cos(h), math.sin(h)
    vf, vr = s.vx - bias[0], s.vy - bias[1]
    return (scale * (vr * c + vf * sn), scale * (-vr * sn + vf * c))

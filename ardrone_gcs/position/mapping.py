"""The tag survey: every tag seen in recorded flights estimated jointly with the drone's track.

A pose graph solved by robust least squares (Levenberg-Marquardt on numpy, no other solver):

* unknowns: the drone's pose (x, y, heading) at each kept picture, every tag's (x, y, yaw), and
  per flight the odometry scale (the AR.Drone under-reads distance by 10-15 %) and the drift
  rate of its heading;
* odometry between consecutive pictures of a flight: the raw odometry displacement, turned into
  the frame of the earlier picture's own heading, times the flight's scale, must equal the
  displacement between the two poses seen from the earlier heading; the heading change must
  equal that of the navdata's psi less the flight's drift;
* every circle of every sighting: the circle's floor offset in the drone's heading frame (the
  ray through its pixel met with the floor at the capture's altitude and tilt, as in the tag
  fix) placed by the picture's pose must meet that circle of the tag placed by the tag's pose;
* the known tags (the anchors) are priors on their own poses.

Residuals are whitened by their sigma and weighed by a Huber loss (a misread or a moved tag
cannot drag the map). The covariance of the solution (the inverse of the Gauss-Newton Hessian,
scaled by the residuals' variance when above 1) gives each tag's sigma. Pure numpy.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from ardrone_gcs.position.posegraph import Graph, rot
from ardrone_gcs.position.tagfix import CIRCLE_OFFSETS_MM, heading_offsets, rigid_fit, wrap_deg


@dataclass(frozen=True)
class MapConfig:
    """Noise model and limits of the survey (defaults suit the AR.Drone 1.0 at 0.7-1.6 m)."""

    pixel_sigma: float = 0.5              # circle centre noise of the detector, px
    circle_floor_mm: float = 5.0          # altitude and tilt errors the pixel noise does not show
    odo_sigma_mm: float = 5.0             # odometry noise between two pictures, mm per sqrt(s) ...
    odo_fraction: float = 0.03            # ... plus this fraction of the distance flown
    odo_gap_mm_s: float = 300.0           # ... plus this per second of a navdata gap over 0.5 s
    yaw_sigma_deg: float = 0.02           # heading change noise between two pictures ...
    yaw_walk_deg_sqrt_s: float = 0.3      # ... plus a random walk (beyond the flight's drift rate)
    anchor_sigma_mm: float = 5.0          # a known tag's position: how well it was measured
    anchor_sigma_deg: float = 0.5
    frame_sigma_mm: float = 0.1           # a lone anchor defines the frame: held this tight
    frame_sigma_deg: float = 0.01
    scale_prior: float = 1.0              # the odometry scale before the data (weak prior)
    scale_prior_sigma: float = 0.5
    drift_prior_sigma_deg_s: float = 1.0  # the gyro's drift (an unknown per flight), weak prior
    huber: float = 2.5                    # whitened residuals beyond this weigh linearly
    node_every_s: float = 0.1             # at most one picture per this interval is a pose ...
    keep_sightings: int = 6               # ... but every picture of a tag seen fewer times is
    iterations: int = 60
    outlier: float = 8.0                  # whitened residual beyond which a sighting or an anchor ...
    outlier_rounds: int = 2               # ... is dropped and the graph solved again
    init_gate_mm: float = 150.0           # starting point: a fix this far (+15 % of the odometry
                                          # since the last fix) from the odometry is not used
    min_sightings: int = 3                # tags seen fewer times are listed as uncertain
    max_sigma_mm: float = 30.0            # ... as are tags less sure than this
    max_sigma_deg: float = 3.0


@dataclass(frozen=True)
class Node:
    """One picture in the graph: raw odometry, navdata heading, time, and its tags' circle
    offsets in the heading frame (value -> 4 x 2 mm)."""

    flight: int
    t: float
    odo: tuple[float, float]
    psi_deg: float
    tags: dict[int, np.ndarray]


@dataclass(frozen=True)
class SurveyedTag:
    """A tag's estimate: pose (mm, deg), one-sigma, how many pictures saw it, its anchor."""

    value: int
    x: float
    y: float
    yaw_deg: float
    sigma_mm: float
    sigma_deg: float
    sightings: int
    known: tuple[float, float, float] | None = None   # the table's pose when it was an anchor
    uncertain: bool = False

    def moved_mm(self) -> float | None:
        """How far the survey puts an anchor from where its table did (None if not an anchor)."""
        return None if self.known is None else math.hypot(self.x - self.known[0], self.y - self.known[1])

    def turned_deg(self) -> float | None:
        """How much the survey turns an anchor from its table's yaw."""
        return None if self.known is None else wrap_deg(self.yaw_deg - self.known[2])


@dataclass(frozen=True)
class SurveyResult:
    """The surveyed tags and figures of the solution."""

    tags: dict[int, SurveyedTag]
    scales: tuple[float, ...]             # odometry scale per flight (true / reported)
    circle_rms_mm: float                  # RMS circle residual
    nodes: int
    iterations: int
    dropped_pictures: int                 # pictures before a flight first saw a mapped tag
    track: list[tuple[int, float, float, float, float]] = field(default_factory=list)  # flight, t, x, y, yaw


class SurveyPicture(Protocol):
    """What the survey reads of a picture with tags (``record.sightings.Picture``)."""

    @property
    def t(self) -> float: ...
    @property
    def odo_x(self) -> float: ...
    @property
    def odo_y(self) -> float: ...
    @property
    def psi_deg(self) -> float: ...
    @property
    def altitude_mm(self) -> float: ...
    @property
    def roll_deg(self) -> float: ...
    @property
    def pitch_deg(self) -> float: ...
    @property
    def tags(self) -> Sequence[tuple[int, Sequence[tuple[float, float]]]]: ...


def make_nodes(flights: Sequence[Sequence[SurveyPicture]], config: MapConfig | None = None) -> list[Node]:
    """The graph's nodes from each flight's pictures (``record.sightings.Picture``-like)."""
    cfg = config or MapConfig()
    nodes: list[Node] = []
    kept: dict[int, int] = {}                    # value -> pictures of it kept so far
    for f, pictures in enumerate(flights):
        last = -math.inf
        for p in pictures:
            rare = any(kept.get(int(v), 0) < cfg.keep_sightings for v, _ in p.tags)
            if p.t - last < cfg.node_every_s and not rare:
                continue
            tags: dict[int, np.ndarray] = {}
            for value, circles in p.tags:
                try:
                    tags[int(value)] = heading_offsets(np.array(circles, dtype=float), p.altitude_mm,
                                                       p.roll_deg, p.pitch_deg)
                except ValueError:
                    continue
            if tags:
                last = p.t
                for v in tags:
                    kept[v] = kept.get(v, 0) + 1
                nodes.append(Node(f, p.t, (p.odo_x, p.odo_y), p.psi_deg, tags))
    return nodes


def _tag_pose_from(pose: np.ndarray, local: np.ndarray) -> tuple[float, float, float]:
    """A tag's (x, y, yaw rad) from its circles' offsets ``local`` seen from ``pose``."""
    world, _ = rot(np.full(4, pose[2]), local)
    world += pose[:2]
    yaw, t, _ = rigid_fit(np.array(CIRCLE_OFFSETS_MM), world)
    return float(t[0]), float(t[1]), float(yaw)


def _initial(nodes: list[Node], known: Mapping[int, tuple[float, float, float]], cfg: MapConfig
             ) -> tuple[list[Node], dict[int, tuple[float, float, float]], list[np.ndarray], int]:
    """Poses and tags chained from the anchors along each flight (the solver's starting point);
    the nodes kept (a flight's pictures before it first sees a placed tag are dropped). A fix
    that disagrees with the odometry (a misread, a moved tag) is not used for the start."""
    placed = {v: (p[0], p[1], math.radians(p[2])) for v, p in known.items()}
    kept: list[Node] = []
    poses: list[np.ndarray] = []
    dropped = 0
    for _ in range(3):          # a flight that saw placed tags only after others placed them
        kept, poses, dropped = [], [], 0
        prev: tuple[Node, np.ndarray] | None = None
        blind = 0.0                     # odometry flown since the last fix used
        for node in nodes:
            if prev is not None and prev[0].flight != node.flight:
                prev = None
            predicted = None
            if prev is not None:
                a, pa = prev
                d = np.array(node.odo) - np.array(a.odo)
                h = math.radians(a.psi_deg)
                local = np.array([d[0] * math.cos(h) - d[1] * math.sin(h), d[0] * math.sin(h) + d[1] * math.cos(h)])
                step, _ = rot(np.array([pa[2]]), local[None, :])
                predicted = np.array([pa[0] + step[0, 0], pa[1] + step[0, 1],
                                      pa[2] + math.radians(wrap_deg(node.psi_deg - a.psi_deg))])
                blind += float(np.hypot(*local))
            pose = None
            seen = [v for v in node.tags if v in placed]
            if seen:
                local = np.vstack([node.tags[v] for v in seen])
                world = np.vstack([rot(np.full(4, placed[v][2]), np.array(CIRCLE_OFFSETS_MM))[0]
                                   + np.array(placed[v][:2]) for v in seen])
                yaw, t, _ = rigid_fit(local, world)
                fix = np.array([t[0], t[1], yaw])
                if predicted is None or math.hypot(*(fix[:2] - predicted[:2])) <= cfg.init_gate_mm + 0.15 * blind:
                    pose, blind = fix, 0.0
            if pose is None:
                pose = predicted
            if pose is None:
                dropped += 1
                continue
            for v, local in node.tags.items():
                if v not in placed:
                    placed[v] = _tag_pose_from(pose, local)
            kept.append(node)
            poses.append(pose)
            prev = (node, pose)
        if dropped == 0:
            break
    return kept, placed, poses, dropped


def _solve(graph: Graph, s: np.ndarray, cfg: MapConfig) -> tuple[np.ndarray, float, np.ndarray, int]:
    """Levenberg-Marquardt from ``s``: (state, cost, Hessian, iterations)."""
    n3m3 = 3 * graph.n + 3 * graph.m
    lam = 1e-4
    cost, h, g = graph.normal(s)
    iterations = 0
    for iterations in range(1, cfg.iterations + 1):
        a = h + np.diag(lam * np.maximum(np.diag(h), 1e-9) + 1e-9)
        try:
            step = np.linalg.solve(a, -g)
        except np.linalg.LinAlgError:
            lam *= 10.0
            continue
        trial = s + step
        new = graph.cost(trial)
        if new < cost:
            s = trial
            done = cost - new < 1e-7 * max(cost, 1.0) and float(np.max(np.abs(step[:n3m3]))) < 0.01
            cost, h, g = graph.normal(s)
            lam = max(lam / 3.0, 1e-9)
            if done:
                break
        else:
            lam *= 5.0
            if lam > 1e8:
                break
    return s, cost, h, iterations


def survey(flights: Sequence[Sequence[SurveyPicture]], known: Mapping[int, tuple[float, float, float]],
           config: MapConfig | None = None) -> SurveyResult:
    """Every tag of the flights' pictures and the flights' tracks, jointly (ValueError when no
    known tag was ever seen: nothing ties the map to the world)."""
    cfg = config or MapConfig()
    all_nodes = make_nodes(flights, cfg)
    if not any(v in known for node in all_nodes for v in node.tags):
        raise ValueError("no known tag was seen in these flights: nothing anchors the survey "
                         "(give the origin tag's table with --tags)")
    nodes, placed, poses, dropped = _initial(all_nodes, known, cfg)
    values = sorted({v for node in nodes for v in node.tags})
    s = np.concatenate([np.array(poses).ravel(),
                        np.array([placed[v] for v in values]).ravel(),
                        np.full(len(flights), cfg.scale_prior), np.zeros(len(flights))])
    anchors = dict(known)
    iterations = 0
    rejected: list[tuple[float, int]] = []
    for _ in range(cfg.outlier_rounds + 1):
        graph = Graph(nodes, values, anchors, len(flights), cfg)
        s, cost, h, its = _solve(graph, s, cfg)
        iterations += its
        bad_anchors, bad_sightings = graph.outliers(s, cfg.outlier)
        if len(anchors) - len(bad_anchors) < 1:
            bad_anchors = []
        if not bad_anchors and not bad_sightings:
            break
        for v in bad_anchors:                 # a known tag that is not where its table says
            anchors.pop(v)
        drop: dict[int, set[int]] = {}
        for i, v in bad_sightings:           # a misread or a bad picture
            drop.setdefault(i, set()).add(v)
            rejected.append((nodes[i].t, v))
        nodes = [Node(n.flight, n.t, n.odo, n.psi_deg, {v: l for v, l in n.tags.items() if v not in drop[i]})
                 if i in drop else n for i, n in enumerate(nodes)]
    n3, m3 = 3 * graph.n, 3 * graph.m
    # covariance of the tags: H^-1 restricted to them, scaled by the residual variance
    rows = sum(len(e) * e.shape[1] for e, _, _ in graph.blocks(s))
    dof = max(1, rows - graph.size)
    scale2 = 2.0 * cost / dof              # the residuals' own variance (a posteriori)
    sel = np.zeros((graph.size, m3))
    sel[n3 + np.arange(m3), np.arange(m3)] = 1.0
    try:
        cov = np.linalg.solve(h + np.eye(graph.size) * 1e-9, sel)[n3:n3 + m3] * scale2
    except np.linalg.LinAlgError:
        cov = np.full((m3, m3), np.inf)
    counts: dict[int, int] = {}
    for pictures in flights:
        for p in pictures:
            for v, _ in p.tags:
                counts[int(v)] = counts.get(int(v), 0) + 1
    tags: dict[int, SurveyedTag] = {}
    for j, v in enumerate(values):
        x, y, th = s[n3 + 3 * j:n3 + 3 * j + 3]
        cxy = cov[3 * j:3 * j + 2, 3 * j:3 * j + 2]
        sig_mm = math.sqrt(max(0.0, float(np.trace(cxy)) / 2.0))
        sig_deg = math.degrees(math.sqrt(max(0.0, float(cov[3 * j + 2, 3 * j + 2]))))
        seen = counts.get(v, 0)
        uncertain = seen < cfg.min_sightings or sig_mm > cfg.max_sigma_mm or sig_deg > cfg.max_sigma_deg
        tags[v] = SurveyedTag(v, float(x), float(y), wrap_deg(math.degrees(th)), sig_mm, sig_deg, seen,
                              known.get(v), uncertain)
    track = [(node.flight, node.t, float(s[3 * i]), float(s[3 * i + 1]), wrap_deg(math.degrees(s[3 * i + 2])))
             for i, node in enumerate(nodes)]
    return SurveyResult(tags, tuple(float(k) for k in s[n3 + m3:n3 + m3 + graph.f]), graph.circle_rms(s), graph.n,
                        iterations, dropped, track)

"""The survey's pose graph: residuals, Jacobians and normal equations (numpy only).

Blocks of whitened residuals with their Jacobians and variable indices: every circle of every
sighting (the circle placed by the picture's pose against the circle placed by the tag's pose),
the odometry between consecutive pictures of a flight (displacement seen from the earlier
heading, times the flight's scale; heading change less the flight's drift), the anchors (known
tags' poses as priors; a lone anchor held tight: it defines the frame) and weak priors on the
scales and drifts. ``normal`` assembles the Huber-weighted Gauss-Newton system with bincount.
State: 3 per pose, 3 per tag, then the scales and the drifts of the flights.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

from ardrone_gcs.position.tagfix import CIRCLE_OFFSETS_MM, wrap_deg

if TYPE_CHECKING:
    from ardrone_gcs.position.mapping import MapConfig, Node


def rot(a: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """R(a) v for clockwise angles a (n,) and vectors v (n, 2), and its derivative in a."""
    c, s = np.cos(a), np.sin(a)
    rv = np.column_stack([v[:, 0] * c + v[:, 1] * s, -v[:, 0] * s + v[:, 1] * c])
    drv = np.column_stack([-v[:, 0] * s + v[:, 1] * c, -v[:, 0] * c - v[:, 1] * s])
    return rv, drv


class Graph:
    """The problem's fixed data and its residuals, Jacobians and normal equations."""

    def __init__(self, nodes: list[Node], tag_values: list[int], known: Mapping[int, tuple[float, float, float]],
                 flights: int, cfg: MapConfig) -> None:
        self.cfg = cfg
        self.n, self.m, self.f = len(nodes), len(tag_values), flights
        self.size = 3 * self.n + 3 * self.m + 2 * self.f      # + per flight: scale, gyro drift
        col = {v: j for j, v in enumerate(tag_values)}
        self.values = list(tag_values)
        offsets = np.array(CIRCLE_OFFSETS_MM)
        on, ot, ol, oo, osig = [], [], [], [], []
        for i, node in enumerate(nodes):
            for value, local in node.tags.items():
                rng = float(np.max(np.hypot(local[:, 0], local[:, 1])))
                sig = math.hypot(cfg.circle_floor_mm, cfg.pixel_sigma * 6.0 + 0.01 * rng)
                for c in range(4):
                    on.append(i)
                    ot.append(col[value])
                    ol.append(local[c])
                    oo.append(offsets[c])
                    osig.append(sig)
        self.o_node, self.o_tag = np.array(on, int), np.array(ot, int)
        self.o_local, self.o_off = np.array(ol).reshape(-1, 2), np.array(oo).reshape(-1, 2)
        self.o_sig = np.array(osig)
        da, db, dl, dpsi, dsig, ysig, dflt, ddt = [], [], [], [], [], [], [], []
        for i in range(1, self.n):
            a, b = nodes[i - 1], nodes[i]
            if a.flight != b.flight:
                continue
            dt = b.t - a.t
            d = np.array(b.odo) - np.array(a.odo)
            h = math.radians(a.psi_deg)
            local = np.array([d[0] * math.cos(h) - d[1] * math.sin(h), d[0] * math.sin(h) + d[1] * math.cos(h)])
            da.append(i - 1)
            db.append(i)
            dl.append(local)
            dpsi.append(math.radians(wrap_deg(b.psi_deg - a.psi_deg)))
            dsig.append(cfg.odo_sigma_mm * math.sqrt(max(dt, 1e-3)) + cfg.odo_fraction * float(np.hypot(*local))
                        + cfg.odo_gap_mm_s * max(0.0, dt - 0.5))
            ysig.append(math.radians(cfg.yaw_sigma_deg + cfg.yaw_walk_deg_sqrt_s * math.sqrt(max(dt, 0.0))))
            dflt.append(a.flight)
            ddt.append(dt)
        self.d_a, self.d_b = np.array(da, int), np.array(db, int)
        self.d_l = np.array(dl).reshape(-1, 2)
        self.d_psi, self.d_sig, self.y_sig = np.array(dpsi), np.array(dsig), np.array(ysig)
        self.d_flight = np.array(dflt, int)
        self.d_dt = np.array(ddt)
        self.a_tag = np.array([col[v] for v in known if v in col], int)
        # one anchor alone defines the frame (the table's frame is its tag's): held tight
        lone = len(self.a_tag) == 1
        self.a_sig_mm = cfg.frame_sigma_mm if lone else cfg.anchor_sigma_mm
        self.a_sig_rad = math.radians(cfg.frame_sigma_deg if lone else cfg.anchor_sigma_deg)
        self.a_pose = np.array([known[v] for v in known if v in col], float).reshape(-1, 3)
        self.a_pose[:, 2] = np.radians(self.a_pose[:, 2])

    # -- residual blocks: (whitened residuals (n, r), whitened Jacobians (n, r, k), indices (n, k))
    def blocks(self, s: np.ndarray) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
        cfg, n3 = self.cfg, 3 * self.n
        poses = s[:n3].reshape(-1, 3)
        tags = s[n3:n3 + 3 * self.m].reshape(-1, 3)
        scales = s[n3 + 3 * self.m:n3 + 3 * self.m + self.f]
        drifts = s[n3 + 3 * self.m + self.f:]            # rad/s: the gyro's drift, per flight
        out = []
        # circles
        p, t = poses[self.o_node], tags[self.o_tag]
        rl, drl = rot(p[:, 2], self.o_local)
        ro, dro = rot(t[:, 2], self.o_off)
        r = p[:, :2] + rl - t[:, :2] - ro
        k = len(r)
        jac = np.zeros((k, 2, 6))
        jac[:, 0, 0] = jac[:, 1, 1] = 1.0
        jac[:, :, 2] = drl
        jac[:, 0, 3] = jac[:, 1, 4] = -1.0
        jac[:, :, 5] = -dro
        idx = np.column_stack([3 * self.o_node, 3 * self.o_node + 1, 3 * self.o_node + 2,
                               n3 + 3 * self.o_tag, n3 + 3 * self.o_tag + 1, n3 + 3 * self.o_tag + 2])
        w = 1.0 / self.o_sig
        out.append((r * w[:, None], jac * w[:, None, None], idx))
        # odometry: position
        if len(self.d_a):
            pa, pb = poses[self.d_a], poses[self.d_b]
            d = pb[:, :2] - pa[:, :2]
            ca, sa = np.cos(pa[:, 2]), np.sin(pa[:, 2])
            rt = np.column_stack([ca * d[:, 0] - sa * d[:, 1], sa * d[:, 0] + ca * d[:, 1]])   # R(a)^T d
            drt = np.column_stack([-sa * d[:, 0] - ca * d[:, 1], ca * d[:, 0] - sa * d[:, 1]])
            kf = scales[self.d_flight]
            r = rt - kf[:, None] * self.d_l
            jac = np.zeros((len(r), 2, 6))
            jac[:, 0, 0], jac[:, 1, 0] = -ca, -sa
            jac[:, 0, 1], jac[:, 1, 1] = sa, -ca
            jac[:, :, 2] = drt
            jac[:, 0, 3], jac[:, 1, 3] = ca, sa
            jac[:, 0, 4], jac[:, 1, 4] = -sa, ca
            jac[:, :, 5] = -self.d_l
            idx = np.column_stack([3 * self.d_a, 3 * self.d_a + 1, 3 * self.d_a + 2,
                                   3 * self.d_b, 3 * self.d_b + 1, n3 + 3 * self.m + self.d_flight])
            w = 1.0 / self.d_sig
            out.append((r * w[:, None], jac * w[:, None, None], idx))
            # odometry: heading
            dy = pb[:, 2] - pa[:, 2] - self.d_psi + drifts[self.d_flight] * self.d_dt
            dy = np.arctan2(np.sin(dy), np.cos(dy))
            jac = np.zeros((len(dy), 1, 3))
            jac[:, 0, 0], jac[:, 0, 1], jac[:, 0, 2] = -1.0, 1.0, self.d_dt
            idx = np.column_stack([3 * self.d_a + 2, 3 * self.d_b + 2,
                                   n3 + 3 * self.m + self.f + self.d_flight])
            w = 1.0 / self.y_sig
            out.append(((dy * w)[:, None], jac * w[:, None, None], idx))
        # anchors
        if len(self.a_tag):
            t = tags[self.a_tag]
            dxy = t[:, :2] - self.a_pose[:, :2]
            dth = np.arctan2(np.sin(t[:, 2] - self.a_pose[:, 2]), np.cos(t[:, 2] - self.a_pose[:, 2]))
            r = np.column_stack([dxy / self.a_sig_mm, dth / self.a_sig_rad])
            jac = np.zeros((len(r), 3, 3))
            jac[:, 0, 0] = jac[:, 1, 1] = 1.0 / self.a_sig_mm
            jac[:, 2, 2] = 1.0 / self.a_sig_rad
            base = n3 + 3 * self.a_tag
            out.append((r, jac, np.column_stack([base, base + 1, base + 2])))
        # scale priors
        r = (scales - cfg.scale_prior) / cfg.scale_prior_sigma
        jac = np.full((self.f, 1, 1), 1.0 / cfg.scale_prior_sigma)
        out.append((r[:, None], jac, (n3 + 3 * self.m + np.arange(self.f))[:, None]))
        sd = math.radians(cfg.drift_prior_sigma_deg_s)
        out.append(((drifts / sd)[:, None], np.full((self.f, 1, 1), 1.0 / sd),
                    (n3 + 3 * self.m + self.f + np.arange(self.f))[:, None]))
        return out

    def normal(self, s: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
        """(robust cost, H, g) at state ``s`` (Huber weights, iteratively re-weighted)."""
        size, delta = self.size, self.cfg.huber
        h = np.zeros(size * size)
        g = np.zeros(size)
        cost = 0.0
        for e, jac, idx in self.blocks(s):
            norm = np.sqrt(np.sum(e * e, axis=1))
            w = np.where(norm <= delta, 1.0, delta / np.maximum(norm, 1e-12))
            cost += float(np.sum(np.where(norm <= delta, 0.5 * norm ** 2, delta * norm - 0.5 * delta ** 2)))
            hb = np.einsum("nri,nrj->nij", jac, jac) * w[:, None, None]
            gb = np.einsum("nri,nr->ni", jac, e) * w[:, None]
            lin = idx[:, :, None] * size + idx[:, None, :]
            h += np.bincount(lin.ravel(), weights=hb.ravel(), minlength=size * size)
            g += np.bincount(idx.ravel(), weights=gb.ravel(), minlength=size)
        return cost, h.reshape(size, size), g

    def outliers(self, s: np.ndarray, limit: float) -> tuple[list[int], list[tuple[int, int]]]:
        """Anchors and sightings (node, value) whose whitened residual exceeds ``limit``."""
        blocks = self.blocks(s)
        e = blocks[0][0]
        per = np.sqrt(np.sum(e * e, axis=1))
        worst: dict[tuple[int, int], float] = {}
        for i, j, r in zip(self.o_node, self.o_tag, per):
            key = (int(i), int(self.values[j]))
            worst[key] = max(worst.get(key, 0.0), float(r))
        sightings = [k for k, r in worst.items() if r > limit]
        anchors: list[int] = []
        if len(self.a_tag):
            ea = next(b for b in blocks if b[2].shape[1] == 3 and b[1].shape[1] == 3)[0]
            for j, r in zip(self.a_tag, np.max(np.abs(ea), axis=1)):
                if r > limit:
                    anchors.append(int(self.values[j]))
        return anchors, sightings

    def cost(self, s: np.ndarray) -> float:
        delta = self.cfg.huber
        total = 0.0
        for e, _, _ in self.blocks(s):
            norm = np.sqrt(np.sum(e * e, axis=1))
            total += float(np.sum(np.where(norm <= delta, 0.5 * norm ** 2, delta * norm - 0.5 * delta ** 2)))
        return total

    def circle_rms(self, s: np.ndarray) -> float:
        e = self.blocks(s)[0][0] * self.o_sig[:, None]
        return float(np.sqrt(np.mean(np.sum(e * e, axis=1)))) if len(e) else 0.0

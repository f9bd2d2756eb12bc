"""Taps: thin wrappers that record what passes through a link's sessions, sender and estimator.

They wrap, they change nothing: every call goes to the wrapped object with the same arguments
and its result is returned as is (attributes they do not define are the wrapped object's). The
same wrappers serve DroneLink (real time) and LockstepLink, which both keep their sessions in
``navdata``/``video`` and their sender in ``sender``. Only datagrams from the drone's host are
recorded (the sessions drop the others).
"""

from __future__ import annotations

import math
import time
from typing import Any, Protocol

from ardrone_gcs.record.log import Kind


class Sink(Protocol):
    """Where the taps send what they see (a FlightRecorder, or a test's list)."""

    def datagram(self, kind: Kind, data: bytes, t_link: float) -> None: ...

    def fix(self, now: float, info: dict[str, Any]) -> None: ...


class _Tap:
    """Delegates every attribute it does not define to ``_inner``."""

    def __init__(self, inner: Any, sink: Sink) -> None:
        object.__setattr__(self, "_inner", inner)
        object.__setattr__(self, "_sink", sink)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._inner, name)

    def __setattr__(self, name: str, value: Any) -> None:
        setattr(self._inner, name, value)


class NavdataTap(_Tap):
    """A NavdataSession whose incoming datagrams are recorded as NAVDATA_RX."""

    def on_datagram(self, data: bytes, addr: Any, now: float) -> Any:
        if addr[0] == self._inner.drone[0]:
            self._sink.datagram(Kind.NAVDATA_RX, data, now)
        return self._inner.on_datagram(data, addr, now)


class VideoTap(_Tap):
    """A VideoSession whose incoming datagrams (one or a backlog) are recorded as VIDEO_RX."""

    def on_datagram(self, data: bytes, addr: Any, now: float) -> Any:
        if addr[0] == self._inner.drone[0]:
            self._sink.datagram(Kind.VIDEO_RX, data, now)
        return self._inner.on_datagram(data, addr, now)

    def on_datagrams(self, batch: list[tuple[bytes, Any]], now: float) -> Any:
        host = self._inner.drone[0]
        for data, addr in batch:
            if addr[0] == host:
                self._sink.datagram(Kind.VIDEO_RX, data, now)
        return self._inner.on_datagrams(batch, now)


class SenderTap(_Tap):
    """A CommandSender whose every produced AT datagram is recorded as AT_TX."""

    def _out(self, datagrams: list[bytes], now: float) -> list[bytes]:
        for data in datagrams:
            self._sink.datagram(Kind.AT_TX, data, now)
        return datagrams

    def send(self, cmd: Any, now: float) -> list[bytes]:
        return self._out(self._inner.send(cmd, now), now)

    def send_now(self, now: float) -> list[bytes]:
        return self._out(self._inner.send_now(now), now)

    def poll(self, now: float) -> list[bytes]:
        return self._out(self._inner.poll(now), now)


class EstimatorTap(_Tap):
    """A position estimator whose accepted tag fixes are recorded with the correction they made.

    ``current(now)`` is pure in every estimator that has it, so calling it around a fix changes
    nothing; the correction is the change of the current estimate at ``now`` caused by the fix.
    """

    def on_navdata(self, nav: Any, now: float) -> Any:
        return self._inner.on_navdata(nav, now)

    def current(self, now: float) -> Any:
        return self._inner.current(now)

    def on_sightings(self, sightings: Any, nav_at_capture: Any, t_capture: float, now: float) -> Any:
        inner = self._inner
        has_current = hasattr(inner, "current")
        start = time.thread_time()
        before = inner.current(now) if has_current else None
        spent = time.thread_time() - start
        result = inner.on_sightings(sightings, nav_at_capture, t_capture, now)
        sighted = getattr(self._sink, "sightings", None)
        if sighted is not None and sightings:
            start = time.thread_time()
            known = getattr(inner, "_table", None) or getattr(inner, "tags", {})
            sighted(now, sightings_info(sightings, nav_at_capture, t_capture, known))
            spent += time.thread_time() - start
        if result:
            start = time.thread_time()
            after = inner.current(now) if has_current else None
            spent += time.thread_time() - start
            self._sink.fix(now, fix_info(result, before, after, sightings, t_capture))
        add_cost = getattr(self._sink, "add_cost", None)
        if add_cost is not None:
            add_cost(spent)
        return result


def sightings_info(sightings: Any, nav: Any, t_capture: float, known: Any) -> dict[str, Any]:
    """What a sightings record holds: every tag of one picture, known to the table or not, with
    its four circle centres (px) and the attitude and altitude of the capture's navdata."""
    demo = getattr(nav, "demo", None)
    info: dict[str, Any] = {"t_capture": float(t_capture), "nav": None, "tags": []}
    if demo is not None:
        info["nav"] = {"seq": int(getattr(nav, "sequence", -1)), "alt": float(demo.altitude_mm),
                       "roll": float(demo.phi_mdeg) / 1000.0, "pitch": float(demo.theta_mdeg) / 1000.0,
                       "psi": float(demo.psi_mdeg) / 1000.0}
    for s in sightings:
        circles = [[float(u), float(v)] for u, v in getattr(s, "circles", ())]
        info["tags"].append({"v": int(s.value), "c": circles,
                             "conf": float(getattr(s, "confidence", 1.0)),
                             "known": int(s.value) in known})
    return info


def fix_info(result: Any, before: Any, after: Any, sightings: Any, t_capture: float) -> dict[str, Any]:
    """What a fix record holds: the tags, the fix pose and the correction of the estimate."""
    tags = getattr(result, "tags", None)
    if tags is None:
        tags = [int(s.value) for s in sightings]
    info: dict[str, Any] = {"t_capture": t_capture, "tags": [int(v) for v in tags]}
    for key, attr in (("x", "x"), ("y", "y"), ("yaw", "yaw_deg"), ("residual", "residual_mm")):
        value = getattr(result, attr, None)
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            info[key] = float(value)
    if before is not None and after is not None:
        anchor = getattr(before, "fix_age_s", 0.0) is None
        info["anchor"] = bool(anchor)
        info["dx"] = float(after.x - before.x)
        info["dy"] = float(after.y - before.y)
        info["dyaw"] = float((after.yaw_deg - before.yaw_deg + 180.0) % 360.0 - 180.0)
        info["since_fix_s"] = None if anchor or before.fix_age_s is None \
            or not math.isfinite(before.fix_age_s) else float(before.fix_age_s)
    return info


class FactoryTap(_Tap):
    """A PartsFactory whose new estimators (a plan loaded in flight) are tapped too."""

    def make_estimator(self, table: Any, config: Any) -> Any:
        return EstimatorTap(self._inner.make_estimator(table, config), self._sink)


def wrap_link(link: Any, sink: Sink) -> None:
    """Tap a DroneLink's or LockstepLink's sessions and sender in place (before ``start``)."""
    for name, tap in (("navdata", NavdataTap), ("video", VideoTap), ("sender", SenderTap)):
        inner = getattr(link, name, None)
        if inner is None:
            raise TypeError(f"cannot record {type(link).__name__}: it has no '{name}'")
        if not isinstance(inner, _Tap):
            setattr(link, name, tap(inner, sink))


def wrap_estimator(estimator: Any, sink: Sink) -> Any:
    """The estimator, tapped (None stays None)."""
    if estimator is None or isinstance(estimator, EstimatorTap):
        return estimator
    return EstimatorTap(estimator, sink)


def wrap_factory(factory: Any, sink: Sink) -> Any:
    """The factory, tapped so that later estimators are recorded as well."""
    return factory if isinstance(factory, FactoryTap) else FactoryTap(factory, sink)

"""The post-flight report of an analysed Flight: text lines, the map PNG and the telemetry CSV."""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path
from typing import Any

import cv2

from ardrone_gcs.errors import UserFileError
from ardrone_gcs.outputs import atomic_write
from ardrone_gcs.record import plot
from ardrone_gcs.record.analysis import Flight
from ardrone_gcs.record.compare import truth_errors
from ardrone_gcs.yamlfile import parse_yaml

CSV_COLUMNS = ("t_s", "navdata_t_s", "sequence", "x_mm", "y_mm", "yaw_deg", "altitude_mm",
               "vx_mm_s", "vy_mm_s", "odometry_x_mm", "odometry_y_mm", "odometry_yaw_deg",
               "fix_age_s", "sigma_xy_mm", "fixes_accepted", "fixes_rejected", "battery_pct",
               "control_state", "flying", "waypoints_reached", "truth_x_mm", "truth_y_mm",
               "truth_yaw_deg", "error_mm")


def table_and_plan(flight: Flight) -> tuple[dict[int, tuple[float, float]], list[tuple[float, float]]]:
    """The tag positions and the plan's waypoints, from the texts embedded in the log's header."""
    tags: dict[int, tuple[float, float]] = {}
    plan: list[tuple[float, float]] = []
    meta = flight.meta
    table = _yaml(meta.get("tags_yaml"), meta.get("tags"))
    if isinstance(table, dict) and isinstance(table.get("tags"), dict):
        for value, pos in table["tags"].items():
            try:
                tags[int(value)] = (float(pos["x"]), float(pos["y"]))
            except (TypeError, KeyError, ValueError):
                continue
    doc = _yaml(meta.get("plan_yaml"), meta.get("plan"))
    if isinstance(doc, dict) and isinstance(doc.get("waypoints"), list):
        for wp in doc["waypoints"]:
            try:
                plan.append((float(wp["x"]), float(wp["y"])))
            except (TypeError, KeyError, ValueError):
                continue
    return tags, plan


def _yaml(text: str | None, path: str | None) -> Any:
    if text is None and path:
        try:
            text = Path(path).read_text(encoding="utf-8")
        except OSError:
            return None
    try:
        return parse_yaml(text, "the file recorded in the log").data if text else None
    except UserFileError:
        return None


def tracks(flight: Flight) -> list[tuple[str, list[tuple[float, float]], plot.BGR]]:
    """The three tracks with their legend names and colours (truth only when simulated)."""
    out = [("odometry", flight.odometry_track, plot.ODOMETRY)]
    if flight.truth_track:
        out.append(("truth", flight.truth_track, plot.TRUTH))
    out.append(("estimate", flight.estimate_track, plot.ESTIMATE))
    return out


def write_png(flight: Flight, path: str | Path, size: tuple[int, int] = plot.SIZE) -> plot.Projection:
    """Draw the map and save it; returns the projection used."""
    tags, plan = table_and_plan(flight)
    img, proj = plot.draw_map(tags, plan, tracks(flight), size, title=flight.path.name)
    ok, png = cv2.imencode(".png", img)
    if not ok:                                  # pragma: no cover - OpenCV failure
        from ardrone_gcs.errors import UserFileError

        raise UserFileError.single(str(path), None, "cannot encode the PNG")
    atomic_write(path, png.tobytes())
    return proj


def write_csv(flight: Flight, path: str | Path) -> int:
    """The telemetry, one row per navdata estimate, with a header row; returns the row count."""
    truth = dict(flight.truth)
    f = io.StringIO(newline="")                 # the whole CSV, then one atomic write
    w = csv.writer(f)
    w.writerow(CSV_COLUMNS)
    for t, e in flight.estimates:
        tr = truth.get(t)
        err = math.hypot(e["x"] - tr["x"], e["y"] - tr["y"]) if tr and e.get("fix") is not None else None
        w.writerow([_f(t), _f(e.get("tn")), e.get("seq"), _f(e["x"]), _f(e["y"]), _f(e["yaw"]),
                    _f(e["alt"]), _f(e["vx"]), _f(e["vy"]), _f(e["ox"]), _f(e["oy"]),
                    _f(e["oyaw"]), _f(e.get("fix")), _f(e.get("sxy")), e.get("acc"),
                    e.get("rej"), e.get("bat"), e.get("ctrl"), int(bool(e.get("fly"))),
                    e.get("wp"), _f(tr["x"]) if tr else "", _f(tr["y"]) if tr else "",
                    _f(tr["yaw"]) if tr else "", _f(err)])
    atomic_write(path, f.getvalue())
    return len(flight.estimates)


def _f(v: Any) -> str:
    return "" if v is None else f"{float(v):.3f}"


def text_lines(flight: Flight) -> list[str]:
    """The report printed by ``ardrone-gcs report``."""
    m = flight.meta
    lines = [f"flight log {flight.path}", f"  {m.get('started', '?')}  {m.get('target', '?')}  "
             f"plan {m.get('plan') or '-'}  ({m.get('program', '?')})",
             f"  {flight.duration_s:.1f} s recorded, {flight.airborne_s():.1f} s airborne"]
    if flight.truncation:
        lines.append(f"  {flight.truncation}")
    bat = flight.battery()
    if bat is not None:
        per_min = (bat[0] - bat[1]) / (flight.duration_s / 60.0) if flight.duration_s > 0 else 0.0
        lines.append(f"battery: {bat[0]} % -> {bat[1]} %, used {bat[0] - bat[1]} % "
                     f"({per_min:.1f} %/min)")
    lines.append("tag hits per leg:")
    for leg in flight.legs:
        name = f"to waypoint {leg.index + 1}" if leg.index < len(table_and_plan(flight)[1]) \
            else "after the last waypoint"
        shift = (f"correction mean {leg.mean_correction_mm:.1f} mm, max {leg.max_correction_mm:.1f} mm"
                if leg.mean_correction_mm is not None else "no correction")
        gap = f", longest without a fix {leg.longest_gap_s:.1f} s" if leg.longest_gap_s is not None else ""
        tags = ",".join(map(str, leg.tags)) or "-"
        lines.append(f"  leg {leg.index + 1} ({name}, {leg.start_t:.1f}-{leg.end_t:.1f} s): "
                     f"{leg.fixes} fixes on tags {tags}"
                     + (f" ({leg.refused} refused)" if leg.refused else "") + f"; {shift}{gap}")
    corr = flight.corrections()
    if corr:
        sizes = sorted(c[1] for c in corr)
        lines.append(f"corrections: {len(corr)} (after the first fix): median {sizes[len(sizes) // 2]:.1f} mm, "
                     f"max {sizes[-1]:.1f} mm, max yaw {max(c[2] for c in corr):.2f} deg")
        bins = [(0, 1), (1, 5), (5, 20), (20, 50), (50, 200), (200, math.inf)]
        counts = [sum(lo <= v < hi for v in sizes) for lo, hi in bins]
        lines.append("  sizes: " + ", ".join(
            f"{lo:g}-{hi:g} mm: {n}" if math.isfinite(hi) else f">= {lo:g} mm: {n}"
            for (lo, hi), n in zip(bins, counts) if n))
        drift = [(c[1] / c[3], c[3], c[1]) for c in corr if c[3] and c[3] > 0]
        if drift:
            worst = max(drift)
            longest = max(drift, key=lambda d: d[1])
            lines.append(f"drift between fixes: worst {worst[0]:.0f} mm/s ({worst[2]:.1f} mm after "
                         f"{worst[1]:.2f} s); longest gap {longest[1]:.2f} s, then corrected by "
                         f"{longest[2]:.1f} mm")
    else:
        lines.append("corrections: none (fewer than two tag fixes)")
    first = next((t for t, f in flight.fixes if f.get("anchor")), None)
    if first is not None:
        lines.append(f"first fix at {first:.2f} s")
    link = flight.link
    lines.append(f"link: navdata {link.navdata} ({link.navdata_hz:.1f} Hz, {link.navdata_lost} lost, "
                 f"{link.navdata_bad} bad), video {link.video} pictures ({link.video_fps:.1f} fps, "
                 f"{link.video_kib:.0f} KiB), AT {link.at_datagrams} datagrams / {link.at_commands} "
                 f"commands ({link.at_hz:.1f} Hz"
                 + (f", longest gap {link.at_longest_gap_ms:.0f} ms)" if link.at_longest_gap_ms else ")"))
    if flight.truth:
        lines.append(f"estimate against truth (with a fix, airborne): "
                     f"{truth_errors(flight.estimates, flight.truth).line()}")
        final = _final_error(flight)
        if final is not None:
            lines.append(f"final position error {final:.0f} mm (estimate {flight.estimate_track[-1][0]:.0f}, "
                         f"{flight.estimate_track[-1][1]:.0f}; truth {flight.truth_track[-1][0]:.0f}, "
                         f"{flight.truth_track[-1][1]:.0f})")
    warnings = [(t, e) for t, e in flight.events if e.get("level") in ("warning", "error")]
    lines.append(f"events: {len(flight.events)}, of which {len(warnings)} warnings/errors")
    for t, e in warnings[:12]:
        lines.append(f"  {t:7.2f} s  {e.get('level'):7s} {e.get('text')}")
    return lines


def _final_error(flight: Flight) -> float | None:
    if not flight.estimate_track or not flight.truth_track:
        return None
    (ex, ey), (tx, ty) = flight.estimate_track[-1], flight.truth_track[-1]
    return math.hypot(ex - tx, ey - ty)

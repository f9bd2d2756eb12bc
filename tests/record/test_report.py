"""The post-flight report: text figures, the map PNG (size, tracks where the coordinates say), CSV."""

from __future__ import annotations

import csv

import cv2
import numpy as np
import pytest

from ardrone_gcs.cli import main
from ardrone_gcs.record import plot
from ardrone_gcs.record.analysis import aligned_odometry, load_flight
from ardrone_gcs.record.log import Kind, LogWriter
from ardrone_gcs.record.report import CSV_COLUMNS, table_and_plan, tracks, write_csv, write_png


def colour_at(img, px):
    col, row = px
    return tuple(int(v) for v in img[row, col])


def distance_to_polyline(p, line):
    """Pixel distance from ``p`` to the polyline through ``line`` (inf for an empty line)."""
    best = float("inf")
    for (ax, ay), (bx, by) in zip(line, line[1:] or line):
        dx, dy = bx - ax, by - ay
        length = dx * dx + dy * dy
        t = 0.0 if length == 0 else max(0.0, min(1.0, ((p[0] - ax) * dx + (p[1] - ay) * dy) / length))
        best = min(best, float(np.hypot(p[0] - ax - t * dx, p[1] - ay - t * dy)))
    return best


def test_report_png_has_its_size_and_the_three_tracks(flight, tmp_path):
    """The PNG is SIZE pixels; each track's samples are drawn in its colour at their projected
    positions wherever a track drawn after it does not pass (the estimate, last, everywhere)."""
    path, _ = flight
    f = load_flight(path)
    assert f.simulated and f.estimate_track and f.odometry_track and f.truth_track
    png = tmp_path / "map.png"
    proj = write_png(f, png)
    img = cv2.imread(str(png))
    assert img.shape == (plot.SIZE[1], plot.SIZE[0], 3)
    layers = tracks(f)
    assert [name for name, _, _ in layers] == ["odometry", "truth", "estimate"]   # drawing order
    for i, (name, points, colour) in enumerate(layers):
        later = [[proj.px(x, y) for x, y in pts] for _, pts, _ in layers[i + 1:]]
        shown = [proj.px(x, y) for x, y in points
                 if all(distance_to_polyline(proj.px(x, y), line) > 3.0 for line in later)]
        assert len(shown) >= 3, f"{name}: covered by the later tracks almost everywhere"
        wrong = [p for p in shown if colour_at(img, p) != colour]
        assert not wrong, f"{name}: {len(wrong)} of {len(shown)} uncovered samples not drawn"
        assert (img == colour).all(axis=2).sum() >= 30, f"{name}: hardly any pixel of its colour"
    # and nothing is drawn where there is nothing: far from tags, plan and tracks
    assert colour_at(img, proj.px(2500.0, 2500.0)) == plot.BACKGROUND


def test_each_track_alone_is_drawn_at_every_sample(flight):
    """Drawn on its own, every sample of every track lies on a pixel of the track's colour."""
    path, _ = flight
    f = load_flight(path)
    tags, plan = table_and_plan(f)
    assert len(tags) == 16 and plan == [(1000.0, 1000.0), (2000.0, 1000.0)]
    for name, points, colour in tracks(f):
        img, proj = plot.draw_map(tags, [], [(name, points, colour)])
        bad = [(x, y) for x, y in points if colour_at(img, proj.px(x, y)) != colour]
        assert not bad, f"{name}: {len(bad)} samples not drawn, e.g. {bad[:3]}"


def test_the_map_is_oriented_and_scaled_like_the_world(tmp_path):
    """A synthetic log: an estimate along y = 0 and a truth along y = 3000 (x 0..3000); the
    estimate is drawn below the truth, x grows to the right, both axes share one scale."""
    log = tmp_path / "synthetic.gcslog"
    table = "name: t\ntags:\n  0: {x: 0, y: 0}\n  1: {x: 3000, y: 3000}\n"
    w = LogWriter(log, {"tags_yaml": table, "plan_yaml": "waypoints: [{x: 0, y: 0}, {x: 3000, y: 0}]"})
    for i in range(31):
        t = i * 0.1
        est = {"tn": t, "seq": i + 1, "x": 100.0 * i, "y": 0.0, "yaw": 90.0, "alt": 1000.0,
               "vx": 1000.0, "vy": 0.0, "ox": 87.0 * i, "oy": 0.0, "oyaw": 90.0, "fix": 0.0,
               "sxy": 5.0, "syaw": 0.5, "k": 1.0, "acc": i, "rej": 0, "bat": 90, "ctrl": 3,
               "fly": True, "em": False, "wp": 0}
        w.write_json(Kind.ESTIMATE, t, est)
        w.write_json(Kind.TRUTH, t, {"x": 100.0 * i, "y": 3000.0, "z": 1000.0, "yaw": 90.0})
    w.close()
    f = load_flight(log)
    img, proj = plot.draw_map(*table_and_plan(f), tracks(f))
    (c0, r0), (c1, r1) = proj.px(0.0, 0.0), proj.px(3000.0, 0.0)
    (c2, r2) = proj.px(0.0, 3000.0)
    assert r0 == r1 and c1 > c0 and r2 < r0 and c2 == c0
    assert abs((c1 - c0) - (r0 - r2)) <= 1                       # one scale for x and y
    assert colour_at(img, proj.px(1500.0, 0.0)) == plot.ESTIMATE
    assert colour_at(img, proj.px(1500.0, 3000.0)) == plot.TRUTH
    assert colour_at(img, proj.px(1500.0, 1500.0)) == plot.BACKGROUND


def test_odometry_is_aligned_on_the_first_fix():
    """The raw odometry is turned and shifted so that it starts at the first fix's pose."""
    base = {"fix": None, "x": 0.0, "y": 0.0, "yaw": 0.0, "ox": 0.0, "oy": 0.0, "oyaw": 0.0}
    estimates = [(0.0, dict(base)),
                 (1.0, dict(base, fix=0.0, x=1000.0, y=1000.0, yaw=90.0, ox=0.0, oy=100.0)),
                 (2.0, dict(base, fix=0.1, x=1100.0, y=1000.0, yaw=90.0, ox=0.0, oy=200.0))]
    track = aligned_odometry(estimates, [])
    assert track[1] == pytest.approx((1000.0, 1000.0))
    assert track[2] == pytest.approx((1100.0, 1000.0))    # odometry "forward" = world +x here


def test_report_text_and_csv(flight, tmp_path, capsys):
    """The printed report has legs, corrections, battery and link lines; the CSV has a header
    row and one row per recorded estimate."""
    path, rt = flight
    out_csv = tmp_path / "t.csv"
    assert main(["report", str(path), "--csv", str(out_csv), "--png", str(tmp_path / "m.png")]) == 0
    text = capsys.readouterr().out
    for needle in ("tag hits per leg:", "leg 1 (to waypoint 1", "corrections: ", "battery: 100 %",
                   "link: navdata ", "estimate against truth", "map: ", "telemetry: "):
        assert needle in text, needle
    with open(out_csv, newline="") as f:
        rows = list(csv.reader(f))
    assert tuple(rows[0]) == CSV_COLUMNS
    f = load_flight(path)
    assert len(rows) - 1 == len(f.estimates) == rt.pipe.bundle.link.stats().navdata.accepted
    last = dict(zip(rows[0], rows[-1]))
    assert float(last["x_mm"]) == pytest.approx(f.estimates[-1][1]["x"], abs=1e-3)
    assert last["truth_x_mm"] != "" and float(last["error_mm"]) >= 0.0
    assert write_csv(f, tmp_path / "again.csv") == len(f.estimates)
    assert np.isfinite([float(r[3]) for r in rows[1:]]).all()


def test_report_of_a_cut_log_says_so(flight, tmp_path, capsys):
    """A log cut mid-record is reported up to the cut, with the message."""
    path, _ = flight
    data = path.read_bytes()
    cut = tmp_path / "cut.gcslog"
    cut.write_bytes(data[: len(data) // 2 + 3])
    assert main(["report", str(cut)]) == 0
    assert "cut or damaged record" in capsys.readouterr().out


def test_report_of_something_else_is_a_clear_error(tmp_path, capsys):
    """Not a flight log: one line naming the file, exit status 1."""
    bad = tmp_path / "notes.txt"
    bad.write_text("hello")
    assert main(["report", str(bad)]) == 1
    assert "notes.txt" in capsys.readouterr().err


def test_legs_split_fixes_by_the_waypoints_reached():
    """Fixes and refusals are counted in the leg they fall in; the anchor is not a correction."""
    from ardrone_gcs.record.analysis import legs

    estimates = [(0.0, {"wp": 0, "rej": 0}), (1.0, {"wp": 0, "rej": 1}), (2.0, {"wp": 1, "rej": 1}),
                 (3.0, {"wp": 1, "rej": 3}), (4.0, {"wp": 2, "rej": 3})]
    fixes = [(0.5, {"tags": [5], "anchor": True, "dx": 900.0, "dy": 0.0}),
             (0.8, {"tags": [5], "dx": 3.0, "dy": 4.0}),
             (2.5, {"tags": [6, 7], "dx": 0.0, "dy": 1.0}), (2.9, {"tags": [6], "dx": 0.0, "dy": 3.0})]
    out = legs(estimates, fixes, 5.0)
    assert [(leg.index, leg.start_t, leg.end_t, leg.fixes, leg.tags, leg.refused) for leg in out] == \
        [(0, 0.0, 2.0, 2, (5,), 1), (1, 2.0, 4.0, 2, (6, 7), 2), (2, 4.0, 5.0, 0, (), 0)]
    assert out[0].mean_correction_mm == 5.0 and out[1].max_correction_mm == 3.0
    assert out[0].longest_gap_s == pytest.approx(1.2) and out[2].longest_gap_s is None
